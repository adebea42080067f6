"""SET_POSITION_TARGET_LOCAL_NED frames read as PX4's receiver reads them
(``vehicle_sim.mavlink.offboard``): frames 1 and 8 decoded at any yaw; offset frames, FORCE and
partial masks refused. The same frames in flight are in
``tests/loopback/vehicle_sim/test_offboard_frames.py``."""

import math
import os

import pytest

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.mavlink.offboard import decode_local_ned, rotation_body_to_ned  # noqa: E402

M = mavutil.mavlink
NAN = float("nan")
YAW = math.radians(90.0)
ATT = (0.0, 0.0, YAW)                 # level, nose east
POS_ONLY, VEL_ONLY, ACC_ONLY = 0x09F8, 0x09C7, 0x0C3F   # as MAVSDK sends them


def decode(frame, mask, pos=(1.0, 2.0, -3.0), vel=(1.0, 0.0, 0.5), acc=(1.0, 0.0, 0.0),
           yaw=0.3, yaw_rate=0.0, att=ATT):
    return decode_local_ned(frame, mask, pos, vel, acc, yaw, yaw_rate, att)


def test_local_ned_is_used_as_given_at_any_yaw():
    d = decode(M.MAV_FRAME_LOCAL_NED, 0x0000 | (1 << 11))
    assert d.error == ""
    assert d.pos_ned_m.tolist() == [1.0, 2.0, -3.0]
    assert d.vel_ned_mps.tolist() == [1.0, 0.0, 0.5]
    assert d.acc_ned_mps2.tolist() == [1.0, 0.0, 0.0]
    assert d.yaw_rad == 0.3 and d.yaw_rate_radps is None


def test_body_ned_velocity_by_yaw_acceleration_by_attitude_position_dropped():
    d = decode(M.MAV_FRAME_BODY_NED, VEL_ONLY)
    assert d.error == "" and d.pos_ned_m is None
    assert d.vel_ned_mps == pytest.approx([0.0, 1.0, 0.5], abs=1e-12)   # forward = east
    tilted = (math.radians(10), math.radians(-20), YAW)
    d = decode(M.MAV_FRAME_BODY_NED, ACC_ONLY, att=tilted)
    assert d.acc_ned_mps2 == pytest.approx(rotation_body_to_ned(*tilted) @ [1.0, 0.0, 0.0])
    assert d.acc_ned_mps2[1] > 0.9 and d.acc_ned_mps2[2] > 0.3      # east, and down (nose up)
    # the velocity is turned by yaw only, even when tilted
    d = decode(M.MAV_FRAME_BODY_NED, VEL_ONLY, att=tilted)
    assert d.vel_ned_mps == pytest.approx([0.0, 1.0, 0.5], abs=1e-12)
    # a position in BODY_NED is never used (PX4), whatever the mask
    d = decode(M.MAV_FRAME_BODY_NED, POS_ONLY)
    assert d.error == "" and d.pos_ned_m is None and d.vel_ned_mps is None
    # any ignore bit drops the whole body velocity (PX4)
    d = decode(M.MAV_FRAME_BODY_NED, VEL_ONLY | (1 << 5))
    assert d.vel_ned_mps is None
    # yaw is absolute in every frame
    assert decode(M.MAV_FRAME_BODY_NED, POS_ONLY).yaw_rad == 0.3


def test_offset_frames_force_and_partial_masks_are_refused():
    for frame in (M.MAV_FRAME_LOCAL_OFFSET_NED, M.MAV_FRAME_BODY_OFFSET_NED,
                  M.MAV_FRAME_BODY_FRD, M.MAV_FRAME_GLOBAL):
        d = decode(frame, VEL_ONLY)
        assert d.error == f"Offboard: coordinate frame {frame} unsupported"
        assert d.pos_ned_m is None and d.vel_ned_mps is None
    assert "force" in decode(M.MAV_FRAME_LOCAL_NED, ACC_ONLY | (1 << 9)).error
    assert decode(M.MAV_FRAME_LOCAL_NED, VEL_ONLY | (1 << 9)).error == ""   # no acc used
    assert "partial position" in decode(M.MAV_FRAME_LOCAL_NED, POS_ONLY | (1 << 2)).error
    assert "NaN" in decode(M.MAV_FRAME_LOCAL_NED, VEL_ONLY, vel=(NAN, 0, 0)).error
