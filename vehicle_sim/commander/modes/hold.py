"""HOLD (PX4's AUTO.LOITER): stop where the vehicle comes to rest and hold there; DO_REPOSITION
flies to a point and holds it. Positions NED m in the local frame, yaw compass rad."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from flightplan import trajectory, transition
from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.sources import TrajectorySource
from vehicle_sim.commander.types import CommandResult, Mode

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander


class HoldMode(FlightMode):
    """Hold position (the brake's end, or the braking distance ahead); DO_REPOSITION."""

    mode = Mode.HOLD

    def on_arm(self, c: Commander) -> None:
        c._hold_here()

    def reposition(self, c: Commander, pos_ned: np.ndarray,
                   yaw_rad: float | None) -> tuple[CommandResult, str]:
        """DO_REPOSITION: fly to ``pos_ned`` (NED m) and hold there, blending into the line at
        speed when it lies ahead."""
        refused = c._not_flying("Reposition")
        if refused:
            return refused
        st = c.status
        if not np.all(np.isfinite(pos_ned)):
            return CommandResult.DENIED, "Reposition: invalid position"
        s = c._nav()
        brake = c._brake_here()
        start = c._current_sd_position(st) if brake is None else brake.end_position_ned
        yaw = st.yaw_rad if yaw_rad is None or not math.isfinite(yaw_rad) else yaw_rad
        yaw = c._roi_yaw(pos_ned, yaw)
        traj = c._builder(start, yaw, s).line_to(tuple(pos_ned), yaw_rad=yaw).build()
        # straight on along the flight: blend into the new line at speed instead of braking
        blend = None if brake is None else transition.blend_line(
            brake, pos_ned, s.v_cr_mps, s.climb_rate_mps, s.sink_rate_mps, s.ramp, s.t_alter_s, yaw)
        traj = trajectory.Trajectory([blend]) if blend is not None else c._lead(brake, traj)
        c.source = TrajectorySource(traj, st.t_s)
        c.mode = Mode.HOLD
        return CommandResult.ACCEPTED, ""
