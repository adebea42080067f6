"""Physics of eq. (1)-(2): equilibria, free fall, drag law, motor lag, ground contact, RK4."""

import math

import numpy as np
import pytest

from vehicle_sim.plant import dynamics
from vehicle_sim.plant.params import DEFAULT_VEHICLE, GRAVITY_MPS2, hover_rotor_speed_radps

DT = 0.002
NO_WIND = np.zeros(3)


def fly(x, w_cmd, seconds, p=DEFAULT_VEHICLE, dt=DT, wind=NO_WIND):
    work = np.empty((5, dynamics.N_STATE))
    for _ in range(round(seconds / dt)):
        dynamics.rk4_step(x, w_cmd, wind, p, dt, work)
    return x


def test_hover_equilibrium_holds():
    w = hover_rotor_speed_radps(DEFAULT_VEHICLE)
    x = dynamics.initial_state((0.0, 0.0, -10.0), 0.3, w)
    fly(x, np.full(4, w), 5.0)
    assert np.allclose(x[0:3], (0.0, 0.0, -10.0), atol=1e-9)
    assert np.allclose(x[3:12], (0, 0, 0, 0, 0, 0.3, 0, 0, 0), atol=1e-9)


def test_free_fall_matches_g():
    p = DEFAULT_VEHICLE._replace(c_d3=0.0, rotor_speed_min_radps=0.0)
    x = dynamics.initial_state((0.0, 0.0, -500.0), 0.0, 0.0)
    fly(x, np.zeros(4), 3.0, p)
    assert x[5] == pytest.approx(GRAVITY_MPS2 * 3.0, rel=1e-9)
    assert x[2] == pytest.approx(-500.0 + 0.5 * GRAVITY_MPS2 * 9.0, rel=1e-9)


def test_terminal_velocity_matches_quadratic_drag():
    p = DEFAULT_VEHICLE._replace(rotor_speed_min_radps=0.0, ground_down_m=1e9)
    x = dynamics.initial_state((0.0, 0.0, 0.0), 0.0, 0.0)
    fly(x, np.zeros(4), 40.0, p)
    v_term = math.sqrt(p.mass_kg * GRAVITY_MPS2 / p.c_d3)
    assert x[5] == pytest.approx(v_term, rel=1e-3)


def test_drag_acts_on_air_relative_velocity():
    p = DEFAULT_VEHICLE
    w = hover_rotor_speed_radps(p)
    x = dynamics.initial_state((0.0, 0.0, -10.0), 0.0, w)
    fly(x, np.full(4, w), 30.0, wind=np.array([0.0, 4.0, 0.0]))
    # quadratic drag on v_rel = v - wind: v_rel(t) = 1 / (1/v_rel0 + c t / m)
    v_rel = 1.0 / (1.0 / -4.0 - p.c_d2 * 30.0 / p.mass_kg)
    assert x[4] == pytest.approx(4.0 + v_rel, rel=1e-6)
    assert abs(x[3]) < 1e-9


def test_motor_lag_step_response():
    p = DEFAULT_VEHICLE
    x = dynamics.initial_state((0.0, 0.0, -100.0), 0.0, 400.0)
    dx = np.empty(dynamics.N_STATE)
    dynamics.derivatives(x, np.full(4, 800.0), NO_WIND, p, dx)
    assert dx[12] == pytest.approx(400.0 / p.motor_tau_up_s)
    fly(x, np.full(4, 800.0), p.motor_tau_up_s, dt=p.motor_tau_up_s / 50)
    assert x[12] == pytest.approx(400.0 + 400.0 * (1 - math.exp(-1)), rel=1e-4)
    # slower down than up
    x = dynamics.initial_state((0.0, 0.0, -100.0), 0.0, 800.0)
    fly(x, np.full(4, 400.0), p.motor_tau_down_s, dt=p.motor_tau_down_s / 50)
    assert x[12] == pytest.approx(800.0 - 400.0 * (1 - math.exp(-1)), rel=1e-4)


def test_roll_torque_sign_and_yaw_reaction():
    p = DEFAULT_VEHICLE
    w = hover_rotor_speed_radps(p)
    x = dynamics.initial_state((0.0, 0.0, -10.0), 0.0, w)
    x[15] += 20.0          # left rotor faster: roll right
    dx = np.empty(dynamics.N_STATE)
    dynamics.derivatives(x, x[12:16].copy(), NO_WIND, p, dx)
    assert dx[9] > 0.0
    x = dynamics.initial_state((0.0, 0.0, -10.0), 0.0, w)
    x[13] += 20.0
    x[15] += 20.0          # counter-clockwise rotors 2 and 4 faster: body yaws clockwise
    dynamics.derivatives(x, x[12:16].copy(), NO_WIND, p, dx)
    assert dx[11] > 0.0


