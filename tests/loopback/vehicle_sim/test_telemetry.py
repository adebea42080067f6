"""Telemetry of the vehicle process, stepped in this process (its endpoint sends to a loopback
port nobody reads): health bits that follow the arming checks, HOME_POSITION only once home is
valid, estimator rates in ATTITUDE, the ATTITUDE_TARGET thrust scale and MAV_SYS_ID."""

import math

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as M  # noqa: E402

from vehicle_sim.commander.types import CommandResult, Mode, OffboardSetpoint  # noqa: E402
from vehicle_sim.harness import free_udp_port
from vehicle_sim.process import ProcessConfig, VehicleProcess  # noqa: E402

GPS = M.MAV_SYS_STATUS_SENSOR_GPS
PREARM = M.MAV_SYS_STATUS_PREARM_CHECK
PX4_SITL_HOME = (47.397742, 8.545594, 488.0)     # PX4_HOME_LAT/LON/ALT of PX4 SITL


def make_vehicle(**kw) -> VehicleProcess:
    kw.setdefault("udp_out", [("127.0.0.1", free_udp_port())])
    return VehicleProcess(ProcessConfig(quiet=True, **kw))


@pytest.fixture
def vehicle():
    v = make_vehicle(seed=3)
    yield v
    v.endpoint.close()


def test_health_bits_and_home_follow_the_arming_checks(vehicle):
    """MAVSDK's rule: global position OK = SYS_STATUS GPS present and healthy, home OK = a
    HOME_POSITION arrived, armable = PREARM_CHECK. At every step of a fresh start, whenever
    a MAVSDK user would arm (global position and home OK) the arm checks pass, and the
    PREARM bit is set exactly when they do."""
    v, ep = vehicle, vehicle.endpoint
    seen_ok = False
    for _ in range(60):                                   # 6 s simulated
        v.step_block(10)
        tel = v.telemetry()
        ss = ep._msg("SYS_STATUS", tel)
        home = ep._msg("HOME_POSITION", tel)
        gps_ok = bool(ss.onboard_control_sensors_present & GPS
                      and ss.onboard_control_sensors_health & GPS)
        why = v.commander.prearm_failure()
        assert bool(ss.onboard_control_sensors_health & PREARM) == (why == ""), why
        if gps_ok and home is not None:
            seen_ok = True
            assert why == "", f"health OK at t={tel.time_s:.2f} s but arming denied: {why}"
        if not tel.estimator_ok:
            assert not gps_ok and home is None, f"healthy before convergence at {tel.time_s}"
    assert seen_ok, "never became healthy in 6 s"
    assert v.commander.arm()[0] == CommandResult.ACCEPTED


def test_home_position_is_the_home_point_in_the_local_frame(vehicle):
    v, ep = vehicle, vehicle.endpoint
    assert ep._msg("HOME_POSITION", v.telemetry()) is None
    while not v.telemetry().home_valid:
        v.step_block(10)
    tel = v.telemetry()
    h = ep._msg("HOME_POSITION", tel)
    # set from the converged estimate: within its error of the start point, x/y/z the same
    # point in the local frame as latitude/longitude/altitude
    assert math.hypot(h.x, h.y) < 1.0 and abs(h.z) < 1.0
    n, e, d = v.commander.ned_of(h.latitude / 1e7, h.longitude / 1e7, h.altitude / 1000)
    assert (n, e, d) == pytest.approx((h.x, h.y, h.z), abs=0.02)
    # a manual home 30 m north, 5 m up: the vehicle does not move, HOME_POSITION and the
    # altitude above home follow
    before = v.core.position_ned()
    res, _ = v.commander.set_home(np.array([30.0, 0.0, -5.0]))
    assert res == CommandResult.ACCEPTED
    v.step_block(5)
    tel = v.telemetry()
    assert np.linalg.norm(v.core.position_ned() - before) < 0.3
    h = ep._msg("HOME_POSITION", tel)
    assert (h.x, h.y, h.z) == pytest.approx((30.0, 0.0, -5.0), abs=1e-3)
    assert h.altitude / 1000 == pytest.approx(PX4_SITL_HOME[2] + 5.0, abs=0.01)
    gp = ep._msg("GLOBAL_POSITION_INT", tel)
    assert gp.relative_alt / 1000 == pytest.approx(-5.0 - tel.pos_ned_m[2], abs=0.002)
    # a manual home sticks at arming (PX4 HomePosition: manual_home); "use current" ends it
    assert v.commander.arm()[0] == CommandResult.ACCEPTED
    assert v.commander.home_ned[0] == pytest.approx(30.0)
    v.commander.disarm()
    assert v.commander.set_home(None)[0] == CommandResult.ACCEPTED
    assert np.linalg.norm(v.commander.home_ned - v.core.position_ned()) < 1e-9


