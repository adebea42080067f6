"""flightplan.mission.LegBuilder, the leg builder the vehicle's navigator flies and the
ground station previews, tested through its own API (NED m relative to home)."""

from __future__ import annotations

import math
from itertools import islice

import numpy as np
import pytest

from flightplan.geodesy import ned_to_geodetic
from flightplan.mission import (
    DO_JUMP_FOREVER_CAP,
    LAND_BELOW_GROUND_M,
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_DO_JUMP,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_LOITER_UNLIM,
    MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_FRAME_LOCAL_NED,
    MAV_FRAME_MISSION,
    Leg,
    LegBuilder,
    MissionItem,
    NavigatorSettings,
    legs_preview,
)
from flightplan.trajectory import Hold, Line

HOME = (47.3977, 8.5456, 488.0)
NAN = float("nan")
S = NavigatorSettings()


def wp(seq, n, e, alt=10.0, p1=0.0, p2=0.0, p3=0.0, cmd=MAV_CMD_NAV_WAYPOINT):
    """A GLOBAL_RELATIVE_ALT item at (n, e) m from home, ``alt`` m above home (flown in the
    tangent plane at home: within 1 mm of (n, e, -alt) this close to home)."""
    lat, lon, _ = ned_to_geodetic(n, e, 0.0, *HOME)
    return MissionItem(seq, cmd, MAV_FRAME_GLOBAL_RELATIVE_ALT, p1, p2, p3, NAN, lat, lon, alt)


def do(seq, cmd, p1=0.0, p2=0.0, p3=0.0):
    return MissionItem(seq, cmd, MAV_FRAME_MISSION, p1, p2, p3, 0.0, 0.0, 0.0, 0.0)


def legs(items, pos=(0.0, 0.0, -10.0), seq=0, on_ground=False, n=None, settings=S):
    gen = LegBuilder(items, HOME, settings).legs(seq, pos, 0.0, on_ground)
    return list(gen if n is None else islice(gen, n))


def end(leg: Leg) -> np.ndarray:
    return np.asarray(leg.segments[-1].end_position_ned, dtype=float)


def test_a_stopping_waypoint_is_one_gated_leg_reported_reached_at_its_end():
    out = legs([wp(0, 30.0, 0.0, p2=4.0)])
    first, last = out
    assert isinstance(first.segments[0], Line)
    assert end(first) == pytest.approx([30.0, 0.0, -10.0], abs=1e-3)
    gate_pt, gate_r = first.gate
    assert gate_pt == pytest.approx([30.0, 0.0, -10.0], abs=1e-3) and gate_r == 4.0
    assert first.pre_events == [("current", 0)] and first.post_events == [("reached", 0)]
    # the end of the mission: a hold there forever, "finished"
    assert last.forever and last.pre_events == [("finished", 0)]
    assert end(last) == pytest.approx(end(first))


def test_the_acceptance_radius_defaults_to_the_setting():
    (first, _) = legs([wp(0, 30.0, 0.0, p2=0.0)])
    assert first.gate[1] == S.acceptance_radius_m


def test_a_hold_time_adds_a_hold_leg_that_reports_reached():
    first, hold, _ = legs([wp(0, 30.0, 0.0, p1=5.0)])
    assert first.gate is not None and first.post_events == []
    assert isinstance(hold.segments[0], Hold) and hold.segments[0].duration_s == 5.0
    assert hold.post_events == [("reached", 0)]


def test_a_fly_through_corner_leaves_at_speed_without_a_gate():
    out = legs([wp(0, 40.0, 0.0, p3=8.0), wp(1, 40.0, 40.0), wp(2, 0.0, 40.0)])
    corner = out[0]
    assert corner.gate is None and corner.exit_speed_mps > 0.0
    # the next leg starts where the arc ended, entered at that speed
    assert np.asarray(out[1].segments[0].start_position_ned) == pytest.approx(end(corner))


def test_on_the_ground_a_takeoff_is_inserted_before_the_first_waypoint():
    first, wp_leg, _ = legs([wp(0, 30.0, 0.0)], pos=(0.0, 0.0, 0.0), on_ground=True)
    assert first.auto_takeoff and first.seq == 0 and first.post_events == []
    assert end(first) == pytest.approx([0.0, 0.0, -S.takeoff_alt_m])
    assert not wp_leg.auto_takeoff
    assert np.asarray(wp_leg.segments[0].start_position_ned) == pytest.approx(end(first))


def test_a_mission_takeoff_is_not_doubled():
    items = [wp(0, 0.0, 0.0, alt=15.0, cmd=MAV_CMD_NAV_TAKEOFF), wp(1, 30.0, 0.0, alt=15.0)]
    first = legs(items, pos=(0.0, 0.0, 0.0), on_ground=True, n=1)[0]
    assert not first.auto_takeoff and first.seq == 0
    assert end(first) == pytest.approx([0.0, 0.0, -15.0])


def test_land_descends_below_the_ground_and_ends_the_legs():
    items = [wp(0, 20.0, 0.0), wp(1, 20.0, 20.0, alt=0.0, cmd=MAV_CMD_NAV_LAND)]
    out = legs(items)
    land = out[-1]
    assert land.land and land.forever and land.seq == 1
    descent = land.segments[land.descent_index]
    assert np.asarray(descent.end_position_ned) == pytest.approx([20.0, 20.0,
                                                                  LAND_BELOW_GROUND_M])
    assert len(out) == 2  # nothing after a land leg


