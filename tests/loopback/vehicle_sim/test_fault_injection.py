"""Failsafes over loopback with injected faults (issue 10): MAV_CMD_INJECT_FAILURE as PX4 SITL
answers it, GPS lost and GPS jumping during a mission, battery low / critical / emergency,
geofence breaches, the offboard stream stopping, an action param 0. Each test scripts the fault
(a command or a param) and checks the outcome in the vehicle's telemetry: HEARTBEAT custom
mode and armed state, STATUSTEXT, the estimated position (GLOBAL_POSITION_INT) against the
truth (HIL_STATE_QUATERNION). Times are the vehicle's simulated time (time_boot_ms)."""

from __future__ import annotations

import math
import struct
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, vehicle_process

from .test_flight import ALT, DLAT, DLON, LAT, LON, NAN, REL, take_off, upload

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
from bench_failsafes import (  # noqa: E402
    BIAS_3SIGMA_ALLOW_M,
    DESCEND_COAST_MAX_M,
    DESCEND_COAST_MIN_M,
)

M = mavutil.mavlink


def px4_mode(main: int, sub: int = 0) -> int:
    return (main << 16) | (sub << 24)


MISSION, HOLD, RTL, LAND = px4_mode(4, 4), px4_mode(4, 3), px4_mode(4, 5), px4_mode(4, 6)
POSCTL, OFFBOARD = px4_mode(3), px4_mode(6)


@dataclass
class Seen:
    """What the ground station has heard so far (positions in m north/east of LAT, LON and
    above ALT)."""

    t_s: float = 0.0                 # the latest simulated time in any message
    mode: int | None = None
    armed: bool = False
    est: tuple[float, float, float] | None = None
    true: tuple[float, float, float] | None = None
    gps: tuple[int, float, float] | None = None     # fix type, north m, east m
    texts: list[tuple[float, str]] = field(default_factory=list)
    modes: list[tuple[float, int]] = field(default_factory=list)   # (t_s, custom mode) changes
    max_est_err_m: float = 0.0

    def text(self, part: str) -> float | None:
        """When a STATUSTEXT containing ``part`` was heard (simulated s), or None."""
        return next((t for t, x in self.texts if part in x), None)

    def entered(self, mode: int) -> float | None:
        return next((t for t, m in self.modes if m == mode), None)

    def est_err_m(self) -> float:
        if self.est is None or self.true is None:
            return 0.0
        return math.hypot(self.est[0] - self.true[0], self.est[1] - self.true[1])


def ne(lat_e7: int, lon_e7: int) -> tuple[float, float]:
    return (lat_e7 / 1e7 - LAT) / DLAT, (lon_e7 / 1e7 - LON) / DLON


def listen(gcs: Gcs, seen: Seen, wall_s: float, until=None, beat: bool = False,
           before=None) -> bool:
    """Read messages into ``seen`` for up to ``wall_s`` until ``until(seen)``; a GCS
    heartbeat every 0.1 s if ``beat``; ``before(seen)`` runs before each read."""
    deadline = time.monotonic() + wall_s
    next_beat = 0.0
    while time.monotonic() < deadline:
        if beat and time.monotonic() >= next_beat:
            gcs.heartbeat()
            next_beat = time.monotonic() + 0.1
        if before is not None:
            before(seen)
        m = gcs.conn.recv_match(blocking=True, timeout=0.05)
        if m is not None:
            note(seen, m)
        if until is not None and until(seen):
            return True
    return until is None


def drain(gcs: Gcs, seen: Seen) -> None:
    """Read everything already received, so that ``seen.t_s`` is the vehicle's time now
    (a loaded machine would otherwise leave the ground station reading old messages)."""
    while True:
        m = gcs.conn.recv_match(blocking=False)
        if m is None:
            return
        note(seen, m)


