"""Where a mission item is: its position (local NED metres relative to home) and its altitude
above home, with the one rule for "not given" that the vehicle, its feasibility checks and
the ground station all share.

``home`` is (lat deg, lon deg, alt m AMSL); NED is x north, y east, z down, metres from home.

"Not given" follows PX4's navigator: a non-finite horizontal target is replaced by the
vehicle's current horizontal position and a non-finite altitude by its current altitude
(src/modules/flight_mode_manager/tasks/Auto/FlightTaskAuto.cpp, ``_evaluateTriplets``).  In the
global frames lat/lon 0/0 also means "here" (this library's convention for a NAV_LAND or
loiter without a position); in LOCAL_NED, x/y 0/0 is a real point, home itself, and only NaN
means "here".  Frame MISSION carries no coordinates (PX4 reads its x/y/z as
params: src/modules/mavlink/mavlink_mission.cpp, ``parse_mavlink_mission_item``), so an item
in it has neither position nor altitude.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from ..geodesy import geodetic_to_ned
from .items import (
    _GLOBAL_FRAMES,
    MAV_CMD_DO_SET_ROI_LOCATION,
    MAV_CMD_DO_SET_ROI_NONE,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_GLOBAL_INT,
    MAV_FRAME_LOCAL_NED,
    MissionItem,
)

__all__ = ["LAND_BELOW_GROUND_M", "alt_above_home_m", "item_end_ned", "item_ned",
           "latlon_given", "roi_kind", "takeoff_alt_above_home_m"]

#: a landing's desired state descends this far below the ground (home altitude, m) so that
#: the vehicle presses on until the touchdown detector fires (mission land, RTL and Land mode)
LAND_BELOW_GROUND_M = 2.0
_AMSL_FRAMES = frozenset({MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_INT})


def latlon_given(it: MissionItem) -> bool:
    """True if the item names a horizontal place: lat/lon (LOCAL_NED: x/y) finite, and in a
    global frame not 0/0.  False means "the current position"."""
    if not (math.isfinite(it.lat_deg) and math.isfinite(it.lon_deg)):
        return False
    if it.frame == MAV_FRAME_LOCAL_NED:
        return True
    return not (it.lat_deg == 0.0 and it.lon_deg == 0.0)


def alt_above_home_m(it: MissionItem, home_alt_m: float) -> float | None:
    """The item's altitude in metres above home (``home_alt_m`` m AMSL); None when it gives
    none: a non-finite altitude ("the current altitude") or a frame without one (MISSION,
    the terrain frames)."""
    if not math.isfinite(it.alt_m):
        return None
    if it.frame == MAV_FRAME_LOCAL_NED:
        return -float(it.alt_m)
    if it.frame in _AMSL_FRAMES:
        return float(it.alt_m) - float(home_alt_m)
    if it.frame in _GLOBAL_FRAMES:
        return float(it.alt_m)
    return None


def takeoff_alt_above_home_m(it: MissionItem, home_alt_m: float, default_m: float) -> float:
    """The altitude (m above home) a NAV_TAKEOFF climbs to: the item's, or ``default_m``
    (MIS_TAKEOFF_ALT) when its altitude field is 0 or it gives none (this simulator's
    convention, beyond PX4)."""
    alt = alt_above_home_m(it, home_alt_m)
    return float(default_m) if alt is None or it.alt_m == 0.0 else alt


def item_ned(it: MissionItem, home: Sequence[float], current_ned: Sequence[float]) -> np.ndarray:
    """The item's position (NED m relative to ``home``) for a vehicle at ``current_ned``: the
    current north/east where the item gives no lat/lon (``latlon_given``), the current down
    where it gives no altitude (``alt_above_home_m``).  A global item with both is converted
    exactly (WGS84 -> the tangent plane at home, ``geodesy.geodetic_to_ned``), so that its
    down includes the plane's rise over the curved earth (0.08 m at 1 km)."""
    out = np.asarray(current_ned, dtype=float).reshape(3).copy()
    lat0, lon0, alt0 = (float(v) for v in home)
    alt = alt_above_home_m(it, alt0)
    if alt is not None:
        out[2] = -alt
    if not latlon_given(it):
        return out
    if it.frame == MAV_FRAME_LOCAL_NED:
        out[:2] = (it.lat_deg, it.lon_deg)
    elif it.frame in _GLOBAL_FRAMES:
        h = alt0 if alt is None else alt0 + alt
        n, e, d = geodetic_to_ned(it.lat_deg, it.lon_deg, h, lat0, lon0, alt0)
        out[:2] = (n, e)
        if alt is not None:
            out[2] = d
    return out


def item_end_ned(it: MissionItem, home: Sequence[float], current_ned: Sequence[float],
                 takeoff_alt_m: float) -> np.ndarray:
    """Where the item leaves a vehicle that starts it at ``current_ned`` (NED m): home on the
    ground for NAV_RETURN_TO_LAUNCH, the ground under the land point for NAV_LAND, the
    current position climbed to the takeoff altitude (the item's, ``takeoff_alt_m`` m above
    home for 0 or none) for NAV_TAKEOFF, ``item_ned`` for any other NAV command and
    ``current_ned`` for DO / CONDITION items."""
    here = np.asarray(current_ned, dtype=float).reshape(3).copy()
    cmd = it.command
    if not mavlink.MAV_CMD_NAV_WAYPOINT <= cmd <= mavlink.MAV_CMD_NAV_LAST:
        return here
    if cmd == MAV_CMD_NAV_RETURN_TO_LAUNCH:
        return np.zeros(3)
    if cmd == MAV_CMD_NAV_TAKEOFF:
        here[2] = min(here[2], -takeoff_alt_above_home_m(it, float(home[2]), takeoff_alt_m))
        return here
    out = item_ned(it, home, here)
    if cmd == MAV_CMD_NAV_LAND:
        out[2] = 0.0
    return out


def roi_kind(it: MissionItem) -> str:
    """For ROI commands: "location", "none" or "invalid"."""
    if it.command == MAV_CMD_DO_SET_ROI_LOCATION:
        return "location"
    if it.command == MAV_CMD_DO_SET_ROI_NONE:
        return "none"
    if it.param1 == mavlink.MAV_ROI_LOCATION or latlon_given(it):
        return "location"
    if it.param1 == mavlink.MAV_ROI_NONE:
        return "none"
    return "invalid"