def test_rtl_climbs_to_the_return_altitude_first():
    out = legs([do(0, MAV_CMD_NAV_RETURN_TO_LAUNCH)], pos=(30.0, 0.0, -5.0))
    (rtl,) = out
    assert rtl.land
    assert np.asarray(rtl.segments[0].end_position_ned) == pytest.approx(
        [30.0, 0.0, -S.rtl_return_alt_m])
    assert np.asarray(rtl.segments[-1].end_position_ned)[:2] == pytest.approx([0.0, 0.0])


def test_do_items_are_reported_at_the_start_of_the_next_leg():
    items = [do(0, MAV_CMD_DO_CHANGE_SPEED, 1.0, 3.0, -1.0), wp(1, 30.0, 0.0)]
    first = legs(items, n=1)[0]
    assert first.pre_events == [("current", 0), ("reached", 0), ("current", 1)]
    assert first.segments[0].path_speed_mps == pytest.approx(3.0)


def test_do_jump_unrolls_its_repeats():
    items = [wp(0, 10.0, 0.0), wp(1, 20.0, 0.0), do(2, MAV_CMD_DO_JUMP, 0.0, 2.0)]
    out = legs(items)
    assert [leg.seq for leg in out[:-1]] == [0, 1, 0, 1, 0, 1]
    # the jump is passed a third time: the end, reported by the last NAV item
    assert out[-1].forever and out[-1].pre_events == [("current", 2), ("reached", 2),
                                                      ("finished", 1)]


def test_do_jump_forever_is_capped():
    items = [wp(0, 10.0, 0.0), wp(1, 20.0, 0.0), do(2, MAV_CMD_DO_JUMP, 0.0, -1.0)]
    seqs = [leg.seq for leg in legs(items)]
    assert seqs.count(0) == DO_JUMP_FOREVER_CAP + 1


def test_set_cruise_speed_changes_the_legs_not_built_yet():
    builder = LegBuilder([wp(0, 30.0, 0.0), wp(1, 60.0, 0.0)], HOME, S)
    builder.set_cruise_speed(2.0)          # before legs(): nothing to change
    gen = builder.legs(0, (0.0, 0.0, -10.0), 0.0, False)
    first = next(gen)
    assert first.segments[0].path_speed_mps == pytest.approx(S.v_cr_mps)
    builder.set_cruise_speed(2.0)
    assert next(gen).segments[0].path_speed_mps == pytest.approx(2.0)


def test_starting_at_a_later_item_flies_from_the_vehicle_position():
    first = legs([wp(0, 30.0, 0.0), wp(1, 30.0, 30.0)], pos=(5.0, 5.0, -10.0), seq=1, n=1)[0]
    assert first.seq == 1 and first.pre_events == [("current", 1)]
    assert np.asarray(first.segments[0].start_position_ned) == pytest.approx([5.0, 5.0, -10.0])


def test_nan_altitude_keeps_the_current_altitude_and_zero_latlon_the_position():
    loiter = MissionItem(0, MAV_CMD_NAV_LOITER_UNLIM, MAV_FRAME_GLOBAL_RELATIVE_ALT, 0.0, 0.0,
                         0.0, NAN, 0.0, 0.0, NAN)
    first = legs([loiter], pos=(7.0, -3.0, -12.0), n=1)[0]
    assert end(first) == pytest.approx([7.0, -3.0, -12.0])


def test_local_ned_land_at_zero_zero_lands_at_home():
    """x/y 0/0 in LOCAL_NED is home, not "here" (the global frames' 0/0 convention)."""
    land = MissionItem(0, MAV_CMD_NAV_LAND, MAV_FRAME_LOCAL_NED, 0.0, 0.0, 0.0, NAN,
                       0.0, 0.0, 0.0)
    (leg,) = legs([land], pos=(30.0, 0.0, -10.0))
    assert leg.land
    assert np.asarray(leg.segments[leg.descent_index].end_position_ned)[:2] == pytest.approx(
        [0.0, 0.0])


def test_a_takeoff_in_frame_mission_climbs_to_the_takeoff_setting():
    """Frame MISSION carries no altitude (PX4 reads its z as a param), so the takeoff flies the
    default, as the vehicle's feasibility check and the ground station judge it."""
    to = MissionItem(0, MAV_CMD_NAV_TAKEOFF, MAV_FRAME_MISSION, 0.0, 0.0, 0.0, NAN,
                     0.0, 0.0, 25.0)
    first = legs([to], pos=(0.0, 0.0, 0.0), on_ground=True, n=1)[0]
    assert end(first) == pytest.approx([0.0, 0.0, -S.takeoff_alt_m])


def test_the_preview_is_the_legs_joined():
    items = [wp(0, 30.0, 0.0, p1=2.0), wp(1, 30.0, 30.0, p3=5.0), wp(2, 0.0, 30.0),
             wp(3, 0.0, 0.0, alt=0.0, cmd=MAV_CMD_NAV_LAND)]
    segs = [seg for leg in legs(items) for seg in leg.segments]
    traj = legs_preview(items, HOME, S, start_pos_ned=(0.0, 0.0, -10.0))
    assert len(traj.segments) == len(segs)
    total = sum(seg.duration_s for seg in segs)
    assert math.isclose(traj.duration_s, total, rel_tol=1e-12)
