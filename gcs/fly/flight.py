"""Flying a planned mission: upload it and let the vehicle fly it (mission mode), or stream its
trajectory as offboard setpoints (offboard mode). Both start on the ground and end landed and
disarmed; the outcome is a ``FlightResult`` whose ``completed`` is True only then.  Where the
plan is flown is ``placement``'s; what an interrupted flight leaves the vehicle in, ``cancel``'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from flightplan.mission import MissionItem
from flightplan.trajectory import Trajectory

from ..link.cancel import CancelToken
from ..link.constants import LANDED_STATE_NAMES, MISSION_STATE_NAMES, M
from ..link.errors import Cancelled, CommandError, LinkError, MissionError, ParamError
from ..link.vehicle import VehicleLink
from .cancel import cancel_flight
from .offboard import OffboardStreamer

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


def apply_params(link: VehicleLink, params: dict[str, float]) -> list[str]:
    """Set the vehicle params the plan needs; returns one note per param: what it was set to
    (and from what), or why it was not (a PX4-like vehicle without it flies its own)."""
    notes = []
    for name, value in params.items():
        try:
            old, ptype = link.param_get(name)
            got = link.param_set(name, value, param_type=ptype)
        except ParamError as exc:
            notes.append(f"{name} not set ({exc}); the vehicle flies its own setting")
            continue
        same = math.isclose(float(old), float(got), rel_tol=1e-6, abs_tol=1e-6)
        notes.append(f"param {name} = {got:g}" + (" (unchanged)" if same else
                                                  f" (was {old:g})"))
    return notes

#: how long (wall s) a vehicle may take from the arm command to flying the mission
ARM_START_WALL_S = 20.0
#: how long (wall s) a disarmed vehicle is asked for its MISSION_CURRENT before its mission
#: is judged unfinished
MISSION_CURRENT_WAIT_S = 5.0
#: ... and for its landed state, before a disarm in the air is taken for one
LANDED_STATE_WAIT_S = 3.0

# Modes whose pre-arm state depends on what the flight itself brings: the setpoint stream
# (OFFBOARD) or the mission about to replace the stored one (MISSION).
FLIGHT_DEPENDENT_MODES = ("OFFBOARD", "MISSION")


def _ready(link: VehicleLink, timeout_s: float) -> None:
    """Wait until the vehicle is disarmed and armable. A vehicle left in OFFBOARD or MISSION
    (by an earlier flight) reports pre-arm failed until it has setpoints or a feasible mission,
    which this flight is about to give it: there its sensors and home being valid suffice, and
    the arm's own ACK says if anything else is wrong."""
    def ready(s) -> bool:
        if s.armed:
            return False
        return s.prearm_ok or (s.health_ok and s.home is not None
                               and s.mode in FLIGHT_DEPENDENT_MODES)
    link.wait_until(ready, wall_s=timeout_s, what="the vehicle to be armable (pre-arm checks)")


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
                ready_timeout_s: float = 60.0, takeover: bool = False,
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
    notes += apply_params(link, params or {})
    link.upload(items, 0)
    if fence:
        link.upload(fence, M.MAV_MISSION_TYPE_FENCE)
    if rally:
        link.upload(rally, M.MAV_MISSION_TYPE_RALLY)
    if not (takeover and link.state.armed):
        _ready(link, ready_timeout_s)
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
                        wall_s=ARM_START_WALL_S,
                        what="the vehicle to arm and start the mission")
    except LinkError as exc:
        raise LinkError(f"{exc} ({describe(link.state)})") from None
    t0 = link.vehicle_now()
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
                 ready_timeout_s: float = 60.0,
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
    if not (takeover and link.state.armed):
        _ready(link, ready_timeout_s)
    link.wait_until(lambda s: link.clock_known, wall_s=5.0, what="the vehicle's clock rate")
    streamer = OffboardStreamer(link, trajectory, rate_hz, home_local_ned, cancel=token)
    streamer.start()
    try:
        link.wait_until(lambda s: streamer.sent >= 5, wall_s=5.0, what="the setpoint stream",
                        cancel=token)
        link.set_mode("OFFBOARD")
        streamer.begin_when_armed()          # not after the ACK: it may come late
        if not link.state.armed:
            link.arm()
        link.wait_until(lambda s: streamer.t0_vehicle is not None, wall_s=10.0,
                        what="the vehicle to arm")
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