def note(seen: Seen, m) -> None:
    kind = m.get_type()
    if m.get_srcSystem() != 1:
        return
    if hasattr(m, "time_boot_ms"):
        seen.t_s = max(seen.t_s, m.time_boot_ms / 1000.0)
    elif hasattr(m, "time_usec") and kind in ("HIL_STATE_QUATERNION", "GPS_RAW_INT"):
        seen.t_s = max(seen.t_s, m.time_usec / 1e6)
    if kind == "HEARTBEAT":
        seen.armed = bool(m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
        if m.custom_mode != seen.mode:
            seen.mode = m.custom_mode
            seen.modes.append((seen.t_s, m.custom_mode))
    elif kind == "STATUSTEXT":
        seen.texts.append((seen.t_s, m.text))
    elif kind == "GLOBAL_POSITION_INT":
        seen.est = (*ne(m.lat, m.lon), m.relative_alt / 1000.0)
    elif kind == "HIL_STATE_QUATERNION":
        seen.true = (*ne(m.lat, m.lon), m.alt / 1000.0 - ALT)
    elif kind == "GPS_RAW_INT":
        seen.gps = (m.fix_type, *ne(m.lat, m.lon))
    if kind in ("GLOBAL_POSITION_INT", "HIL_STATE_QUATERNION"):
        seen.max_est_err_m = max(seen.max_est_err_m, seen.est_err_m())


def set_param(gcs: Gcs, name: str, value: float, int32: bool = True) -> None:
    wire = struct.unpack("<f", struct.pack("<i", int(value)))[0] if int32 else float(value)
    kind = M.MAV_PARAM_TYPE_INT32 if int32 else M.MAV_PARAM_TYPE_REAL32
    for _ in range(3):
        gcs.mav.param_set_send(1, 1, name.encode(), wire, kind)
        if gcs.wait("PARAM_VALUE", 2, cond=lambda m: m.param_id == name) is not None:
            return
    raise AssertionError(f"no PARAM_VALUE for {name}")


def inject(gcs: Gcs, unit: int, failure_type: int, instance: int = 0) -> int:
    ack = gcs.command(M.MAV_CMD_INJECT_FAILURE, unit, failure_type, instance)
    assert ack is not None, "no COMMAND_ACK for INJECT_FAILURE"
    return ack.result


def want_truth(gcs: Gcs) -> None:
    ack = gcs.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_HIL_STATE_QUATERNION,
                      50_000)
    assert ack.result == M.MAV_RESULT_ACCEPTED


def start_vehicle(speed: float):
    return vehicle_process("--home", f"{LAT},{LON},{ALT}", speed=speed)


@pytest.fixture
def vehicle():
    with start_vehicle(10.0) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None
        yield proc, gcs
        gcs.close()


def cruise_north(gcs: Gcs, seen: Seen, far_m: float = 400.0) -> None:
    """Mission: take off to 10 m, fly due north ``far_m``; returns once at cruise speed."""
    assert upload(gcs, [(REL, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, 0, 0, 10.0),
                        (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, far_m, 0, 10.0),
                        (REL, M.MAV_CMD_NAV_LAND, 0, 0, 0, NAN, far_m, 0, 0.0)]) == 0
    want_truth(gcs)
    take_off(gcs, 10.0, 9500)
    assert gcs.command(M.MAV_CMD_MISSION_START, 0, 0).result == M.MAV_RESULT_ACCEPTED
    assert listen(gcs, seen, 20, lambda s: s.mode == MISSION and s.est is not None
                  and s.est[0] > 25.0), "the mission did not get going"


