"""Unit tests of the pure failsafe pieces: PX4 action numbering
(vehicle_sim.commander.failsafe), the battery charge state
(vehicle_sim.plant.battery.charge_state), the RTL destination
(vehicle_sim.commander.rtl) and the ramped mid-leg speed change (flightplan.speed_change)."""

from __future__ import annotations

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink

from flightplan import trajectory
from flightplan.speed_change import RampedProfile, change_trajectory_speed
from vehicle_sim.commander.failsafe import (
    DLL_WALL_GRACE_S,
    Action,
    BatteryMonitor,
    DataLinkMonitor,
    datalink_action,
    geofence_action,
    low_battery_action,
    offboard_loss_action,
)
from vehicle_sim.commander.rtl import rtl_destination_ne
from vehicle_sim.plant.battery import charge_state

OK = mavlink.MAV_BATTERY_CHARGE_STATE_OK
LOW = mavlink.MAV_BATTERY_CHARGE_STATE_LOW
CRIT = mavlink.MAV_BATTERY_CHARGE_STATE_CRITICAL
EMERG = mavlink.MAV_BATTERY_CHARGE_STATE_EMERGENCY


def test_px4_action_numbering():
    assert [datalink_action(v) for v in (0, 1, 2, 3, 5, 6)] == [
        Action.NONE, Action.HOLD, Action.RTL, Action.LAND, Action.TERMINATE, Action.DISARM]
    assert datalink_action(4) == Action.HOLD          # no 4 in PX4: the safe choice
    assert [geofence_action(v) for v in range(6)] == [
        Action.NONE, Action.WARN, Action.HOLD, Action.RTL, Action.TERMINATE, Action.LAND]
    assert [offboard_loss_action(v) for v in range(8)] == [
        Action.POSCTL, Action.POSCTL, Action.POSCTL, Action.RTL, Action.LAND, Action.HOLD,
        Action.TERMINATE, Action.DISARM]


@pytest.mark.parametrize("act, low, crit, emerg", [
    (0, Action.WARN, Action.WARN, Action.WARN),
    (1, Action.WARN, Action.RTL, Action.RTL),
    (2, Action.WARN, Action.LAND, Action.LAND),
    (3, Action.WARN, Action.RTL, Action.LAND),
])
def test_low_battery_action_table(act, low, crit, emerg):
    assert low_battery_action(act, OK) == Action.NONE
    assert [low_battery_action(act, s) for s in (LOW, CRIT, EMERG)] == [low, crit, emerg]


def test_charge_state_thresholds_are_strict():
    th = (0.15, 0.07, 0.05)
    assert charge_state(0.15, *th) == OK
    assert charge_state(0.1499, *th) == LOW
    assert charge_state(0.07, *th) == LOW
    assert charge_state(0.0699, *th) == CRIT
    assert charge_state(0.05, *th) == CRIT
    assert charge_state(0.0499, *th) == EMERG


def test_battery_monitor_acts_once_per_worse_level_and_not_on_a_level_known_at_arming():
    m = BatteryMonitor()
    m.armed(CRIT)                                     # armed with a critical battery
    assert m.update(CRIT, 3) is None
    d = m.update(EMERG, 3)
    assert d.action == Action.LAND and "landing" in d.text
    assert m.update(EMERG, 3) is None
    m.reset()
    assert m.update(LOW, 3).action == Action.WARN


def test_datalink_monitor_needs_a_heartbeat_and_both_clocks():
    m = DataLinkMonitor()
    assert m.update(100.0, 100.0, None, None, 10.0, 2, False) is None     # never seen
    # 11 s of simulated time but only 1 s of wall time: not lost (a 1 Hz GCS at --speed 10)
    assert m.update(11.0, 1.0, 0.0, 0.0, 10.0, 2, False) is None
    d = m.update(11.0, DLL_WALL_GRACE_S + 0.1, 0.0, 0.0, 10.0, 2, False)
    assert d.action == Action.RTL and d.text.startswith("GCS connection lost")
    assert m.update(12.0, 4.0, 0.0, 0.0, 10.0, 2, False) is None          # once
    r = m.update(12.5, 4.5, 12.4, 4.4, 10.0, 2, False)
    assert r.clears and r.text == "GCS connection regained"
    m2 = DataLinkMonitor()
    assert m2.update(20.0, 20.0, 0.0, 0.0, 10.0, 2, True).action == Action.NONE  # in Land


