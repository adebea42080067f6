"""The trajectory controller's terms of section VI.A/B, one by one."""

import math

import numpy as np
import pytest

from vehicle_sim.autopilot import control
from vehicle_sim.plant.params import DEFAULT_GAINS, DEFAULT_VEHICLE, GRAVITY_MPS2

HOME = np.array([math.radians(53.1467), math.radians(8.1811), 10.0])
G = DEFAULT_GAINS


def step_paper(pos, vel=(0, 0, 0), sd_pos=(0, 0, -10), sd_vel=(0, 0, 0), psi=0.0, gains=G,
               ctrl=None, acc=(0, 0, 0)):
    ctrl = np.zeros(control.N_CTRL) if ctrl is None else ctrl
    sd = np.array([*sd_pos, *sd_vel, 0, 0, 0, psi, 0.0])
    control.paper_trajectory_control(np.array(pos, float), np.array(vel, float), np.array(acc,
                                                                                          float),
                                 np.array([0.0, 0.0, psi]), sd, HOME, gains, DEFAULT_VEHICLE,
                                 ctrl, 0.01)
    return ctrl


def test_tilt_limit_keeps_direction():
    phi, theta, alpha = control.limit_tilt(0.6, -0.8, 0.5)
    assert alpha == pytest.approx(1.0)
    assert math.hypot(phi, theta) == pytest.approx(0.5)
    assert math.atan2(theta, phi) == pytest.approx(math.atan2(-0.8, 0.6))
    assert control.limit_tilt(0.1, 0.1, 0.5)[:2] == (0.1, 0.1)


def test_z_loss_formula_and_scaling_of_tilt():
    assert control.z_loss_factor(0.5, 1.0) == 1.0
    assert control.z_loss_factor(1.0, 1.0) == 1.0
    assert control.z_loss_factor(3.0, 1.0) == pytest.approx(1.0 / 3.0)
    # same horizontal error, once at the right altitude, once 3 m too low
    level = step_paper(pos=(-5.0, 0.0, -10.0))
    low = step_paper(pos=(-5.0, 0.0, -7.0))
    assert low[control.Z_LOSS] == pytest.approx(1.0 / (3.0 - (G.e_z_err_m - 1.0)))
    assert low[control.THETA_D] == pytest.approx(level[control.THETA_D] * low[control.Z_LOSS],
                                                 rel=1e-6)


def step_feedforward(pos, sd_pos=(0, 0, -10), sd_acc=(0, 0, 0), gains=G):
    ctrl = np.zeros(control.N_CTRL)
    sd = np.array([*sd_pos, 0, 0, 0, *sd_acc, 0.0, 0.0])
    control.feedforward_trajectory_control(np.array(pos, float), np.zeros(3), np.zeros(3),
                                       np.zeros(3), sd, HOME, gains, DEFAULT_VEHICLE, ctrl, 0.01)
    return ctrl


def test_paper_z_loss_acts_only_when_the_vehicle_is_too_low():
    # e_z = z_d - z_c with z up: 3 m too high is e_z = -3, no loss of tilt
    level = step_paper(pos=(-5.0, 0.0, -10.0))
    high = step_paper(pos=(-5.0, 0.0, -13.0))
    assert high[control.Z_LOSS] == 1.0
    assert high[control.THETA_D] == pytest.approx(level[control.THETA_D], rel=1e-6)


@pytest.mark.parametrize("down_m, z_loss", [(-7.0, 1.0 / (3.0 - (G.e_z_err_m - 1.0))),
                                            (-9.5, 1.0), (-12.0, 1.0)])
