"""The vehicle process over loopback with a plain pymavlink ground station: identity, streams,
commands and ACKs, the param and mission protocols, bad input."""

import math
import os
import signal
import socket
import struct

import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, vehicle_process

M = mavutil.mavlink
NAN = float("nan")


@pytest.fixture(scope="module")
def vehicle(tmp_path_factory):
    state = tmp_path_factory.mktemp("state")
    # at the site of the module's mission, fence and rally items (the fence must contain it)
    with vehicle_process("--home", "53.1467,8.1811,10", speed=10.0,
                         state_dir=str(state)) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None, "no heartbeat from vehicle-sim"
        yield proc, gcs, state
        gcs.close()


def wait_armable(gcs):
    m = gcs.wait("SYS_STATUS", 30, cond=lambda m: m.onboard_control_sensors_health
                 & M.MAV_SYS_STATUS_PREARM_CHECK)
    assert m is not None, "vehicle never became armable"


def test_identity_is_a_px4_quadrotor(vehicle):
    _, gcs, _ = vehicle
    hb = gcs.wait("HEARTBEAT", 5)
    assert (hb.type, hb.autopilot) == (M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4)
    assert (hb.get_srcSystem(), hb.get_srcComponent()) == (1, 1)
    assert hb.base_mode & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert hb.system_status == M.MAV_STATE_STANDBY
    assert hb.custom_mode == (4 << 16) | (3 << 24)          # AUTO.LOITER on the ground
    ack = gcs.command(M.MAV_CMD_REQUEST_MESSAGE, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    assert (ack.target_system, ack.target_component) == (255, 190)
    av = gcs.wait("AUTOPILOT_VERSION", 5, backlog=True)
    for cap in (M.MAV_PROTOCOL_CAPABILITY_MISSION_INT, M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT,
                M.MAV_PROTOCOL_CAPABILITY_MAVLINK2, M.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT,
                M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED,
                M.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET,
                M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE, M.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY):
        assert av.capabilities & cap
    assert av.uid != 0


def test_streams_and_message_interval(vehicle):
    _, gcs, _ = vehicle
    for name in ("SYS_STATUS", "ATTITUDE", "ATTITUDE_QUATERNION", "LOCAL_POSITION_NED",
                 "GLOBAL_POSITION_INT", "GPS_RAW_INT", "EXTENDED_SYS_STATE", "BATTERY_STATUS",
                 "ALTITUDE", "VFR_HUD", "POSITION_TARGET_LOCAL_NED", "MISSION_CURRENT",
                 "HOME_POSITION"):
        assert gcs.wait(name, 8) is not None, f"{name} is not streamed"
    assert gcs.wait("HIL_STATE_QUATERNION", 1.0) is None            # only on request
    ack = gcs.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_HIL_STATE_QUATERNION,
                      1e6 / 25)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    first = gcs.wait("HIL_STATE_QUATERNION", 5)
    n, last = 1, first
    while n < 40:
        last = gcs.wait("HIL_STATE_QUATERNION", 5)
        n += 1
    rate_hz = (n - 1) / ((last.time_usec - first.time_usec) / 1e6)   # per simulated second
    assert rate_hz == pytest.approx(25.0, rel=0.1)
    ack = gcs.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_HIL_STATE_QUATERNION, -1)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    ack = gcs.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, 9999, 1e5)
    assert ack.result == M.MAV_RESULT_UNSUPPORTED


def test_unknown_command_is_unsupported_and_retransmission_is_idempotent(vehicle):
    _, gcs, _ = vehicle
    assert gcs.command(31999).result == M.MAV_RESULT_UNSUPPORTED
    a = gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 6, 0)            # OFFBOARD without setpoints
    b = gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 6, 0)
    assert a.result == b.result == M.MAV_RESULT_TEMPORARILY_REJECTED


