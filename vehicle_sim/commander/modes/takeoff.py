"""TAKEOFF (PX4's AUTO.TAKEOFF): a vertical climb to the takeoff altitude above home, then
Hold. Positions NED m in the local frame, yaw compass rad."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.sources import TrajectorySource
from vehicle_sim.commander.types import CommandResult, LandedState, Mode, VehicleStatus

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander


class TakeoffMode(FlightMode):
    """Climb from where the vehicle is (or comes to rest) to MIS_TAKEOFF_ALT (or the
    commanded altitude) above home; Hold when the climb is done."""

    mode = Mode.TAKEOFF
    resumable = False

    def activate(self, c: Commander) -> tuple[CommandResult, str]:
        return self.command(c, None)

    def command(self, c: Commander, alt_above_home_m: float | None) -> tuple[CommandResult, str]:
        """NAV_TAKEOFF to ``alt_above_home_m`` (m above home; None, NaN or <= 0:
        MIS_TAKEOFF_ALT); refused disarmed or without a position estimate."""
        refused = c._no_position("Takeoff")
        if refused:
            return refused
        c.failsafes.takeover()       # a mode command ends a failsafe that could clear
        st = c.status
        if not c.armed or st is None:
            return CommandResult.TEMPORARILY_REJECTED, "Takeoff: not armed"
        s = c._nav()
        alt = s.takeoff_alt_m if (alt_above_home_m is None or not math.isfinite(
            alt_above_home_m) or alt_above_home_m <= 0) else alt_above_home_m
        brake, start, yaw = c._lead_in(st.pos_ned)
        if st.on_ground:
            start[2] = 0.0
        target = np.array([start[0], start[1], c.home_point()[2] - alt])   # above home
        traj = c._builder(start, yaw, s).line_to(tuple(target)).build()
        c.source = TrajectorySource(c._lead(brake, traj), st.t_s)
        c.mode = Mode.TAKEOFF
        c.landed_state = LandedState.TAKEOFF
        c._say(f"Takeoff to {alt:.1f} m")
        return CommandResult.ACCEPTED, ""

    def on_active(self, c: Commander, status: VehicleStatus) -> None:
        if c.source is not None and c.source.done(status.t_s):
            c.landed_state = LandedState.IN_AIR
            c.mode = Mode.HOLD
            c._say("Takeoff complete: holding")

    def on_disarm(self, c: Commander) -> Mode:
        return Mode.HOLD