def test_feedforward_z_loss_cuts_the_tilt_only_when_too_low(down_m, z_loss):
    # S_d 10 m up and accelerating north; the vehicle 3 m too low, 0.5 m too low, 2 m too high
    g0 = G._replace(ff_k_i_xy=0.0, ff_k_i_z=0.0)
    c = step_feedforward(pos=(0.0, 0.0, down_m), sd_acc=(2.0, 0.0, 0.0), gains=g0)
    assert c[control.Z_LOSS] == pytest.approx(z_loss)
    assert c[control.ALPHA] < G.alpha_max_rad                     # the tilt limit did not act
    # forward (nose down) by the commanded tilt times z_loss
    assert c[control.THETA_D] == pytest.approx(-c[control.ALPHA] * z_loss, rel=1e-9)


def test_target_ahead_pitches_nose_down_and_target_right_rolls_right():
    ahead = step_paper(pos=(-1.0, 0.0, -10.0))          # target 1 m north, facing north
    assert ahead[control.THETA_D] < 0.0 and abs(ahead[control.PHI_D]) < 1e-6
    assert G.k_p_xy * 1.0 < G.alpha_max_rad             # below the tilt limit
    assert ahead[control.THETA_D] == pytest.approx(
        -G.k_p_xy * 1.0 - G.k_ih * 0 - G.k_il * 1.0 * 0.01, rel=1e-3)
    right = step_paper(pos=(0.0, -2.0, -10.0))          # target 2 m east
    assert right[control.PHI_D] > 0.0 and abs(right[control.THETA_D]) < 1e-6
    # facing east, the same target is straight ahead
    east = step_paper(pos=(0.0, -2.0, -10.0), psi=math.pi / 2)
    assert east[control.THETA_D] < 0.0 and abs(east[control.PHI_D]) < 1e-6


def test_asymmetric_integral_picks_k_ih_when_moving_away():
    assert control.asymmetric_integral_rate(2.0, -1.0, 0.3, 0.1) == pytest.approx(0.6)
    assert control.asymmetric_integral_rate(2.0, +1.0, 0.3, 0.1) == pytest.approx(0.2)
    away = step_paper(pos=(-2.0, 0.0, -10.0), vel=(-1.0, 0.0, 0.0))
    towards = step_paper(pos=(-2.0, 0.0, -10.0), vel=(1.0, 0.0, 0.0))
    # d comes from latitude/longitude: metres agree to ~1e-5 relative
    assert away[control.I_XYZ] == pytest.approx(G.k_ih * 2.0 * 0.01, rel=1e-4)
    assert towards[control.I_XYZ] == pytest.approx(G.k_il * 2.0 * 0.01, rel=1e-4)


def test_integrals_are_limited():
    ctrl = np.zeros(control.N_CTRL)
    # d_x = 50 m moving away (k_ih), e_z = 10 m at zero climb (k_il_z): twice the steps needed
    steps = 2 * max(G.i_xy_limit_rad / (G.k_ih * 50.0 * 0.01),
                    G.i_z_limit_n / (G.k_il_z * 10.0 * 0.01))
    for _ in range(int(steps) + 1):
        step_paper(pos=(-50.0, 0.0, 0.0), vel=(-1.0, 0, 0), ctrl=ctrl)
    assert ctrl[control.I_XYZ] == pytest.approx(G.i_xy_limit_rad)
    assert ctrl[control.I_XYZ + 2] == pytest.approx(G.i_z_limit_n)


def test_velocity_damping_and_thrust_and_tilt_limits():
    # level flight only (phi = theta = 0): the tilt compensation is in test_control_terms.py
    still = step_paper(pos=(0.0, 0.0, -10.0))
    assert still[control.THR] == pytest.approx(DEFAULT_VEHICLE.mass_kg * GRAVITY_MPS2, rel=1e-6)
    moving = step_paper(pos=(0.0, 0.0, -10.0), vel=(1.0, 0.0, 0.0))   # desired 0: brake
    assert moving[control.THETA_D] == pytest.approx(G.k_v * 1.0, rel=1e-3)
    climbing_too_slow = step_paper(pos=(0.0, 0.0, -10.0), sd_vel=(0, 0, -1.0))
    assert climbing_too_slow[control.THR] == pytest.approx(still[control.THR] + G.k_v_z * 1.0,
                                                           rel=1e-6)
    huge = step_paper(pos=(0.0, 0.0, 50.0))
    assert huge[control.THR] == G.thr_max_n
    far = step_paper(pos=(-200.0, 0.0, -10.0))
    assert math.hypot(far[control.PHI_D], far[control.THETA_D]) == pytest.approx(G.alpha_max_rad)


