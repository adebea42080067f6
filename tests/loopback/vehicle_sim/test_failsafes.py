"""Loopback flights (pymavlink ground station) of the MAVLink-visible parts of issue 7:
DO_CHANGE_SPEED as a command during a goto, DO_ORBIT "hold initial heading", the GCS
data-link failsafe (NAV_DLL_ACT) on stopped GCS heartbeats, its timing (COM_DL_LOSS_T) and its
clearing,
BATTERY_STATUS.charge_state, and a stored MAV_SYS_ID. Bounds are physical and read from the
vehicle's messages."""

import math
import struct
import time

import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, free_udp_port, vehicle_process
from vehicle_sim.params.store import ParamStore
from vehicle_sim.process import ProcessConfig, VehicleProcess

from .test_flight import ALT, DLAT, DLON, LAT, LON, NAN, REL, take_off, upload

M = mavutil.mavlink


@pytest.fixture
def vehicle():
    with vehicle_process("--home", f"{LAT},{LON},{ALT}", speed=10.0) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None
        yield proc, gcs
        gcs.close()


def set_param(gcs, name: str, value, int32: bool = True) -> None:
    wire = struct.unpack("<f", struct.pack("<i", value))[0] if int32 else float(value)
    kind = M.MAV_PARAM_TYPE_INT32 if int32 else M.MAV_PARAM_TYPE_REAL32
    gcs.mav.param_set_send(1, 1, name.encode(), wire, kind)
    assert gcs.wait("PARAM_VALUE", 5, cond=lambda m: m.param_id == name) is not None


def wait_beating(gcs, timeout_s, cond, msg_type="HEARTBEAT", beat=True):
    """Wait for a message while sending a GCS heartbeat every 0.5 s (wall), if ``beat``."""
    deadline = time.monotonic() + timeout_s
    next_beat = 0.0
    while time.monotonic() < deadline:
        if beat and time.monotonic() >= next_beat:
            gcs.heartbeat()
            next_beat = time.monotonic() + 0.5
        m = gcs.wait(msg_type, 0.3, cond=cond)
        if m is not None:
            return m
    return None


def mode_is(main, sub):
    return lambda m: m.get_srcSystem() == 1 and m.custom_mode == (main << 16) | (sub << 24)


def test_change_speed_command_speeds_up_a_goto(vehicle):
    proc, gcs = vehicle
    take_off(gcs, 10.0, 9500)
    ack = gcs.command(M.MAV_CMD_DO_REPOSITION, -1, 1, 0, NAN, LAT + 400 * DLAT, LON, ALT + 10)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    cruise = gcs.wait("LOCAL_POSITION_NED", 30, cond=lambda m: m.vx > 4.5)
    assert cruise is not None, "the goto never reached its 5 m/s cruise"
    ack = gcs.command(M.MAV_CMD_DO_CHANGE_SPEED, 1, 9.0, -1)    # as MAVSDK set_current_speed
    assert ack.result == M.MAV_RESULT_ACCEPTED
    fast = gcs.wait("LOCAL_POSITION_NED", 30, cond=lambda m: m.vx > 8.5)
    assert fast is not None, "DO_CHANGE_SPEED had no effect on the goto"
    # ramped over t_alter (3 s), not stepped: at least 2 s of simulated time to get there
    assert fast.time_boot_ms - cruise.time_boot_ms > 2000


def test_orbit_hold_initial_heading_keeps_the_heading_it_had(vehicle):
    proc, gcs = vehicle
    take_off(gcs, 10.0, 9500)
    centre = (LAT, LON + 15 * DLON)          # 15 m east: the vehicle is on the circle
    ack = gcs.command(M.MAV_CMD_DO_ORBIT, 15.0, 2.0, 0, NAN, centre[0], centre[1], ALT + 10)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    # nose to the centre: turning away from north
    g = gcs.wait("GLOBAL_POSITION_INT", 30, cond=lambda m: 45 < m.hdg / 100 < 135)
    assert g is not None
    att = gcs.wait("ATTITUDE", 2)
    heading0 = math.degrees(att.yaw) % 360
    ack = gcs.command(M.MAV_CMD_DO_ORBIT, 15.0, 2.0, 1, NAN, centre[0], centre[1], ALT + 10)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    start = gcs.wait("GLOBAL_POSITION_INT", 2)
    errs, bearings = [], []
    last = start
    while last.time_boot_ms - start.time_boot_ms < 15000:
        last = gcs.wait("GLOBAL_POSITION_INT", 2)
        assert last is not None
        if last.time_boot_ms - start.time_boot_ms > 4000:   # the turn it had has stopped
            errs.append(abs((last.hdg / 100 - heading0 + 180) % 360 - 180))
        n = (last.lat / 1e7 - centre[0]) / DLAT
        e = (last.lon / 1e7 - centre[1]) / DLON
        bearings.append(math.degrees(math.atan2(e, n)))
    assert max(errs) < 6.0, f"heading left {heading0:.0f} deg by {max(errs):.0f} deg"
    swept = abs((bearings[-1] - bearings[0] + 180) % 360 - 180)
    assert swept > 45.0                      # and it did orbit meanwhile


