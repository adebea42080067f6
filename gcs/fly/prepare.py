"""Before anything is sent: the plan checked against the vehicle's ranges, placed at its home
and checked there (``prepare_upload``), and for a flight its start where the vehicle stands and
its trajectory from there (``prepare_flight``). Both faces (``gcs upload`` / ``gcs fly`` and
the TUI's write and fly keys) go through here, so they refuse the same plans."""

from __future__ import annotations

import math
from dataclasses import dataclass

from flightplan.trajectory import Trajectory

from ..link.constants import M
from ..link.vehicle import VehicleLink
from ..plan import Mission
from .placement import Placement, place, start_position
from .ranges import check_vehicle_ranges


class Refused(RuntimeError):
    """The plan must not be uploaded or flown as it is placed (``placement.error`` says why;
    ``placement.notes`` what was done, ``placement.infeasible`` the feasibility errors)."""

    def __init__(self, placement: Placement) -> None:
        super().__init__(placement.error or "refused")
        self.placement = placement


def prepare_upload(link: VehicleLink, mission: Mission, keep_home: bool = False,
                   force: bool = False) -> Placement:
    """The plan checked against the vehicle's own ranges (``check_vehicle_ranges``:
    OutOfRange) and placed at it (``place``; its notes first those of the range check);
    Refused if it must not be flown there, unless ``force`` (then ``error`` still says why)."""
    notes = check_vehicle_ranges(link, mission)
    placement = place(link, mission, keep_home)
    placement.notes[:0] = notes
    if placement.error and not force:
        raise Refused(placement)
    return placement


def armed_state(link: VehicleLink) -> str | None:
    """None for a disarmed vehicle, else how it is ("in the air, mode HOLD, 20 m above home")."""
    s = link.state
    if not s.armed:
        return None
    where = "on the ground" if s.landed_state == M.MAV_LANDED_STATE_ON_GROUND else "in the air"
    alt = f", {s.rel_alt_m:.0f} m above home" if math.isfinite(s.rel_alt_m) else ""
    return f"{where}, mode {s.mode}{alt}"


@dataclass
class FlightPlan:
    """A flight ready to go: the plan placed at the vehicle (``placement``), where it starts
    (NED m from home), whether it takes over an armed vehicle (from where it is, in the air),
    and its trajectory from there."""

    placement: Placement
    start_ned: tuple[float, float, float]
    takeover: bool
    trajectory: Trajectory

    @property
    def mission(self) -> Mission:
        return self.placement.mission

    def planned_path(self, rate_hz: float = 10.0):
        """The plan's ``PlannedPath`` from its start (the tracking reference)."""
        return self.mission.planned_path(rate_hz=rate_hz, start_pos_ned=self.start_ned,
                                         on_ground=not self.takeover)


def prepare_flight(link: VehicleLink, mission: Mission, keep_home: bool = False,
                   takeover: bool = False) -> FlightPlan:
    """``prepare_upload``, then the start where the vehicle stands (``start_position``; in
    the air with ``takeover``, the vehicle armed already) and the trajectory from there."""
    placement = prepare_upload(link, mission, keep_home)
    start = start_position(link, in_air=takeover)
    traj = placement.mission.trajectory(start_pos_ned=start, on_ground=not takeover)
    return FlightPlan(placement, start, takeover, traj)
