"""`gcs`: the ground station's headless command line, a thin layer over the gcs library.

    gcs plan IN [-o OUT] [--check]
    gcs upload IN [--keep-home]
    gcs download -o OUT
    gcs param list | get NAME | set NAME VALUE
    gcs command arm | disarm | takeoff [ALT] | land | rtl | hold | mode NAME
    gcs fly IN [--offboard] [--keep-home] [--takeover] [--on-cancel hold|rtl|land|none]
            [--tlog PATH] [--summary-json PATH] [--report DIR]
    gcs report TLOG -o DIR [--plan FILE]

Every command that talks to a vehicle takes --connect URL (pymavlink syntax, default
udpin:0.0.0.0:14550) and --sysid N. Exit codes: 0 success, 1 a flight that did not complete or
an infeasible plan with --check, or a flight interrupted by Ctrl-C, 2 bad input (file,
arguments), 3 no vehicle, a busy UDP port, an armed vehicle without --takeover, or a refused
command.

Ctrl-C during `gcs fly` puts the vehicle in HOLD (--on-cancel: hold, rtl, land or none) and
still writes the summary, with completed false and the reason.

A TOML plan is defined in metres from its home: `gcs fly` and `gcs upload` place it at the
vehicle's home (HOME_POSITION) when that is elsewhere, and say so; --keep-home flies it where
the file says.  A plan whose first waypoint is farther from the vehicle's home than the
vehicle's MIS_DIST_1WP (PX4's default 900 m if the vehicle has none) is refused with both
positions (exit 1, as an infeasible plan).
"""

from __future__ import annotations

import argparse
import errno
import json
import math
import os
import socket
import sys
import time
from pathlib import Path

from .client import (
    DEFAULT_URL,
    PX4_MODES,
    CommandError,
    LinkError,
    MissionError,
    ParamError,
    VehicleLink,
)

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_VEHICLE = 0, 1, 2, 3
M_LANDED_ON_GROUND = 1          # MAV_LANDED_STATE_ON_GROUND


ON_CANCEL = ("hold", "rtl", "land", "none")     # gcs.flight.ON_CANCEL


class InputError(Exception):
    """Bad file or argument (exit 2)."""


def _load(path: str):
    from .formats import load

    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    try:
        return load(path)
    except (ValueError, KeyError, TypeError, OSError) as exc:
        raise InputError(str(exc)) from exc


def _feasibility(mission):
    from .feasibility import check

    return check(mission)


def _print_table(rows: list[dict], cols: list[tuple[str, str, str]]) -> None:
    """cols: (key, header, format)."""
    cells = [[h for _, h, _ in cols]]
    for r in rows:
        line = []
        for key, _, fmt in cols:
            v = r.get(key, "")
            if isinstance(v, float) and not math.isfinite(v):
                v = "-"
            line.append(format(v, fmt) if (fmt and isinstance(v, int | float)) else str(v))
        cells.append(line)
    widths = [max(len(c[i]) for c in cells) for i in range(len(cols))]
    for i, c in enumerate(cells):
        print("  ".join(x.rjust(w) if j else x.ljust(w) for j, (x, w) in
                        enumerate(zip(c, widths, strict=True))))
        if i == 0:
            print("  ".join("-" * w for w in widths))


SEGMENT_COLS = [("index", "#", ""), ("type", "segment", ""), ("length_m", "length m", ".1f"),
                ("duration_s", "time s", ".1f"), ("v_cr_mps", "v_cr m/s", ".1f"),
                ("ramp", "ramp", ""), ("t_alter_s", "t_alter s", ".1f"),
                ("notes", "notes", "")]


def cmd_plan(args) -> int:
    mission = _load(args.input)
    print(f"{args.input}: {mission.name}")
    _print_table(mission.segment_table(), SEGMENT_COLS)
    report = _feasibility(mission)
    tot = report.totals
    print(f"total: {tot.get('length_m', math.nan):.1f} m, {tot.get('duration_s', math.nan):.1f} s")
    for w in report.warnings:
        print(f"warning: {w}")
    for e in report.errors:
        print(f"infeasible: {e}")
    if args.output:
        from .formats import save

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