def test_rtl_destination_rules():
    assert np.allclose(rtl_destination_ne((50, 0), []), (0, 0))
    assert np.allclose(rtl_destination_ne((50, 0), [(40, 0), (0, 45)]), (40, 0))
    # within 10 m of home: ignored; not more than 2 m better than home: home
    assert np.allclose(rtl_destination_ne((5, 0), [(9, 0)]), (0, 0))
    assert np.allclose(rtl_destination_ne((25, 0), [(0, 26)]), (0, 0))
    assert np.allclose(rtl_destination_ne((25, 0), [(50, 0.5)]), (0, 0))   # 25 vs 25.0
    assert np.allclose(rtl_destination_ne((25, 0), [(0, float("nan")), (46, 0)]), (46, 0))


@pytest.mark.parametrize("ramp", ["cos", "x", "jerk"])
@pytest.mark.parametrize("v0, v1", [(5.0, 9.0), (5.0, 2.0), (0.0, 4.0)])
def test_ramped_profile_is_continuous_and_arrives(ramp, v0, v1):
    p = RampedProfile(200.0, 30.0, v0, v1, ramp, 3.0)
    assert p.ok
    t = np.arange(0.0, p.duration_s + 0.5, 0.001)
    s, sd, sdd = p.eval(t)
    assert s[0] == pytest.approx(30.0) and sd[0] == pytest.approx(v0)
    assert np.max(np.abs(np.diff(sd))) < 0.02                         # no speed step
    assert sd[int(3.0 / 0.001) + 10] == pytest.approx(v1, abs=1e-6)   # v1 after t_alter
    assert s[-1] == 200.0 and sd[-1] == 0.0
    # s is the integral of s_dot, s_dot the integral of s_ddot
    assert np.allclose(np.cumsum(sd[:-1]) * 0.001 + 30.0, s[1:], atol=0.05)
    assert np.allclose(np.cumsum(sdd[:-1]) * 0.001 + v0, sd[1:], atol=0.05)


def test_ramped_profile_lowers_the_speed_on_a_short_rest_and_gives_up_when_ending():
    p = RampedProfile(40.0, 10.0, 5.0, 10.0, "cos", 3.0)
    assert p.ok and p.v1 < 10.0
    s, sd, _ = p.eval(np.array([p.duration_s - 1e-9, p.duration_s]))
    assert s[1] == 40.0
    assert not RampedProfile(40.0, 38.0, 5.0, 4.0, "cos", 3.0).ok


def test_change_trajectory_speed_keeps_the_path_and_the_past():
    line = trajectory.Line((0, 0, -10), (200, 0, -10), v_cr_mps=5.0, t_alter_up_s=3,
                           t_alter_down_s=3)
    traj = trajectory.Trajectory([line, trajectory.Hold((200, 0, -10), 2.0, 0.0)])
    new = change_trajectory_speed(traj, 10.0, 8.0, 2.0, 1.5, "cos", 3.0)
    t = np.arange(0.0, 10.0, 0.01)
    assert np.allclose(new.sample(t).pos_ned, traj.sample(t).pos_ned)   # the past is kept
    later = new.sample(np.array([14.0]))
    assert np.linalg.norm(later.vel_ned[0]) == pytest.approx(8.0)
    assert abs(later.pos_ned[0, 1]) < 1e-9                              # still on the line
    end = new.sample(np.array([new.duration_s + 1.0]))
    assert np.allclose(end.pos_ned[0], (200, 0, -10))
    assert new.duration_s < traj.duration_s
    # again on the changed one: back to 3 m/s
    again = change_trajectory_speed(new, 16.0, 3.0, 2.0, 1.5, "cos", 3.0)
    assert np.linalg.norm(again.sample(np.array([20.0])).vel_ned[0]) == pytest.approx(3.0)
    # nothing to change on a hold or a vertical line
    assert change_trajectory_speed(traj, traj.duration_s - 1.0, 8.0, 2, 1.5, "cos", 3) is None
    up = trajectory.Trajectory([trajectory.Line((0, 0, 0), (0, 0, -20))])
    assert change_trajectory_speed(up, 2.0, 8.0, 2.0, 1.5, "cos", 3.0) is None


