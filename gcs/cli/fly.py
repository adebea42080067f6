"""``gcs fly``: a plan flown on the vehicle (mission upload or offboard stream) with progress
on the terminal, then its verdict and summary (and ``--summary-json``, ``--report``)."""

from __future__ import annotations

import json
import math
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from ..fly.prepare import FlightPlan, Refused, armed_state, prepare_flight
from ..fly.ranges import OutOfRange
from ..link.constants import M
from ..link.errors import CommandError, LinkError
from ..link.vehicle import VehicleLink
from .common import EXIT_FAILED, EXIT_OK, EXIT_VEHICLE, InputError, feasibility, load_plan
from .connect import open_link
from .mission import print_placement
from .report import planned_path, print_summary, summarize_flight

#: streams the flight's figures need, asked for at 10 Hz: ground truth, attitude target
FLIGHT_STREAMS_HZ = ((M.MAVLINK_MSG_ID_HIL_STATE_QUATERNION, 10.0),
                     (M.MAVLINK_MSG_ID_ATTITUDE_TARGET, 10.0))


class ProgressPrinter:
    """Prints a flight's progress line (in place on a terminal, every 2 s to a file)."""

    def __init__(self, prefix: str = "", lines: bool = False) -> None:
        self.last = 0.0
        self.prefix = prefix
        self.tty = sys.stdout.isatty() and not lines      # lines: a new line every 2 s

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
        line = (f"{self.prefix}[{phase}] {where}  mode {s.mode:<8} alt {s.rel_alt_m:6.1f} m  "
                f"speed {v:4.1f} m/s  |S_d - S_c| {err:5.2f} m  vehicle t {link.vehicle_now():6.1f}"
                " s")
        print(("\r" + line) if self.tty else line, end="" if self.tty else "\n", flush=True)


@dataclass
class Flight:
    """One vehicle's flight of ``gcs fly``: its plan, placed at its home, and its result."""

    link: VehicleLink
    path: str
    mission: object
    placement: object = None
    start: tuple = (0.0, 0.0, 0.0)
    takeover: bool = False
    traj: object = None
    result: object = None

    def prepared(self, plan: FlightPlan) -> None:
        """Take the prepared flight's placed plan, start and trajectory."""
        self.placement, self.mission = plan.placement, plan.mission
        self.start, self.takeover, self.traj = plan.start_ned, plan.takeover, plan.trajectory

    @property
    def sysid(self) -> int:
        return self.link.target_sysid


