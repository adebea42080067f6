"""Flying a planned mission: upload it and let the vehicle fly it (mission mode), or stream its
trajectory as offboard setpoints (offboard mode). Both start on the ground and end landed and
disarmed; the outcome is a ``FlightResult`` whose ``completed`` is True only then
(``fly_mission``, ``fly_offboard``: ``gcs fly``). ``start_mission`` / ``launch_mission`` start a
mission and leave the vehicle flying it (the TUI's keys). Where the plan is flown is
``placement``'s; when the vehicle may be armed, ``ready``'s; what an interrupted flight leaves
the vehicle in, ``cancel``'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from flightplan.mission import MissionItem
from flightplan.trajectory import Trajectory

from ..link.cancel import CancelToken
from ..link.constants import LANDED_STATE_NAMES, MISSION_STATE_NAMES, M
from ..link.errors import Cancelled, CommandError, LinkError, MissionError
from ..link.vehicle import VehicleLink
from .cancel import cancel_flight
from .offboard import engage, open_stream
from .prepare import FlightPlan
from .ready import READY_TIMEOUT_S, wait_ready
from .transfer import Progress as TransferProgress
from .transfer import Uploaded, apply_params, upload_items, upload_plan

Progress = Callable[[str, VehicleLink, dict], None]
#: MAV_LANDED_STATE values of a vehicle on the ground (UNDEFINED: it does not say)
ON_THE_GROUND = (M.MAV_LANDED_STATE_UNDEFINED, M.MAV_LANDED_STATE_ON_GROUND)


@dataclass
class FlightResult:
    """The outcome of a flight: ``completed`` (landed and disarmed at the end), ``mode``
    ("mission" / "offboard"), ``reason``, vehicle times (s) of its start, end and of the
    offboard trajectory's t = 0, the notes of what was set, and ``cancelled``."""

    completed: bool
    mode: str
    reason: str
    t_start_vehicle_s: float = math.nan
    t_end_vehicle_s: float = math.nan
    offboard_t0_vehicle_s: float | None = None
    notes: list[str] = field(default_factory=list)
    cancelled: bool = False              # interrupted (Ctrl-C, a cancel); ``reason`` says how


def _cancelled(link: VehicleLink, mode: str, on_cancel: str, t0: float | None,
               notes: list[str], why: str = "interrupted (Ctrl-C)") -> FlightResult:
    """The result of a flight interrupted (Ctrl-C, or ``why``), after ``cancel_flight``; a
    second Ctrl-C meanwhile is ignored so the vehicle is not left mid-command."""
    import signal
    import threading

    old = None
    if threading.current_thread() is threading.main_thread():
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        what = cancel_flight(link, on_cancel)
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)
    return FlightResult(False, mode, f"{why}: {what}",
                        math.nan if t0 is None else t0, link.vehicle_now(),
                        t0 if mode == "offboard" else None, notes, cancelled=True)


def describe(s) -> str:
    """The vehicle's state in a few words, for an error that says what it was doing."""
    state = MISSION_STATE_NAMES.get(s.mission_state, str(s.mission_state))
    landed = LANDED_STATE_NAMES.get(s.landed_state, str(s.landed_state))
    text = f"; last message: {s.texts[-1]!r}" if s.texts else ""
    return (f"vehicle {'armed' if s.armed else 'disarmed'}, mode {s.mode}, mission {state} "
            f"at item {s.mission_seq} of {s.mission_total}, {landed}{text}")


#: how long (wall s) a vehicle may take from the arm command to flying the mission
ARM_START_WALL_S = 20.0
#: how long (wall s) a disarmed vehicle is asked for its MISSION_CURRENT before its mission
#: is judged unfinished
MISSION_CURRENT_WAIT_S = 5.0
#: ... and for its landed state, before a disarm in the air is taken for one
LANDED_STATE_WAIT_S = 3.0


