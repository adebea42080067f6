"""Tests for flightplan.mission (mission items -> trajectory legs) and
vehicle_sim.commander.navigator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flightplan.angles import wrap_angle
from flightplan.geodesy import ned_to_geodetic
from flightplan.mission import (
    DO_JUMP_FOREVER_CAP,
    MAV_CMD_CONDITION_YAW,
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_DO_JUMP,
    MAV_CMD_DO_SET_ROI,
    MAV_CMD_DO_SET_ROI_LOCATION,
    MAV_CMD_DO_SET_ROI_NONE,
    MAV_CMD_NAV_ARC_WAYPOINT,
    MAV_CMD_NAV_DELAY,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_LOITER_TIME,
    MAV_CMD_NAV_LOITER_TURNS,
    MAV_CMD_NAV_LOITER_UNLIM,
    MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_FRAME_MISSION,
    MissionEvent,
    MissionItem,
    MissionResult,
    NavigatorSettings,
    legs_preview,
    validate_mission,
)
from flightplan.trajectory import Arc, Circle, GeocentricCircle, Line
from vehicle_sim.commander.navigator import MissionNavigator

HOME = (47.3977, 8.5456, 488.0)
NAN = float("nan")


def nav_item(seq, cmd, n=0.0, e=0.0, alt=10.0, p1=0.0, p2=0.0, p3=0.0, p4=NAN,
             frame=MAV_FRAME_GLOBAL_RELATIVE_ALT):
    """Item at NED offset (n, e) from home, ``alt`` above home."""
    lat, lon, _ = ned_to_geodetic(n, e, 0.0, *HOME)
    return MissionItem(seq, cmd, frame, p1, p2, p3, p4, lat, lon, alt)


def do_item(seq, cmd, p1=0.0, p2=0.0, p3=0.0, p4=0.0):
    return MissionItem(seq, cmd, MAV_FRAME_MISSION, p1, p2, p3, p4, 0.0, 0.0, 0.0)


def survey_mission():
    """takeoff -> wp -> wp (corner 10 m) -> wp -> ROI at centre -> loiter turns -> ROI none
    -> change speed 3 m/s -> wp -> land."""
    return [
        nav_item(0, MAV_CMD_NAV_TAKEOFF, alt=10.0),
        nav_item(1, MAV_CMD_NAV_WAYPOINT, 40.0, 0.0),
        nav_item(2, MAV_CMD_NAV_WAYPOINT, 40.0, 40.0, p3=10.0),
        nav_item(3, MAV_CMD_NAV_WAYPOINT, 0.0, 40.0),
        nav_item(4, MAV_CMD_DO_SET_ROI_LOCATION, -20.0, 40.0, alt=0.0),
        nav_item(5, MAV_CMD_NAV_LOITER_TURNS, -20.0, 40.0, p1=1.0, p3=10.0),
        do_item(6, MAV_CMD_DO_SET_ROI_NONE),
        do_item(7, MAV_CMD_DO_CHANGE_SPEED, 1.0, 3.0, -1.0),
        nav_item(8, MAV_CMD_NAV_WAYPOINT, 0.0, 0.0),
        nav_item(9, MAV_CMD_NAV_LAND, 0.0, 0.0, alt=0.0),
    ]


def fly(nav, t0, t_max_s, block=10, rate=100.0, follow=True, lag_pos=None):
    """Sample block by block with a vehicle that follows S_d perfectly (the last desired
    position of a block is the position passed with the next block) and touches down when
    the desired position reaches the ground."""
    pos = np.zeros(3) if lag_pos is None else np.asarray(lag_pos, float)
    states, events = [], []
    k = 0
    landed = False
    while k / rate < t_max_s:
        t = t0 + (k + np.arange(block)) / rate
        st, ev = nav.sample(t, pos)
        states.append(st)
        events += ev
        if follow:
            pos = st.pos_ned[-1].copy()
        if landed:
            break
        if nav.landing and st.pos_ned[-1, 2] >= 0.0:
            landed = nav.notify_landed(float(t[-1]))
        if nav.finished and not landed:
            break
        k += block
    cat = {
        f: np.concatenate([getattr(s, f) for s in states])
        for f in ("t_s", "pos_ned", "vel_ned", "acc_ned", "yaw_rad", "yaw_rate_radps", "segment")
    }
    return cat, events


def _angdiff(a, b):
    return wrap_angle(np.asarray(a) - np.asarray(b))


# ------------------------------------------------------------------------------ full mission
@pytest.fixture(scope="module")
def survey_flight():
    items = survey_mission()
    nav = MissionNavigator(items, *HOME, NavigatorSettings())
    t0 = 100.0
    nav.start(0, np.zeros(3), 0.0, t0, on_ground=True)
    st, events = fly(nav, t0, 400.0)
    return items, nav, t0, st, events


def test_mission_events_in_order_and_finishes(survey_flight):
    items, nav, t0, st, events = survey_flight
    assert all(isinstance(e, MissionEvent) for e in events)
    kinds = [(e.kind, e.seq) for e in events]
    expected = []
    for s in range(10):
        expected += [("current", s), ("reached", s)]
    expected.append(("finished", 9))
    assert kinds == expected
    times = [e.t_s for e in events]
    assert times == sorted(times) and times[0] == t0
    current = [e.seq for e in events if e.kind == "current"]
    assert current == sorted(current)
    assert nav.finished and nav.current_seq == 9 and nav.landing and nav.wants_land
    # landed near home after the descent
    assert np.hypot(*st["pos_ned"][-1, :2]) < 1e-6
    assert st["pos_ned"][-1, 2] >= 0.0
    # mission stays within its box, climbs to 10 m first
    assert np.min(st["pos_ned"][:, 2]) == pytest.approx(-10.0, abs=0.01)


def test_mission_corner_is_flown_through(survey_flight):
    items, nav, t0, st, events = survey_flight
    t_cur2 = next(e.t_s for e in events if e.kind == "current" and e.seq == 2)
    t_rch2 = next(e.t_s for e in events if e.kind == "reached" and e.seq == 2)
    t_rch3 = next(e.t_s for e in events if e.kind == "reached" and e.seq == 3)
    m = (st["t_s"] > t_cur2 + 3.5) & (st["t_s"] < t_rch3 - 3.5)
    speed = np.linalg.norm(st["vel_ned"], axis=1)
    assert np.min(speed[m]) > 4.9  # never stops at the corner
    dv = np.linalg.norm(np.diff(st["vel_ned"][m], axis=0), axis=1)
    assert np.max(dv) < 0.05  # continuous velocity at 100 Hz
    # the corner: a 10 m arc around (30, 10)... centre at (40 - 10, 30) for a 90 deg turn
    arc_m = (st["t_s"] > t_rch2 - 3.0) & (st["t_s"] < t_rch2 - 0.1)
    rel = st["pos_ned"][arc_m, :2] - np.array([30.0, 30.0])
    np.testing.assert_allclose(np.hypot(rel[:, 0], rel[:, 1]), 10.0, atol=1e-3)
    assert np.all(speed[arc_m] <= math.sqrt(2.5 * 10.0) + 1e-9)


def test_mission_loiter_is_geocentric_and_speed_changes(survey_flight):
    items, nav, t0, st, events = survey_flight
    t_c5 = next(e.t_s for e in events if e.kind == "current" and e.seq == 5)
    t_r5 = next(e.t_s for e in events if e.kind == "reached" and e.seq == 5)
    centre = np.array([-20.0, 40.0])
    rel = st["pos_ned"][:, :2] - centre
    on_circle = (st["t_s"] >= t_c5) & (st["t_s"] < t_r5) & (np.abs(np.hypot(*rel.T) - 10) < 1e-3)
    assert np.sum(on_circle) > 1000  # ~ 2 pi 10 / 5 + 3 s at 100 Hz
    to_centre = np.arctan2(-rel[on_circle, 1], -rel[on_circle, 0])
    # nose at the centre (the ROI to within the tangent-plane curvature, < 1 mm)
    np.testing.assert_allclose(_angdiff(st["yaw_rad"][on_circle], to_centre), 0.0, atol=1e-3)
    # also on the line to the entry point the nose points at the ROI
    line = (st["t_s"] >= t_c5) & ~on_circle & (st["t_s"] < t_r5) & (np.hypot(*rel.T) > 10.5)
    to_roi = np.arctan2(-rel[line, 1], -rel[line, 0])
    np.testing.assert_allclose(_angdiff(st["yaw_rad"][line], to_roi), 0.0, atol=1e-3)
    # after DO_CHANGE_SPEED the leg to waypoint 8 cruises at 3 m/s
    t_c8 = next(e.t_s for e in events if e.kind == "current" and e.seq == 8)
    t_r8 = next(e.t_s for e in events if e.kind == "reached" and e.seq == 8)
    leg = (st["t_s"] >= t_c8) & (st["t_s"] < t_r8)
    vh = np.hypot(st["vel_ned"][leg, 0], st["vel_ned"][leg, 1])
    assert np.max(vh) == pytest.approx(3.0)


def test_mission_land_descends_at_land_speed(survey_flight):
    items, nav, t0, st, events = survey_flight
    t_c9 = next(e.t_s for e in events if e.kind == "current" and e.seq == 9)
    m = st["t_s"] >= t_c9
    assert np.max(st["vel_ned"][m, 2]) == pytest.approx(0.7)
    assert np.max(np.abs(st["vel_ned"][m, :2])) < 1e-6  # already above the land point


def test_preview_equals_online(survey_flight):
    items, nav, t0, st, events = survey_flight
    traj = legs_preview(items, HOME, NavigatorSettings(), np.zeros(3), on_ground=True)
    pv = traj.sample(st["t_s"] - t0)
    for f in ("pos_ned", "vel_ned", "acc_ned", "yaw_rate_radps"):
        np.testing.assert_allclose(getattr(pv, f), st[f], atol=1e-9)
    np.testing.assert_allclose(_angdiff(pv.yaw_rad, st["yaw_rad"]), 0.0, atol=1e-9)
    np.testing.assert_array_equal(pv.segment, st["segment"])
    kinds = [type(s) for s in traj.segments]
    assert Arc in kinds and GeocentricCircle in kinds
    # the preview ends with the land descent 2 m below the ground
    np.testing.assert_allclose(traj.segments[-1].end_position_ned, [0, 0, 2.0], atol=1e-6)


def test_preview_equals_online_midair_start_with_roi_and_yaw():
    items = [
        do_item(0, MAV_CMD_CONDITION_YAW, 90.0, 0.0, 1.0, 0.0),
        nav_item(1, MAV_CMD_NAV_WAYPOINT, 30.0, 10.0, alt=15.0, p3=5.0),
        nav_item(2, MAV_CMD_NAV_WAYPOINT, 30.0, 40.0, alt=15.0, p3=5.0),
        nav_item(3, MAV_CMD_DO_SET_ROI_LOCATION, 0.0, 60.0, alt=0.0),
        nav_item(4, MAV_CMD_NAV_WAYPOINT, 0.0, 50.0, alt=12.0, p1=2.0),
        nav_item(5, MAV_CMD_NAV_LOITER_TIME, 10.0, 60.0, alt=12.0, p1=20.0, p3=-8.0),
        nav_item(6, MAV_CMD_NAV_ARC_WAYPOINT, 0.0, 80.0, alt=12.0, p1=90.0),
        do_item(7, MAV_CMD_DO_SET_ROI_NONE),
        do_item(8, MAV_CMD_NAV_DELAY, 1.5),
        do_item(9, MAV_CMD_NAV_RETURN_TO_LAUNCH),
    ]
    assert validate_mission(items) == []
    start = np.array([5.0, -5.0, -20.0])
    nav = MissionNavigator(items, *HOME)
    nav.start(0, start, 0.3, 50.0, on_ground=False)
    st, events = fly(nav, 50.0, 600.0, block=7)
    assert nav.finished
    traj = legs_preview(items, HOME, None, start, yaw_rad=0.3)
    pv = traj.sample(st["t_s"] - 50.0)
    np.testing.assert_allclose(pv.pos_ned, st["pos_ned"], atol=1e-9)
    np.testing.assert_allclose(pv.vel_ned, st["vel_ned"], atol=1e-9)
    np.testing.assert_allclose(_angdiff(pv.yaw_rad, st["yaw_rad"]), 0.0, atol=1e-9)
    # CONDITION_YAW 90 deg absolute: first leg flown with nose east (no ROI yet)
    first = st["segment"] == 0
    np.testing.assert_allclose(st["yaw_rad"][first], np.pi / 2)
    # with the ROI set, the nose points at it
    t3 = next(e.t_s for e in events if e.kind == "reached" and e.seq == 3)
    t6 = next(e.t_s for e in events if e.kind == "reached" and e.seq == 6)
    m = (st["t_s"] >= t3) & (st["t_s"] < t6)
    to_roi = np.arctan2(60.0 - st["pos_ned"][m, 1], 0.0 - st["pos_ned"][m, 0])
    np.testing.assert_allclose(_angdiff(st["yaw_rad"][m], to_roi), 0.0, atol=1e-3)
    # loiter time: counter-clockwise circle, lasting ~20 s
    t_c5 = next(e.t_s for e in events if e.kind == "current" and e.seq == 5)
    t_r5 = next(e.t_s for e in events if e.kind == "reached" and e.seq == 5)
    circ = [s for s in traj.segments if isinstance(s, Circle)]
    assert len(circ) == 1 and circ[0].dir == -1 and circ[0].duration_s == pytest.approx(20.0)
    assert t_r5 - t_c5 > 20.0
    # arc waypoint: ends at its position, 90 deg clockwise
    arcs = [s for s in traj.segments if isinstance(s, Arc) and not isinstance(s, Circle)]
    assert arcs[-1].dir == 1 and arcs[-1].angle_rad == pytest.approx(np.pi / 2)
    # (1e-3: the tangent plane at 12 m above home differs from the ellipsoid normal's)
    np.testing.assert_allclose(arcs[-1].end_position_ned[:2], [0.0, 80.0], atol=1e-3)
    # RTL: climbs to 30 m, returns home, lands
    assert np.min(st["pos_ned"][:, 2]) == pytest.approx(-30.0, abs=0.01)
    np.testing.assert_allclose(st["pos_ned"][-1, :2], 0.0, atol=1e-6)
    assert [e.kind for e in events[-2:]] == ["reached", "finished"]
    assert events[-2].seq == 9


# ------------------------------------------------------------------------------ behaviours
def test_do_jump_repeats():
    items = [
        nav_item(0, MAV_CMD_NAV_TAKEOFF, alt=5.0),
        nav_item(1, MAV_CMD_NAV_WAYPOINT, 10.0, 0.0, alt=5.0),
        nav_item(2, MAV_CMD_NAV_WAYPOINT, 0.0, 0.0, alt=5.0),
        do_item(3, MAV_CMD_DO_JUMP, 1.0, 2.0),
        nav_item(4, MAV_CMD_NAV_WAYPOINT, 0.0, 10.0, alt=5.0),
    ]
    nav = MissionNavigator(items, *HOME)
    nav.start(0, np.zeros(3), 0.0, 0.0, on_ground=True)
    st, events = fly(nav, 0.0, 300.0, block=25)
    reached = [e.seq for e in events if e.kind == "reached"]
    assert reached == [0, 1, 2, 3, 1, 2, 3, 1, 2, 3, 4]
    assert nav.finished and events[-1].kind == "finished" and events[-1].seq == 4
    # mission end without land: hold at the last waypoint
    np.testing.assert_allclose(st["pos_ned"][-1], [0.0, 10.0, -5.0], atol=1e-3)
    np.testing.assert_allclose(st["vel_ned"][-1], 0.0)
    # forever is capped; the preview unrolls the jumps
    items[3] = do_item(3, MAV_CMD_DO_JUMP, 1.0, -1.0)
    traj = legs_preview(items, HOME, None, np.zeros(3), on_ground=True)
    lines = [s for s in traj.segments if isinstance(s, Line)]
    assert len(lines) == 1 + 2 * (DO_JUMP_FOREVER_CAP + 1) + 1


def test_auto_takeoff_inserted_on_ground():
    items = [nav_item(0, MAV_CMD_NAV_WAYPOINT, 20.0, 0.0, alt=2.5)]
    nav = MissionNavigator(items, *HOME)
    nav.start(0, np.zeros(3), 0.0, 0.0, on_ground=True)
    st, events = fly(nav, 0.0, 60.0)
    # vertical climb to takeoff_alt_m first (2.5 m is shorter than two 3 s ramps at the
    # 2 m/s climb rate, so the peak climb speed is lowered to 2.5 / 3 m/s)
    first = st["segment"] == 0
    np.testing.assert_allclose(st["pos_ned"][first, :2], 0.0)
    assert np.min(st["vel_ned"][first, 2]) == pytest.approx(-2.5 / 3.0)
    assert np.min(st["pos_ned"][:, 2]) == pytest.approx(-2.5)
    assert [(e.kind, e.seq) for e in events] == [
        ("current", 0), ("reached", 0), ("finished", 0)]
    assert events[0].t_s == pytest.approx(6.0)  # the waypoint leg starts after the climb


def test_acceptance_gate_waits_for_vehicle():
    items = [nav_item(0, MAV_CMD_NAV_WAYPOINT, 20.0, 0.0), nav_item(1, MAV_CMD_NAV_DELAY, p1=1.0)]
    items[1] = do_item(1, MAV_CMD_NAV_DELAY, 1.0)
    nav = MissionNavigator(items, *HOME)
    nav.start(0, np.array([0.0, 0.0, -10.0]), 0.0, 0.0, on_ground=False)
    dur = 20.0 / 5.0 + 3.0
    # the vehicle stays behind: the waypoint is never reached, S_d holds at it
    st, events = fly(nav, 0.0, dur + 5.0, follow=False, lag_pos=(0.0, 0.0, -10.0))
    assert [e.kind for e in events] == ["current"]
    np.testing.assert_allclose(st["pos_ned"][-1], [20.0, 0.0, -10.0], atol=1e-3)
    # the vehicle arrives: the next item starts at the next block
    t = dur + 5.1 + np.arange(10) / 100.0
    _, ev = nav.sample(t, np.array([20.2, 0.0, -10.0]))
    assert [(e.kind, e.seq) for e in ev] == [("reached", 0), ("current", 1)]
    assert ev[0].t_s == pytest.approx(t[0])


def test_loiter_unlim_holds_forever():
    items = [nav_item(0, MAV_CMD_NAV_LOITER_UNLIM, 10.0, 0.0),
             nav_item(1, MAV_CMD_NAV_WAYPOINT, 0.0, 0.0)]
    nav = MissionNavigator(items, *HOME)
    nav.start(0, np.array([0.0, 0.0, -10.0]), 0.0, 0.0, on_ground=False)
    st, events = fly(nav, 0.0, 120.0, block=50)
    assert [(e.kind, e.seq) for e in events] == [("current", 0)]
    assert not nav.finished
    np.testing.assert_allclose(st["pos_ned"][-1], [10.0, 0.0, -10.0], atol=1e-3)
    # the preview treats it as a 0 s hold and continues
    traj = legs_preview(items, HOME, None, (0.0, 0.0, -10.0))
    np.testing.assert_allclose(traj.segments[-1].end_position_ned, [0, 0, -10], atol=1e-3)


def test_notify_landed_ignored_before_descent():
    items = [nav_item(0, MAV_CMD_NAV_LAND, 30.0, 0.0, alt=0.0)]
    nav = MissionNavigator(items, *HOME)
    nav.start(0, np.array([0.0, 0.0, -10.0]), 0.0, 0.0, on_ground=False)
    nav.sample(np.array([0.0, 0.01]), np.array([0.0, 0.0, -10.0]))
    assert nav.wants_land and not nav.landing
    assert nav.notify_landed(0.02) is False and not nav.finished


# ------------------------------------------------------------------------------ validation
def test_validate_mission_codes():
    good = survey_mission()
    assert validate_mission(good) == []
    bad = [
        do_item(0, 999),  # unknown command
        MissionItem(1, MAV_CMD_NAV_WAYPOINT, 4, 0, 0, 0, NAN, 47.0, 8.0, 10.0),  # frame 4
        nav_item(2, MAV_CMD_NAV_LOITER_TURNS, 10.0, 0.0, p1=1.0, p3=0.0),  # radius 0
        nav_item(3, MAV_CMD_NAV_WAYPOINT, 10.0, 0.0, p1=-1.0),  # negative hold
        MissionItem(4, MAV_CMD_NAV_WAYPOINT, 3, 0, 0, 0, NAN, 91.0, 8.0, 10.0),  # lat
        MissionItem(5, MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, NAN, 47.0, 181.0, 10.0),  # lon
        MissionItem(6, MAV_CMD_NAV_WAYPOINT, 3, 0, 0, 0, NAN, 47.0, 8.0, float("inf")),
        do_item(7, MAV_CMD_DO_JUMP, 42.0, 1.0),  # no such seq
        do_item(8, MAV_CMD_DO_CHANGE_SPEED, 1.0, -5.0),
        do_item(9, MAV_CMD_DO_SET_ROI_LOCATION),  # ROI needs a position frame
        do_item(10, MAV_CMD_DO_SET_ROI, 2.0),  # WPINDEX mode unsupported
        nav_item(11, MAV_CMD_NAV_ARC_WAYPOINT, 10.0, 0.0, p1=0.0),
        MissionItem(12, MAV_CMD_NAV_WAYPOINT, 3, NAN, 0, 0, NAN, 47.0, 8.0, 10.0),
        do_item(13, MAV_CMD_CONDITION_YAW, 10.0, 0.0, 2.0, 0.0),
    ]
    issues = validate_mission(bad)
    got = {(i.seq, i.reason) for i in issues}
    assert got == {
        (0, MissionResult.UNSUPPORTED),
        (1, MissionResult.UNSUPPORTED_FRAME),
        (2, MissionResult.INVALID_PARAM3),
        (3, MissionResult.INVALID_PARAM1),
        (4, MissionResult.INVALID_PARAM5_X),
        (5, MissionResult.INVALID_PARAM6_Y),
        (6, MissionResult.INVALID_PARAM7),
        (7, MissionResult.INVALID_PARAM1),
        (8, MissionResult.INVALID_PARAM2),
        (9, MissionResult.UNSUPPORTED_FRAME),
        (10, MissionResult.INVALID_PARAM1),
        (11, MissionResult.INVALID_PARAM1),
        (12, MissionResult.INVALID_PARAM1),
        (13, MissionResult.INVALID_PARAM3),
    }
    seq, reason = issues[0]  # unpacks as (seq, reason)
    assert seq == 0 and reason == MissionResult.UNSUPPORTED == 3
    assert issues[0].message and reason.mavlink_name == "MAV_MISSION_UNSUPPORTED"
    assert MissionResult.INVALID_PARAM5_X == 10 and MissionResult.INVALID_PARAM7 == 12
    # sequence numbers must match positions
    seqerr = validate_mission([do_item(1, MAV_CMD_DO_SET_ROI_NONE)])
    assert [(i.seq, i.reason) for i in seqerr] == [(1, MissionResult.INVALID_SEQUENCE)]
    with pytest.raises(ValueError, match=r"^items: invalid mission"):
        MissionNavigator(bad, *HOME)


def test_accepts_nan_yaw_and_current_position_items():
    items = [
        MissionItem(0, MAV_CMD_NAV_TAKEOFF, 3, 0, 0, 0, NAN, NAN, NAN, NAN),
        MissionItem(1, MAV_CMD_NAV_LOITER_TIME, 3, 2.0, 0, 0, NAN, 0.0, 0.0, NAN),
        MissionItem(2, MAV_CMD_NAV_LAND, MAV_FRAME_GLOBAL, 0, 0, 0, NAN, 0.0, 0.0, 0.0),
    ]
    assert validate_mission(items) == []
    nav = MissionNavigator(items, *HOME)
    nav.start(0, np.zeros(3), 0.0, 0.0, on_ground=True)
    st, events = fly(nav, 0.0, 60.0)
    assert nav.finished
    # takeoff to the default 2.5 m, hold 2 s there, land straight down
    assert np.min(st["pos_ned"][:, 2]) == pytest.approx(-2.5)
    np.testing.assert_allclose(st["pos_ned"][:, :2], 0.0, atol=1e-9)
    assert [(e.kind, e.seq) for e in events][-2:] == [("reached", 2), ("finished", 2)]


def test_start_seq_out_of_range_and_sample_before_start():
    nav = MissionNavigator(survey_mission(), *HOME)
    with pytest.raises(RuntimeError, match="start"):
        nav.sample(np.array([0.0]), np.zeros(3))
    with pytest.raises(ValueError, match=r"^seq:"):
        nav.start(11, np.zeros(3), 0.0, 0.0, False)


def test_roi_via_do_set_roi_mode_location_and_loiter_with_offset_roi():
    items = [
        nav_item(0, MAV_CMD_DO_SET_ROI, 30.0, 5.0, alt=0.0, p1=3.0),
        nav_item(1, MAV_CMD_NAV_LOITER_TURNS, 30.0, 0.0, p1=0.5, p3=-10.0),
    ]
    traj = legs_preview(items, HOME, None, (0.0, 0.0, -10.0))
    circ = [s for s in traj.segments if isinstance(s, Circle)][0]
    assert not isinstance(circ, GeocentricCircle)  # ROI 5 m off the centre
    assert circ.yaw_mode == "target" and circ.dir == -1 and circ.turns == 0.5
    np.testing.assert_allclose(circ.target_ne, [30.0, 5.0], atol=1e-3)
    # entry point: on the circle nearest the start (south of the centre)
    np.testing.assert_allclose(circ.start_position_ned[:2], [20.0, 0.0], atol=1e-3)