def test_feedforward_inverts_desired_acceleration_exactly():
    ctrl = np.zeros(control.N_CTRL)
    a = 2.0
    sd = np.array([0, 0, -10, 0, 0, 0, a, 0, 0, 0.0, 0.25])
    g0 = G._replace(ff_k_i_xy=0.0, ff_k_i_z=0.0)
    control.feedforward_trajectory_control(np.array([0, 0, -10.0]), np.zeros(3), np.zeros(3),
                                       np.zeros(3), sd, HOME, g0, DEFAULT_VEHICLE, ctrl, 0.01)
    assert ctrl[control.THETA_D] == pytest.approx(-math.atan2(a, GRAVITY_MPS2), rel=1e-9)
    assert ctrl[control.THR] == pytest.approx(DEFAULT_VEHICLE.mass_kg * math.hypot(a, GRAVITY_MPS2))
    assert ctrl[control.PSI_RATE_D] == 0.25


def test_mixer_inverts_rotor_forces():
    from vehicle_sim.plant.dynamics import rotor_forces

    w = np.empty(4)
    control.mix(15.0, 0.4, -0.3, 0.05, DEFAULT_VEHICLE, w)
    u = rotor_forces(w, DEFAULT_VEHICLE)
    assert np.allclose(u, (15.0, 0.4, -0.3, 0.05), rtol=1e-9)


def _roll_torque(rate_d, rates_seq, **gains):
    """Roll torque (N m) of the 500 Hz rate loop after the given sequence of measured rates,
    holding level with the rate integral off."""
    from vehicle_sim.plant.dynamics import rotor_forces

    g = G._replace(rate_d_roll=rate_d, rate_i_roll=0.0, **gains)
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.THR] = DEFAULT_VEHICLE.mass_kg * GRAVITY_MPS2
    w = np.empty(4)
    for r in rates_seq:
        control.attitude_control(np.zeros(3), np.array([r, 0.0, 0.0]), g, DEFAULT_VEHICLE, ctrl,
                             0.002, w)
    return rotor_forces(w, DEFAULT_VEHICLE)[1] * DEFAULT_VEHICLE.arm_length_m, ctrl


def test_rate_loop_d_term_acts_on_the_measured_angular_acceleration():
    """MC_ROLLRATE_D (rate_d_roll): normalized torque -K D d(p)/dt, the derivative low-passed
    at DGYRO_CUTOFF_HZ, times the vehicle's torque per unit; a constant rate gives no D
    torque."""
    seq = (0.0, 0.0, 0.1)                                   # p steps by 0.1 rad/s in 2 ms
    tau0, _ = _roll_torque(0.0, seq)
    tau_d, ctrl = _roll_torque(0.005, seq)
    a_lp = 0.002 / (0.002 + 1.0 / (2 * math.pi * control.DGYRO_CUTOFF_HZ))
    assert ctrl[control.ANG_ACC] == pytest.approx(a_lp * 0.1 / 0.002)
    scale = control.torque_scale_nm(DEFAULT_VEHICLE)[0]
    assert tau_d - tau0 == pytest.approx(-scale * 0.005 * ctrl[control.ANG_ACC], rel=1e-6)
    steady0, _ = _roll_torque(0.0, (0.1,) * 400)
    steady_d, _ = _roll_torque(0.005, (0.1,) * 400)
    assert steady_d == pytest.approx(steady0, rel=1e-6, abs=1e-9)