def udp_listen_port(url: str) -> tuple[str, int] | None:
    """(host, port) a pymavlink URL listens on (``udpin:`` / ``udp:``), else None."""
    kind, _, rest = url.partition(":")
    if kind not in ("udpin", "udp") or ":" not in rest:
        return None
    host, _, port = rest.rpartition(":")
    try:
        return host, int(port)
    except ValueError:
        return None


def check_port_free(url: str) -> None:
    """LinkError if another program already listens on ``url``'s UDP port.  pymavlink binds
    udpin with SO_REUSEADDR, so a second ground station would share the port silently and the
    two would split the vehicle's datagrams: a probe bound without it fails instead."""
    where = udp_listen_port(url)
    if where is None:
        return
    host, port = where
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.bind((host, port))
    except OSError as exc:
        if exc.errno in (errno.EADDRINUSE, errno.EACCES):
            raise LinkError(f"UDP port {port} ({url}) is already in use by another program "
                            "(another gcs, MAVProxy or QGroundControl?): stop it or use "
                            "another --connect port") from None
        raise LinkError(f"cannot listen on {url}: {exc.strerror or exc}") from None
    finally:
        probe.close()


def _link(args, tlog: str | None = None) -> VehicleLink:
    check_port_free(args.connect)
    link = VehicleLink(args.connect, target_sysid=args.sysid, tlog=tlog)
    try:
        link.connect(args.timeout)
    except LinkError:
        link.close()
        raise
    return link


def _place(link: VehicleLink, mission, keep_home: bool, cmd: str, force: bool = False):
    """The plan placed at the vehicle (``flight.place_plan``), its notes printed; None (after
    printing why) if it must not be flown, unless ``force``."""
    from .flight import first_waypoint_limit, place_plan, vehicle_home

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
    report = _feasibility(placement.mission)
    if not report.ok:
        for e in report.errors:
            print(f"infeasible: {e}", file=sys.stderr)
        print(f"gcs {cmd}: {'warning' if force else 'refused'}: the plan is not feasible "
              "where it is flown", file=sys.stderr)
        return placement if force else None
    return placement


def cmd_upload(args) -> int:
    mission = _load(args.input)
    report = _feasibility(mission)
    if not report.ok and not args.force:
        for e in report.errors:
            print(f"infeasible: {e}", file=sys.stderr)
        print("gcs upload: refused (the plan is not feasible; --force uploads anyway)",
              file=sys.stderr)
        return EXIT_FAILED
    with _link(args) as link:
        from .flight import apply_params

        placement = _place(link, mission, args.keep_home, "upload", force=args.force)
        if placement is None:
            return EXIT_FAILED
        mission = placement.mission

        for note in apply_params(link, mission.vehicle_params()):
            print(note if note.startswith("param ") else f"note: {note}")
        items = mission.to_items()
        link.upload(items, 0, progress=None)
        fence, rally = mission.fence_items(), mission.rally_items()
        if fence:
            link.upload(fence, 1)
        if rally:
            link.upload(rally, 2)
        print(f"uploaded {len(items)} mission items"
              + (f", {len(fence)} fence items" if fence else "")
              + (f", {len(rally)} rally points" if rally else ""))
        for d in mission.dropped_for_items():
            print(f"note: not expressible as mission items: {d}")
    return EXIT_OK


def cmd_download(args) -> int:
    from .formats import save
    from .model import Mission

    with _link(args) as link:
        items = link.download(0)
        fence = link.download(1)
        rally = link.download(2)
        link.wait_until(lambda s: s.home is not None, wall_s=5.0, what="HOME_POSITION")
        home = link.state.home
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


def cmd_param(args) -> int:
    value = None
    if args.action == "set":
        if not args.name or args.value is None:
            raise InputError("param set: NAME and VALUE are needed")
        value = _number(args.value, "param set: VALUE")
    elif args.action == "get" and not args.name:
        raise InputError("param get: NAME is missing")
    with _link(args) as link:
        if args.action == "list":
            params = link.param_list()
            for name, value in params.items():
                print(f"{name:<17} {value:g}" if isinstance(value, float) else
                      f"{name:<17} {value}")
        elif args.action == "get":
            value, _ = link.param_get(args.name)
            print(f"{args.name} = {value:g}" if isinstance(value, float) else
                  f"{args.name} = {value}")
        else:
            assert value is not None
            got = link.param_set(args.name, value)
            print(f"{args.name} = {got:g}" if isinstance(got, float) else f"{args.name} = {got}")
    return EXIT_OK


