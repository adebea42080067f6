"""gcs.plan: validation, items both ways, the trajectory the vehicle flies."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flightplan import mission, trajectory
from flightplan.mission import MissionItem, legs_preview
from gcs.plan import (
    Arc,
    Circle,
    GeocentricCircle,
    GeoPoint,
    Land,
    Line,
    Loiter,
    Mission,
    NavigatorSettings,
    Offset,
    ReturnToLaunch,
    Takeoff,
)

HOME = (53.1467, 8.1811, 10.0)


def prev(n: float = 0.0, e: float = 0.0, up: float = 0.0) -> Offset:
    return Offset(n, e, up, "previous")


def schedule(**settings) -> Mission:
    """Every segment type, overrides, a fly-through corner."""
    return Mission(
        "all", HOME, NavigatorSettings(corner_radius_m=10.0, **settings),
        [
            Takeoff(10.0),
            Line(prev(60)),
            Line(prev(0, 60), v_cr_mps=4.0, ramp="x2"),
            Arc(180.0, centre=prev(-20), dir=1),
            Line(prev(0, -60, 20), climb_rate_mps=1.0),
            GeocentricCircle(Offset(-20, 0, 30), 25.0, turns=1.0, dir=-1),
            Circle(Offset(-20, 0, 30), 10.0, turns=0.5, dir=1, t_alter_s=5.0),
            Loiter(2.0),
            Line(Offset(0, 0, 5)),
            Land(),
        ],
    )


def items_equal(a: list[MissionItem], b: list[MissionItem], tol_m: float = 1e-5) -> bool:
    """Same commands, frames and params; positions within ``tol_m`` metres (lat/lon as deg)."""
    if len(a) != len(b):
        return False
    tols = (1e-9, 1e-9, 1e-9, 1e-9, tol_m / 1.1e5, tol_m / 1.1e5, tol_m)
    for x, y in zip(a, b, strict=True):
        if (x.command, x.frame) != (y.command, y.frame):
            return False
        for u, v, tol in zip(
            (x.param1, x.param2, x.param3, x.param4, x.lat_deg, x.lon_deg, x.alt_m),
            (y.param1, y.param2, y.param3, y.param4, y.lat_deg, y.lon_deg, y.alt_m),
            tols, strict=True,
        ):
            if math.isnan(u) != math.isnan(v) or (not math.isnan(u) and abs(u - v) > tol):
                return False
    return True


# ------------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    "segments, message",
    [
        ([Takeoff(), Line(prev(10)), Circle(prev(), 0.0)],
         "segment 2 (circle): radius_m: must be > 0 (got 0)"),
        ([Line(GeoPoint(100.0, 8.0, 10.0))], "segment 0 (line): to: lat_deg: must be in [-90, 90]"),
        ([Arc(90.0, exit=prev(10), centre=prev(0, 10))], "segment 0 (arc): exit / centre"),
        ([Arc(0.0, exit=prev(10))], "segment 0 (arc): angle_deg: must be in (0, 360) (got 0)"),
        ([Arc(90.0, exit=prev(0, 0, 5))], "segment 0 (arc): exit: coincides"),
        ([Circle(prev(), 5.0, dir=2)], "segment 0 (circle): dir: must be +1"),
        ([Loiter(-1.0)], "segment 0 (loiter): time_s: must be >= 0 (got -1)"),
        ([Line(prev(10), v_cr_mps=0.0)], "segment 0 (line): v_cr_mps: must be > 0 (got 0)"),
        ([Line(prev(10), ramp="sine")], "segment 0 (line): ramp: unknown ramp 'sine'"),
        ([Circle(prev(), 5.0, corner_radius_m=3.0)],
         "segment 0 (circle): corner_radius_m: only lines have corners"),
        ([Line(Offset(10, 0, -5))], "segment 0 (line): to: altitude -5 m is below home"),
        ([Land(), Line(prev(10))], "segment 1 (line): follows segment 0 (land)"),
        ([Line(Offset(10, 0, 5, "somewhere"))], "segment 0 (line): to: from: must be"),
        ([Line("north")], "segment 0 (line): to: must be a GeoPoint or an Offset"),
    ],
)
def test_validation_names_segment_and_field(segments, message):
    with pytest.raises(ValueError) as e:
        Mission("bad", HOME, NavigatorSettings(), segments)
    assert message in str(e.value)


def test_settings_and_home_validation():
    with pytest.raises(ValueError, match=r"settings: v_cr_mps: must be in \[0.1, 20\]"):
        Mission("bad", HOME, NavigatorSettings(v_cr_mps=25.0), [])
    with pytest.raises(ValueError, match="settings: ramp: unknown ramp 'foo'"):
        Mission("bad", HOME, NavigatorSettings(ramp="foo"), [])
    with pytest.raises(ValueError, match="home: lat: must be in"):
        Mission("bad", (95.0, 8.0, 10.0))
    with pytest.raises(ValueError, match="name"):
        Mission("", HOME)


# ------------------------------------------------------------------------- geometry
def test_offsets_resolve_from_home_and_previous():
    m = Mission("g", HOME, NavigatorSettings(), [
        Takeoff(10.0), Line(prev(100)), Line(Offset(0, 50, 20)), Line(prev(0, 0, -5))])
    ends = [g["end"] for g in m.geometry()]
    np.testing.assert_allclose(ends[0], [0, 0, -10], atol=1e-12)
    np.testing.assert_allclose(ends[1], [100, 0, -10], atol=1e-12)
    np.testing.assert_allclose(ends[2], [0, 50, -20], atol=1e-12)
    np.testing.assert_allclose(ends[3], [0, 50, -15], atol=1e-12)
    # without a takeoff, "previous" of segment 0 is home at the automatic takeoff altitude
    m2 = Mission("g", HOME, NavigatorSettings(takeoff_alt_m=7.0), [Line(prev(10))])
    np.testing.assert_allclose(m2.geometry()[0]["end"], [10, 0, -7], atol=1e-12)


def test_geopoint_resolves_with_pymap3d():
    from flightplan.geodesy import ned_to_geodetic

    lat, lon, alt = ned_to_geodetic(30.0, -20.0, -15.0, *HOME)
    m = Mission("g", HOME, NavigatorSettings(), [Line(GeoPoint(lat, lon, alt - HOME[2]))])
    np.testing.assert_allclose(m.geometry()[0]["end"], [30, -20, -15], atol=1e-6)


def test_model_geometry_matches_the_flown_trajectory():
    m = schedule()
    traj = m.trajectory()
    groups = m.trajectory_segments_by_model(traj)
    for i, g in enumerate(m.geometry()[:-1]):  # land ends 2 m below ground
        end = groups[i][-1].end_position_ned
        if isinstance(m.segments[i], Line) and i + 1 < len(m.segments) and isinstance(
                m.segments[i + 1], Line):
            continue  # fly-through corner: ends at the arc's exit, not the waypoint
        np.testing.assert_allclose(end, g["end"], atol=1e-3, err_msg=f"segment {i}")


# ------------------------------------------------------------------------- items
def test_to_items_mapping():
    m = schedule()
    items = m.to_items()
    cmds = [it.command for it in items]
    assert cmds == [
        mission.MAV_CMD_NAV_TAKEOFF,
        mission.MAV_CMD_NAV_WAYPOINT,                     # corner flown through (next: line)
        mission.MAV_CMD_DO_CHANGE_SPEED,                  # 4 m/s for segment 2
        mission.MAV_CMD_NAV_WAYPOINT,
        mission.MAV_CMD_DO_CHANGE_SPEED,                  # back to 5 m/s
        mission.MAV_CMD_NAV_ARC_WAYPOINT,
        mission.MAV_CMD_DO_CHANGE_SPEED,                  # climb 1 m/s for segment 4
        mission.MAV_CMD_NAV_WAYPOINT,
        mission.MAV_CMD_DO_CHANGE_SPEED,                  # climb back to 3 m/s
        mission.MAV_CMD_DO_SET_ROI_LOCATION,
        mission.MAV_CMD_NAV_LOITER_TURNS,
        mission.MAV_CMD_DO_SET_ROI_NONE,
        mission.MAV_CMD_NAV_LOITER_TURNS,
        mission.MAV_CMD_NAV_LOITER_TIME,
        mission.MAV_CMD_NAV_WAYPOINT,
        mission.MAV_CMD_NAV_LAND,
    ]
    assert not mission.validate_mission(items)
    assert items[1].param3 == 10.0 and items[3].param3 == 0.0  # next is an arc: no corner
    assert (items[2].param1, items[2].param2) == (1.0, 4.0)
    assert (items[4].param1, items[4].param2) == (1.0, 5.0)
    assert (items[6].param1, items[6].param2, items[8].param2) == (2.0, 1.0, 3.0)
    assert items[5].param1 == 180.0
    assert items[10].param3 == -25.0 and items[10].param1 == 1.0  # ccw: negative radius
    assert items[12].param3 == 10.0 and items[12].param1 == 0.5
    for it in items:
        want = mission.MAV_FRAME_MISSION if it.command in (178, 197, 20) else 3
        assert it.frame == want
    assert items[0].alt_m == 10.0
    seg_of = m.segment_of_item()
    assert [seg_of[k] for k in range(len(items))] == [0, 1, 2, 2, 3, 3, 4, 4, 5, 5, 5, 5, 6,
                                                      7, 8, 9]
    dropped = m.dropped_for_items()
    assert any("segment 2 (line): ramp 'x2'" in d for d in dropped)
    assert any("segment 6 (circle): t_alter_s 5 s" in d for d in dropped)


def test_arc_direction_sign_and_centre_form():
    m = Mission("a", HOME, NavigatorSettings(), [
        Takeoff(10.0), Line(prev(0, 40)), Arc(90.0, centre=prev(-20), dir=1),
        Arc(90.0, centre=prev(0, 20), dir=-1)])
    items = m.to_items()
    assert items[2].param1 == 90.0 and items[3].param1 == -90.0
    traj = m.trajectory()
    groups = m.trajectory_segments_by_model(traj)
    arcs = [[s for s in groups[i] if isinstance(s, trajectory.Arc)][0] for i in (2, 3)]
    np.testing.assert_allclose(arcs[0].center_ne, [-20, 40], atol=1e-4)
    np.testing.assert_allclose(arcs[0].end_position_ned, [-20, 60, -10], atol=1e-4)
    np.testing.assert_allclose(arcs[1].end_position_ned, [-40, 80, -10], atol=1e-4)
    assert arcs[0].dir == 1 and arcs[1].dir == -1


def test_vehicle_params():
    m = Mission("p", HOME, NavigatorSettings(v_cr_mps=3.0, climb_rate_mps=1.8, sink_rate_mps=1.2,
                                           ramp="x2", t_alter_s=6.0, takeoff_alt_m=12.0), [])
    assert m.vehicle_params() == {
        "TRJ_RAMP": 2, "TRJ_T_ALTER": 6.0, "MPC_XY_CRUISE": 3.0, "MPC_Z_V_AUTO_UP": 1.8,
        "MPC_Z_V_AUTO_DN": 1.2, "MPC_LAND_SPEED": 0.7, "MIS_TAKEOFF_ALT": 12.0}


def test_from_items_round_trip():
    m = schedule()
    items = m.to_items()
    back = Mission.from_items(items, HOME, name="all", settings=m.settings)
    assert items_equal(back.to_items(), items)
    types = [s.TYPE for s in back.segments]
    assert types == [s.TYPE for s in m.segments]
    assert back.segments[2].v_cr_mps == 4.0 and back.segments[3].v_cr_mps is None
    assert back.segments[4].climb_rate_mps == 1.0
    assert isinstance(back.segments[5], GeocentricCircle) and back.segments[5].target is None
    assert back.segments[5].dir == -1 and back.segments[6].dir == 1
    assert back.segments[-1].at is None
    assert not back.notes


def test_from_items_target_waypoint_hold_and_rtl():
    m = Mission("t", HOME, NavigatorSettings(), [
        Takeoff(), GeocentricCircle(Offset(30, 0, 10), 15.0, target=Offset(35, 5, 0)),
        ReturnToLaunch()])
    back = Mission.from_items(m.to_items(), HOME)
    assert isinstance(back.segments[1].target, GeoPoint)
    assert isinstance(back.segments[2], ReturnToLaunch)
    # a waypoint with a hold time is a line and a loiter
    it = m.to_items()
    hold = MissionItem(0, 16, 3, 4.0, 0.0, 0.0, math.nan, 53.1469, 8.1811, 10.0)
    b2 = Mission.from_items([hold], HOME)
    assert [s.TYPE for s in b2.segments] == ["line", "loiter"] and b2.segments[1].time_s == 4.0
    assert it[0].command == mission.MAV_CMD_NAV_TAKEOFF


def test_from_items_refuses_what_the_model_cannot_say():
    yaw = MissionItem(0, mission.MAV_CMD_CONDITION_YAW, 2, 90.0, 10.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"item 0 \(CONDITION_YAW\): command 115"):
        Mission.from_items([yaw], HOME)
    roi = MissionItem(0, mission.MAV_CMD_DO_SET_ROI_LOCATION, 3, 0, 0, 0, 0, 53.147, 8.1811, 0.0)
    wp = MissionItem(1, 16, 3, 0, 0, 0, math.nan, 53.1469, 8.1811, 10.0)
    with pytest.raises(ValueError, match=r"item 1 \(NAV_WAYPOINT\): the ROI of item 0"):
        Mission.from_items([roi, wp], HOME)
    bad = MissionItem(0, 16, 3, 0, 0, 0, math.nan, 95.0, 8.1811, 10.0)
    with pytest.raises(ValueError, match="item 0: MAV_MISSION_INVALID_PARAM5_X"):
        Mission.from_items([bad], HOME)


# ------------------------------------------------------------------------- trajectory
def test_trajectory_is_the_vehicles_preview():
    m = schedule()
    traj = m.trajectory()
    ref = legs_preview(m.to_items(), HOME, m.navigator_settings(), (0, 0, 0), on_ground=True)
    assert traj.duration_s == pytest.approx(ref.duration_s)
    t = np.linspace(0, traj.duration_s, 500)
    np.testing.assert_allclose(traj.sample(t).pos_ned, ref.sample(t).pos_ned)
    assert traj.segment_item_seq == ref.segment_item_seq


def test_planned_path_segments_and_geocentric_target():
    m = schedule()
    pp = m.planned_path()
    assert np.allclose(np.diff(pp.t_s[:-1]), 0.1)
    assert set(pp.segment.tolist()) == set(range(len(m.segments)))
    assert np.all(np.diff(pp.segment) >= 0)
    on = pp.segment == 5
    assert np.all(~np.isnan(pp.target_ne[on])) and np.all(np.isnan(pp.target_ne[~on]))
    np.testing.assert_allclose(pp.target_ne[on][0], [-20, 0], atol=1e-9)
    bearing = np.arctan2(pp.target_ne[on, 1] - pp.pos_ned[on, 1],
                         pp.target_ne[on, 0] - pp.pos_ned[on, 0])
    err = (bearing - pp.yaw_rad[on] + np.pi) % (2 * np.pi) - np.pi
    assert np.max(np.abs(err)) < 1e-6
    assert pp.n_segments == len(m.segments) and pp.segment_types[5] == "geocentric_circle"
    np.testing.assert_allclose(pp.segment_target(5), [-20, 0], atol=1e-9)
    assert pp.segment_target(4) is None and pp.item_to_segment == m.segment_of_item()


def test_automatic_takeoff_is_segment_minus_one():
    m = Mission("a", HOME, NavigatorSettings(takeoff_alt_m=5.0), [Line(prev(20)), Land()])
    pp = m.planned_path()
    assert pp.segment[0] == -1 and set(pp.segment.tolist()) == {-1, 0, 1}
    rows = m.segment_table()
    assert rows[0]["index"] == -1 and rows[0]["type"] == "takeoff (automatic)"


def test_segment_table():
    m = schedule()
    rows = m.segment_table()
    assert [r["index"] for r in rows] == list(range(len(m.segments)))
    keys = {"index", "type", "start_ned", "end_ned", "length_m", "duration_s", "v_cr_mps",
            "ramp", "t_alter_s", "climb_rate_mps", "sink_rate_mps", "notes"}
    assert all(set(r) == keys for r in rows)
    assert rows[1]["length_m"] == pytest.approx(50 + 10 * math.pi / 2, abs=1e-4)
    assert rows[2]["v_cr_mps"] == 4.0 and rows[2]["ramp"] == "x2"
    assert "fly-through corner r=10.0 m" in rows[1]["notes"] and rows[0]["notes"] == ""
    assert "ramp 'x2' cannot be sent" in rows[2]["notes"]
    assert sum(r["duration_s"] for r in rows) == pytest.approx(m.trajectory().duration_s)


# ------------------------------------------------------------------------- file items
def test_kept_items_come_back_item_for_item_until_edited():
    m = schedule()
    items = m.to_items()
    items.insert(1, MissionItem(1, mission.MAV_CMD_DO_CHANGE_SPEED, 2, 1.0, 5.0, -1.0, 0.0, 0.0,
                                0.0, 0.0))          # a speed change to the default: redundant
    for k, it in enumerate(items):
        it.seq = k
    with_source = Mission.from_items(items, HOME, settings=m.settings, keep_items=True)
    assert len(with_source.to_items()) == len(items) and not with_source.edited
    assert len(with_source.model_items()) == len(items) - 1
    assert with_source.normalisation()[0].startswith("item 1 (DO_CHANGE_SPEED [1, 5, -1")
    assert with_source.segment_of_item()[1] == 1                # it precedes segment 1
    with_source.segments[1].to = prev(61)
    assert with_source.edited and len(with_source.to_items()) == len(items) - 1


def test_raw_items_keep_do_jump_targets_when_edited():
    items = [
        MissionItem(0, mission.MAV_CMD_NAV_TAKEOFF, 3, 0, 0, 0, math.nan, *HOME[:2], 10.0),
        MissionItem(1, mission.MAV_CMD_NAV_WAYPOINT, 3, 0, 0, 0, math.nan, 53.1470, 8.1811, 10.0),
        MissionItem(2, mission.MAV_CMD_NAV_WAYPOINT, 3, 0, 0, 0, math.nan, 53.1470, 8.1815, 10.0),
        MissionItem(3, mission.MAV_CMD_DO_JUMP, 2, 1, 2, 0, 0, 0, 0, 0),
        MissionItem(4, mission.MAV_CMD_NAV_LAND, 3, 0, 0, 0, math.nan, 0, 0, 0),
    ]
    with pytest.raises(ValueError, match="item 3: MAV_MISSION_UNSUPPORTED|DO_JUMP"):
        Mission.from_items(items, HOME)                  # the segment model has no jumps
    m = Mission.from_items(items, HOME, keep_items=True)
    assert [s.TYPE for s in m.segments] == ["items"] * 4 and "raw items" in m.notes[0]
    assert m.to_items()[3].param1 == 1.0
    m.segments.insert(0, Takeoff(5.0))                   # edited: everything moves by one
    out = m.to_items()
    assert m.edited and out[4].command == mission.MAV_CMD_DO_JUMP and out[4].param1 == 2.0
    assert out[2].lat_deg == 53.1470 and out[2].command == mission.MAV_CMD_NAV_WAYPOINT
    once = [MissionItem(**{**vars(it), "param2": 0.0}) if it.command == mission.MAV_CMD_DO_JUMP
            else it for it in out]
    assert legs_preview(out, HOME).duration_s > legs_preview(once, HOME).duration_s + 10


def test_moved_to_keeps_every_offset_from_home():
    m = schedule()
    m.segments[5].target = GeoPoint(53.1466, 8.1812, 0.0)
    new = (47.397742, 8.545594, 488.0)
    moved = m.moved_to(new)
    assert moved.home == new
    for a, b in zip(m.geometry(), moved.geometry(), strict=True):
        for k in ("start", "end", "centre", "target"):
            if a[k] is not None:
                assert np.allclose(a[k], b[k], atol=0.01), k


def test_check_against_the_vehicles_param_bounds():
    m = Mission("b", HOME, NavigatorSettings(v_cr_mps=15.0),
                [Takeoff(), Line(prev(50), v_cr_mps=18.0)])
    m.check()  # the table's MPC_XY_CRUISE range is [0.1, 20] m/s
    with pytest.raises(ValueError, match=r"^settings: v_cr_mps: must be in \[0.1, 12\] m/s "
                                         r"\(vehicle param MPC_XY_CRUISE\) \(got 15\)"):
        m.check(bounds={"MPC_XY_CRUISE": (0.1, 12.0)})
    with pytest.raises(ValueError, match=r"^segment 1 \(line\): v_cr_mps: must be in "
                                         r"\[0.1, 16\] m/s \(vehicle param MPC_XY_CRUISE\)"):
        m.check(bounds={"MPC_XY_CRUISE": (0.1, 16.0)})


def test_one_planned_path_for_the_plan_and_the_flight_figures():
    from gcs.analysis import metrics
    from gcs.plan import PlannedPath

    assert metrics.PlannedPath is PlannedPath
    m = Mission("a", HOME, NavigatorSettings(takeoff_alt_m=5.0), [Line(prev(20)), Land()])
    pp = m.planned_path()
    n = pp.t_s.size
    assert pp.vel_ned.shape == (n, 3) and pp.yaw_rad.shape == (n,) and pp.item_seq.shape == (n,)
    fromt = PlannedPath.from_trajectory(m.trajectory(), rate_hz=10.0)
    np.testing.assert_allclose(fromt.pos_ned, pp.pos_ned)
    np.testing.assert_allclose(fromt.vel_ned, pp.vel_ned)
    np.testing.assert_array_equal(fromt.item_seq, pp.item_seq)
    with pytest.raises(ValueError, match="yaw_rad"):
        PlannedPath(pp.t_s, pp.pos_ned, pp.segment, pp.segment_types, pp.target_ne,
                    yaw_rad=np.zeros(n + 1))


def test_raw_items_resolve_as_the_vehicle_flies_them():
    """The plan's raw-item resolution is the vehicle's (``flightplan.mission.item_end_ned``):
    a LOCAL_NED land at 0/0 ends at home (0/0 is "here" only in the global frames), a
    takeoff with a position climbs in place as the navigator flies it."""
    from flightplan.geodesy import ned_to_geodetic
    from gcs.plan.items import item_has_position
    from gcs.plan.to_items import Resolver

    nan = float("nan")
    here = np.array([7.0, -3.0, -12.0])
    res = Resolver(HOME, 2.5, None)
    land = MissionItem(0, mission.MAV_CMD_NAV_LAND, mission.MAV_FRAME_LOCAL_NED, 0, 0, 0, nan,
                       0.0, 0.0, 0.0)
    assert res.item_end(land, here.copy()) == pytest.approx([0.0, 0.0, 0.0])
    assert item_has_position(land)
    lat, lon, _ = ned_to_geodetic(40.0, 30.0, 0.0, *HOME)
    to = MissionItem(1, mission.MAV_CMD_NAV_TAKEOFF, mission.MAV_FRAME_GLOBAL_RELATIVE_ALT, 0, 0,
                     0, nan,
                     lat, lon, 30.0)
    assert res.item_end(to, here.copy()) == pytest.approx([here[0], here[1], -30.0])