def start_mission(link: VehicleLink, takeover: bool = False,
                  ready_timeout_s: float = READY_TIMEOUT_S,
                  cancel: CancelToken | None = None) -> float:
    """Fly the vehicle's mission from its first item: once the vehicle is armable
    (``wait_ready``; ``takeover``: it may be armed already, then it is switched to the mission
    where it is), MISSION, arm. Returns the vehicle time (s) the mission was seen started:
    armed (the HEARTBEAT's armed flag, not the arm's ACK, which a lossy link may delay) with
    the previous mission's COMPLETE gone, or an item reached."""
    if not (takeover and link.state.armed):
        wait_ready(link, ready_timeout_s, cancel)
    link.clear_reached()
    link.set_current(0)
    link.set_mode("MISSION")
    if not link.state.armed:
        link.arm()
    # the state of the previous mission (COMPLETE, disarmed) must not end this one at once;
    # an item reached since says it started even if the armed snapshots went by unseen
    try:
        link.wait_until(lambda s: (s.armed and s.mission_state != M.MISSION_STATE_COMPLETE)
                        or bool(s.reached),
                        wall_s=ARM_START_WALL_S, cancel=cancel,
                        what="the vehicle to arm and start the mission")
    except Cancelled:
        raise
    except LinkError as exc:
        raise LinkError(f"{exc} ({describe(link.state)})") from None
    return link.vehicle_now()


def launch_mission(link: VehicleLink, flight: FlightPlan,
                   progress: TransferProgress | None = None,
                   cancel: CancelToken | None = None) -> tuple[Uploaded, float]:
    """Upload the prepared plan (``upload_plan``) and start it (``start_mission``): the
    vehicle flies it on its own. Returns what was uploaded and the vehicle time (s) the
    mission was seen started."""
    up = upload_plan(link, flight.placement, progress, cancel)
    return up, start_mission(link, flight.takeover, cancel=cancel)


def _mission_finished(link: VehicleLink, n: int) -> bool:
    """Whether the mission of ``n`` items finished, for a vehicle that disarmed on the
    ground: its last item reported reached, or MISSION_CURRENT saying COMPLETE. Either can
    be lost on the way (and the disarm be seen first), so without them MISSION_CURRENT is
    asked for (``request_message``) before the flight is judged unfinished."""
    def finished() -> bool:
        s = link.state
        return (n - 1) in s.reached or s.mission_state == M.MISSION_STATE_COMPLETE
    if finished():
        return True
    try:
        link.request_message(M.MAVLINK_MSG_ID_MISSION_CURRENT, MISSION_CURRENT_WAIT_S)
    except LinkError:
        pass                     # judged on what was seen
    return finished()


def _fresh_landed_state(link: VehicleLink) -> None:
    """For a vehicle seen disarmed: its landed state as it is now, asked for
    (EXTENDED_SYS_STATE, ``request_message``) unless it says on the ground already; the
    EXTENDED_SYS_STATE that followed the touchdown may have been lost, and the disarm be the
    first news of it (the flight's verdict, and the summary judged on the .tlog, whose last
    landed state must say on the ground, need it)."""
    if link.state.landed_state in ON_THE_GROUND:
        return
    try:
        link.request_message(M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE, LANDED_STATE_WAIT_S)
    except LinkError:
        pass                     # judged on what was seen


def fly_mission(link: VehicleLink, items: list[MissionItem], planned_s: float,
                fence: list[MissionItem] | None = None, rally: list[MissionItem] | None = None,
                params: dict | None = None, progress: Progress | None = None,
                ready_timeout_s: float = READY_TIMEOUT_S, takeover: bool = False,
                on_cancel: str = "hold") -> FlightResult:
    """Upload, arm, fly the mission on the vehicle, land, disarm.  ``takeover``: the vehicle
    may be armed already (flying): it is switched to the mission where it is.  Ctrl-C
    (KeyboardInterrupt) puts it in ``on_cancel`` (``cancel_flight``) and returns a result
    with ``cancelled``."""
    notes: list[str] = []
    t0: float | None = None
    try:
        return _fly_mission(link, items, planned_s, fence, rally, params, progress,
                            ready_timeout_s, takeover, notes)
    except KeyboardInterrupt:
        return _cancelled(link, "mission", on_cancel, t0, notes)


def _fly_mission(link, items, planned_s, fence, rally, params, progress, ready_timeout_s,
                 takeover, notes) -> FlightResult:
    notes += upload_items(link, items, fence, rally, params)
    t0 = start_mission(link, takeover, ready_timeout_s)
    timeout = 2.0 * planned_s + 120.0
    n = len(items)
    deadline_v = t0 + timeout
    while True:
        s = link.state
        if progress:
            progress("mission", link, {"seq": s.mission_seq, "total": n})
        if s.mission_state == M.MISSION_STATE_COMPLETE and not s.armed:
            _fresh_landed_state(link)         # the log's last word on it, too
            return FlightResult(True, "mission", "mission complete, landed and disarmed", t0,
                                link.vehicle_now(), notes=notes)
        if not s.armed and link.vehicle_now() - t0 > 5.0 and \
                s.landed_state in ON_THE_GROUND:
            done = _mission_finished(link, n)
            return FlightResult(done, "mission", "landed and disarmed" if done else
                                "the vehicle disarmed before the mission ended", t0,
                                link.vehicle_now(), notes=notes)
        if link.vehicle_now() > deadline_v:
            return FlightResult(False, "mission", f"mission not finished after {timeout:.0f} s "
                                "(vehicle time)", t0, link.vehicle_now(), notes=notes)
        try:
            link.pause(min(1.0, max(0.1, 1.0 / s.speed_factor)))
        except LinkError as exc:
            return FlightResult(False, "mission", str(exc), t0, link.vehicle_now(), notes=notes)