# ----------------------------------------------------------------------------- the command
def test_inject_failure_answers_as_px4_sitl(vehicle):
    _, gcs = vehicle
    G, B = M.FAILURE_UNIT_SENSOR_GPS, M.FAILURE_UNIT_SYSTEM_BATTERY
    assert inject(gcs, G, M.FAILURE_TYPE_OFF) == M.MAV_RESULT_DENIED      # SYS_FAILURE_EN 0
    set_param(gcs, "SYS_FAILURE_EN", 1)
    assert inject(gcs, M.FAILURE_UNIT_SENSOR_GYRO, M.FAILURE_TYPE_OFF) == \
        M.MAV_RESULT_UNSUPPORTED
    assert inject(gcs, G, M.FAILURE_TYPE_STUCK) == M.MAV_RESULT_UNSUPPORTED
    assert inject(gcs, G, M.FAILURE_TYPE_OFF, 2) == M.MAV_RESULT_UNSUPPORTED   # one receiver
    seen = Seen()
    assert listen(gcs, seen, 10, lambda s: s.gps is not None and s.gps[0] >= 3)
    assert inject(gcs, G, M.FAILURE_TYPE_OFF) == M.MAV_RESULT_ACCEPTED
    assert listen(gcs, seen, 10, lambda s: s.gps[0] == M.GPS_FIX_TYPE_NO_GPS), \
        "GPS_RAW_INT still reports a fix with the receiver off"
    assert inject(gcs, G, M.FAILURE_TYPE_OK) == M.MAV_RESULT_ACCEPTED
    assert listen(gcs, seen, 10, lambda s: s.gps[0] >= 3), "the fix did not come back"
    # battery WRONG: the level QT_FAIL_BAT_LVL names, 0.01 below its threshold
    set_param(gcs, "QT_FAIL_BAT_LVL", 1)
    assert inject(gcs, B, M.FAILURE_TYPE_WRONG) == M.MAV_RESULT_ACCEPTED
    bs = gcs.wait("BATTERY_STATUS", 5, cond=lambda m: m.charge_state ==
                  M.MAV_BATTERY_CHARGE_STATE_LOW)
    assert bs is not None and bs.battery_remaining in (13, 14)     # 0.15 - 0.01
    assert inject(gcs, B, M.FAILURE_TYPE_OK) == M.MAV_RESULT_ACCEPTED
    assert gcs.wait("BATTERY_STATUS", 5, cond=lambda m: m.charge_state ==
                    M.MAV_BATTERY_CHARGE_STATE_OK) is not None
    # battery OFF: the pack reads disconnected (no BATTERY_STATUS, SYS_STATUS unknown)
    assert inject(gcs, B, M.FAILURE_TYPE_OFF) == M.MAV_RESULT_ACCEPTED
    assert gcs.wait("STATUSTEXT", 5, cond=lambda m: m.text == "Battery disconnected",
                    backlog=True)          # sent before the ACK
    assert gcs.wait("SYS_STATUS", 5, cond=lambda m: m.battery_remaining == -1) is not None
    assert gcs.wait("BATTERY_STATUS", 2.5) is None          # 1 Hz at --speed 10: 0.1 s apart
    assert inject(gcs, B, M.FAILURE_TYPE_OK) == M.MAV_RESULT_ACCEPTED
    assert gcs.wait("BATTERY_STATUS", 5) is not None


