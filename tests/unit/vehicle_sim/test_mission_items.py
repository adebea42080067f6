"""Every mission item PX4 accepts for a multicopter is accepted (issue 7), the navigator
passes the camera / gimbal / payload items like any DO item, and the simulated camera and
gimbal state machines do what those items say."""

from __future__ import annotations

import math

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan.geodesy import ned_to_geodetic
from flightplan.mission import (
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_FRAME_MISSION,
    MissionItem,
    legs_preview,
    validate_mission,
)
from vehicle_sim.commander.navigator import MissionNavigator
from vehicle_sim.payload.camera import Camera
from vehicle_sim.payload.gimbal import Gimbal

HOME = (47.397742, 8.545594, 488.0)
NAN = float("nan")
M = mavlink

#: the DO / camera / gimbal / payload items PX4 parses in MAV_FRAME_MISSION and its
#: FeasibilityChecker lets through for a multicopter
PX4_DO_COMMANDS = [
    M.MAV_CMD_DO_JUMP, M.MAV_CMD_DO_CHANGE_SPEED, M.MAV_CMD_DO_SET_HOME,
    M.MAV_CMD_DO_LAND_START, M.MAV_CMD_DO_TRIGGER_CONTROL, M.MAV_CMD_DO_DIGICAM_CONTROL,
    M.MAV_CMD_DO_MOUNT_CONFIGURE, M.MAV_CMD_DO_MOUNT_CONTROL,
    M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, M.MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE,
    M.MAV_CMD_SET_CAMERA_FOCUS, M.MAV_CMD_SET_CAMERA_ZOOM, M.MAV_CMD_IMAGE_START_CAPTURE,
    M.MAV_CMD_IMAGE_STOP_CAPTURE, M.MAV_CMD_VIDEO_START_CAPTURE, M.MAV_CMD_VIDEO_STOP_CAPTURE,
    M.MAV_CMD_DO_CONTROL_VIDEO, M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, M.MAV_CMD_OBLIQUE_SURVEY,
    M.MAV_CMD_DO_SET_CAM_TRIGG_INTERVAL, M.MAV_CMD_SET_CAMERA_MODE,
    M.MAV_CMD_SET_CAMERA_SOURCE, M.MAV_CMD_NAV_DELAY, M.MAV_CMD_DO_SET_ROI_WPNEXT_OFFSET,
    M.MAV_CMD_DO_SET_ROI_NONE, M.MAV_CMD_DO_SET_SERVO, M.MAV_CMD_DO_SET_ACTUATOR,
    M.MAV_CMD_DO_GRIPPER, M.MAV_CMD_DO_WINCH, M.MAV_CMD_CONDITION_GATE,
]


def wp(seq: int, n: float, e: float, alt: float = 10.0, cmd: int = M.MAV_CMD_NAV_WAYPOINT,
       p1: float = 0.0) -> MissionItem:
    lat, lon, _ = ned_to_geodetic(n, e, 0.0, *HOME)
    return MissionItem(seq, cmd, MAV_FRAME_GLOBAL_RELATIVE_ALT, p1, 0.0, 0.0, NAN, lat, lon, alt)


def do(seq: int, cmd: int, *p: float) -> MissionItem:
    q = list(p) + [0.0] * (7 - len(p))
    return MissionItem(seq, cmd, MAV_FRAME_MISSION, *q)


