"""``gcs plan``, ``gcs upload`` and ``gcs download``: plan files shown, converted and checked,
and moved to and from the vehicle (``gcs.fly``'s workflow; here the flags and what is
printed)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from .common import (
    EXIT_FAILED,
    EXIT_OK,
    InputError,
    feasibility,
    home_arg,
    load_plan,
    print_table,
)
from .connect import open_link

SEGMENT_COLS = [("index", "#", ""), ("type", "segment", ""), ("length_m", "length m", ".1f"),
                ("duration_s", "time s", ".1f"), ("v_cr_mps", "v_cr m/s", ".1f"),
                ("ramp", "ramp", ""), ("t_alter_s", "t_alter s", ".1f"),
                ("notes", "notes", "")]


def cmd_plan(args) -> int:
    """Show a plan's segments and feasibility; write it to ``-o`` in another format."""
    mission = load_plan(args.input, home_arg(args.home))
    print(f"{args.input}: {mission.name}")
    for w in (mission.source.warnings if mission.source is not None else []):
        print(f"warning: {w}")
    report = feasibility(mission)
    try:
        if mission.segments:
            print_table(mission.segment_table(), SEGMENT_COLS)
    except ValueError:
        pass                   # no trajectory: the report's error below says why
    tot = report.totals
    length, duration = tot.get("length_m", math.nan), tot.get("duration_s", math.nan)
    if math.isfinite(length) and math.isfinite(duration):
        print(f"total: {length:.1f} m, {duration:.1f} s")
    else:                      # no trajectory: the report's errors below say why
        print("total: - (no trajectory: the plan cannot be flown as it stands, see below)")
    for w in report.warnings:
        print(f"warning: {w}")
    for e in report.errors:
        print(f"infeasible: {e}")
    if args.output:
        from ..formats import save

        try:
            dropped = save(mission, args.output)
        except (ValueError, OSError) as exc:
            raise InputError(str(exc)) from exc
        print(f"wrote {args.output}")
        for d in dropped:
            if d.startswith("normalised: ") or d.startswith("complex item "):
                print(f"  {d}")            # what the TOML path / an edit changed
            else:
                print(f"  {Path(args.output).suffix} cannot hold: {d}")
    if args.check:
        print("feasible" if report.ok else "NOT feasible")
        return EXIT_OK if report.ok else EXIT_FAILED
    return EXIT_OK


def print_placement(placement, cmd: str, force: bool = False) -> bool:
    """Print what placing the plan did and, if it must not be flown (``placement.error``),
    why: as a warning with ``force``, else as the refusal. True if it may go on."""
    for n in placement.notes:
        print(f"note: {n}")
    if not placement.error:
        return True
    for e in placement.infeasible:
        print(f"infeasible: {e}", file=sys.stderr)
    print(f"gcs {cmd}: {'warning' if force else 'refused'}: {placement.error}", file=sys.stderr)
    return force


def cmd_upload(args) -> int:
    """Upload a plan (mission, fence, rally and the params it needs), placed at the vehicle."""
    mission = load_plan(args.input, home_arg(args.home))
    report = feasibility(mission)
    if not report.ok and not args.force:
        for e in report.errors:
            print(f"infeasible: {e}", file=sys.stderr)
        print("gcs upload: refused (the plan is not feasible; --force uploads anyway)",
              file=sys.stderr)
        return EXIT_FAILED
    with open_link(args) as link:
        from ..fly.prepare import Refused, prepare_upload
        from ..fly.ranges import OutOfRange
        from ..fly.transfer import upload_plan

        try:
            placement = prepare_upload(link, mission, args.keep_home, force=args.force)
        except OutOfRange as exc:
            raise InputError(str(exc)) from None
        except Refused as exc:
            print_placement(exc.placement, "upload")
            return EXIT_FAILED
        if not print_placement(placement, "upload", force=args.force):
            return EXIT_FAILED
        up = upload_plan(link, placement)
        for note in up.notes:
            print(note if note.startswith("param ") else f"note: {note}")
        print(f"uploaded {up.n_items} mission items"
              + (f", {up.n_fence} fence items" if up.n_fence else "")
              + (f", {up.n_rally} rally points" if up.n_rally else ""))
        for d in up.dropped:
            print(f"note: not expressible as mission items: {d}")
    return EXIT_OK


def cmd_download(args) -> int:
    """Download the vehicle's mission, fence and rally points into a plan file."""
    from ..fly.transfer import download_plan
    from ..formats import save

    with open_link(args) as link:
        try:
            got = download_plan(link, name=f"downloaded from {args.connect}")
        except ValueError as exc:
            raise InputError(str(exc)) from exc
    try:
        dropped = save(got.mission, args.output)
    except (ValueError, OSError) as exc:
        raise InputError(str(exc)) from exc
    print(f"downloaded {got.n_items} mission items, {got.n_fence} fence, {got.n_rally} rally"
          f" -> {args.output}")
    for d in dropped:
        print(f"  {Path(args.output).suffix} cannot hold: {d}")
    return EXIT_OK
