"""SET_POSITION_TARGET_LOCAL_NED frames in flight, with the vehicle at a non-zero yaw: frames 1
and 8 flown as PX4's receiver reads them (frame 1 axis by axis), 7, 9 and the rest refused
with PX4's STATUSTEXT. The
pure decoding is in ``tests/unit/vehicle_sim/test_offboard.py``."""

import math

import pytest
from pymavlink import mavutil  # noqa: E402

M = mavutil.mavlink
NAN = float("nan")
YAW = math.radians(90.0)
POS_ONLY, VEL_ONLY, ACC_ONLY = 0x09F8, 0x09C7, 0x0C3F   # as MAVSDK sends them
BODY_VEL_YAWRATE = 0x05C7
POS_XY_VEL_Z = 0x0800 | 0b111_011_100   # x, y position, vz; yaw (yaw rate ignored)


# ------------------------------------------------------------------ in flight
def stream(gcs, sim_s, frame, mask, pos=(0, 0, 0), vel=(0, 0, 0), acc=(0, 0, 0), yaw=0.0,
           yaw_rate=0.0):
    """Send one setpoint every ~50 ms simulated for ``sim_s``; first and last
    LOCAL_POSITION_NED."""
    start = gcs.wait("LOCAL_POSITION_NED", 2)
    last = start
    while last.time_boot_ms - start.time_boot_ms < sim_s * 1000:
        gcs.mav.set_position_target_local_ned_send(0, 1, 1, frame, mask, *pos, *vel, *acc, yaw,
                                                   yaw_rate)
        last = gcs.wait("LOCAL_POSITION_NED", 0.1) or last
    return start, last


def test_frames_in_flight_at_yaw_90(vehicle):
    _, gcs = vehicle
    assert gcs.wait("SYS_STATUS", 30, cond=lambda m: m.onboard_control_sensors_health
                    & M.MAV_SYS_STATUS_PREARM_CHECK) is not None
    home = gcs.wait("HOME_POSITION", 10)
    gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert gcs.command(M.MAV_CMD_NAV_TAKEOFF, NAN, NAN, NAN, NAN, NAN, NAN,
                       home.altitude / 1000 + 6.0).result == M.MAV_RESULT_ACCEPTED
    assert gcs.wait("GLOBAL_POSITION_INT", 60, cond=lambda m: m.relative_alt > 5500)
    lp = gcs.wait("LOCAL_POSITION_NED", 2)
    here = (lp.x, lp.y, -6.0)
    stream(gcs, 0.3, M.MAV_FRAME_LOCAL_NED, POS_ONLY, pos=here, yaw=YAW)
    assert gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 6, 0).result == M.MAV_RESULT_ACCEPTED
    stream(gcs, 4.0, M.MAV_FRAME_LOCAL_NED, POS_ONLY, pos=here, yaw=YAW)   # turn nose east
    att = gcs.wait("ATTITUDE", 2)
    assert abs(att.yaw - YAW) < math.radians(5), f"yaw {math.degrees(att.yaw):.0f} deg"

    # BODY_NED position (5 m "ahead", z 0) is not flown, as PX4 drops it: no dive to z = 0
    a, b = stream(gcs, 2.0, M.MAV_FRAME_BODY_NED, POS_ONLY, pos=(5.0, 0.0, 0.0), yaw=YAW)
    assert math.dist((a.x, a.y, a.z), (b.x, b.y, b.z)) < 1.0, (a, b)
    # LOCAL_OFFSET_NED and BODY_OFFSET_NED are refused with PX4's STATUSTEXT, not flown
    for frame in (M.MAV_FRAME_LOCAL_OFFSET_NED, M.MAV_FRAME_BODY_OFFSET_NED):
        gcs.mav.set_position_target_local_ned_send(0, 1, 1, frame, VEL_ONLY, 0, 0, 0, 1.0, 0,
                                                   0, 0, 0, 0, 0, 0)
        txt = gcs.wait("STATUSTEXT", 3, cond=lambda m, f=frame: m.text ==
                       f"Offboard: coordinate frame {f} unsupported")
        assert txt is not None, f"frame {frame} not refused"
    # BODY_NED velocity 1.5 m/s forward (yaw rate 0): flown east
    stream(gcs, 2.0, M.MAV_FRAME_BODY_NED, BODY_VEL_YAWRATE, vel=(1.5, 0.0, 0.0))
    a, b = stream(gcs, 2.0, M.MAV_FRAME_BODY_NED, BODY_VEL_YAWRATE, vel=(1.5, 0.0, 0.0))
    dt = (b.time_boot_ms - a.time_boot_ms) / 1000
    assert (b.y - a.y) / dt == pytest.approx(1.5, abs=0.3) and abs(b.x - a.x) / dt < 0.3
    # hold, then BODY_NED acceleration 1 m/s^2 forward: the vehicle speeds up east
    stream(gcs, 3.0, M.MAV_FRAME_LOCAL_NED, POS_ONLY, pos=(b.x, b.y, -6.0), yaw=YAW)
    a, b = stream(gcs, 1.5, M.MAV_FRAME_BODY_NED, ACC_ONLY, acc=(1.0, 0.0, 0.0))
    assert b.vy - a.vy > 0.6 and abs(b.vx - a.vx) < 0.4, (a, b)
    # FORCE with an acceleration is refused with a STATUSTEXT
    gcs.mav.set_position_target_local_ned_send(0, 1, 1, M.MAV_FRAME_LOCAL_NED,
                                               ACC_ONLY | (1 << 9), 0, 0, 0, 0, 0, 0, 1.0, 0,
                                               0, 0, 0)
    assert gcs.wait("STATUSTEXT", 3, cond=lambda m: "force" in m.text) is not None
    # LOCAL_NED position x/y with a climb rate vz (z position ignored: PX4 makes only that
    # axis NaN): the vehicle goes to x/y and climbs at 1 m/s
    target = (b.x + 3.0, b.y, -6.0)
    stream(gcs, 4.0, M.MAV_FRAME_LOCAL_NED, POS_ONLY, pos=target, yaw=YAW)
    a, b = stream(gcs, 4.0, M.MAV_FRAME_LOCAL_NED, POS_XY_VEL_Z, pos=(*target[:2], NAN),
                  vel=(NAN, NAN, -1.0), yaw=YAW)
    dt = (b.time_boot_ms - a.time_boot_ms) / 1000
    assert (a.z - b.z) / dt == pytest.approx(1.0, abs=0.25), (a, b)
    assert math.dist((b.x, b.y), target[:2]) < 0.5, (b, target)