# ----------------------------------------------------------------------------- GPS
def test_gps_lost_in_a_mission_dead_reckons_then_descends_and_disarms(vehicle):
    """PX4: the estimator dead-reckons for EKF2_NOAID_TOUT (5 s) and the mission flies on;
    then no mode can run without a position: Descend (AUTO.LAND), landed and disarmed."""
    _, gcs = vehicle
    set_param(gcs, "SYS_FAILURE_EN", 1)
    seen = Seen()
    cruise_north(gcs, seen)
    assert inject(gcs, M.FAILURE_UNIT_SENSOR_GPS, M.FAILURE_TYPE_OFF) == M.MAV_RESULT_ACCEPTED
    t_loss = seen.t_s
    seen.max_est_err_m = 0.0
    # dead reckoning: still MISSION, the estimate stays close to the truth
    assert listen(gcs, seen, 10, lambda s: s.mode != MISSION)
    t_fs = seen.entered(LAND)
    assert t_fs is not None, f"not AUTO.LAND after the GPS loss: {seen.modes}"
    print(f"GPS loss: Descend after {t_fs - t_loss:.2f} s, dead-reckoning drift "
          f"{seen.max_est_err_m:.2f} m")
    assert 4.0 < t_fs - t_loss < 6.5, f"dead reckoning lasted {t_fs - t_loss:.1f} s, not ~5 s"
    assert seen.max_est_err_m < 5.0, f"dead-reckoning drift {seen.max_est_err_m:.1f} m"
    assert listen(gcs, seen, 5, lambda s: s.text("no position estimate") is not None)
    at_fs = seen.true
    # descend, land and disarm within 30 s of the loss; no flyaway meanwhile
    far = [0.0]

    def track(s):
        if s.true is not None:
            far[0] = max(far[0], math.hypot(s.true[0] - at_fs[0], s.true[1] - at_fs[1]))
        return not s.armed

    assert listen(gcs, seen, 30, track), "did not disarm after the GPS loss"
    print(f"GPS loss: disarmed {seen.t_s - t_loss:.1f} s after it, {far[0]:.1f} m from where "
          "the descent began")
    assert seen.t_s - t_loss < 30.0, f"disarmed {seen.t_s - t_loss:.1f} s after the loss"
    assert seen.true[2] < 0.5
    # Descend has no horizontal control (PX4's neither): a level coast from 5 m/s at 10 m
    # against the airframe's drag, 41-50 m (benchmarks/bench_failsafes.py works the band out),
    # widened by what an unobservable accelerometer bias of up to 3 sigma along the track moves
    # a level hold over the descent (this process's bias is not read here)
    lo, hi = DESCEND_COAST_MIN_M - BIAS_3SIGMA_ALLOW_M, DESCEND_COAST_MAX_M + BIAS_3SIGMA_ALLOW_M
    assert lo <= far[0] <= hi, \
        f"flew {far[0]:.1f} m while descending, not the level coast's {lo:.1f}-{hi:.1f} m"


def test_gps_jump_is_gated_and_the_mission_flies_on(vehicle):
    """Every fix 50 m north of the truth: the innovation gate rejects the positions, the GPS
    velocity still aids, the estimate stays on the truth and the vehicle on its path."""
    _, gcs = vehicle
    set_param(gcs, "SYS_FAILURE_EN", 1)
    set_param(gcs, "QT_GPS_JUMP", 50.0, int32=False)
    seen = Seen()
    cruise_north(gcs, seen)
    assert inject(gcs, M.FAILURE_UNIT_SENSOR_GPS, M.FAILURE_TYPE_WRONG) == \
        M.MAV_RESULT_ACCEPTED
    t0 = seen.t_s
    seen.max_est_err_m = 0.0
    side = [0.0]
    jumped = [0.0]

    def watch(s):
        if s.true is not None:
            side[0] = max(side[0], abs(s.true[1]))
        if s.gps is not None and s.true is not None:
            jumped[0] = max(jumped[0], s.gps[1] - s.true[0])
        return s.t_s - t0 > 20.0

    assert listen(gcs, seen, 20, watch)
    assert jumped[0] > 45.0, "the GPS fixes never jumped"
    assert seen.mode == MISSION and not any(m != MISSION for t, m in seen.modes if t > t0)
    print(f"GPS jump {jumped[0]:.1f} m: estimate error {seen.max_est_err_m:.2f} m, off the "
          f"path {side[0]:.2f} m")
    assert seen.max_est_err_m < 2.0, f"the estimate followed the jump: {seen.max_est_err_m} m"
    assert side[0] < 2.0 and seen.true[2] > 8.0, "left the path"
    assert inject(gcs, M.FAILURE_UNIT_SENSOR_GPS, M.FAILURE_TYPE_OK) == M.MAV_RESULT_ACCEPTED
    t1 = seen.t_s
    assert listen(gcs, seen, 5, lambda s: s.t_s - t1 > 5.0)
    assert seen.est_err_m() < 2.0 and seen.mode == MISSION


