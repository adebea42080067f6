"""Mission feasibility on the vehicle, as PX4's (issue 7), unit tests of
``vehicle_sim.commander.mission_checks``: a plan made for another home, items below the ground or
outside the fence, a senseless takeoff altitude. The loopback flight is in
``tests/loopback/vehicle_sim/test_mission_checks.py``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flightplan.geodesy import ned_to_geodetic
from flightplan.mission import (
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MissionItem,
)
from vehicle_sim.commander.mission_checks import FeasibilitySettings, check_mission

NAN = float("nan")
ZURICH = (47.397742, 8.545594, 488.0)      # the README's --home example (PX4 SITL's home)
OLDENBURG = (53.1467, 8.1811, 10.0)


def item(seq, cmd, home, n=0.0, e=0.0, alt=10.0, frame=MAV_FRAME_GLOBAL_RELATIVE_ALT):
    lat, lon, _ = ned_to_geodetic(n, e, 0.0, *home)
    return MissionItem(seq, cmd, frame, 0.0, 0.0, 0.0, NAN, lat, lon, alt)


def plan(home, alts=(10.0, 12.0)):
    """takeoff, two waypoints 30 m out, land: made for ``home``."""
    return [item(0, MAV_CMD_NAV_TAKEOFF, home, alt=alts[0]),
            item(1, MAV_CMD_NAV_WAYPOINT, home, 30.0, 0.0, alts[1]),
            item(2, MAV_CMD_NAV_WAYPOINT, home, 30.0, 30.0, alts[1]),
            item(3, MAV_CMD_NAV_LAND, home, 30.0, 30.0, 0.0)]


def test_a_plan_for_this_home_is_feasible():
    res = check_mission(plan(ZURICH), ZURICH)
    assert res.ok and res.errors == [] and res.reason == ""
    assert check_mission([], ZURICH).ok


def test_first_waypoint_far_from_home_only_warns_as_px4_v1_16():
    """MIS_DIST_1WP (PX4 v1.16: warns, no effect on validity, measured from home)."""
    res = check_mission(plan(OLDENBURG), ZURICH)
    assert not any("First waypoint" in e for e in res.errors)
    (warning,) = [w for w in res.warnings if w.startswith("First waypoint ")]
    dist_m = int(warning.split(" ")[2].rstrip("m"))
    assert 600_000 < dist_m < 700_000 and warning.endswith("m from home: > MIS_DIST_1WP")
    assert len(warning) <= 50                                    # one STATUSTEXT
    # MIS_DIST_1WP is the limit; 0 switches the check off (as PX4)
    # (the first item with a position counts, a takeoff too, as PX4's item_contains_position)
    near = [item(0, MAV_CMD_NAV_WAYPOINT, ZURICH, 500.5, 0.0, 12.0),
            item(1, MAV_CMD_NAV_LAND, ZURICH, 500.5, 0.0, 0.0)]
    assert check_mission(near, ZURICH).warnings == []
    res = check_mission(near, ZURICH, FeasibilitySettings(dist_1wp_m=400.0))
    assert res.ok and res.warnings == ["First waypoint 500m from home: > MIS_DIST_1WP"]
    far_ok = check_mission(plan(OLDENBURG), ZURICH, FeasibilitySettings(dist_1wp_m=0.0))
    assert not any("First waypoint" in w for w in far_ok.warnings + far_ok.errors)
    # measured from home, as PX4 v1.16, wherever the vehicle is
    assert check_mission(near, ZURICH, FeasibilitySettings(dist_1wp_m=400.0),
                         position_ned=np.array([450.0, 0.0, -10.0]), landed=False).warnings


def test_items_below_the_ground_are_refused():
    # the case: a plan with AMSL altitudes of a home 478 m lower, and one 32 km below
    low = plan(ZURICH)
    low[1] = item(1, MAV_CMD_NAV_WAYPOINT, ZURICH, 30.0, 0.0, 20.0, frame=MAV_FRAME_GLOBAL)
    low[2] = item(2, MAV_CMD_NAV_WAYPOINT, ZURICH, 30.0, 30.0, -32_000.0)
    res = check_mission(low, ZURICH)
    assert res.errors == ["Mission rejected: Waypoint 2 below home (-468 m)",
                          "Mission rejected: Waypoint 3 below home (-32000 m)"]
    # the land item's altitude is not flown (the descent ends on the ground): no error
    land_low = plan(ZURICH)
    land_low[3] = item(3, MAV_CMD_NAV_LAND, ZURICH, 30.0, 30.0, -5.0)
    assert check_mission(land_low, ZURICH).ok


def test_takeoff_altitude_and_order():
    # NAV_ACC_RAD 2 m: a 2.5 m takeoff is reached before the vehicle is 1 m up (PX4's rule)
    s = FeasibilitySettings(acceptance_radius_m=2.0)
    assert check_mission(plan(ZURICH, alts=(10.0, 12.0)), ZURICH, s).ok
    low = check_mission(plan(ZURICH, alts=(2.5, 12.0)), ZURICH, s)
    assert low.errors == ["Mission rejected: Takeoff altitude too low! (2.5 m)"]
    # 0 / NaN mean MIS_TAKEOFF_ALT in this simulator
    dflt = plan(ZURICH, alts=(0.0, 12.0))
    assert check_mission(dflt, ZURICH, FeasibilitySettings(takeoff_alt_m=10.0)).ok
    assert not check_mission(dflt, ZURICH, FeasibilitySettings(takeoff_alt_m=1.0)).ok
    # AMSL takeoff altitude below home
    amsl = plan(ZURICH)
    amsl[0] = item(0, MAV_CMD_NAV_TAKEOFF, ZURICH, alt=400.0, frame=MAV_FRAME_GLOBAL)
    assert check_mission(amsl, ZURICH).reason.startswith("Mission rejected: Takeoff altitude")
    late = [item(0, MAV_CMD_NAV_WAYPOINT, ZURICH, 30.0, 0.0, 12.0),
            item(1, MAV_CMD_NAV_TAKEOFF, ZURICH, alt=10.0)]
    assert "Mission rejected: takeoff not first waypoint item" in check_mission(
        late, ZURICH).errors
    # a "home row" at the vehicle's position before the takeoff (QGC WPL via MAVProxy) is fine
    home_row = [item(0, MAV_CMD_NAV_WAYPOINT, ZURICH, alt=0.0)] + plan(ZURICH)
    for k, it in enumerate(home_row):
        it.seq = k
    assert check_mission(home_row, ZURICH).ok
    lands = [item(0, MAV_CMD_NAV_LAND, ZURICH, alt=0.0)]
    assert check_mission(lands, ZURICH, landed=True).errors == [
        "Mission rejected: starts with landing"]
    assert check_mission(lands, ZURICH, landed=False).ok


def test_items_outside_the_fence():
    def fence(pos):
        return "maximum distance from home" if math.hypot(pos[0], pos[1]) > 35.0 else None

    res = check_mission(plan(ZURICH), ZURICH, fence=fence)
    assert res.errors == ["Geofence violation for waypoint 3",
                          "Geofence violation for waypoint 4"]
    assert check_mission(plan(ZURICH), ZURICH, fence=lambda p: None).ok


def test_takeoff_land_requirement():
    no_land = plan(ZURICH)[:3]
    assert check_mission(no_land, ZURICH, FeasibilitySettings(takeoff_land_req=0)).ok
    assert check_mission(no_land, ZURICH, FeasibilitySettings(takeoff_land_req=2)).errors == [
        "Mission rejected: Landing waypoint/pattern required."]
    assert check_mission(no_land, ZURICH, FeasibilitySettings(takeoff_land_req=4)).errors == [
        "Mission rejected: Add Landing item or remove Takeoff."]
    assert check_mission(plan(ZURICH), ZURICH, FeasibilitySettings(takeoff_land_req=3)).ok


# ---------------------------------------------------------------------------- loopback
LAT, LON, ALT = ZURICH


def test_a_nan_altitude_item_is_checked_at_the_altitude_it_is_flown():
    """The fence check judged a NaN-altitude item at home altitude; the vehicle flies it at the
    altitude it arrives with (``flightplan.mission.item_ned``, PX4's FlightTaskAuto keeps the
    current altitude), here the takeoff's 60 m above a 50 m fence."""
    from flightplan.mission import MAV_CMD_NAV_LOITER_UNLIM

    lat, lon, _ = ned_to_geodetic(20.0, 0.0, 0.0, *ZURICH)
    items = [MissionItem(0, MAV_CMD_NAV_TAKEOFF, MAV_FRAME_GLOBAL_RELATIVE_ALT, 0, 0, 0, NAN,
                         0.0, 0.0, 60.0),
             MissionItem(1, MAV_CMD_NAV_LOITER_UNLIM, MAV_FRAME_GLOBAL_RELATIVE_ALT, 0, 0, 0,
                         NAN, lat, lon, NAN)]
    seen = []

    def fence(ned):
        seen.append(np.asarray(ned, dtype=float).copy())
        return "too high" if -ned[2] > 50.0 else None

    res = check_mission(items, ZURICH, fence=fence)
    assert seen[-1] == pytest.approx([20.0, 0.0, -60.0], abs=1e-6)
    assert "Geofence violation for waypoint 2" in res.errors