def test_home_is_set_again_at_arming(vehicle):
    v, c = vehicle, vehicle.commander
    while not v.telemetry().home_valid:
        v.step_block(10)
    first = c.home_ned.copy()
    for _ in range(20):
        v.step_block(10)
    moved = v.core.position_ned()
    assert not np.allclose(moved, first)          # the estimate wanders a little
    assert np.allclose(c.home_ned, first)         # below PX4's 1 m / 1.5 m thresholds
    assert c.arm()[0] == CommandResult.ACCEPTED
    assert np.allclose(c.home_ned, c.status.pos_ned)


def test_attitude_rates_come_from_the_estimator(vehicle):
    v, ep = vehicle, vehicle.endpoint
    for _ in range(5):
        v.step_block(10)
        tel = v.telemetry()
        att = ep._msg("ATTITUDE", tel)
        est = v.core.estimated_body_rates()
        assert (att.rollspeed, att.pitchspeed, att.yawspeed) == pytest.approx(tuple(est))
        hil = ep._msg("HIL_STATE_QUATERNION", tel)
        truth = v.core.body_rates()
        assert (hil.rollspeed, hil.pitchspeed, hil.yawspeed) == pytest.approx(tuple(truth))
    # at rest on the ground the truth is zero; the estimate carries gyro noise
    assert np.all(truth == 0.0) and np.any(est != 0.0)


def test_attitude_target_thrust_is_on_the_input_scale(vehicle):
    v = vehicle
    c = v.commander
    while not v.telemetry().estimator_ok:
        v.step_block(10)
    sp = OffboardSetpoint(attitude=(0.0, 0.0, 0.0, 0.55), t_s=v.core.t_s)
    c.offboard_setpoint(sp)
    assert c.set_mode(Mode.OFFBOARD)[0] == CommandResult.ACCEPTED
    assert c.arm()[0] == CommandResult.ACCEPTED
    for _ in range(3):
        sp.t_s = v.core.t_s
        v.step_block(10)
    at = v.endpoint._msg("ATTITUDE_TARGET", v.telemetry())
    assert at.thrust == pytest.approx(0.55, abs=1e-6)


def test_mav_sys_id_sets_the_system_id_at_the_next_start(tmp_path):
    v = make_vehicle(state_dir=str(tmp_path))
    assert v.sysid == 1
    v.params.set("MAV_SYS_ID", 7)
    assert v.endpoint.sysid == 1                     # not before the next start (as PX4)
    v.params.save()
    v.endpoint.close()
    v = make_vehicle(state_dir=str(tmp_path))
    assert v.sysid == 7 and v.endpoint.mav.srcSystem == 7
    v.endpoint.close()
    v = make_vehicle(state_dir=str(tmp_path), instance=2)
    assert v.sysid == 9                              # --instance offsets it
    v.endpoint.close()
    v = make_vehicle(state_dir=str(tmp_path), sysid=3)
    assert v.sysid == 3                              # --sysid wins for that run
    v.endpoint.close()
    with pytest.raises(ValueError, match="MAV_SYS_ID"):
        make_vehicle(state_dir=str(tmp_path), instance=250)