def _number(text: str, what: str) -> float:
    """A finite number from the command line, else InputError naming ``what``."""
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{what} must be a number (got {text!r})") from None
    if not math.isfinite(value):
        raise InputError(f"{what} must be a finite number (got {text!r})")
    return value


def cmd_command(args) -> int:
    a = args.action
    alt = None
    if a == "takeoff" and args.arg is not None:
        alt = _number(args.arg, "command takeoff: ALT (m above home)")
        if alt <= 0.0:
            raise InputError(f"command takeoff: ALT must be above home, > 0 m (got {args.arg})")
    elif a == "mode":
        if not args.arg:
            raise InputError("command mode: NAME is missing (e.g. HOLD, MISSION, OFFBOARD)")
        if args.arg.upper() not in PX4_MODES:
            raise InputError(f"command mode: unknown mode {args.arg!r}; one of "
                             f"{', '.join(sorted(PX4_MODES))}")
    elif args.arg is not None:
        raise InputError(f"command {a}: takes no argument (got {args.arg!r})")
    with _link(args) as link:
        if a == "arm":
            link.arm(force=args.force)
        elif a == "disarm":
            link.disarm(force=args.force)
        elif a == "takeoff":
            link.wait_until(lambda s: s.home is not None, wall_s=5.0, what="HOME_POSITION")
            link.takeoff(alt)
        elif a == "land":
            link.land()
        elif a == "rtl":
            link.rtl()
        elif a == "hold":
            link.hold()
        elif a == "mode":
            link.set_mode(args.arg)
        print(f"{a}: accepted")
    return EXIT_OK


class _ProgressPrinter:
    def __init__(self) -> None:
        self.last = 0.0
        self.tty = sys.stdout.isatty()

    def __call__(self, phase: str, link: VehicleLink, info: dict) -> None:
        now = time.monotonic()
        if now - self.last < (0.5 if self.tty else 2.0):
            return
        self.last = now
        s = link.state
        if phase == "mission":
            where = f"item {max(0, info['seq'])}/{info['total']}"
        else:
            where = f"t {info['t']:.1f}/{info['duration']:.1f} s"
        sd = s.sd_ned
        err = math.dist(s.local_ned, sd) if all(map(math.isfinite, sd + s.local_ned)) \
            else math.nan
        v = math.hypot(s.local_vel[0], s.local_vel[1]) if math.isfinite(s.local_vel[0]) \
            else math.nan
        line = (f"[{phase}] {where}  mode {s.mode:<8} alt {s.rel_alt_m:6.1f} m  "
                f"speed {v:4.1f} m/s  |S_d - S_c| {err:5.2f} m  vehicle t {link.vehicle_now():6.1f}"
                " s")
        print(("\r" + line) if self.tty else line, end="" if self.tty else "\n", flush=True)


