"""SET_POSITION_TARGET_LOCAL_NED frames read as PX4's receiver reads them
(``vehicle_sim.mavlink.offboard``): frames 1 and 8 decoded at any yaw, each ignore bit of
frame 1 making only its axis NaN; offset frames and FORCE refused. The offboard source flying
NaN axes as PX4's position controller (``vehicle_sim.commander.sources``). The same frames
in flight are in ``tests/loopback/vehicle_sim/test_offboard_frames.py``."""

import math

import numpy as np
import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.commander.sources import OffboardSource  # noqa: E402
from vehicle_sim.commander.types import OffboardSetpoint, VehicleStatus  # noqa: E402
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


def test_offset_frames_and_force_are_refused():
    for frame in (M.MAV_FRAME_LOCAL_OFFSET_NED, M.MAV_FRAME_BODY_OFFSET_NED,
                  M.MAV_FRAME_BODY_FRD, M.MAV_FRAME_GLOBAL):
        d = decode(frame, VEL_ONLY)
        assert d.error == f"Offboard: coordinate frame {frame} unsupported"
        assert d.pos_ned_m is None and d.vel_ned_mps is None
    assert "force" in decode(M.MAV_FRAME_LOCAL_NED, ACC_ONLY | (1 << 9)).error
    assert decode(M.MAV_FRAME_LOCAL_NED, VEL_ONLY | (1 << 9)).error == ""   # no acc used
    assert "NaN" in decode(M.MAV_FRAME_LOCAL_NED, VEL_ONLY, vel=(NAN, 0, 0)).error


POS_XY_VEL_Z = 0x0800 | 0b111_011_100      # x, y position; vz; yaw; no acceleration


def test_local_ned_each_ignore_bit_makes_only_its_axis_nan():
    """PX4 (mavlink_receiver.cpp): in LOCAL_NED each ignore bit makes its own axis NaN; a NaN
    in an ignored field is fine, a NaN in a used one is refused."""
    d = decode(M.MAV_FRAME_LOCAL_NED, POS_XY_VEL_Z, pos=(1.0, 2.0, NAN), vel=(NAN, NAN, -0.5))
    assert d.error == ""
    assert d.pos_ned_m[:2].tolist() == [1.0, 2.0] and math.isnan(d.pos_ned_m[2])
    assert math.isnan(d.vel_ned_mps[0]) and math.isnan(d.vel_ned_mps[1])
    assert d.vel_ned_mps[2] == -0.5 and d.acc_ned_mps2 is None
    d = decode(M.MAV_FRAME_LOCAL_NED, POS_ONLY | (1 << 2))          # z position ignored
    assert d.error == "" and d.pos_ned_m[:2].tolist() == [1.0, 2.0]
    assert math.isnan(d.pos_ned_m[2]) and d.vel_ned_mps is None
    assert "NaN" in decode(M.MAV_FRAME_LOCAL_NED, POS_XY_VEL_Z, vel=(0, 0, NAN)).error


def test_body_ned_one_ignore_bit_drops_the_whole_velocity():
    d = decode(M.MAV_FRAME_BODY_NED, VEL_ONLY | (1 << 5))            # vz ignored
    assert d.error == "" and d.vel_ned_mps is None


def _offboard_flight(sp: OffboardSetpoint, seconds: float):
    """The S_d an OffboardSource gives for ``sp`` from a hover at 10 m, the vehicle following
    its S_d exactly."""
    st = VehicleStatus(t_s=0.0, pos_ned=np.array([0.0, 0.0, -10.0]), vel_ned=np.zeros(3),
                       yaw_rad=0.0, on_ground=False, estimator_ok=True)
    src = OffboardSource(st)
    src.sp = sp
    out = []
    for k in range(int(seconds / 0.1)):
        t = k * 0.1 + np.arange(10) * 0.01
        sd = src.sample(t, st)
        st.pos_ned, st.t_s = sd.pos_ned[-1].copy(), float(t[-1])
        out.append(sd)
    return out


def test_position_xy_with_a_climb_rate_flies_both():
    """PX4's PositionControl: a NaN position axis with a velocity is velocity-controlled. x/y
    held at (5, 3) by position while vz = -1 m/s climbs."""
    d = decode(M.MAV_FRAME_LOCAL_NED, POS_XY_VEL_Z, pos=(5.0, 3.0, NAN), vel=(NAN, NAN, -1.0))
    sp = OffboardSetpoint(pos=d.pos_ned_m, vel=d.vel_ned_mps, acc=d.acc_ned_mps2)
    sds = _offboard_flight(sp, 4.0)
    last = sds[-1]
    assert last.pos_ned[-1, :2].tolist() == [5.0, 3.0]
    assert last.vel_ned[-1].tolist() == [0.0, 0.0, -1.0]
    zs = np.concatenate([s.pos_ned[:, 2] for s in sds])
    assert np.all(np.diff(zs) < 0)                     # climbing all the time
    assert np.isfinite(np.concatenate([s.pos_ned for s in sds])).all()


def test_a_setpoint_px4_would_refuse_holds():
    """x without y (PX4: "x and y input setpoints always have to come in pairs") or an axis
    with nothing: PX4's position controller refuses the input and holds; so does the source."""
    for sp in (OffboardSetpoint(pos=np.array([5.0, NAN, -10.0])),
               OffboardSetpoint(vel=np.array([1.0, 1.0, NAN]))):
        sds = _offboard_flight(sp, 2.0)
        pos = np.concatenate([s.pos_ned for s in sds])
        assert np.allclose(pos, [0.0, 0.0, -10.0]), sp
