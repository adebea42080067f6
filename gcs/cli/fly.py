"""``gcs fly``: a plan flown on the vehicle (mission upload or offboard stream) with progress
on the terminal, then its verdict and summary (and ``--summary-json``, ``--report``)."""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from ..link.constants import M
from ..link.errors import CommandError
from ..link.vehicle import VehicleLink
from .common import EXIT_FAILED, EXIT_OK, EXIT_VEHICLE, feasibility, load_plan
from .connect import open_link
from .mission import check_vehicle_ranges, place
from .report import planned_path, print_summary, summarize_flight

#: streams the flight's figures need, asked for at 10 Hz: ground truth, attitude target
FLIGHT_STREAMS_HZ = ((M.MAVLINK_MSG_ID_HIL_STATE_QUATERNION, 10.0),
                     (M.MAVLINK_MSG_ID_ATTITUDE_TARGET, 10.0))


class ProgressPrinter:
    """Prints a flight's progress line (in place on a terminal, every 2 s to a file)."""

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


def armed_state(link: VehicleLink) -> str | None:
    """None for a disarmed vehicle, else how it is ("in the air, mode HOLD, 20 m above home")."""
    s = link.state
    if not s.armed:
        return None
    where = "on the ground" if s.landed_state == M.MAV_LANDED_STATE_ON_GROUND else "in the air"
    alt = f", {s.rel_alt_m:.0f} m above home" if math.isfinite(s.rel_alt_m) else ""
    return f"{where}, mode {s.mode}{alt}"


def start_position(link: VehicleLink, in_air: bool = False) -> tuple[float, float, float]:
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


def cmd_fly(args) -> int:
    """Fly a plan; exit 0 only for a completed flight."""
    mission = load_plan(args.input)
    report = feasibility(mission)
    if not report.ok:
        for e in report.errors:
            print(f"infeasible: {e}", file=sys.stderr)
        print("gcs fly: refused: the plan is not feasible", file=sys.stderr)
        return EXIT_FAILED
    tlog = args.tlog or time.strftime("logs/flight-%Y%m%d-%H%M%S.tlog")
    from ..fly.flight import fly_mission, fly_offboard

    mode = "offboard" if args.offboard else "mission"
    print(f"flying {args.input} ({mission.name}) in {mode} mode; log {tlog}")
    progress = ProgressPrinter()
    with open_link(args, tlog=tlog) as link:
        in_air = armed_state(link)
        if in_air and not args.takeover:
            print(f"gcs fly: refused: the vehicle is already armed ({in_air}); --takeover "
                  "flies the plan from where it is", file=sys.stderr)
            return EXIT_VEHICLE
        check_vehicle_ranges(link, mission)
        placement = place(link, mission, args.keep_home, "fly")
        if placement is None:
            return EXIT_FAILED
        mission = placement.mission
        takeover = bool(in_air)
        if takeover:
            print(f"note: --takeover: taking over the armed vehicle ({in_air})")
        start = start_position(link, in_air=takeover)
        traj = mission.trajectory(start_pos_ned=start, on_ground=not takeover)
        for msg_id, rate in FLIGHT_STREAMS_HZ:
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
    summary = summarize_flight(tlog, mission, mode, result, start,
                               home=(placement.vehicle_home, placement.vehicle_home_local_ned),
                               on_ground=not takeover)
    summary.update(placement.summary())
    summary["cancelled"] = result.cancelled                 # added fields only
    summary["on_cancel"] = args.on_cancel
    summary["takeover"] = takeover
    verdict = "COMPLETED" if summary["completed"] else "NOT COMPLETED"
    print(f"\n{verdict}: {result.reason}")
    print_summary(summary)
    if args.summary_json:
        Path(args.summary_json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.summary_json).write_text(json.dumps(summary, indent=2))
        print(f"summary: {args.summary_json}")
    if args.report:
        from ..analysis.flightlog import FlightLog
        from ..analysis.report import write_report

        home = (placement.vehicle_home, placement.vehicle_home_local_ned)
        paths = write_report(FlightLog.read(tlog, home=home), summary, args.report,
                             plan=planned_path(mission, start, on_ground=not takeover))
        print(f"report: {len(paths)} files in {args.report}/ (summary.md and plots)")
    return EXIT_OK if summary["completed"] else EXIT_FAILED