def test_every_px4_multicopter_item_is_accepted():
    items = [wp(0, 0.0, 0.0, cmd=M.MAV_CMD_NAV_TAKEOFF)]
    for cmd in PX4_DO_COMMANDS:
        p2 = -1.0 if cmd == M.MAV_CMD_DO_CHANGE_SPEED else 0.0      # -1: speed unchanged
        items.append(do(len(items), cmd, 1.0, p2))
    items.append(wp(len(items), 20.0, 0.0, 12.0, cmd=M.MAV_CMD_NAV_LOITER_TO_ALT))
    items.append(wp(len(items), 20.0, 0.0, 0.0, cmd=M.MAV_CMD_NAV_LAND))
    assert validate_mission(items) == []
    # MAVSDK's mission plugin: a photo and a gimbal pitch at a waypoint
    mavsdk_like = [wp(0, 0.0, 0.0, cmd=M.MAV_CMD_NAV_TAKEOFF),
                   wp(1, 10.0, 0.0),
                   do(2, M.MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE, -2, -2, -1, -1, 0, 0, 0),
                   do(3, M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, -30.0, 0.0, NAN, NAN,
                      M.GIMBAL_MANAGER_FLAGS_ROLL_LOCK | M.GIMBAL_MANAGER_FLAGS_PITCH_LOCK),
                   do(4, M.MAV_CMD_IMAGE_START_CAPTURE, 0, 0, 1, 0),
                   wp(5, 10.0, 0.0, 0.0, cmd=M.MAV_CMD_NAV_LAND)]
    assert validate_mission(mavsdk_like) == []
    # VTOL items stay refused on a multicopter (PX4: "Mission contains VTOL items")
    vtol = [do(0, M.MAV_CMD_DO_VTOL_TRANSITION, 4.0)]
    assert [i.reason.name for i in validate_mission(vtol)] == ["UNSUPPORTED"]


def test_navigator_passes_payload_items_and_flies_loiter_to_alt():
    items = [wp(0, 0.0, 0.0, cmd=M.MAV_CMD_NAV_TAKEOFF),
             do(1, M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, 10.0, 0.0, 1.0),
             do(2, M.MAV_CMD_DO_MOUNT_CONTROL, -90.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0),
             wp(3, 30.0, 0.0, 15.0, cmd=M.MAV_CMD_NAV_LOITER_TO_ALT),
             do(4, M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, 0.0),
             wp(5, 30.0, 0.0, 0.0, cmd=M.MAV_CMD_NAV_LAND)]
    traj = legs_preview(items, HOME, start_pos_ned=(0.0, 0.0, 0.0), on_ground=True)
    end_of_item3 = max(i for i, s in enumerate(traj.segment_item_seq) if s == 3)
    np.testing.assert_allclose(traj.segments[end_of_item3].end_position_ned, [30.0, 0.0, -15.0],
                               atol=1e-3)
    nav = MissionNavigator(items, *HOME)
    nav.start(0, np.zeros(3), 0.0, 0.0, True)
    reached: list[int] = []
    pos = np.zeros(3)
    for k in range(6000):
        t = 0.1 * k + np.arange(10) * 0.01
        sd, ev = nav.sample(t, pos)
        pos = sd.pos_ned[-1].copy()
        reached += [e.seq for e in ev if e.kind == "reached"]
        if nav.landing:
            break
    assert reached == [0, 1, 2, 3, 4], reached


def test_camera_distance_trigger_spaces_shots_along_the_line():
    cam = Camera()
    assert cam.command(M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, (10.0, 0.0, 1.0, 0, 0, 0, 0), 0.0)
    shots = []
    q = (1.0, 0.0, 0.0, 0.0)
    # 0.37 m steps (blocks of odd length): shots still exactly 10 m apart
    for k in range(300):
        shots += cam.update(0.1 * k, np.array([0.37 * k, 0.0, -10.0]), q)
    cam.command(M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, (0.0, 0, 0, 0, 0, 0, 0), 30.0)
    shots += cam.update(31.0, np.array([200.0, 0.0, -10.0]), q)
    assert [s.index for s in shots] == list(range(len(shots)))
    north = [s.pos_ned[0] for s in shots]
    np.testing.assert_allclose(north, 10.0 * np.arange(len(shots)), atol=1e-9)
    assert len(shots) == 12                          # 0 m (at once) .. 110 m of 110.6 m
    times = [s.t_s for s in shots]
    np.testing.assert_allclose(times, np.array(north) / 3.7, atol=1e-9)


