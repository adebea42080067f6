"""LAND (PX4's AUTO.LAND) and Descend, the landing without a horizontal position. Positions
NED m in the local frame, yaw compass rad."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from flightplan.mission import LAND_BELOW_GROUND_M
from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.sources import DescendSource, TrajectorySource
from vehicle_sim.commander.types import CommandResult, LandedState, Mode

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander

LAND_LOOKAHEAD_S = 0.3       # without a brake, a landing starts this far ahead along the velocity


class LandMode(FlightMode):
    """Straight down at MPC_LAND_SPEED from where the vehicle comes to rest; without a
    position estimate PX4's Descend (``descend``)."""

    mode = Mode.LAND
    needs_position = False
    resumable = False

    def activate(self, c: Commander) -> tuple[CommandResult, str]:
        return self.command(c)

    def command(self, c: Commander) -> tuple[CommandResult, str]:
        """Land where the vehicle comes to rest (a Descend without a position estimate)."""
        if c.armed and c.position_monitor.lost:
            if c.mode != Mode.LAND:     # without a position a landing is a Descend
                self.descend(c)
            return CommandResult.ACCEPTED, ""
        st = c._enter(Mode.LAND)
        if st is None:
            return CommandResult.TEMPORARILY_REJECTED, "Land: no position"
        if c.armed:
            s = c._nav()
            brake, start, yaw = c._lead_in(st.pos_ned + st.vel_ned * LAND_LOOKAHEAD_S)
            target = np.array([start[0], start[1], LAND_BELOW_GROUND_M])
            traj = c._builder(start, yaw, s, sink=s.land_speed_mps).line_to(
                tuple(target)).build()
            c.source = TrajectorySource(c._lead(brake, traj), st.t_s)
            c.landed_state = LandedState.LANDING
            c._say("Landing at current position")
        return CommandResult.ACCEPTED, ""

    def descend(self, c: Commander) -> None:
        """PX4's Descend (Land without a horizontal position; reported as AUTO.LAND): level,
        sinking at MPC_LAND_SPEED on the barometric height (``DescendSource``)."""
        st = c.status
        c.mode = Mode.LAND
        if st is None:
            return
        c.source = DescendSource(st, c._nav().land_speed_mps, LAND_BELOW_GROUND_M)
        c.landed_state = LandedState.LANDING

    def on_arm(self, c: Commander) -> None:
        c.mode = Mode.HOLD
        c._hold_here()

    def on_disarm(self, c: Commander) -> Mode:
        return Mode.HOLD
