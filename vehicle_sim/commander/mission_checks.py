"""Mission feasibility on the vehicle, as PX4's navigator checks a mission.

``validate_mission`` (``flightplan.mission``) decides whether an upload is *well formed*
(MISSION_ACK codes).  This module decides whether a stored mission can be *flown from here*,
as PX4's FeasibilityChecker (src/modules/navigator/MissionFeasibility/FeasibilityChecker.cpp)
does.  PX4 accepts the upload (MISSION_ACK ACCEPTED), runs these checks when the mission
arrives and again before it starts, sends each failure as a critical STATUSTEXT and refuses to
enter Mission mode (and to arm in it) while a check fails; the vehicle does the same.

Checks (item numbers in the texts count from 1, as PX4's do):

* first waypoint: a first item with a position ``MIS_DIST_1WP`` or more from home (<= 0: off)
  gives a *warning* only, as PX4 since v1.16 (PR 23568: the check only warns, against home;
  up to v1.15 it refused the mission, measured from the current position).
* takeoff: the NAV_TAKEOFF altitude (``MIS_TAKEOFF_ALT`` when the item gives 0 or NaN, this
  simulator's convention) must exceed the acceptance radius ``NAV_ACC_RAD`` by 1 m, and no
  item with a position may come before it (unlike PX4, items at the vehicle's own position
  do not count: MAVProxy uploads the home row 0 of a QGC WPL file as a waypoint).
* "starts with landing": a first item NAV_LAND while the vehicle is on the ground.
* below ground: PX4 only *warns* "Waypoint N below home" (real terrain can lie below home).
  This simulator's ground is the flat plane at the home altitude, so an item flown below home
  is flown into the ground: it is refused (issue 7).  NAV_LAND is exempt (its altitude is not
  flown: the land descent always ends on the ground).
* geofence: every item with a position must lie inside the fence (``GF_MAX_HOR_DIST``,
  ``GF_MAX_VER_DIST``, the fence circles and polygons), as PX4's mission geofence check.
* ``takeoff_land_req`` 0..5: a takeoff and / or land item required, as PX4's
  ``MIS_TKO_LAND_REQ`` (no such param on this vehicle yet: 0, nothing required).

Item positions and altitudes come from ``flightplan.mission.geometry``, as the navigator flies
them: an item without an altitude (NaN) is checked at the altitude the vehicle arrives with.

Params: ``MIS_DIST_1WP`` (default 10000 m, PX4's mission_params.c default), ``NAV_ACC_RAD``,
``MIS_TAKEOFF_ALT``; the fence checks follow ``GF_ACTION`` (0: no fence, no check).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from flightplan.mission import (
    MAV_CMD_NAV_ARC_WAYPOINT,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_LOITER_TIME,
    MAV_CMD_NAV_LOITER_TO_ALT,
    MAV_CMD_NAV_LOITER_TURNS,
    MAV_CMD_NAV_LOITER_UNLIM,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MissionItem,
    alt_above_home_m,
    item_end_ned,
    item_ned,
    latlon_given,
    takeoff_alt_above_home_m,
)

__all__ = ["FeasibilitySettings", "Feasibility", "check_mission"]

#: items that carry a position the vehicle flies to (PX4's item_contains_position)
_POSITION_ITEMS = frozenset({
    MAV_CMD_NAV_WAYPOINT, MAV_CMD_NAV_LOITER_UNLIM, MAV_CMD_NAV_LOITER_TURNS,
    MAV_CMD_NAV_LOITER_TIME, MAV_CMD_NAV_LAND, MAV_CMD_NAV_TAKEOFF, MAV_CMD_NAV_LOITER_TO_ALT,
    MAV_CMD_NAV_ARC_WAYPOINT,
})


@dataclass(frozen=True)
class FeasibilitySettings:
    """The params the checks use (PX4 names): ``dist_1wp_m`` MIS_DIST_1WP (m, <= 0 off),
    ``acceptance_radius_m`` NAV_ACC_RAD (m), ``takeoff_alt_m`` MIS_TAKEOFF_ALT (m above
    home), ``takeoff_land_req`` as PX4's MIS_TKO_LAND_REQ."""

    dist_1wp_m: float = 10000.0
    acceptance_radius_m: float = 2.0
    takeoff_alt_m: float = 2.5
    takeoff_land_req: int = 0


