"""Flying a planned mission: upload it and let the vehicle fly it (mission mode), or stream its
trajectory as offboard setpoints (offboard mode). Both start on the ground and end landed and
disarmed; the outcome is a ``FlightResult`` whose ``completed`` is True only then.

Before either, ``place_plan`` puts the plan where the vehicle is: a plan made of segments (the
TOML format: metres from its home) is placed at the vehicle's home (HOME_POSITION) unless
``keep_home``; a plan of absolute items (.plan, WPL) stays where the file says.  Either way
its first waypoint must lie within the vehicle's MIS_DIST_1WP of the vehicle's home.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass, field

from flightplan.geodesy import geodetic_to_ned
from flightplan.mission import MissionItem
from flightplan.trajectory import Trajectory

from ..client import CommandError, LinkError, M, MissionError, ParamError, VehicleLink
from ..link.cancel import CancelToken
from ..link.errors import Cancelled
from ..model import Mission, _cmd_name, item_has_position
from .offboard import OffboardStreamer

#: PX4's MIS_DIST_1WP default (m), used when the vehicle has no such param.  PX4 up to v1.13
#: (navigator/mission_params.c) defaults to 900 m and refuses a mission whose first waypoint
#: is farther from home; newer PX4 defaults to 10000 m and only warns.  The ground station
#: follows the refusing behaviour: the plan is not uploaded.
PX4_MIS_DIST_1WP_M = 900.0
#: homes closer than this (m, horizontally and vertically) count as the same place
SAME_HOME_M = 1.0

Progress = Callable[[str, VehicleLink, dict], None]


@dataclass
class FlightResult:
    completed: bool
    mode: str
    reason: str
    t_start_vehicle_s: float = math.nan
    t_end_vehicle_s: float = math.nan
    offboard_t0_vehicle_s: float | None = None
    notes: list[str] = field(default_factory=list)
    cancelled: bool = False              # interrupted (Ctrl-C); ``reason`` says what was done


#: what ``gcs fly`` does with a vehicle in the air when the flight is interrupted (Ctrl-C)
ON_CANCEL = ("hold", "rtl", "land", "none")


def cancel_flight(link: VehicleLink, on_cancel: str = "hold", wall_s: float = 5.0) -> str:
    """Leave an interrupted flight's vehicle in a safe, stated mode: HOLD (PX4 AUTO.LOITER),
    RTL, LAND, or as it is (``none``).  Returns what was done, for the flight's reason; never
    raises for a vehicle that refuses or is gone (it says so instead)."""
    if on_cancel not in ON_CANCEL:
        raise ValueError(f"on_cancel: one of {', '.join(ON_CANCEL)} (got {on_cancel!r})")
    s = link.state
    if not s.armed:
        return "the vehicle is disarmed"
    if on_cancel == "none":
        return f"the vehicle was left as it was (armed, {s.mode}; --on-cancel none)"
    want = {"hold": "HOLD", "rtl": "RTL", "land": "LAND"}[on_cancel]
    try:
        {"hold": link.hold, "rtl": link.rtl, "land": link.land}[on_cancel]()
        link.wait_until(lambda st: st.mode == want, wall_s=wall_s,
                        what=f"the vehicle to switch to {want}")
    except (CommandError, LinkError) as exc:
        return f"could not put the vehicle in {want} ({exc}); it is in {link.state.mode}"
    return f"the vehicle was put in {want}" + (" (armed, in the air)" if link.state.armed
                                               and link.state.landed_state != 1 else "")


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


def vehicle_home(link: VehicleLink, timeout_s: float = 5.0) -> tuple[float, float, float]:
    """The vehicle's home (lat, lon deg, alt m AMSL) from HOME_POSITION; asked for with
    MAV_CMD_REQUEST_MESSAGE if none has been seen yet."""
    if link.state.home is None:
        try:
            link.command(M.MAV_CMD_REQUEST_MESSAGE, M.MAVLINK_MSG_ID_HOME_POSITION)
        except CommandError:
            pass                         # an older vehicle: wait for its periodic stream
    link.wait_until(lambda s: s.home is not None, wall_s=timeout_s, what="HOME_POSITION")
    assert link.state.home is not None
    return link.state.home


def first_waypoint_limit(link: VehicleLink) -> tuple[float, str | None]:
    """The vehicle's MIS_DIST_1WP (m) and a note if PX4's default had to be assumed."""
    try:
        value, _ = link.param_get("MIS_DIST_1WP")
        return float(value), None
    except ParamError:
        return PX4_MIS_DIST_1WP_M, (f"the vehicle has no MIS_DIST_1WP param: using PX4's "
                                    f"default {PX4_MIS_DIST_1WP_M:g} m")


def _ne_m(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float]:
    """North, east (m) of WGS84 point ``a`` from ``b`` (lat, lon deg)."""
    n, e, _ = geodetic_to_ned(a[0], a[1], 0.0, b[0], b[1], 0.0)
    return float(n), float(e)


def _fmt_pos(p: tuple[float, ...]) -> str:
    return f"({p[0]:.7f}, {p[1]:.7f}" + (f", {p[2]:g} m AMSL)" if len(p) > 2 else ")")


@dataclass
class Placement:
    """Where a plan is flown: the ``mission`` to upload / stream, what was done (``notes``),
    the file's and the vehicle's homes (lat, lon, alt m AMSL), whether the plan was placed at
    the vehicle's home (``placed``) and how far it moved horizontally (``moved_m``), and
    ``error`` (None, or why it must not be flown)."""

    mission: Mission
    notes: list[str]
    plan_home: tuple[float, float, float]
    vehicle_home: tuple[float, float, float]
    moved_m: float = 0.0
    error: str | None = None
    placed: bool = False
    # the vehicle's home in its local NED frame (HOME_POSITION x/y/z) when the plan was placed:
    # the one reference of the flight (the vehicle re-sets home at arming, as PX4 does, a few
    # decimetres off by its estimate)
    vehicle_home_local_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def summary(self) -> dict:
        """Fields for the flight summary JSON."""
        return {"plan_home": list(self.plan_home), "vehicle_home": list(self.vehicle_home),
                "placed_at_vehicle_home": self.placed, "plan_moved_m": self.moved_m}


def place_plan(mission: Mission, home: tuple[float, float, float], keep_home: bool = False,
               max_first_wp_m: float = PX4_MIS_DIST_1WP_M) -> Placement:
    """Put ``mission`` at the vehicle's ``home`` (see the module docstring); refuse it
    (``error``) if its first waypoint is farther than ``max_first_wp_m`` (MIS_DIST_1WP; <= 0
    disables the check) from ``home``, naming both positions."""
    plan_home = tuple(float(x) for x in mission.home)
    n, e = _ne_m(home, plan_home)
    dist = math.hypot(n, e)
    differ = dist > SAME_HOME_M or abs(home[2] - plan_home[2]) > SAME_HOME_M
    notes: list[str] = []
    moved = 0.0
    placed = mission
    at_vehicle_home = False
    if mission.source is None and not differ and not keep_home and (
            dist > 1e-3 or abs(home[2] - plan_home[2]) > 1e-3):
        # the same site: still referred to the vehicle's home exactly (set from its estimate,
        # so off the file's by decimetres), as the vehicle flies the items from its home
        placed = mission.moved_to(home)
    elif differ and mission.source is None:
        if keep_home:
            placed = copy.copy(mission)           # the caller's mission stays as it is
            placed.flight_home = (float(home[0]), float(home[1]), float(home[2]))
            notes.append(f"--keep-home: flying the plan where the file says (its home "
                         f"{_fmt_pos(plan_home)}, {dist:.0f} m from the vehicle's home "
                         f"{_fmt_pos(home)})")
        else:
            placed = mission.moved_to(home)
            at_vehicle_home = True
            moved = dist
            notes.append(f"placing the plan at the vehicle's home {_fmt_pos(home)} instead of "
                         f"the file's home {_fmt_pos(plan_home)}, {dist:.0f} m away (the plan "
                         "is defined in metres from its home; --keep-home flies it where the "
                         "file says)")
    elif differ:
        placed = copy.copy(mission)
        placed.flight_home = (float(home[0]), float(home[1]), float(home[2]))
        notes.append(f"the plan's positions are absolute: flown where the file says (its "
                     f"home {_fmt_pos(plan_home)}, the vehicle's {_fmt_pos(home)}, {dist:.0f} "
                     "m apart)")
    out = Placement(placed, notes, plan_home, (float(home[0]), float(home[1]),
                                               float(home[2])), moved,
                    placed=at_vehicle_home)
    first = next((it for it in placed.to_items() if item_has_position(it)
                  and it.frame != M.MAV_FRAME_LOCAL_NED), None)
    if first is not None and max_first_wp_m > 0.0:
        d = math.hypot(*_ne_m((first.lat_deg, first.lon_deg), home))
        if d > max_first_wp_m:
            out.error = (f"the first waypoint (item {first.seq}, {_cmd_name(first.command)}) at "
                         f"{_fmt_pos((first.lat_deg, first.lon_deg))} is {d:.0f} m from the "
                         f"vehicle's home {_fmt_pos(home)}: farther than MIS_DIST_1WP "
                         f"{max_first_wp_m:g} m")
    return out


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
    # the state of the previous mission (COMPLETE, disarmed) must not end this one at once
    link.wait_until(lambda s: s.armed and s.mission_state != 5, wall_s=10.0,
                    what="the vehicle to arm and start the mission")
    t0 = link.vehicle_now()
    timeout = 2.0 * planned_s + 120.0
    n = len(items)
    deadline_v = t0 + timeout
    while True:
        s = link.state
        if progress:
            progress("mission", link, {"seq": s.mission_seq, "total": n})
        if s.mission_state == 5 and not s.armed:
            return FlightResult(True, "mission", "mission complete, landed and disarmed", t0,
                                link.vehicle_now(), notes=notes)
        if not s.armed and link.vehicle_now() - t0 > 5.0 and s.landed_state in (0, 1):
            done = (n - 1) in s.reached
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
        if not link.state.armed:
            link.arm()
        link.wait_until(lambda s: s.armed, wall_s=10.0, what="the vehicle to arm")
        streamer.begin()
        t0 = streamer.t0_vehicle
        while not streamer.finished:
            if progress:
                progress("offboard", link, {"t": streamer.elapsed_s,
                                            "duration": trajectory.duration_s})
            if not link.state.armed and streamer.elapsed_s > 3.0:
                if link.state.landed_state in (0, 1) and \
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
