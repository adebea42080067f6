"""The flight modes, one builder each, as PX4's navigator has one NavigatorMode subclass per
mode: each file holds one mode's checks, S_d source and per-block work (``base.FlightMode``).
A new mode (e.g. follow-target) is a new file here, a ``Mode`` member and a line below."""

from __future__ import annotations

from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.modes.hold import HoldMode
from vehicle_sim.commander.modes.land import LandMode
from vehicle_sim.commander.modes.manual import ManualMode
from vehicle_sim.commander.modes.mission import MissionMode
from vehicle_sim.commander.modes.offboard import OffboardMode
from vehicle_sim.commander.modes.orbit import OrbitMode
from vehicle_sim.commander.modes.rtl import RtlMode
from vehicle_sim.commander.modes.takeoff import TakeoffMode
from vehicle_sim.commander.types import Mode

__all__ = ["FlightMode", "build_modes"]


def build_modes() -> dict[Mode, FlightMode]:
    """One builder per mode, fresh for each commander (modes may keep state of their own)."""
    modes: list[FlightMode] = [
        HoldMode(),
        ManualMode(Mode.POSCTL, altitude=False),
        ManualMode(Mode.ALTCTL, altitude=True),
        TakeoffMode(),
        MissionMode(),
        RtlMode(),
        LandMode(),
        OffboardMode(),
        OrbitMode(),
    ]
    return {m.mode: m for m in modes}