@dataclass
class Feasibility:
    """The outcome: ``errors`` (each a STATUSTEXT-sized reason; any makes the mission
    infeasible) and ``warnings``."""

    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.errors

    @property
    def reason(self) -> str:
        """The first error ('' when feasible)."""
        return self.errors[0] if self.errors else ""


def check_mission(
    items: Sequence[MissionItem],
    home: tuple[float, float, float],
    settings: FeasibilitySettings | None = None,
    position_ned: np.ndarray | None = None,
    landed: bool = True,
    fence: Callable[[np.ndarray], str | None] | None = None,
) -> Feasibility:
    """Check a (well-formed) mission for vehicle ``home`` = (lat deg, lon deg, alt m AMSL).

    ``position_ned``: the vehicle's position (NED m relative to home; None: at home),
    ``landed``: on the ground, ``fence(pos_ned)``: the reason a point breaches the geofence
    or None (None: no fence).  Returns the errors and warnings; an empty mission is feasible.
    """
    s = FeasibilitySettings() if settings is None else settings
    out = Feasibility()
    here = np.zeros(3) if position_ned is None else np.asarray(position_ned, dtype=float)
    at = here.copy()      # where the vehicle is when the item starts (NaN fields: "from here")
    first_pos_seen = False
    dist_checked = False
    has_takeoff = has_land = False
    for i, it in enumerate(items):
        n = i + 1
        cmd = it.command
        ned = item_ned(it, home, at) if latlon_given(it) else None
        at = item_end_ned(it, home, at, s.takeoff_alt_m)
        if cmd == MAV_CMD_NAV_TAKEOFF:
            has_takeoff = True
            alt = takeoff_alt_above_home_m(it, home[2], s.takeoff_alt_m)
            if alt - 1.0 < s.acceptance_radius_m:
                out.errors.append(f"Mission rejected: Takeoff altitude too low! ({alt:.1f} m)")
            if first_pos_seen:
                out.errors.append("Mission rejected: takeoff not first waypoint item")
        if cmd == MAV_CMD_NAV_LAND:
            has_land = True
            if i == 0 and landed:
                out.errors.append("Mission rejected: starts with landing")
        if cmd in _POSITION_ITEMS and cmd != MAV_CMD_NAV_TAKEOFF:
            # PX4 counts every item with a position; an item at the vehicle's own position
            # (the "home row" 0 of ArduPilot-style QGC WPL files that MAVProxy uploads as
            # is) moves nothing, so here it does not count (a deviation from PX4)
            if ned is not None and math.hypot(ned[0] - here[0], ned[1] - here[1]) > max(
                    s.acceptance_radius_m, 1.0):
                first_pos_seen = True
        if cmd in _POSITION_ITEMS:
            if ned is not None and not dist_checked and s.dist_1wp_m > 0.0:
                dist_checked = True
                d = float(math.hypot(ned[0], ned[1]))          # from home, as PX4 v1.16
                if d >= s.dist_1wp_m:
                    out.warnings.append(      # (fits STATUSTEXT's 50 characters)
                        f"First waypoint {int(d)}m from home: > MIS_DIST_1WP")
            if cmd not in (MAV_CMD_NAV_LAND, MAV_CMD_NAV_TAKEOFF):
                alt = alt_above_home_m(it, home[2])
                if alt is not None and alt < 0.0:
                    out.errors.append(f"Mission rejected: Waypoint {n} below home ({alt:.0f} m)")
            if fence is not None and ned is not None:
                why = fence(ned)
                if why:
                    out.errors.append(f"Geofence violation for waypoint {n}")
    req = int(s.takeoff_land_req)
    both_or_neither = has_takeoff == has_land
    if req == 1 and not has_takeoff:
        out.errors.append("Mission rejected: Takeoff waypoint required.")
    elif req == 2 and not has_land:
        out.errors.append("Mission rejected: Landing waypoint/pattern required.")
    elif req == 3 and not (has_takeoff and has_land):
        out.errors.append("Mission rejected: Takeoff or Landing item missing.")
    elif req == 5 and not landed and not has_land:
        out.errors.append("Mission rejected: Landing waypoint/pattern required.")
    elif (req == 4 or (req == 5 and landed)) and not both_or_neither:
        out.errors.append("Mission rejected: Add Landing item or remove Takeoff." if has_takeoff
                          else "Mission rejected: Add Takeoff item or remove Landing.")
    return out