def _vehicles(args) -> list[int] | None:
    """The sysids of ``--vehicles`` (None: one vehicle, ``--sysid`` or the first autopilot
    heard)."""
    if args.vehicles is None:
        return None
    try:
        ids = [int(x) for x in args.vehicles.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--vehicles: a comma-separated list of system ids (got "
                         f"{args.vehicles!r})") from None
    if not ids or any(not 1 <= i <= 255 for i in ids) or len(set(ids)) != len(ids):
        raise InputError(f"--vehicles: distinct system ids in 1..255 (got {args.vehicles!r})")
    return ids


def _prepare(f: Flight, args) -> int | None:
    """Check, place and plan one vehicle's flight before anything flies (an exit code when it
    must not fly)."""
    link = f.link
    in_air = armed_state(link)
    if in_air and not args.takeover:
        print(f"gcs fly: refused: vehicle {f.sysid} is already armed ({in_air}); --takeover "
              "flies the plan from where it is", file=sys.stderr)
        return EXIT_VEHICLE
    try:
        plan = prepare_flight(link, f.mission, args.keep_home, takeover=bool(in_air))
    except OutOfRange as exc:
        raise InputError(str(exc)) from None
    except Refused as exc:
        print_placement(exc.placement, "fly")
        return EXIT_FAILED
    print_placement(plan.placement, "fly")
    if in_air:
        print(f"note: --takeover: taking over the armed vehicle {f.sysid} ({in_air})")
    f.prepared(plan)
    for msg_id, rate in FLIGHT_STREAMS_HZ:
        try:
            link.request_message_interval(msg_id, rate)
        except CommandError as exc:
            print(f"note: {exc}")
    return None


def _fly(f: Flight, args, progress) -> None:
    from ..fly.flight import fly_mission, fly_offboard

    if args.offboard:
        f.result = fly_offboard(f.link, f.traj, progress=progress,
                                home_local_ned=f.placement.vehicle_home_local_ned,
                                takeover=f.takeover, on_cancel=args.on_cancel)
    else:
        f.result = fly_mission(f.link, f.mission.to_items(), f.traj.duration_s,
                               fence=f.mission.fence_items(), rally=f.mission.rally_items(),
                               params=f.mission.vehicle_params(), progress=progress,
                               takeover=f.takeover, on_cancel=args.on_cancel)


def _fly_together(flights: list[Flight], args) -> None:
    """Fly every vehicle at once, one thread each. Ctrl-C cancels them all; each vehicle is
    then put in ``--on-cancel``'s mode."""
    from ..fly.cancel import cancel_flight
    from ..fly.flight import FlightResult

    threads = [threading.Thread(target=_fly, args=(f, args, ProgressPrinter(
        f"vehicle {f.sysid} ", lines=True)), name=f"fly-{f.sysid}", daemon=True)
        for f in flights]
    for t in threads:
        t.start()
    try:
        for t in threads:
            while t.is_alive():
                t.join(0.2)
    except KeyboardInterrupt:
        for f in flights:
            f.link.cancel_all("interrupted (Ctrl-C)")
        for t in threads:
            t.join(10.0)
        for f in flights:
            what = cancel_flight(f.link, args.on_cancel)
            r = f.result
            mode = "offboard" if args.offboard else "mission"
            f.result = FlightResult(False, mode, f"interrupted (Ctrl-C): {what}",
                                    r.t_start_vehicle_s if r else math.nan,
                                    f.link.vehicle_now(), None, r.notes if r else [],
                                    cancelled=True)


def _summary(f: Flight, args, tlog: str, mode: str) -> dict:
    r = f.result
    summary = summarize_flight(tlog, f.mission, mode, r, f.start,
                               home=(f.placement.vehicle_home,
                                     f.placement.vehicle_home_local_ned),
                               on_ground=not f.takeover, sysid=f.sysid)
    summary.update(f.placement.summary())
    summary["cancelled"] = r.cancelled                      # added fields only
    summary["on_cancel"] = args.on_cancel
    summary["takeover"] = f.takeover
    summary["sysid"] = f.sysid
    summary["plan"] = f.path
    return summary


def cmd_fly(args) -> int:
    """Fly a plan (or one per vehicle with ``--vehicles``); exit 0 only when every flight
    completed."""
    inputs = list(args.input)
    sysids = _vehicles(args)
    if sysids is None and len(inputs) > 1:
        raise InputError("gcs fly: several plans need --vehicles (one plan per vehicle, or "
                         "one plan for all)")
    if sysids is not None and len(inputs) not in (1, len(sysids)):
        raise InputError(f"gcs fly: {len(inputs)} plans for {len(sysids)} vehicles: give one "
                         "plan for all, or one per vehicle")
    plans = []
    for path in inputs:
        mission = load_plan(path)
        report = feasibility(mission)
        if not report.ok:
            for e in report.errors:
                print(f"infeasible: {path}: {e}" if len(inputs) > 1 else f"infeasible: {e}",
                      file=sys.stderr)
            print("gcs fly: refused: the plan is not feasible", file=sys.stderr)
            return EXIT_FAILED
        plans.append((path, mission))
    tlog = args.tlog or time.strftime("logs/flight-%Y%m%d-%H%M%S.tlog")
    mode = "offboard" if args.offboard else "mission"
    if sysids is not None:
        args.sysid = sysids[0]
    with open_link(args, tlog=tlog) as link:
        if sysids is None:
            flights = [Flight(link, inputs[0], plans[0][1])]
        else:
            try:
                link.wait_until(lambda _s: set(sysids) <= set(link.vehicles()),
                                wall_s=args.timeout, what=f"vehicles {sysids}")
            except LinkError:
                missing = sorted(set(sysids) - set(link.vehicles()))
                raise LinkError(f"no heartbeat from vehicle(s) {missing} on {args.connect} "
                                f"within {args.timeout:g} s (heard: "
                                f"{sorted(link.vehicles()) or 'none'})") from None
            pairs = plans * len(sysids) if len(plans) == 1 else plans
            flights = [Flight(link.vehicle(s), p, m) for s, (p, m) in zip(sysids, pairs,
                                                                          strict=True)]
        for f in flights:
            who = f" on vehicle {f.sysid}" if sysids is not None else ""
            print(f"flying {f.path} ({f.mission.name}){who} in {mode} mode; log {tlog}")
        for f in flights:
            code = _prepare(f, args)
            if code is not None:
                return code
        if sysids is None:
            progress = ProgressPrinter()
            _fly(flights[0], args, progress)
            if progress.tty:
                print()
        else:
            _fly_together(flights, args)
        for f in flights:
            if f.result.cancelled:
                print(f"gcs fly: vehicle {f.sysid}: {f.result.reason}" if sysids else
                      f"gcs fly: {f.result.reason}", file=sys.stderr)
    summaries = []
    for f in flights:
        if sysids is not None:
            print(f"\n=== vehicle {f.sysid}: {f.path}")
        for n in f.result.notes:
            print(n if n.startswith("param ") else f"note: {n}")
        summary = _summary(f, args, tlog, mode)
        verdict = "COMPLETED" if summary["completed"] else "NOT COMPLETED"
        print(f"\n{verdict}: {f.result.reason}")
        print_summary(summary)
        summaries.append(summary)
    completed = all(s["completed"] for s in summaries)
    if args.summary_json:
        doc = summaries[0] if sysids is None else {
            "completed": completed, "vehicles": summaries, "tlog": tlog}
        Path(args.summary_json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.summary_json).write_text(json.dumps(doc, indent=2))
        print(f"summary: {args.summary_json}")
    if args.report:
        from ..analysis.flightlog import FlightLog
        from ..analysis.report import write_report

        for f, summary in zip(flights, summaries, strict=True):
            out = Path(args.report) if sysids is None else \
                Path(args.report) / f"vehicle_{f.sysid}"
            home = (f.placement.vehicle_home, f.placement.vehicle_home_local_ned)
            paths = write_report(FlightLog.read(tlog, sysid=f.sysid, home=home), summary, out,
                                 plan=planned_path(f.mission, f.start,
                                                   on_ground=not f.takeover))
            print(f"report: {len(paths)} files in {out}/ (summary.md and plots)")
    return EXIT_OK if completed else EXIT_FAILED