def cmd_fly(args) -> int:
    mission = _load(args.input)
    report = _feasibility(mission)
    if not report.ok:
        for e in report.errors:
            print(f"infeasible: {e}", file=sys.stderr)
        print("gcs fly: refused: the plan is not feasible", file=sys.stderr)
        return EXIT_FAILED
    tlog = args.tlog or time.strftime("logs/flight-%Y%m%d-%H%M%S.tlog")
    from .flight import fly_mission, fly_offboard

    mode = "offboard" if args.offboard else "mission"
    print(f"flying {args.input} ({mission.name}) in {mode} mode; log {tlog}")
    progress = _ProgressPrinter()
    with _link(args, tlog=tlog) as link:
        in_air = _armed_state(link)
        if in_air and not args.takeover:
            print(f"gcs fly: refused: the vehicle is already armed ({in_air}); --takeover "
                  "flies the plan from where it is", file=sys.stderr)
            return EXIT_VEHICLE
        placement = _place(link, mission, args.keep_home, "fly")
        if placement is None:
            return EXIT_FAILED
        mission = placement.mission
        takeover = bool(in_air)
        if takeover:
            print(f"note: --takeover: taking over the armed vehicle ({in_air})")
        start = _start_position(link, in_air=takeover)
        traj = mission.trajectory(start_pos_ned=start, on_ground=not takeover)
        for msg_id, rate in ((115, 10.0), (83, 10.0)):        # ground truth, attitude target
            try:
                link.request_message_interval(msg_id, rate)
            except CommandError as exc:
                print(f"note: {exc}")
        if args.offboard:
            result = fly_offboard(link, traj, progress=progress,
                                  home_local_ned=placement.vehicle_home_local_ned,
                                  takeover=takeover, on_cancel=args.on_cancel)
        else:
            result = fly_mission(link, mission.to_items(), traj.duration_s,
                                 fence=mission.fence_items(),
                                 rally=mission.rally_items(),
                                 params=mission.vehicle_params(), progress=progress,
                                 takeover=takeover, on_cancel=args.on_cancel)
        if progress.tty:
            print()
        if result.cancelled:
            print(f"gcs fly: {result.reason}", file=sys.stderr)
    for n in result.notes:
        print(n if n.startswith("param ") else f"note: {n}")
    summary = _summarize(tlog, mission, mode, result, start,
                         home=(placement.vehicle_home, placement.vehicle_home_local_ned),
                         on_ground=not takeover)
    summary.update(placement.summary())
    summary["cancelled"] = result.cancelled                 # added fields only
    summary["on_cancel"] = args.on_cancel
    summary["takeover"] = takeover
    verdict = "COMPLETED" if summary["completed"] else "NOT COMPLETED"
    print(f"\n{verdict}: {result.reason}")
    _print_summary(summary)
    if args.summary_json:
        Path(args.summary_json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.summary_json).write_text(json.dumps(summary, indent=2))
        print(f"summary: {args.summary_json}")
    if args.report:
        from .flightlog import FlightLog
        from .report import write_report

        home = (placement.vehicle_home, placement.vehicle_home_local_ned)
        paths = write_report(FlightLog.read(tlog, home=home), summary, args.report,
                             plan=_plan(mission, start, on_ground=not takeover))
        print(f"report: {len(paths)} files in {args.report}/ (summary.md and plots)")
    return EXIT_OK if summary["completed"] else EXIT_FAILED


def _armed_state(link: VehicleLink) -> str | None:
    """None for a disarmed vehicle, else how it is ("in the air, mode HOLD, 20 m above home")."""
    s = link.state
    if not s.armed:
        return None
    where = "on the ground" if s.landed_state == M_LANDED_ON_GROUND else "in the air"
    alt = f", {s.rel_alt_m:.0f} m above home" if math.isfinite(s.rel_alt_m) else ""
    return f"{where}, mode {s.mode}{alt}"


def _start_position(link: VehicleLink, in_air: bool = False) -> tuple[float, float, float]:
    """Where the vehicle stands (NED m from home, on the ground; where it is with
    ``in_air``): plans start there, as the vehicle's own navigator starts a mission from where
    it is. LOCAL_POSITION_NED is in the vehicle's local frame, whose origin is not home once
    home has moved."""
    link.wait_until(lambda s: math.isfinite(s.local_ned[0]), wall_s=10.0,
                    what="LOCAL_POSITION_NED")
    hn, he, hd = link.state.home_local_ned
    n, e = link.state.local_ned[0] - hn, link.state.local_ned[1] - he
    if in_air:
        return (round(n, 2), round(e, 2), round(link.state.local_ned[2] - hd, 2))
    if math.hypot(n, e) < 1.0:
        n, e = 0.0, 0.0                      # at home: plan from home exactly
    return (round(n, 2), round(e, 2), 0.0)


def _plan(mission, start=(0.0, 0.0, 0.0), on_ground: bool = True):
    return mission.planned_path(start_pos_ned=start, on_ground=on_ground)


def _summarize(tlog: str, mission, mode: str, result, start, home=None,
               on_ground: bool = True) -> dict:
    from .flightlog import FlightLog
    from .metrics import summarize

    log = FlightLog.read(tlog, home=home)       # the home the plan was placed at
    summary = summarize(log, _plan(mission, start, on_ground), mode=mode)
    summary["completed"] = bool(result.completed and summary.get("completed", True))
    summary["reason"] = result.reason
    summary["tlog"] = tlog
    return summary