def fly_offboard(link: VehicleLink, trajectory: Trajectory, params: dict | None = None,
                 progress: Progress | None = None, rate_hz: float = 50.0,
                 ready_timeout_s: float = READY_TIMEOUT_S,
                 home_local_ned: tuple[float, float, float] | None = None,
                 takeover: bool = False, on_cancel: str = "hold",
                 cancel: CancelToken | None = None) -> FlightResult:
    """Stream the trajectory (NED from home; home at ``home_local_ned`` in the vehicle's
    local frame, default as HOME_POSITION says now) from the ground, then land (or hold if it
    ends in the air).  ``takeover``: the vehicle may be armed already (the trajectory then
    starts where it is).  Ctrl-C (KeyboardInterrupt) puts it in ``on_cancel``
    (``cancel_flight``) while the setpoints still flow, and returns a result with
    ``cancelled``.  ``cancel`` (or the link's ``cancel_all()``) stops the setpoint stream at
    once and then puts the vehicle in ``on_cancel`` the same way."""
    token = link.cancel_token(cancel)
    notes = apply_params(link, params or {})
    streamer = open_stream(link, trajectory, rate_hz, home_local_ned, takeover,
                           ready_timeout_s, token)
    try:
        engage(link, streamer, token)
        t0 = streamer.t0_vehicle
        while not streamer.finished:
            if progress:
                progress("offboard", link, {"t": streamer.elapsed_s,
                                            "duration": trajectory.duration_s})
            if not link.state.armed and streamer.elapsed_s > 3.0:
                _fresh_landed_state(link)
                if link.state.landed_state in ON_THE_GROUND and \
                        trajectory.segments[-1].end_position_ned[2] >= 0.0 and \
                        streamer.elapsed_s >= float(trajectory.start_times_s[-1]):
                    # the stream's own landing touched down and the vehicle disarmed after
                    # COM_DISARM_LAND (PX4 does so in offboard too) before the stream ended
                    return FlightResult(True, "offboard", "trajectory flown, landed and "
                                        "disarmed", t0, link.vehicle_now(), t0, notes)
                return FlightResult(False, "offboard", "the vehicle disarmed during the stream",
                                    t0, link.vehicle_now(), t0, notes)
            if link.state.mode != "OFFBOARD" and streamer.elapsed_s > 1.0:
                return FlightResult(False, "offboard", f"the vehicle left offboard "
                                    f"({link.state.mode}): {list(link.state.texts)[-1:]}",
                                    t0, link.vehicle_now(), t0, notes)
            if token.wait(min(0.5, max(0.02, 0.5 / link.state.speed_factor))):
                token.check("the offboard flight")
        # trajectory over: land where it ended (the vehicle disarms on the ground)
        if link.state.armed:
            link.land()
        link.wait_until(lambda s: not s.armed, vehicle_s=120.0, what="landing and disarm",
                        cancel=token)
        _fresh_landed_state(link)
        return FlightResult(True, "offboard", "trajectory flown, landed and disarmed", t0,
                            link.vehicle_now(), t0, notes)
    except KeyboardInterrupt:
        # the stream keeps flowing until the vehicle is in its new mode: no offboard loss
        return _cancelled(link, "offboard", on_cancel, streamer.t0_vehicle, notes)
    except Cancelled as exc:
        # the stream stopped with the token: the new mode must come before PX4's offboard loss
        return _cancelled(link, "offboard", on_cancel, streamer.t0_vehicle, notes,
                          why=f"cancelled ({token.reason or exc})")
    except (CommandError, MissionError, LinkError) as exc:
        t_end = link.vehicle_now()
        return FlightResult(False, "offboard", str(exc), streamer.t0_vehicle or math.nan,
                            t_end, streamer.t0_vehicle, notes)
    finally:
        streamer.stop()
