"""MISSION (PX4's AUTO.MISSION): the stored mission flown by the navigator
(``vehicle_sim.commander.navigator``) from the current item. Positions NED m in the local frame."""

from __future__ import annotations

from typing import TYPE_CHECKING

from flightplan import transition
from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.sources import MissionSource
from vehicle_sim.commander.types import (
    CommandResult,
    LandedState,
    MissionState,
    Mode,
    VehicleStatus,
)

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander


class MissionMode(FlightMode):
    """Fly the stored mission; refused without one or while it is infeasible."""

    mode = Mode.MISSION

    def activate(self, c: Commander) -> tuple[CommandResult, str]:
        if not c.mission_items:
            return CommandResult.TEMPORARILY_REJECTED, "Mission: no mission stored"
        errors = c.mission_feasibility()
        if errors:
            return CommandResult.DENIED, errors[0]
        c.mode = Mode.MISSION
        if c.armed:
            self.start(c)
        return CommandResult.ACCEPTED, ""

    def on_arm(self, c: Commander) -> None:
        self.start(c)

    def start(self, c: Commander) -> None:
        """A fresh navigator from the current item, led in from where the vehicle comes to
        rest."""
        st = c.status
        if c.navigator_factory is None or st is None:
            return
        if c.mission_state == MissionState.COMPLETE:
            c.mission_current = 0
        brake, start, yaw = c._lead_in(st.pos_ned)   # from the old source, before it goes
        c.navigator = c.navigator_factory(c.mission_items, c.home, c._nav())
        c.navigator.start(c.mission_current, start, yaw, st.t_s, st.on_ground,
                             lead_in=transition.with_lead_in(brake, []))
        c.source = MissionSource(c.navigator)
        c.mission_state = MissionState.ACTIVE
        if st.on_ground:
            c.landed_state = LandedState.TAKEOFF
        c._say(f"Mission started at item {c.mission_current}")

    def on_active(self, c: Commander, status: VehicleStatus) -> None:
        if c.navigator is not None and getattr(c.navigator, "landing", False) and \
                not status.on_ground and c.landed_state != LandedState.ON_GROUND:
            c.landed_state = LandedState.LANDING

    def on_disarm(self, c: Commander) -> Mode:
        return Mode.HOLD if c.mission_state == MissionState.COMPLETE else Mode.MISSION