# --- issue 10: failure injection and the detectors it exercises ---------------------------
def test_inject_failure_answers_and_flags():
    from vehicle_sim.mavlink.failure_injection import InjectedFailures, inject_failure

    G, B = mavlink.FAILURE_UNIT_SENSOR_GPS, mavlink.FAILURE_UNIT_SYSTEM_BATTERY
    OK_, OFF, WRONG = mavlink.FAILURE_TYPE_OK, mavlink.FAILURE_TYPE_OFF, \
        mavlink.FAILURE_TYPE_WRONG
    s = InjectedFailures()
    assert inject_failure(s, G, OFF, 0, enabled=False) == mavlink.MAV_RESULT_DENIED
    assert not s.any()
    assert inject_failure(s, G, OFF, 1, True) == mavlink.MAV_RESULT_ACCEPTED and s.gps_off
    assert inject_failure(s, G, WRONG, 0, True) == mavlink.MAV_RESULT_ACCEPTED and s.gps_wrong
    assert inject_failure(s, G, OK_, 0, True) == mavlink.MAV_RESULT_ACCEPTED
    assert not (s.gps_off or s.gps_wrong)
    assert inject_failure(s, B, WRONG, 0, True) == mavlink.MAV_RESULT_ACCEPTED
    assert s.battery_wrong
    assert inject_failure(s, B, OFF, 0, True) == mavlink.MAV_RESULT_ACCEPTED
    assert s.battery_off and s.battery_wrong
    assert inject_failure(s, B, OK_, 0, True) == mavlink.MAV_RESULT_ACCEPTED
    assert not s.any()
    for unit, ftype, inst in ((G, mavlink.FAILURE_TYPE_STUCK, 0), (G, OFF, 2), (B, OFF, 2),
                              (mavlink.FAILURE_UNIT_SENSOR_GYRO, OFF, 0),
                              (mavlink.FAILURE_UNIT_SYSTEM_MOTOR, OFF, 1)):
        assert inject_failure(s, unit, ftype, inst, True) == mavlink.MAV_RESULT_UNSUPPORTED
    assert not s.any()


def test_injected_battery_level_reads_just_below_its_threshold():
    from vehicle_sim.mavlink.failure_injection import InjectedFailures, battery_reading

    th = (0.15, 0.07, 0.05)
    s = InjectedFailures()
    assert battery_reading(0.8, s, 2, *th) == 0.8
    s.battery_wrong = True
    for level, want in ((1, LOW), (2, CRIT), (3, EMERG), (9, CRIT)):
        r = battery_reading(0.8, s, level, *th)
        assert charge_state(r, *th) == want
        assert r == pytest.approx({1: 0.14, 3: 0.04}.get(level, 0.06))
    assert battery_reading(0.01, s, 1, *th) == 0.01          # a real level below it stays


def test_position_monitor_and_offboard_land_due():
    from vehicle_sim.commander.failsafe import PositionMonitor, offboard_land_due

    m = PositionMonitor()
    assert m.update(True, 1.0, 5.0) is None
    d = m.update(False, 1.0, 5.0)
    assert d.action == Action.LAND and "no position estimate" in d.text
    assert m.update(False, 9.0, 5.0) is None                 # once
    r = m.update(True, 1.0, 5.0)
    assert r.clears and r.action == Action.NONE
    assert m.update(True, 6.0, 5.0).action == Action.LAND    # eph over COM_POS_FS_EPH
    assert PositionMonitor().update(True, 99.0, 0.0) is None  # limit 0: not checked
    assert not offboard_land_due(10.0, None, 5.0)
    assert not offboard_land_due(10.0, 6.0, 5.0)
    assert offboard_land_due(11.0, 6.0, 5.0)
    assert not offboard_land_due(100.0, 6.0, 0.0)


