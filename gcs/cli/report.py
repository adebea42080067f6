"""``gcs report`` and the flight summary both ``report`` and ``fly`` print: a .tlog (or ULog) read,
checked to be a flight's, summarised (``gcs.analysis``) and printed as tables."""

from __future__ import annotations

import math
import os

from .common import EXIT_OK, InputError, load_plan, print_table


def planned_path(mission, start=(0.0, 0.0, 0.0), on_ground: bool = True):
    """The plan's densely sampled path from ``start`` (NED m from home)."""
    return mission.planned_path(start_pos_ned=start, on_ground=on_ground)


def summarize_flight(tlog: str, mission, mode: str, result, start, home=None,
                     on_ground: bool = True, sysid: int = 1) -> dict:
    """The summary of a flight just flown: its log against its plan, with the flight's own
    verdict (``result``: a ``FlightResult``)."""
    from ..analysis.flightlog import FlightLog
    from ..analysis.metrics import summarize

    log = FlightLog.read(tlog, sysid=sysid, home=home)   # the home the plan was placed at
    summary = summarize(log, planned_path(mission, start, on_ground), mode=mode)
    summary["completed"] = bool(result.completed and summary.get("completed", True))
    summary["reason"] = result.reason
    summary["tlog"] = tlog
    return summary


def _fmt(stat: dict | None, key: str) -> str:
    if not stat or stat.get(key) is None:
        return "-"
    return f"{stat[key]:.3f}"


def print_summary(summary: dict) -> None:
    """Print the summary: duration, the overall figures and one row per planned segment."""
    d = summary.get("duration_s")
    dur = "duration n/a (the vehicle never armed)" if d is None else f"duration {d:.1f} s"
    if summary.get("ended_armed"):
        dur += " (to the log's end: it ended before the vehicle disarmed)"
    print(f"{dur}, mode {summary['mode']}")
    if summary.get("truncated"):
        print("log truncated: cut mid-record")
    if summary.get("clock_restarts"):
        n = summary["clock_restarts"]
        print(f"the autopilot restarted {n} time{'s' if n > 1 else ''} in the log (its clock "
              "started again): times go on across the restart on the log's receive clock")
    rows = []
    for name, key in (("tracking error (m)", "tracking_error_m"),
                      ("path deviation (m)", "path_deviation_m"),
                      ("heading error (deg)", "heading_error_deg"),
                      ("estimation error (m)", "estimation_error_m")):
        st = summary.get(key)
        rows.append({"figure": name, "mean": _fmt(st, "mean"), "rms": _fmt(st, "rms"),
                     "max": _fmt(st, "max")})
    print_table(rows, [("figure", "figure", ""), ("mean", "mean", ""), ("rms", "rms", ""),
                       ("max", "max", "")])
    segs = summary.get("segments") or []
    if segs:
        print()
        srows = [{"index": s.get("index"), "type": s.get("type"),
                  "track": _fmt(s.get("tracking_error_m"), "rms"),
                  "path": _fmt(s.get("path_deviation_m"), "rms"),
                  "heading": _fmt(s.get("heading_error_deg"), "mean")} for s in segs]
        print_table(srows, [("index", "#", ""), ("type", "segment", ""),
                            ("track", "tracking rms m", ""), ("path", "path rms m", ""),
                            ("heading", "heading mean deg", "")])


def cmd_report(args) -> int:
    """Plots and summary of a .tlog or PX4 ULog; anything that is not a flight's log is
    exit 2."""
    from ..analysis.flightlog import FlightLog
    from ..analysis.metrics import summarize
    from ..analysis.report import write_report

    if not os.path.exists(args.tlog):
        raise InputError(f"{args.tlog}: no such file")
    from ..analysis.ulog_reader import UlogError

    try:
        log = FlightLog.read(args.tlog)
    except OSError as exc:
        raise InputError(f"{args.tlog}: cannot read: {exc.strerror or exc}") from None
    except UlogError as exc:
        raise InputError(f"{args.tlog}: {exc}") from None
    size = os.path.getsize(args.tlog)
    if size == 0:
        raise InputError(f"{args.tlog}: empty file, not a telemetry log (.tlog)")
    if log.time_range() is None and log.source == "ulog":
        raise InputError(f"{args.tlog}: a PX4 ULog without a flight: none of its "
                         f"{log.n_records} samples is of the vehicle topics (vehicle_status, "
                         "vehicle_local_position, vehicle_attitude, ...)")
    if log.time_range() is None:
        what = (f"no MAVLink frames in its {size} bytes" if log.n_known == 0 else
                f"no telemetry from the vehicle (system id {log.sysid}) in its "
                f"{log.n_known} MAVLink messages")
        raise InputError(f"{args.tlog}: not a telemetry log (.tlog) of a flight: {what}")
    plan = None
    if args.plan:
        mission = load_plan(args.plan)
        start = (0.0, 0.0, 0.0)
        if len(log.est_pos_ned):
            n, e = float(log.est_pos_ned[0][0]), float(log.est_pos_ned[0][1])
            if math.hypot(n, e) >= 1.0:
                start = (round(n, 2), round(e, 2), 0.0)
        plan = planned_path(mission, start)
    mode = "offboard" if log.offboard_setpoints else "mission"
    summary = summarize(log, plan, mode=mode)
    summary["tlog"] = args.tlog
    paths = write_report(log, summary, args.output, plan=plan)
    print_summary(summary)
    print(f"report: {len(paths)} files in {args.output}/")
    return EXIT_OK
