"""RTL (PX4's AUTO.RTL): climb to RTL_RETURN_ALT, fly to the closest of home and the rally
points (``commander.rtl``) and land there. Positions NED m in the local frame, yaw compass rad."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from flightplan.mission import LAND_BELOW_GROUND_M, latlon_given
from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.rtl import rtl_destination_ne
from vehicle_sim.commander.sources import TrajectorySource
from vehicle_sim.commander.types import CommandResult, LandedState, Mode, VehicleStatus

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander

RTL_LANDING_HEIGHT_M = 5.0   # an RTL below this height (m) and descending is landing
RTL_DESCENDING_MPS = 0.1     # (down speed m/s)


class RtlMode(FlightMode):
    """Return to home or the closest rally point (RTL_TYPE 0), then land."""

    mode = Mode.RTL

    def activate(self, c: Commander) -> tuple[CommandResult, str]:
        return self.command(c)

    def command(self, c: Commander) -> tuple[CommandResult, str]:
        """Return at RTL_RETURN_ALT (m above home) or higher, then land; on the ground it
        holds."""
        refused = c._no_position("RTL")
        if refused:
            return refused
        st = c._enter(Mode.RTL)
        if st is None:
            return CommandResult.TEMPORARILY_REJECTED, "RTL: no position"
        if not c.armed:
            return CommandResult.ACCEPTED, ""
        if st.on_ground:
            c._hold_here()
            return CommandResult.ACCEPTED, ""
        s = c._nav()
        brake, start, yaw = c._lead_in(st.pos_ned)
        hn, he, hd = c.home_point()
        b = c._builder(start, yaw, s)
        alt = max(hd - start[2], s.rtl_return_alt_m)          # above home
        if alt > hd - start[2] + 0.5:
            b.line_to((start[0], start[1], hd - alt))
        # RTL_TYPE 0 as PX4: the closest of home and the rally points
        dest = rtl_destination_ne(start[:2], self._rally_ne(c), home_ne=(hn, he))
        rel = dest - start[:2]
        yaw_home = math.atan2(rel[1], rel[0]) if math.hypot(rel[0], rel[1]) > 2 \
            else st.yaw_rad
        if math.hypot(rel[0], rel[1]) > s.acceptance_radius_m:
            b.line_to((dest[0], dest[1], hd - alt), yaw_rad=yaw_home)
        b.line_to((dest[0], dest[1], LAND_BELOW_GROUND_M), sink_rate_mps=max(
            s.land_speed_mps, min(s.sink_rate_mps, 0.5 * alt)))
        c.source = TrajectorySource(c._lead(brake, b.build()), st.t_s)
        where = "home" if math.hypot(dest[0] - hn, dest[1] - he) < 1e-6 else "rally point"
        c._say(f"RTL: return to {where} at {alt:.0f} m above home")
        return CommandResult.ACCEPTED, ""

    def _rally_ne(self, c: Commander) -> list[np.ndarray]:
        """North, east (m, local frame) of the stored rally points with a position."""
        out = []
        for it in c.rally_points:
            if latlon_given(it):
                out.append(c.ned_of(it.lat_deg, it.lon_deg, c.home[2])[:2])
        return out

    def on_arm(self, c: Commander) -> None:
        c.mode = Mode.HOLD
        c._hold_here()

    def on_active(self, c: Commander, status: VehicleStatus) -> None:
        if not status.on_ground and isinstance(c.source, TrajectorySource) and \
                -status.pos_ned[2] < RTL_LANDING_HEIGHT_M and \
                status.vel_ned[2] > RTL_DESCENDING_MPS:
            c.landed_state = LandedState.LANDING

    def on_disarm(self, c: Commander) -> Mode:
        return Mode.HOLD