def _fmt(stat: dict | None, key: str) -> str:
    if not stat or stat.get(key) is None:
        return "-"
    return f"{stat[key]:.3f}"


def _print_summary(summary: dict) -> None:
    d = summary.get("duration_s")
    dur = "duration n/a (the vehicle never armed)" if d is None else f"duration {d:.1f} s"
    if summary.get("ended_armed"):
        dur += " (to the log's end: it ended before the vehicle disarmed)"
    print(f"{dur}, mode {summary['mode']}")
    if summary.get("truncated"):
        print("log truncated: cut mid-record")
    rows = []
    for name, key in (("tracking error (m)", "tracking_error_m"),
                      ("path deviation (m)", "path_deviation_m"),
                      ("heading error (deg)", "heading_error_deg"),
                      ("estimation error (m)", "estimation_error_m")):
        st = summary.get(key)
        rows.append({"figure": name, "mean": _fmt(st, "mean"), "rms": _fmt(st, "rms"),
                     "max": _fmt(st, "max")})
    _print_table(rows, [("figure", "figure", ""), ("mean", "mean", ""), ("rms", "rms", ""),
                        ("max", "max", "")])
    segs = summary.get("segments") or []
    if segs:
        print()
        srows = [{"index": s.get("index"), "type": s.get("type"),
                  "track": _fmt(s.get("tracking_error_m"), "rms"),
                  "path": _fmt(s.get("path_deviation_m"), "rms"),
                  "heading": _fmt(s.get("heading_error_deg"), "mean")} for s in segs]
        _print_table(srows, [("index", "#", ""), ("type", "segment", ""),
                             ("track", "tracking rms m", ""), ("path", "path rms m", ""),
                             ("heading", "heading mean deg", "")])


def cmd_report(args) -> int:
    from .flightlog import FlightLog
    from .metrics import summarize
    from .report import write_report

    if not os.path.exists(args.tlog):
        raise InputError(f"{args.tlog}: no such file")
    try:
        log = FlightLog.read(args.tlog)
    except OSError as exc:
        raise InputError(f"{args.tlog}: cannot read: {exc.strerror or exc}") from None
    size = os.path.getsize(args.tlog)
    if size == 0:
        raise InputError(f"{args.tlog}: empty file, not a telemetry log (.tlog)")
    if log.time_range() is None:
        what = (f"no MAVLink frames in its {size} bytes" if log.n_known == 0 else
                f"no telemetry from the vehicle (system id {log.sysid}) in its "
                f"{log.n_known} MAVLink messages")
        raise InputError(f"{args.tlog}: not a telemetry log (.tlog) of a flight: {what}")
    plan = None
    mode = "mission"
    if args.plan:
        mission = _load(args.plan)
        start = (0.0, 0.0, 0.0)
        if len(log.est_pos_ned):
            n, e = float(log.est_pos_ned[0][0]), float(log.est_pos_ned[0][1])
            if math.hypot(n, e) >= 1.0:
                start = (round(n, 2), round(e, 2), 0.0)
        plan = _plan(mission, start)
    if getattr(log, "offboard_setpoints", None) is not None and len(log.offboard_setpoints):
        mode = "offboard"
    summary = summarize(log, plan, mode=mode)
    summary["tlog"] = args.tlog
    paths = write_report(log, summary, args.output, plan=plan)
    _print_summary(summary)
    print(f"report: {len(paths)} files in {args.output}/")
    return EXIT_OK