def _torque_free_tumble(seconds):
    """A tumbling body with spinning rotors and no torque on it: drag, rotor reaction torques
    and thrust differences off, unequal inertias (so no term drops out by symmetry), rotors 1, 3
    faster than 2, 4 (a net rotor angular momentum along body z)."""
    p = DEFAULT_VEHICLE._replace(i_xx_kgm2=0.02, i_yy_kgm2=0.035, i_zz_kgm2=0.055,
                                 i_rot_kgm2=2.0e-4, c_d1=0.0, c_d2=0.0, c_d3=0.0, c_d4=0.0,
                                 c_d5=0.0, k_moment_m=0.0, ground_down_m=1e9,
                                 rotor_speed_min_radps=0.0)
    x = dynamics.initial_state((0.0, 0.0, 0.0), 0.0, 0.0)
    x[12:16] = (600.0, 400.0, 600.0, 400.0)
    x[9:12] = (1.2, -0.8, 0.6)
    history = [x.copy()]
    for _ in range(int(seconds / 0.1)):
        fly(x, x[12:16].copy(), 0.1, p)
        history.append(x.copy())
    return p, np.array(history)


def test_torque_free_rotation_conserves_energy_and_angular_momentum():
    """Eq. (1) treats its rates (x[9:12]) as body rates; with no torque, Euler's equations then
    keep the kinetic energy 1/2 w.I w and |H|, H = I w + I_rot Omega_z e_z (rotors' angular
    momentum along body z, FRD: clockwise seen from above is +z), constant. A sign error in any
    cross-coupling or gyroscopic term breaks one of the two."""
    p, hist = _torque_free_tumble(3.0)
    inertia = np.array([p.i_xx_kgm2, p.i_yy_kgm2, p.i_zz_kgm2])
    w = hist[:, 9:12]
    omega_z = hist[:, 12] - hist[:, 13] + hist[:, 14] - hist[:, 15]
    energy = 0.5 * np.sum(inertia * w * w, axis=1)
    h = inertia * w
    h[:, 2] += p.i_rot_kgm2 * omega_z
    h_norm = np.linalg.norm(h, axis=1)
    assert np.all(np.ptp(w, axis=0) > 0.05)                  # it really tumbles
    assert np.ptp(energy) < 1e-7 * energy[0]
    assert np.ptp(h_norm) < 1e-7 * h_norm[0]


def test_rk4_error_at_500hz_is_small_and_far_below_euler():
    """A tilted, spinning, accelerating flight: RK4 at 500 Hz against RK4 at 20 kHz."""
    p = DEFAULT_VEHICLE
    w = hover_rotor_speed_radps(p)
    cmd = np.array([w * 1.05, w * 0.98, w * 1.0, w * 1.02])

    def start():
        x = dynamics.initial_state((0.0, 0.0, -50.0), 0.0, w)
        x[9], x[10] = 0.3, -0.2
        return x

    ref = fly(start(), cmd, 2.0, dt=5e-5)
    rk4 = fly(start(), cmd, 2.0, dt=DT)
    err_rk4 = np.max(np.abs(rk4[0:12] - ref[0:12]))
    x = start()
    dx = np.empty(dynamics.N_STATE)
    for _ in range(round(2.0 / DT)):
        dynamics.derivatives(x, cmd, NO_WIND, p, dx)
        x += DT * dx
    err_euler = np.max(np.abs(x[0:12] - ref[0:12]))
    assert err_rk4 < 1e-4
    assert err_euler > 100 * err_rk4


def test_ground_contact_sits_takes_off_and_lands_without_bounce():
    p = DEFAULT_VEHICLE
    x = dynamics.initial_state((0.0, 0.0, 0.0), 0.0, p.rotor_speed_min_radps)
    fly(x, np.full(4, p.rotor_speed_min_radps), 2.0)
    assert x[2] == pytest.approx(0.0) and x[5] == 0.0          # sits, does not sink
    assert dynamics.on_ground(x, p)
    w = hover_rotor_speed_radps(p)
    fly(x, np.full(4, w * 1.1), 1.5)
    assert x[2] < -0.5                                         # took off
    # cut the motors: it falls, touches down, and stays down
    fly(x, np.full(4, p.rotor_speed_min_radps), 3.0)
    heights = []
    work = np.empty((5, dynamics.N_STATE))
    for _ in range(500):
        dynamics.rk4_step(x, np.full(4, p.rotor_speed_min_radps), NO_WIND, p, DT, work)
        heights.append(x[2])
    assert max(heights) == pytest.approx(0.0, abs=1e-12)       # no bounce
    assert np.allclose(x[3:6], 0.0) and np.allclose(x[6:8], 0.0)


def test_specific_force_at_hover_is_minus_g_body_z():
    p = DEFAULT_VEHICLE
    x = dynamics.initial_state((0.0, 0.0, -10.0), 1.0, hover_rotor_speed_radps(p))
    f = np.empty(3)
    dynamics.specific_force_body(x, NO_WIND, p, f)
    assert np.allclose(f, (0.0, 0.0, -GRAVITY_MPS2), atol=1e-9)
