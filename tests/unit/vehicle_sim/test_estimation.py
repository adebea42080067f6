"""Section V: the delayed-GPS Kalman filter against the naive one, and the sensor chain."""

import math

import numpy as np
import pytest

from flightplan.trajectory import TrajectoryBuilder
from vehicle_sim.autopilot import estimation as est_mod
from vehicle_sim.experiments.scenario import Scenario, run_scenario
from vehicle_sim.plant.params import DEFAULT_ESTIMATOR, DEFAULT_SENSORS
from vehicle_sim.plant.sensors import GpsReceiver

LINE_M = 120.0


def fly(delay_compensation, seed=3):
    ep = DEFAULT_ESTIMATOR._replace(delay_compensation=delay_compensation)
    traj = TrajectoryBuilder((0, 0, -10), v_cr_mps=5, ramp="cos", t_alter_s=4).line_by(
        LINE_M, 0, 0).build()
    # "shadow": the controllers fly the true state, so both filters see the very same flight
    return run_scenario(Scenario(traj, controller="feedforward", sensing="shadow",
                                 seed=seed, estimator=ep))


@pytest.fixture(scope="module")
def flights():
    return fly(1.0), fly(0.0)


def test_delay_compensated_filter_beats_naive_which_lags_by_v_tp(flights):
    comp, naive = flights
    t = comp.t_s - comp.t_traj0_s
    cruise = (t > 8) & (t < 22)
    v = comp.true_vel[cruise, 0].mean()
    lag_naive = (naive.true_pos - naive.est_pos)[cruise, 0].mean()
    lag_comp = (comp.true_pos - comp.est_pos)[cruise, 0].mean()
    t_p = DEFAULT_SENSORS.gps_latency_s
    assert lag_naive == pytest.approx(v * t_p, rel=0.25)
    assert abs(lag_comp) < 0.15
    rms = lambda r: math.sqrt(np.mean(r.estimation_error()[r.during_trajectory()] ** 2))  # noqa: E731
    assert rms(comp) < 0.3
    assert rms(naive) > 5 * rms(comp)


def test_every_fix_was_fused_against_the_buffered_past(flights):
    comp, naive = flights
    assert np.array_equal(comp.true_pos, naive.true_pos)      # the same seeded flight
    expected = comp.simulated_s * DEFAULT_SENSORS.gps_rate_hz
    # fixes of the last t_p are still in flight when the run ends
    assert expected - 5 <= comp.gps_fixes_fused <= expected


def test_correction_is_carried_to_present_and_past_states():
    buf = np.zeros((10, est_mod.N_BUF_COLS))
    est = np.zeros(est_mod.N_EST)
    dt = 0.1
    dx = np.array([1.0, 0, 0, 0.5, 0, 0, 0.2, 0, 0])
    est_mod.apply_correction(est, buf, 3, 7, dx, dt)
    tau = 0.4
    assert est[est_mod.P] == pytest.approx(1.0 + 0.5 * tau - 0.5 * 0.2 * tau**2)
    assert est[est_mod.V] == pytest.approx(0.5 - 0.2 * tau)
    assert buf[3, 0] == pytest.approx(1.0) and buf[3, 3] == pytest.approx(0.5)
    assert buf[5, 0] == pytest.approx(1.0 + 0.5 * 0.2 - 0.5 * 0.2 * 0.04)
    assert buf[2, 0] == 0.0 and buf[8, 0] == 0.0          # before the fix / not yet written


def test_gps_fix_arrives_latency_late_describing_the_past():
    rng = np.random.default_rng(0)
    sp = DEFAULT_SENSORS._replace(gps_pos_noise_m=0.0, gps_vel_noise_mps=0.0)
    gps = GpsReceiver(sp, 0.002, (53.0, 8.0, 0.0), rng)
    assert gps.period_steps == 100 and gps.latency_steps == 250
    fix = gps.measure(100, np.array([10.0, -5.0, -20.0]), np.array([5.0, 0.0, 0.0]))
    assert fix.t_arrival_s - fix.t_measured_s == pytest.approx(0.5)
    assert gps.pop_arrived(349) == []
    assert gps.pop_arrived(350) == [fix]
    assert fix.alt_m == pytest.approx(20.0, abs=1e-3)
    assert fix.lat_deg > 53.0 and fix.lon_deg < 8.0


