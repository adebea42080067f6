"""When a vehicle may be armed for a flight: the one rule of both faces (``gcs fly`` and the
TUI's fly, start-mission and offboard keys)."""

from __future__ import annotations

from ..link.cancel import CancelToken
from ..link.state import VehicleState
from ..link.vehicle import VehicleLink

#: how long (wall s) a flight waits for the vehicle to become armable (a vehicle just started
#: needs some seconds for its estimator and home)
READY_TIMEOUT_S = 60.0
#: modes whose pre-arm state depends on what the flight itself brings: the setpoint stream
#: (OFFBOARD) or the mission about to replace the stored one (MISSION)
FLIGHT_DEPENDENT_MODES = ("OFFBOARD", "MISSION")


def armable(s: VehicleState) -> bool:
    """Disarmed and armable: pre-arm checks passed, or, for a vehicle left in OFFBOARD or
    MISSION (by an earlier flight), which reports pre-arm failed until it has setpoints or a
    feasible mission that this flight is about to give it, its sensors healthy and its home
    set (the arm's own ACK then says if anything else is wrong)."""
    if s.armed:
        return False
    return s.prearm_ok or (s.health_ok and s.home is not None
                           and s.mode in FLIGHT_DEPENDENT_MODES)


def wait_ready(link: VehicleLink, timeout_s: float = READY_TIMEOUT_S,
               cancel: CancelToken | None = None) -> None:
    """Wait until the vehicle is disarmed and ``armable``; LinkError after ``timeout_s``."""
    link.wait_until(armable, wall_s=timeout_s, cancel=cancel,
                    what="the vehicle to be armable (pre-arm checks)")
