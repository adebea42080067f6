"""flightplan.mission.geometry: one rule for an item's position and altitude above home (the
vehicle's navigator and checks and the ground station's plan all use it)."""

from __future__ import annotations

import numpy as np
import pytest

from flightplan.geodesy import ned_to_geodetic
from flightplan.mission import (
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_GLOBAL_INT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    MAV_FRAME_GLOBAL_TERRAIN_ALT,
    MAV_FRAME_LOCAL_NED,
    MAV_FRAME_MISSION,
    MissionItem,
    alt_above_home_m,
    item_end_ned,
    item_ned,
    latlon_given,
    takeoff_alt_above_home_m,
)

HOME = (47.3977, 8.5456, 488.0)
NAN = float("nan")
INF = float("inf")
HERE = np.array([7.0, -3.0, -12.0])


def item(frame, lat, lon, alt, cmd=MAV_CMD_NAV_WAYPOINT):
    return MissionItem(0, cmd, frame, 0.0, 0.0, 0.0, NAN, lat, lon, alt)


@pytest.mark.parametrize("frame, lat, lon, given", [
    (MAV_FRAME_GLOBAL_RELATIVE_ALT, 47.4, 8.5, True),
    (MAV_FRAME_GLOBAL_RELATIVE_ALT, 0.0, 0.0, False),    # 0/0: "here" in the global frames
    (MAV_FRAME_GLOBAL_INT, 0.0, 8.5, True),               # one zero is a place
    (MAV_FRAME_GLOBAL, NAN, 8.5, False),
    (MAV_FRAME_GLOBAL, 47.4, INF, False),
    (MAV_FRAME_LOCAL_NED, 0.0, 0.0, True),                # 0/0 in LOCAL_NED is home
    (MAV_FRAME_LOCAL_NED, 5.0, NAN, False),
])
def test_latlon_given(frame, lat, lon, given):
    assert latlon_given(item(frame, lat, lon, 10.0)) is given


@pytest.mark.parametrize("frame, alt, above_home", [
    (MAV_FRAME_GLOBAL, 500.0, 12.0),                      # AMSL, home at 488 m
    (MAV_FRAME_GLOBAL_INT, 480.0, -8.0),
    (MAV_FRAME_GLOBAL_RELATIVE_ALT, 15.0, 15.0),
    (MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 0.0, 0.0),
    (MAV_FRAME_LOCAL_NED, -20.0, 20.0),                   # z down
    (MAV_FRAME_GLOBAL_RELATIVE_ALT, NAN, None),           # "the current altitude"
    (MAV_FRAME_GLOBAL, INF, None),
    (MAV_FRAME_MISSION, 25.0, None),                      # no coordinates in frame MISSION
    (MAV_FRAME_GLOBAL_TERRAIN_ALT, 25.0, None),           # no terrain data: no altitude
])
def test_alt_above_home(frame, alt, above_home):
    got = alt_above_home_m(item(frame, 47.4, 8.5, alt), HOME[2])
    assert got == (None if above_home is None else pytest.approx(above_home))


def test_item_ned_takes_what_is_missing_from_the_current_position():
    lat, lon, _ = ned_to_geodetic(40.0, 30.0, 0.0, *HOME)
    full = item_ned(item(MAV_FRAME_GLOBAL_RELATIVE_ALT, lat, lon, 20.0), HOME, HERE)
    assert full == pytest.approx([40.0, 30.0, -20.0], abs=1e-3)   # exact: the plane's rise
    assert full[2] > -20.0
    no_alt = item_ned(item(MAV_FRAME_GLOBAL_RELATIVE_ALT, lat, lon, NAN), HOME, HERE)
    assert no_alt == pytest.approx([40.0, 30.0, HERE[2]], abs=1e-6)
    no_pos = item_ned(item(MAV_FRAME_GLOBAL, 0.0, 0.0, HOME[2] + 5.0), HOME, HERE)
    assert no_pos == pytest.approx([HERE[0], HERE[1], -5.0])
    local = item_ned(item(MAV_FRAME_LOCAL_NED, 0.0, 0.0, NAN), HOME, HERE)
    assert local == pytest.approx([0.0, 0.0, HERE[2]])
    assert item_ned(item(MAV_FRAME_MISSION, 5.0, 5.0, 5.0), HOME, HERE) == pytest.approx(HERE)


def test_item_end_ned_per_command():
    lat, lon, _ = ned_to_geodetic(40.0, 30.0, 0.0, *HOME)
    land = item(MAV_FRAME_GLOBAL_RELATIVE_ALT, lat, lon, NAN, MAV_CMD_NAV_LAND)
    assert item_end_ned(land, HOME, HERE, 2.5) == pytest.approx([40.0, 30.0, 0.0], abs=1e-6)
    rtl = item(MAV_FRAME_MISSION, 0.0, 0.0, 0.0, MAV_CMD_NAV_RETURN_TO_LAUNCH)
    assert item_end_ned(rtl, HOME, HERE, 2.5) == pytest.approx([0.0, 0.0, 0.0])
    # a takeoff climbs where the vehicle is (its lat/lon are not flown), never down
    to = item(MAV_FRAME_GLOBAL_RELATIVE_ALT, lat, lon, 30.0, MAV_CMD_NAV_TAKEOFF)
    assert item_end_ned(to, HOME, HERE, 2.5) == pytest.approx([HERE[0], HERE[1], -30.0])
    low = item(MAV_FRAME_GLOBAL_RELATIVE_ALT, 0.0, 0.0, 5.0, MAV_CMD_NAV_TAKEOFF)
    assert item_end_ned(low, HOME, HERE, 2.5) == pytest.approx(HERE)
    dflt = item(MAV_FRAME_GLOBAL_RELATIVE_ALT, 0.0, 0.0, 0.0, MAV_CMD_NAV_TAKEOFF)
    assert item_end_ned(dflt, HOME, np.zeros(3), 2.5) == pytest.approx([0.0, 0.0, -2.5])
    do = item(MAV_FRAME_MISSION, 1.0, 3.0, 0.0, MAV_CMD_DO_CHANGE_SPEED)
    assert item_end_ned(do, HOME, HERE, 2.5) == pytest.approx(HERE)


@pytest.mark.parametrize("frame, alt, expected", [
    (MAV_FRAME_GLOBAL_RELATIVE_ALT, 12.0, 12.0),
    (MAV_FRAME_GLOBAL_RELATIVE_ALT, 0.0, 2.5),      # 0: the MIS_TAKEOFF_ALT default
    (MAV_FRAME_GLOBAL_RELATIVE_ALT, NAN, 2.5),
    (MAV_FRAME_GLOBAL, 0.0, 2.5),                   # the field's 0, whatever the frame
    (MAV_FRAME_GLOBAL, HOME[2] + 12.0, 12.0),
    (MAV_FRAME_MISSION, 25.0, 2.5),
])
def test_takeoff_altitude(frame, alt, expected):
    it = item(frame, 0.0, 0.0, alt, MAV_CMD_NAV_TAKEOFF)
    assert takeoff_alt_above_home_m(it, HOME[2], 2.5) == pytest.approx(expected)