def test_datalink_loss_holds_and_the_mission_resumes_when_the_link_returns(vehicle):
    proc, gcs = vehicle
    set_param(gcs, "NAV_DLL_ACT", 1)                             # PX4: 1 = Hold
    set_param(gcs, "COM_DL_LOSS_T", 5)
    bs = gcs.wait("BATTERY_STATUS", 5)
    assert bs.charge_state == M.MAV_BATTERY_CHARGE_STATE_OK
    assert upload(gcs, [(REL, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, 0, 0, 10.0),
                        (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, 500, 0, 10.0)]) == 0
    gcs.heartbeat()
    take_off(gcs, 10.0, 9500)
    assert gcs.command(M.MAV_CMD_MISSION_START, 0, 0).result == M.MAV_RESULT_ACCEPTED
    assert wait_beating(gcs, 10, mode_is(4, 4)) is not None
    assert wait_beating(gcs, 10, lambda m: m.vx > 4.0, "LOCAL_POSITION_NED") is not None
    # the GCS falls silent: "GCS connection lost", Hold
    txt = wait_beating(gcs, 20, lambda m: "GCS connection lost" in m.text, "STATUSTEXT",
                       beat=False)
    assert txt is not None
    assert wait_beating(gcs, 10, mode_is(4, 3), beat=False) is not None
    stopped = wait_beating(gcs, 20, lambda m: abs(m.vx) < 0.3, "LOCAL_POSITION_NED", beat=False)
    assert stopped is not None, "did not hold"
    # the link returns: regained, and the mission goes on (PX4 v1.14/v1.15)
    assert wait_beating(gcs, 10, lambda m: "regained" in m.text, "STATUSTEXT") is not None
    assert wait_beating(gcs, 10, mode_is(4, 4)) is not None
    moving = wait_beating(gcs, 20, lambda m: m.vx > 3.0, "LOCAL_POSITION_NED")
    assert moving is not None and moving.x > stopped.x


def test_stored_mav_sys_id_applies_at_the_next_start(tmp_path):
    store = ParamStore(tmp_path)
    store.set("MAV_SYS_ID", 7)
    store.save()
    for sysid, want in ((None, 7), (3, 3)):       # no --sysid: the stored one; --sysid wins
        cfg = ProcessConfig(udp_out=[("127.0.0.1", free_udp_port())], state_dir=str(tmp_path),
                            sysid=sysid, quiet=True)
        proc = VehicleProcess(cfg)
        try:
            assert proc.sysid == want and proc.endpoint.sysid == want
        finally:
            proc.endpoint.close()


def test_datalink_loss_returns_within_com_dl_loss_t_and_says_regained():
    """NAV_DLL_ACT 2 (Return, PX4 SITL airframes' value): RTL COM_DL_LOSS_T +- 0.2 s of
    simulated time after the last GCS heartbeat; "regained" when they come back, and Return
    stays (PX4 v1.14/v1.15). At --speed 4, COM_DL_LOSS_T 12 s is 3 s of wall time, more than
    the 2.5 s wall grace."""
    from .test_fault_injection import RTL, Seen, drain, listen, set_param, start_vehicle

    with start_vehicle(4.0) as (_, ports):
        gcs = Gcs(ports[0])
        try:
            assert gcs.wait("HEARTBEAT", 20) is not None
            set_param(gcs, "NAV_DLL_ACT", 2)
            set_param(gcs, "COM_DL_LOSS_T", 12)
            take_off(gcs, 10.0, 9500)
            seen = Seen()
            beat_t = [0.0, 0.0]                  # next beat (wall s), last beat (sim s)

            def beat(s):
                if time.monotonic() >= beat_t[0]:
                    drain(gcs, s)
                    gcs.heartbeat()
                    beat_t[:] = [time.monotonic() + 0.05, s.t_s]

            listen(gcs, seen, 2.0, before=beat)
            t_last = beat_t[1]
            assert listen(gcs, seen, 30, lambda s: s.mode == RTL), f"no RTL: {seen.modes}"
            dt = seen.entered(RTL) - t_last
            print(f"datalink loss: RTL {dt:.3f} s after the last heartbeat (COM_DL_LOSS_T 12)")
            assert abs(dt - 12.0) <= 0.2, f"RTL {dt:.2f} s after the last heartbeat"
            assert seen.text("GCS connection lost, returning") is not None
            assert listen(gcs, seen, 10, lambda s: s.text("regained") is not None, beat=True)
            listen(gcs, seen, 1.0, beat=True)
            assert seen.mode == RTL
        finally:
            gcs.close()