def test_params_list_read_set_and_int32_encoding(vehicle):
    _, gcs, _ = vehicle
    gcs.mav.param_request_list_send(1, 1)
    got = {}
    first = gcs.wait("PARAM_VALUE", 5)
    total = first.param_count
    got[first.param_index] = first
    while len(got) < total:
        m = gcs.wait("PARAM_VALUE", 5)
        assert m is not None, f"param list stopped after {len(got)} of {total}"
        got[m.param_index] = m
    names = {m.param_id for m in got.values()}
    for n in ("MIS_TAKEOFF_ALT", "RTL_RETURN_ALT", "TRJ_KIH", "TRJ_KIL", "TRJ_T_ALTER",
              "MPC_TILTMAX_AIR", "QT_GPS_DELAY", "COM_OF_LOSS_T"):
        assert n in names
    gcs.mav.param_request_read_send(1, 1, b"TRJ_RAMP", -1)
    m = gcs.wait("PARAM_VALUE", 5, cond=lambda m: m.param_id == "TRJ_RAMP")
    assert m.param_type == M.MAV_PARAM_TYPE_INT32
    ramp = struct.unpack("<i", struct.pack("<f", m.param_value))[0]
    assert ramp == 5                                             # "cos", bitwise in the float
    gcs.mav.param_request_read_send(1, 1, b"", m.param_index)
    assert gcs.wait("PARAM_VALUE", 5, cond=lambda x: x.param_id == "TRJ_RAMP") is not None
    wire = struct.unpack("<f", struct.pack("<i", 3))[0]
    gcs.mav.param_set_send(1, 1, b"TRJ_RAMP", wire, M.MAV_PARAM_TYPE_INT32)
    echo = gcs.wait("PARAM_VALUE", 5, cond=lambda x: x.param_id == "TRJ_RAMP")
    assert echo.param_type == M.MAV_PARAM_TYPE_INT32
    assert struct.unpack("<i", struct.pack("<f", echo.param_value))[0] == 3
    gcs.mav.param_set_send(1, 1, b"MIS_TAKEOFF_ALT", 12.5, M.MAV_PARAM_TYPE_REAL32)
    echo = gcs.wait("PARAM_VALUE", 5, cond=lambda x: x.param_id == "MIS_TAKEOFF_ALT")
    assert echo.param_value == pytest.approx(12.5) and echo.param_type == 9
    # below PX4's minimum 0 (PX4 gives MIS_TAKEOFF_ALT no maximum): refused, the old value kept
    gcs.mav.param_set_send(1, 1, b"MIS_TAKEOFF_ALT", -5.0, M.MAV_PARAM_TYPE_REAL32)
    echo = gcs.wait("PARAM_VALUE", 5, cond=lambda x: x.param_id == "MIS_TAKEOFF_ALT")
    assert echo.param_value == pytest.approx(12.5)
    gcs.mav.param_set_send(1, 1, b"MIS_TAKEOFF_ALT", NAN, M.MAV_PARAM_TYPE_REAL32)
    echo = gcs.wait("PARAM_VALUE", 5, cond=lambda x: x.param_id == "MIS_TAKEOFF_ALT")
    assert echo.param_value == pytest.approx(12.5)
    for n, v in (("TRJ_RAMP", 5), ("MIS_TAKEOFF_ALT", 2.5)):
        wire = struct.unpack("<f", struct.pack("<i", v))[0] if n == "TRJ_RAMP" else v
        gcs.mav.param_set_send(1, 1, n.encode(), wire, 6 if n == "TRJ_RAMP" else 9)
        assert gcs.wait("PARAM_VALUE", 5, cond=lambda x, n=n: x.param_id == n) is not None