# ----------------------------------------------------------------------------- battery
def test_battery_low_then_critical_then_emergency_warns_returns_lands(vehicle):
    """COM_LOW_BAT_ACT 3 (PX4 SITL's): low warns, critical returns, emergency lands."""
    _, gcs = vehicle
    set_param(gcs, "SYS_FAILURE_EN", 1)
    seen = Seen()
    cruise_north(gcs, seen)
    listen(gcs, seen, 3, lambda s: s.est[0] > 40.0)
    set_param(gcs, "QT_FAIL_BAT_LVL", 1)
    assert inject(gcs, M.FAILURE_UNIT_SYSTEM_BATTERY, M.FAILURE_TYPE_WRONG) == \
        M.MAV_RESULT_ACCEPTED
    assert listen(gcs, seen, 5, lambda s: s.text("Battery low") is not None)
    assert not listen(gcs, seen, 1, lambda s: s.mode != MISSION), "low battery changed mode"
    set_param(gcs, "QT_FAIL_BAT_LVL", 2)
    assert listen(gcs, seen, 5, lambda s: s.mode == RTL), "critical battery: no RTL"
    assert seen.text("Battery critical, returning") is not None
    # heading home
    n0 = seen.est[0]
    assert listen(gcs, seen, 10, lambda s: s.est[0] < n0 - 10.0), "RTL did not head home"
    set_param(gcs, "QT_FAIL_BAT_LVL", 3)
    assert listen(gcs, seen, 5, lambda s: s.mode == LAND), "emergency battery: no land"
    assert seen.text("dangerously low, landing") is not None
    assert listen(gcs, seen, 40, lambda s: not s.armed), "did not land and disarm"


# ----------------------------------------------------------------------------- geofence
def breach_and_return(gcs: Gcs, seen: Seen, limit_reached) -> None:
    """Wait for the breach, RTL at once, back home landed and disarmed."""
    last = []

    def until(s):
        if s.mode != RTL and s.true is not None:
            last.append(s.true)
        return s.mode == RTL

    assert listen(gcs, seen, 30, until), "no RTL on the breach"
    assert seen.text("Geofence breached") is not None
    limit_reached(last[-1])
    assert listen(gcs, seen, 60, lambda s: not s.armed), "RTL did not end disarmed"
    assert math.hypot(seen.true[0], seen.true[1]) < 2.0 and seen.true[2] < 0.5


def test_geofence_circle_breach_returns_home(vehicle):
    """An inclusion circle of 30 m round home, GF_ACTION 3 (Return): RTL in the next control
    block after crossing it (at 5 m/s a block of 0.1 s is 0.5 m), ending at home."""
    _, gcs = vehicle
    set_param(gcs, "GF_ACTION", 3)
    assert gcs.upload([(M.MAV_FRAME_GLOBAL, M.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, 30.0, 0, 0,
                        0, LAT, LON, 0)], mission_type=M.MAV_MISSION_TYPE_FENCE) == 0
    want_truth(gcs)
    take_off(gcs, 10.0, 9500)
    seen = Seen()
    ack = gcs.command(M.MAV_CMD_DO_REPOSITION, -1, 1, 0, NAN, LAT + 80 * DLAT, LON, ALT + 10)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    breach_and_return(gcs, seen, lambda p: math.hypot(p[0], p[1]) < 31.5)


def test_geofence_max_altitude_breach_returns_home(vehicle):
    _, gcs = vehicle
    set_param(gcs, "GF_ACTION", 3)
    set_param(gcs, "GF_MAX_VER_DIST", 20.0, int32=False)
    want_truth(gcs)
    take_off(gcs, 10.0, 9500)
    seen = Seen()
    ack = gcs.command(M.MAV_CMD_DO_REPOSITION, -1, 1, 0, NAN, LAT + 20 * DLAT, LON, ALT + 40)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    breach_and_return(gcs, seen, lambda p: p[2] < 21.0)