def cmd_tui(args) -> int:
    if args.web is None:
        check_port_free(args.connect)
    from .tui import run
    return run(args.input, args.connect, args.sysid, args.tlog, args.web)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="gcs", description="Ground station for fixed-wing-style "
                                "quadrocopter trajectories (Puls & Hein, IROS 2010).")
    sub = p.add_subparsers(dest="command", required=True)

    def vehicle_args(sp):
        sp.add_argument("--connect", default=DEFAULT_URL, metavar="URL",
                        help=f"pymavlink connection (default {DEFAULT_URL})")
        sp.add_argument("--sysid", type=int, default=1, help="the vehicle's system id")
        sp.add_argument("--timeout", type=float, default=15.0, metavar="S",
                        help="seconds to wait for the vehicle (default 15)")

    def keep_home_arg(sp):
        sp.add_argument("--keep-home", action="store_true",
                        help="fly a TOML plan where the file says instead of placing it at "
                        "the vehicle's home")

    sp = sub.add_parser("plan", help="convert, validate and show a mission file")
    sp.add_argument("input", metavar="IN")
    sp.add_argument("-o", "--output", metavar="OUT", help="write to OUT (.toml, .plan, "
                    ".waypoints)")
    sp.add_argument("--check", action="store_true", help="exit 1 unless the plan is feasible")
    sp.set_defaults(fn=cmd_plan)
    sp = sub.add_parser("upload", help="upload a mission file to the vehicle")
    sp.add_argument("input", metavar="IN")
    sp.add_argument("--force", action="store_true", help="upload even if infeasible")
    keep_home_arg(sp)
    vehicle_args(sp)
    sp.set_defaults(fn=cmd_upload)
    sp = sub.add_parser("download", help="download the vehicle's mission to a file")
    sp.add_argument("-o", "--output", metavar="OUT", required=True)
    vehicle_args(sp)
    sp.set_defaults(fn=cmd_download)
    sp = sub.add_parser("param", help="list, get or set vehicle params")
    sp.add_argument("action", choices=("list", "get", "set"))
    sp.add_argument("name", nargs="?")
    sp.add_argument("value", nargs="?")
    vehicle_args(sp)
    sp.set_defaults(fn=cmd_param)
    sp = sub.add_parser("command", help="arm, disarm, takeoff, land, rtl, hold, mode NAME")
    sp.add_argument("action", choices=("arm", "disarm", "takeoff", "land", "rtl", "hold",
                                       "mode"))
    sp.add_argument("arg", nargs="?", help="takeoff altitude (m above home) or mode name")
    sp.add_argument("--force", action="store_true", help="force arm/disarm")
    vehicle_args(sp)
    sp.set_defaults(fn=cmd_command)
    sp = sub.add_parser("fly", help="fly a mission file: upload or stream, land, report")
    sp.add_argument("input", metavar="IN")
    sp.add_argument("--offboard", action="store_true",
                    help="stream the trajectory as offboard setpoints instead of uploading")
    sp.add_argument("--tlog", metavar="PATH", help="telemetry log (default logs/flight-*.tlog)")
    sp.add_argument("--summary-json", metavar="PATH", help="write the flight summary as JSON")
    sp.add_argument("--report", metavar="DIR", help="write plots and summary.md to DIR")
    sp.add_argument("--takeover", action="store_true",
                    help="fly even if the vehicle is armed already (flying): the plan starts "
                    "where it is")
    sp.add_argument("--on-cancel", choices=ON_CANCEL, default="hold",
                    help="what the vehicle does when the flight is interrupted (Ctrl-C): "
                    "hold (default, PX4 HOLD/AUTO.LOITER), rtl, land, or none (left as it is)")
    keep_home_arg(sp)
    vehicle_args(sp)
    sp.set_defaults(fn=cmd_fly)
    sp = sub.add_parser("tui", help="the terminal ground station (fly, plan, params views)")
    sp.add_argument("input", metavar="FILE", nargs="?", help="a mission file to open")
    sp.add_argument("--tlog", metavar="PATH", help="telemetry log (default logs/tui-*.tlog)")
    sp.add_argument("--web", type=int, metavar="PORT", help="serve the app in a browser")
    vehicle_args(sp)
    sp.set_defaults(fn=cmd_tui)
    sp = sub.add_parser("report", help="plots and summary of a .tlog")
    sp.add_argument("tlog", metavar="TLOG")
    sp.add_argument("-o", "--output", metavar="DIR", required=True)
    sp.add_argument("--plan", metavar="FILE", help="the mission file that was flown")
    sp.set_defaults(fn=cmd_report)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.fn(args)
    except InputError as exc:
        print(f"gcs {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except (LinkError, CommandError, MissionError, ParamError) as exc:
        print(f"gcs {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_VEHICLE
    except KeyboardInterrupt:
        print(f"gcs {args.command}: interrupted", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