def _filter_and_fix(offset_n_m: float = 0.0, vel=(5.0, 0.0, 0.0)):
    import math as _m

    from vehicle_sim.autopilot import estimation as est_mod
    from vehicle_sim.autopilot.geo import ned_to_geodetic_fast
    from vehicle_sim.plant.params import DEFAULT_ESTIMATOR
    from vehicle_sim.plant.sensors import GpsFix

    home = (47.0, 8.0, 400.0)
    kf = est_mod.DelayedGpsFilter(DEFAULT_ESTIMATOR, 0.002, home)
    buf = np.zeros((400, est_mod.N_BUF_COLS))
    est = est_mod.initial_estimate(np.array([0.0, 0.0, -10.0]), np.array(vel, dtype=float),
                                   np.zeros(3), buf)

    def fix(step: int, n: float):
        lat, lon, alt = ned_to_geodetic_fast(n + offset_n_m, 0.0, -10.0, _m.radians(home[0]),
                                             _m.radians(home[1]), home[2])
        return GpsFix(step * 0.002, step * 0.002, step, step, _m.degrees(lat),
                      _m.degrees(lon), alt, np.array([n, 0.0, -10.0]), np.array(vel, float))

    return kf, est, buf, fix


def test_gps_position_jump_is_gated_but_its_velocity_still_aids():
    kf, est, buf, fix = _filter_and_fix(offset_n_m=50.0)
    kf.fuse(fix(100, 0.0), est, buf, 100)
    assert kf.rejected == 1 and kf.last_pos_step is None and kf.last_aid_step == 100
    assert abs(est[7]) < 0.01                                # position untouched
    assert np.isnan(kf.last_innovation[0]) and np.isfinite(kf.last_innovation[3])
    kf2, est2, buf2, fix2 = _filter_and_fix(offset_n_m=0.3)  # within the gate: fused
    kf2.fuse(fix2(100, 0.0), est2, buf2, 100)
    assert kf2.rejected == 0 and kf2.last_pos_step == 100 and est2[7] > 0.01


def test_without_fixes_the_uncertainty_grows_and_the_aid_ages():
    kf, est, buf, fix = _filter_and_fix()
    kf.fuse(fix(100, 0.0), est, buf, 100)
    s0 = kf.predicted_position_sigma_m(100)
    assert kf.aid_age_s(100) == 0.0 and kf.aid_age_s(2600) == pytest.approx(5.0)
    for step in range(200, 2600, 100):                       # baro only, 5 Hz
        kf.fuse_baro(est, buf, step, step)
    assert kf.predicted_position_sigma_m(2600) > 3 * s0
    assert kf.aid_age_s(2600) == pytest.approx(5.0)          # the barometer is no aid


def test_gps_receiver_off_measures_nothing_and_an_offset_moves_the_fix():
    from vehicle_sim.plant.params import DEFAULT_SENSORS
    from vehicle_sim.plant.sensors import GpsReceiver

    rx = GpsReceiver(DEFAULT_SENSORS, 0.002, (47.0, 8.0, 400.0), np.random.default_rng(1))
    rx.off = True
    assert rx.measure(0, np.zeros(3), np.zeros(3)) is None and not rx.in_flight
    rx.off = False
    rx.offset_ned_m = np.array([50.0, 0.0, 0.0])
    f = rx.measure(100, np.zeros(3), np.zeros(3))
    assert f is not None and 47.0 < f.pos_ned_m[0] < 53.0 and rx.in_flight == [f]


def test_after_the_dead_reckoning_timeout_the_gps_is_taken_again_ungated():
    kf, est, buf, fix = _filter_and_fix(vel=(0.0, 0.0, 0.0))
    kf.fuse(fix(100, 0.0), est, buf, 100)
    for step in range(200, 3700, 100):                       # 7 s without GPS
        kf.fuse_baro(est, buf, step, step)
    kf.fuse(fix(3700, 80.0), est, buf, 3700)                 # the vehicle is 80 m away now
    assert kf.last_pos_step == 3700 and kf.rejected == 0
    assert est[7] > 60.0                                     # nearly reset to the fix