# ----------------------------------------------------------------------------- offboard
def test_offboard_stream_stop_holds_in_time_then_lands():
    """At --speed 3 (the 0.25 s wall grace is 0.75 s of simulated time, inside
    COM_OF_LOSS_T): no stream, OFFBOARD is TEMPORARILY_REJECTED; the stream stops: position
    hold within COM_OF_LOSS_T + 0.1 s, a landing QT_OBL_LAND_T later, disarmed."""
    with start_vehicle(3.0) as (_, ports):
        gcs = Gcs(ports[0])
        try:
            assert gcs.wait("HEARTBEAT", 20) is not None
            set_param(gcs, "QT_OBL_LAND_T", 3.0, int32=False)
            take_off(gcs, 5.0, 4600)
            assert gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 6, 0).result == \
                M.MAV_RESULT_TEMPORARILY_REJECTED
            seen = Seen()
            sent = [0.0]

            def stream(s):
                drain(gcs, s)
                gcs.mav.set_position_target_local_ned_send(
                    0, 1, 1, M.MAV_FRAME_LOCAL_NED, 0x0DC7, 0, 0, 0, 1.0, 0, 0, 0, 0, 0,
                    0.0, 0.0)
                sent[0] = s.t_s

            listen(gcs, seen, 0.5, before=stream)
            assert gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 6, 0).result == M.MAV_RESULT_ACCEPTED
            assert listen(gcs, seen, 5, lambda s: s.mode == OFFBOARD, before=stream)
            listen(gcs, seen, 1.0, before=stream)
            t_stop = sent[0]
            assert listen(gcs, seen, 15, lambda s: s.mode != OFFBOARD)
            t_hold = seen.entered(POSCTL)
            assert t_hold is not None, f"no position hold: {seen.modes}"
            print(f"offboard loss: hold {t_hold - t_stop:.3f} s after the last setpoint")
            assert 0.9 <= t_hold - t_stop <= 1.0 + 0.1, \
                f"hold {t_hold - t_stop:.2f} s after the last setpoint (COM_OF_LOSS_T 1 s)"
            assert listen(gcs, seen, 15, lambda s: s.mode == LAND)
            t_land = seen.entered(LAND)
            print(f"offboard loss: land {t_land - t_hold:.3f} s after the hold")
            assert 2.9 <= t_land - t_hold <= 3.2, f"landed {t_land - t_hold:.2f} s after hold"
            assert seen.text("still lost, landing") is not None
            assert listen(gcs, seen, 40, lambda s: not s.armed)
        finally:
            gcs.close()


# ----------------------------------------------------------------------------- action 0
def test_action_params_zero_change_no_mode(vehicle):
    """COM_LOW_BAT_ACT 0 only warns, GF_ACTION 0 does nothing, NAV_DLL_ACT 0 only says the
    link is lost: the vehicle stays in Hold."""
    _, gcs = vehicle
    for name, value in (("SYS_FAILURE_EN", 1), ("COM_LOW_BAT_ACT", 0), ("GF_ACTION", 0),
                        ("QT_FAIL_BAT_LVL", 3)):
        set_param(gcs, name, value)
    set_param(gcs, "GF_MAX_VER_DIST", 5.0, int32=False)
    set_param(gcs, "COM_DL_LOSS_T", 5)
    seen = Seen()
    take_off(gcs, 10.0, 9500)                    # above GF_MAX_VER_DIST: breached, no action
    assert listen(gcs, seen, 10, lambda s: s.mode == HOLD)
    seen.modes.clear()
    listen(gcs, seen, 1.0, beat=True)            # the GCS link is seen from here on
    assert inject(gcs, M.FAILURE_UNIT_SYSTEM_BATTERY, M.FAILURE_TYPE_WRONG) == \
        M.MAV_RESULT_ACCEPTED
    assert listen(gcs, seen, 5, lambda s: s.text("Battery dangerously low") is not None,
                  beat=True)
    assert listen(gcs, seen, 10, lambda s: s.text("GCS connection lost") is not None), \
        "no link-loss warning"
    listen(gcs, seen, 1.0)
    assert seen.modes == [] and seen.mode == HOLD, f"a mode changed: {seen.modes}"
    assert seen.armed and seen.text("Geofence") is None
