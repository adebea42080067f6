"""``gcs plan``, ``gcs upload`` and ``gcs download``: plan files shown, converted and checked,
and moved to and from the vehicle; ``place`` puts a plan where the vehicle is (also for fly)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from ..link.constants import M
from ..link.vehicle import VehicleLink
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


def check_vehicle_ranges(link: VehicleLink, mission) -> None:
    """The plan's settings checked against the connected vehicle's own param metadata
    (``VehicleLink.param_metadata``); InputError (exit 2) naming the setting, the param and
    the vehicle's range. Without metadata the table's check (at load) stands, silently.

    A file's planning speed outside the vehicle range (``ItemSource.speed_mps``: a plan made
    for another vehicle type, previewed at the nearest speed in range) is checked here, and
    only here: refused if it lies outside this vehicle's range (its metadata, else the
    navigation param table's, PX4's), else flown at the nearest speed the plan model takes."""
    from flightplan.component_metadata import bounds_of

    from ..formats.qgc_plan import clamp_speed

    meta = link.param_metadata()
    bounds = bounds_of(meta) if meta else None
    src = mission.source
    if src is not None and src.speed_mps is not None and \
            mission.settings.v_cr_mps == clamp_speed(src.speed_mps)[0]:
        try:
            mission.settings._replace(v_cr_mps=src.speed_mps).checked(bounds)
        except ValueError as exc:
            whose = ("the vehicle's own range (its param metadata)" if meta else
                     "the vehicle range (the vehicle offers no param metadata: PX4's)")
            raise InputError(f"the plan's planning speed {src.speed_mps:g} m/s (a plan made "
                             f"for another vehicle type?): {exc}: outside {whose}") from None
        print(f"note: the plan's speed {src.speed_mps:g} m/s is within the vehicle's range but "
              f"not the plan model's: flown at {mission.settings.v_cr_mps:g} m/s")
    if not meta:
        return
    try:
        mission.check(bounds=bounds)
    except ValueError as exc:
        raise InputError(f"{exc}: outside the vehicle's own range (its param metadata)") \
            from None


def place(link: VehicleLink, mission, keep_home: bool, cmd: str, force: bool = False):
    """The plan placed at the vehicle (``gcs.fly.placement.place_plan``), its notes printed;
    None (after printing why) if it must not be flown, unless ``force``."""
    from ..fly.placement import first_waypoint_limit, place_plan, vehicle_home

    home = vehicle_home(link)
    home_local = link.state.home_local_ned
    limit, note = first_waypoint_limit(link)
    if note:
        print(f"note: {note}")
    placement = place_plan(mission, home, keep_home=keep_home, max_first_wp_m=limit)
    placement.vehicle_home_local_ned = home_local
    for n in placement.notes:
        print(f"note: {n}")
    if placement.error:
        print(f"gcs {cmd}: {'warning' if force else 'refused'}: {placement.error}",
              file=sys.stderr)
        return placement if force else None
    report = feasibility(placement.mission)
    if not report.ok:
        for e in report.errors:
            print(f"infeasible: {e}", file=sys.stderr)
        print(f"gcs {cmd}: {'warning' if force else 'refused'}: the plan is not feasible "
              "where it is flown", file=sys.stderr)
        return placement if force else None
    return placement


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
        from ..fly.flight import apply_params

        check_vehicle_ranges(link, mission)
        placement = place(link, mission, args.keep_home, "upload", force=args.force)
        if placement is None:
            return EXIT_FAILED
        mission = placement.mission

        for note in apply_params(link, mission.vehicle_params()):
            print(note if note.startswith("param ") else f"note: {note}")
        items = mission.to_items()
        link.upload(items, M.MAV_MISSION_TYPE_MISSION, progress=None)
        fence, rally = mission.fence_items(), mission.rally_items()
        if fence:
            link.upload(fence, M.MAV_MISSION_TYPE_FENCE)
        if rally:
            link.upload(rally, M.MAV_MISSION_TYPE_RALLY)
        print(f"uploaded {len(items)} mission items"
              + (f", {len(fence)} fence items" if fence else "")
              + (f", {len(rally)} rally points" if rally else ""))
        for d in mission.dropped_for_items():
            print(f"note: not expressible as mission items: {d}")
    return EXIT_OK


def cmd_download(args) -> int:
    """Download the vehicle's mission, fence and rally points into a plan file."""
    from ..formats import save
    from ..plan import Mission

    with open_link(args) as link:
        items = link.download(M.MAV_MISSION_TYPE_MISSION)
        fence = link.download(M.MAV_MISSION_TYPE_FENCE)
        rally = link.download(M.MAV_MISSION_TYPE_RALLY)
        home = link.wait_home(5.0)
    try:
        mission = Mission.from_items(items, home, name=f"downloaded from {args.connect}",
                                     fence=Mission.fence_from_items(fence),
                                     rally=Mission.rally_from_items(rally), keep_items=True)
    except ValueError as exc:
        raise InputError(f"the vehicle's mission cannot be expressed as a plan: {exc}") \
            from exc
    try:
        dropped = save(mission, args.output)
    except (ValueError, OSError) as exc:
        raise InputError(str(exc)) from exc
    print(f"downloaded {len(items)} mission items, {len(fence)} fence, {len(rally)} rally"
          f" -> {args.output}")
    for d in dropped:
        print(f"  {Path(args.output).suffix} cannot hold: {d}")
    return EXIT_OK
