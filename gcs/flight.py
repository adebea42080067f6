"""Flying a planned mission: upload it and let the vehicle fly it (mission mode), or stream its
trajectory as offboard setpoints (offboard mode). Both start on the ground and end landed and
disarmed; the outcome is a ``FlightResult`` whose ``completed`` is True only then.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from vehicle_sim.mission import MissionItem
from vehicle_sim.trajectory import Trajectory

from .client import CommandError, LinkError, M, MissionError, ParamError, VehicleLink
from .offboard import OffboardStreamer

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


def apply_params(link: VehicleLink, params: dict[str, float]) -> list[str]:
    """Set the vehicle params the plan needs; a PX4-like vehicle without them is told so."""
    notes = []
    for name, value in params.items():
        try:
            link.param_set(name, value)
        except ParamError as exc:
            notes.append(f"{name} not set ({exc}); the vehicle flies its own setting")
    return notes


def _ready(link: VehicleLink, timeout_s: float) -> None:
    link.wait_until(lambda s: s.prearm_ok and not s.armed, wall_s=timeout_s,
                    what="the vehicle to be armable (pre-arm checks)")


def fly_mission(link: VehicleLink, items: list[MissionItem], planned_s: float,
                fence: list[MissionItem] | None = None, rally: list[MissionItem] | None = None,
                params: dict | None = None, progress: Progress | None = None,
                ready_timeout_s: float = 60.0) -> FlightResult:
    """Upload, arm, fly the mission on the vehicle, land, disarm."""
    notes = apply_params(link, params or {})
    link.upload(items, 0)
    if fence:
        link.upload(fence, M.MAV_MISSION_TYPE_FENCE)
    if rally:
        link.upload(rally, M.MAV_MISSION_TYPE_RALLY)
    _ready(link, ready_timeout_s)
    link.state.reached.clear()
    link.set_current(0)
    link.set_mode("MISSION")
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
                 ready_timeout_s: float = 60.0) -> FlightResult:
    """Stream the trajectory from the ground, then land (or hold if it ends in the air)."""
    notes = apply_params(link, params or {})
    _ready(link, ready_timeout_s)
    link.wait_until(lambda s: link.clock_known, wall_s=5.0, what="the vehicle's clock rate")
    streamer = OffboardStreamer(link, trajectory, rate_hz)
    streamer.start()
    try:
        link.wait_until(lambda s: streamer.sent >= 5, wall_s=5.0, what="the setpoint stream")
        link.set_mode("OFFBOARD")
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
            time.sleep(min(0.5, max(0.02, 0.5 / link.state.speed_factor)))
        # trajectory over: land where it ended (the vehicle disarms on the ground)
        if link.state.armed:
            link.land()
        link.wait_until(lambda s: not s.armed, vehicle_s=120.0, what="landing and disarm")
        return FlightResult(True, "offboard", "trajectory flown, landed and disarmed", t0,
                            link.vehicle_now(), t0, notes)
    except (CommandError, MissionError, LinkError) as exc:
        t_end = link.vehicle_now()
        return FlightResult(False, "offboard", str(exc), streamer.t0_vehicle or math.nan,
                            t_end, streamer.t0_vehicle, notes)
    finally:
        streamer.stop()