def test_camera_interval_single_shot_and_trigger_control():
    cam = Camera()
    q = (1.0, 0.0, 0.0, 0.0)
    cam.update(0.0, np.zeros(3), q)
    cam.command(M.MAV_CMD_IMAGE_START_CAPTURE, (0, 2.0, 3, 0, 0, 0, 0), 1.0)   # 3 images, 2 s
    shots = []
    for k in range(1, 101):
        shots += cam.update(0.1 * k, np.array([0.1 * k, 0.0, 0.0]), q)
    np.testing.assert_allclose([s.t_s for s in shots], [1.0, 3.0, 5.0], atol=1e-9)
    np.testing.assert_allclose([s.pos_ned[0] for s in shots], [1.0, 3.0, 5.0], atol=1e-9)
    cam.command(M.MAV_CMD_IMAGE_START_CAPTURE, (0, 0.0, 1, 0, 0, 0, 0), 10.0)   # one photo
    cam.command(M.MAV_CMD_DO_DIGICAM_CONTROL, (0, 0, 0, 0, 1, 0, 0), 10.0)     # one more
    more = cam.update(10.1, np.zeros(3), q)
    assert [s.index for s in more] == [3, 4]
    cam.command(M.MAV_CMD_DO_TRIGGER_CONTROL, (0, 1, -1, 0, 0, 0, 0), 11.0)   # off, reset
    cam.command(M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, (5.0, 0, 0, 0, 0, 0, 0), 11.0)
    assert cam.update(20.0, np.array([50.0, 0.0, 0.0]), q) == []
    cam.command(M.MAV_CMD_DO_TRIGGER_CONTROL, (1, -1, -1, 0, 0, 0, 0), 20.0)   # on again
    again = cam.update(21.0, np.array([61.0, 0.0, 0.0]), q)
    assert [s.index for s in again] == [0, 1] and math.isclose(again[0].pos_ned[0], 55.0)
    # nonsense is ignored, not a crash
    for bad in ((NAN,) * 7, (-1.0, -5.0, -2.0, 0, 0, 0, 0), ("x",) * 7):
        for cmd in (M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, M.MAV_CMD_IMAGE_START_CAPTURE,
                    M.MAV_CMD_DO_SET_CAM_TRIGG_INTERVAL, M.MAV_CMD_DO_TRIGGER_CONTROL):
            assert cam.command(cmd, bad, 30.0)
    assert not cam.command(M.MAV_CMD_NAV_WAYPOINT, (0,) * 7, 30.0)


def test_gimbal_slews_to_pitch_and_locks_yaw_to_north():
    g = Gimbal()
    g.update(0.0, 0.0)
    assert g.command(M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW,
                     (-45.0, 90.0, NAN, NAN, M.GIMBAL_MANAGER_FLAGS_YAW_LOCK, 0, 0), 0.0)
    g.update(0.25, math.radians(30.0))                 # 90 deg/s: 22.5 deg so far
    assert math.isclose(math.degrees(g.pitch_rad), -22.5, abs_tol=1e-9)
    for k in range(2, 21):
        g.update(0.25 * k, math.radians(30.0))
    assert math.isclose(math.degrees(g.pitch_rad), -45.0, abs_tol=1e-9)
    assert math.isclose(math.degrees(g.yaw_rad), 60.0, abs_tol=1e-9)   # 90 north - 30 heading
    w, x, y, z = g.attitude_q()
    pitch = math.asin(2.0 * (w * y - z * x))
    assert math.isclose(math.degrees(pitch), -45.0, abs_tol=1e-6) and g.yaw_lock
    g.command(M.MAV_CMD_DO_MOUNT_CONTROL, (10.0, 0.0, 0.0, 0, 0, 0, 2.0), 5.0)
    for k in range(21, 40):
        g.update(0.25 * k, 0.0)
    assert math.isclose(math.degrees(g.pitch_rad), 10.0, abs_tol=1e-9) and not g.yaw_lock
    g.command(M.MAV_CMD_DO_MOUNT_CONTROL, (NAN,) * 7, 10.0)          # no mode: ignored
    g.command(M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, (NAN,) * 7, 10.0)
    g.update(20.0, 0.0)
    assert math.isclose(math.degrees(g.pitch_rad), 10.0, abs_tol=1e-9)