def test_attitude_estimate_follows_truth_in_flight(flights):
    comp, _ = flights
    m = comp.during_trajectory()
    err = np.degrees(np.abs(comp.est_euler[m] - comp.true_euler[m]))
    assert err[:, 0:2].mean() < 1.5
    yaw_err = np.abs(np.angle(np.exp(1j * (comp.est_euler[m, 2] - comp.true_euler[m, 2]))))
    # a tilt error leaks into the magnetometer heading by about B_down / B_horizontal (~2.4)
    assert np.degrees(yaw_err).max() < 5.0


def test_compensated_filter_in_the_loop_keeps_the_flight_on_track():
    traj = TrajectoryBuilder((0, 0, -10), v_cr_mps=5, ramp="cos", t_alter_s=4).line_by(
        LINE_M, 0, 0).build()
    res = run_scenario(Scenario(traj, controller="feedforward", sensing="full", seed=5))
    m = res.during_trajectory()
    assert math.sqrt(np.mean(res.estimation_error()[m] ** 2)) < 0.3
    assert math.sqrt(np.mean(res.position_error()[m] ** 2)) < 0.35


def _fuse_two_fixes(kf):
    """Fuse two noise-free fixes 1 m north of the estimate; returns the two corrections."""
    buf = np.zeros((est_mod.buffer_length(0.5, 0.002), est_mod.N_BUF_COLS))
    est = est_mod.initial_estimate(np.array([0.0, 0.0, -10.0]), np.zeros(3), np.zeros(3), buf)
    sp = DEFAULT_SENSORS._replace(gps_pos_noise_m=0.0, gps_vel_noise_mps=0.0)
    gps = GpsReceiver(sp, 0.002, (53.1467, 8.1811, 10.0), np.random.default_rng(0))
    out = []
    for step in (100, 200):
        fix = gps.measure(step, np.array([1.0, 0.0, -10.0]), np.zeros(3))
        out.append(kf.fuse(fix, est, buf, step + 250))
    return out


@pytest.mark.parametrize("field, value", [("gps_pos_sigma_m", 3.0), ("gps_vel_sigma_mps", 1.0),
                                          ("baro_sigma_m", 3.0), ("acc_noise_psd", 2.0)])
def test_noise_parameters_changed_at_run_time_take_effect(field, value):
    """EKF2_GPS_P_NOISE / _V_NOISE / BARO_NOISE / ACC_NOISE set in flight (the vehicle process
    assigns the new parameters to ``kf.ep``) act as if the filter had been built with them."""
    home = (53.1467, 8.1811, 10.0)
    changed = DEFAULT_ESTIMATOR._replace(**{field: value})
    at_run_time = est_mod.DelayedGpsFilter(DEFAULT_ESTIMATOR, 0.002, home)
    at_run_time.ep = changed
    built = _fuse_two_fixes(est_mod.DelayedGpsFilter(changed, 0.002, home))
    default = _fuse_two_fixes(est_mod.DelayedGpsFilter(DEFAULT_ESTIMATOR, 0.002, home))
    run_time = _fuse_two_fixes(at_run_time)
    for a, b in zip(run_time, built, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15)
    assert not np.allclose(run_time[1], default[1], rtol=1e-6, atol=0.0)


def test_larger_gps_noise_set_at_run_time_lowers_the_kalman_gain():
    home = (53.1467, 8.1811, 10.0)
    kf = est_mod.DelayedGpsFilter(DEFAULT_ESTIMATOR, 0.002, home)
    dx_default = _fuse_two_fixes(kf)[0][0]
    kf = est_mod.DelayedGpsFilter(DEFAULT_ESTIMATOR, 0.002, home)
    kf.ep = DEFAULT_ESTIMATOR._replace(gps_pos_sigma_m=5.0)
    dx_noisy = _fuse_two_fixes(kf)[0][0]
    assert 0.0 < dx_noisy < 0.5 * dx_default
    assert kf.kf.R[0, 0] == pytest.approx(25.0)