def _upload(gcs, items, mission_type=0):
    """Drive the upload as a ground station does; returns the final MISSION_ACK."""
    gcs.mav.mission_count_send(1, 1, len(items), mission_type)
    while True:
        m = gcs.wait(["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], 5)
        assert m is not None, "upload stalled"
        if m.get_type() == "MISSION_ACK":
            return m
        it = items[m.seq]
        gcs.mav.mission_item_int_send(1, 1, m.seq, it[0], it[1], 0, 1, *it[2:6],
                                      int(it[6] * 1e7), int(it[7] * 1e7), it[8], mission_type)


def _download(gcs, mission_type=0):
    gcs.mav.mission_request_list_send(1, 1, mission_type)
    cnt = gcs.wait("MISSION_COUNT", 5)
    out = []
    for seq in range(cnt.count):
        gcs.mav.mission_request_int_send(1, 1, seq, mission_type)
        out.append(gcs.wait("MISSION_ITEM_INT", 5, cond=lambda m, s=seq: m.seq == s))
    gcs.mav.mission_ack_send(1, 1, M.MAV_MISSION_ACCEPTED, mission_type)
    return out


LAT, LON = 53.1467, 8.1811
MISSION = [
    (M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, LAT, LON, 10.0),
    (M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_NAV_WAYPOINT, 0, 0.5, 0, NAN, LAT + 2e-4,
     LON, 10.0),
    (M.MAV_FRAME_MISSION, M.MAV_CMD_DO_CHANGE_SPEED, 1, 3.0, -1, 0, 0, 0, 0),
    (M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_NAV_LAND, 0, 0, 0, NAN, LAT + 2e-4,
     LON + 2e-4, 0.0),
]


def test_mission_upload_download_and_errors(vehicle):
    _, gcs, _ = vehicle
    assert _upload(gcs, MISSION).type == M.MAV_MISSION_ACCEPTED
    down = _download(gcs)
    assert [d.command for d in down] == [it[1] for it in MISSION]
    for d, it in zip(down, MISSION, strict=True):
        assert d.x == int(it[6] * 1e7) and d.y == int(it[7] * 1e7)
        assert d.z == pytest.approx(it[8]) and d.frame == it[0]
    # an unsupported command ends the upload with an error; the stored mission stays
    bad = MISSION[:1] + [(M.MAV_FRAME_MISSION, 31999, 0, 0, 0, 0, 0, 0, 0)]
    assert _upload(gcs, bad).type == M.MAV_MISSION_UNSUPPORTED
    bad_frame = [(M.MAV_FRAME_BODY_FRD, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, LAT, LON, 10.0)]
    assert _upload(gcs, bad_frame).type == M.MAV_MISSION_UNSUPPORTED_FRAME
    # altitude above terrain: refused as PX4 refuses it (mavlink_mission.cpp), never AMSL
    terrain = [(M.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, LAT,
                LON, 10.0)]
    assert _upload(gcs, terrain).type == M.MAV_MISSION_UNSUPPORTED_FRAME
    bad_lat = [(M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0, 95.0,
                LON, 10.0)]
    assert _upload(gcs, bad_lat).type == M.MAV_MISSION_INVALID_PARAM5_X
    assert len(_download(gcs)) == len(MISSION)
    # a wrong sequence number is ignored and the expected item asked for again
    gcs.mav.mission_count_send(1, 1, 2, 0)
    req = gcs.wait("MISSION_REQUEST_INT", 5)
    assert req.seq == 0
    it = MISSION[1]
    gcs.mav.mission_item_int_send(1, 1, 1, it[0], it[1], 0, 1, *it[2:6], int(it[6] * 1e7),
                                  int(it[7] * 1e7), it[8], 0)
    again = gcs.wait("MISSION_REQUEST_INT", 5)
    assert again.seq == 0
    gcs.mav.mission_ack_send(1, 1, M.MAV_MISSION_OPERATION_CANCELLED, 0)
    # fence and rally types
    fence = [(M.MAV_FRAME_GLOBAL, M.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, 300.0, 0, 0, 0, LAT, LON,
              0.0)]
    assert _upload(gcs, fence, 1).type == M.MAV_MISSION_ACCEPTED
    rally = [(M.MAV_FRAME_GLOBAL_RELATIVE_ALT, M.MAV_CMD_NAV_RALLY_POINT, 0, 0, 0, 0, LAT, LON,
              20.0)]
    assert _upload(gcs, rally, 2).type == M.MAV_MISSION_ACCEPTED
    assert len(_download(gcs, 1)) == 1 and len(_download(gcs, 2)) == 1
    assert len(_download(gcs, 0)) == len(MISSION)
    cur = gcs.wait("MISSION_CURRENT", 5)
    assert cur.total == len(MISSION)


def test_bad_input_never_crashes_or_poisons_the_state(vehicle):
    proc, gcs, _ = vehicle
    vehicle_addr = next(iter(gcs.conn.clients))        # where the vehicle sends from
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.sendto(os.urandom(300), vehicle_addr)
    s.sendto(b"\xfd" + os.urandom(40), vehicle_addr)                 # truncated v2 frame
    good = gcs.mav.command_long_encode(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0)
    frame = bytearray(good.pack(gcs.mav))
    frame[-1] ^= 0xFF                                                  # wrong CRC
    s.sendto(bytes(frame), vehicle_addr)
    unknown = bytearray(frame)
    unknown[7:10] = b"\x99\x99\x00"                                    # an unknown message id
    s.sendto(bytes(unknown), vehicle_addr)
    # NaN and out-of-range values
    gcs.mav.set_position_target_local_ned_send(0, 1, 1, M.MAV_FRAME_LOCAL_NED, 0x09F8, NAN, 0, -5,
                                               0, 0, 0, 0, 0, 0, 0, 0)
    ack = gcs.command(M.MAV_CMD_DO_REPOSITION, -1, 1, 0, NAN, 95.0, 400.0, 20.0)
    assert ack.result in (M.MAV_RESULT_DENIED, M.MAV_RESULT_TEMPORARILY_REJECTED)
    ack = gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, NAN)
    assert ack.result == M.MAV_RESULT_DENIED
    gcs.mav.param_set_send(1, 1, b"NO_SUCH_PARAM", 1.0, 9)
    assert gcs.wait("STATUSTEXT", 5, cond=lambda m: "NO_SUCH_PARAM" in m.text) is not None
    assert gcs.command(M.MAV_CMD_REQUEST_MESSAGE, 148).result == M.MAV_RESULT_ACCEPTED
    # still alive, state finite
    assert proc.poll() is None
    lp = gcs.wait("LOCAL_POSITION_NED", 5)
    assert all(math.isfinite(v) for v in (lp.x, lp.y, lp.z, lp.vx, lp.vy, lp.vz))
    assert gcs.command(M.MAV_CMD_REQUEST_MESSAGE, 148).result == M.MAV_RESULT_ACCEPTED


def test_arm_takeoff_hold_disarm_refused_in_air_then_land(vehicle):
    _, gcs, _ = vehicle
    wait_armable(gcs)
    assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == M.MAV_RESULT_ACCEPTED
    hb = gcs.wait("HEARTBEAT", 5, cond=lambda m: m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
    assert hb is not None and hb.system_status == M.MAV_STATE_ACTIVE
    home = gcs.wait("HOME_POSITION", 10)
    assert home is not None
    ack = gcs.command(M.MAV_CMD_NAV_TAKEOFF, NAN, NAN, NAN, NAN, NAN, NAN,
                      home.altitude / 1000 + 8.0)                          # AMSL
    assert ack.result == M.MAV_RESULT_ACCEPTED
    up = gcs.wait("GLOBAL_POSITION_INT", 60, cond=lambda m: m.relative_alt > 7800)
    assert up is not None, "did not climb to 8 m"
    ext = gcs.wait("EXTENDED_SYS_STATE", 5, cond=lambda m: m.landed_state == 2)
    assert ext is not None
    assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0).result == M.MAV_RESULT_DENIED
    assert gcs.command(M.MAV_CMD_NAV_LAND).result == M.MAV_RESULT_ACCEPTED
    hb = gcs.wait("HEARTBEAT", 90, cond=lambda m: not m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
    assert hb is not None, "did not disarm after landing"


def test_sigterm_ends_cleanly_and_params_persist(tmp_path):
    with vehicle_process(speed=10.0, state_dir=str(tmp_path)) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20)
        gcs.mav.param_set_send(1, 1, b"RTL_RETURN_ALT", 42.0, 9)
        assert gcs.wait("PARAM_VALUE", 5, cond=lambda m: m.param_id == "RTL_RETURN_ALT")
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10) == 0
        out = proc.stdout.read()
        assert "link udp-out" in out and "stopped" in out and "Traceback" not in out
        gcs.close()
    with vehicle_process(speed=10.0, state_dir=str(tmp_path)) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20)
        gcs.mav.param_request_read_send(1, 1, b"RTL_RETURN_ALT", -1)
        m = gcs.wait("PARAM_VALUE", 5, cond=lambda m: m.param_id == "RTL_RETURN_ALT")
        assert m.param_value == pytest.approx(42.0)
        gcs.close()


def test_bad_flags_are_clear_errors():
    import subprocess
    import sys

    for args, needle in ((["--speed", "-2"], "--speed"), (["--home", "1,2"], "--home"),
                         (["--udp-out", "nohost"], "--udp-out"), (["--wind", "a,b,c"], "--wind")):
        out = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", *args],
                             capture_output=True, text=True, timeout=30)
        assert out.returncode == 2
        assert needle in out.stderr and "Traceback" not in out.stderr
