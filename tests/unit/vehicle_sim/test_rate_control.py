"""The 500 Hz attitude and rate loop in PX4's units: MC_*_P angle gains, the rate loop's
normalized torque and its scale on this vehicle, PX4's defaults flying well damped."""

import math

import numpy as np
import pytest

from vehicle_sim.autopilot import control
from vehicle_sim.autopilot.core import FlightCore
from vehicle_sim.experiments.scenario import LOG_COLUMNS
from vehicle_sim.params.store import ParamStore
from vehicle_sim.plant.dynamics import rotor_forces
from vehicle_sim.plant.params import DEFAULT_GAINS, DEFAULT_VEHICLE, GRAVITY_MPS2

from . import px4_reference as px4

V = DEFAULT_VEHICLE
HOVER_N = V.mass_kg * GRAVITY_MPS2


def test_one_unit_of_normalized_torque_is_what_px4s_allocation_makes_of_it():
    """The torque of one unit of roll, pitch and yaw torque: PX4's normalized allocation moves
    the rotors' outputs, an output moves a rotor between its speed limits (thrust slope at
    hover), and the plant's rotor forces give the torque back (px4_reference)."""
    roll_nm, yaw_nm = control.torque_scale_nm(V)
    assert px4.torque_per_unit_nm(V) == pytest.approx([roll_nm, roll_nm, yaw_nm], rel=1e-9)
    mix = px4.normalized_allocation(px4.actuator_effectiveness(V))
    assert np.abs(mix[:, 0]).max() == pytest.approx(1 / math.sqrt(2))   # +-0.707 output
    assert np.abs(mix[:, 2]).max() == pytest.approx(1.0)


def _torques(euler_sp, rates, gains, steps=1):
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.THR] = HOVER_N
    ctrl[control.PHI_D], ctrl[control.THETA_D], ctrl[control.PSI_D] = euler_sp
    w = np.empty(4)
    for _ in range(steps):
        control.attitude_control(np.zeros(3), np.array(rates, float), gains, V, ctrl, 0.002, w)
    u = rotor_forces(w, V)
    return np.array([u[1] * V.arm_length_m, u[2] * V.arm_length_m, u[3]]), ctrl


def test_rate_p_gains_are_normalized_torque_per_rad_s_per_axis_and_k_scales_them():
    """MC_ROLL_P 6.5: 0.02 rad of roll error asks 0.13 rad/s; MC_ROLLRATE_P x MC_ROLLRATE_K
    normalized torque per rad/s of it; pitch and yaw have their own gains."""
    g = DEFAULT_GAINS._replace(rate_i_roll=0.0, rate_i_pitch=0.0, rate_i_yaw=0.0,
                               rate_d_roll=0.0, rate_d_pitch=0.0)
    roll_nm, yaw_nm = control.torque_scale_nm(V)
    tau, _ = _torques((0.02, 0.0, 0.0), (0.0, 0.0, 0.0), g)
    assert tau[0] == pytest.approx(0.15 * 6.5 * 0.02 * roll_nm, rel=1e-6)
    assert tau[1] == pytest.approx(0.0, abs=1e-9) and tau[2] == pytest.approx(0.0, abs=1e-9)
    tau, _ = _torques((0.0, 0.0, 0.0), (0.0, 0.1, 0.05),
                      g._replace(rate_p_pitch=0.3, rate_k_yaw=2.0))
    assert tau[1] == pytest.approx(-0.3 * 0.1 * roll_nm, rel=1e-6)
    assert tau[2] == pytest.approx(-2.0 * 0.2 * 0.05 * yaw_nm, rel=1e-6)
    tau, _ = _torques((0.02, 0.0, 0.0), (0.0, 0.0, 0.0), g._replace(rate_k_roll=0.5))
    assert tau[0] == pytest.approx(0.5 * 0.15 * 6.5 * 0.02 * roll_nm, rel=1e-6)


def test_rate_integral_is_normalized_torque_held_within_px4s_limit():
    """The integral adds K I e dt per step (normalized torque), less for large errors by PX4's
    factor 1 - (e / 400 deg/s)^2, and stops at +-0.3."""
    g = DEFAULT_GAINS._replace(rate_d_roll=0.0)
    _, ctrl = _torques((0.0, 0.0, 0.0), (-0.5, 0.0, 0.0), g, steps=10)
    i_factor = 1.0 - (0.5 / math.radians(400.0)) ** 2
    assert ctrl[control.I_RATE] == pytest.approx(10 * i_factor * 0.2 * 0.5 * 0.002, rel=1e-9)
    _, ctrl = _torques((0.0, 0.0, 0.0), (-2.0, 0.0, 0.0), g._replace(rate_i_roll=50.0),
                       steps=200)
    assert ctrl[control.I_RATE] == pytest.approx(control.RATE_INT_LIM)


def test_each_step_adds_its_integral_after_its_torque_as_px4s_rate_control():
    """RateControl::update: the torque is K (P e + I_int - D w_dot) with the integral of the
    steps before, and only then does the integral take this step's K I e dt (scaled by
    i_factor): from rest the first step's torque has no I part, the second has the first's."""
    g = DEFAULT_GAINS._replace(rate_d_roll=0.0, rate_d_pitch=0.0, rate_i_roll=0.4,
                               rate_i_pitch=0.3, rate_i_yaw=0.25, rate_k_roll=1.2,
                               rate_k_pitch=0.9, rate_k_yaw=1.3)
    ref = px4.RateControl(p=(g.rate_p_roll, g.rate_p_pitch, g.rate_p_yaw),
                          i=(g.rate_i_roll, g.rate_i_pitch, g.rate_i_yaw), d=(0.0, 0.0, 0.0),
                          k=(g.rate_k_roll, g.rate_k_pitch, g.rate_k_yaw))
    scale = px4.torque_per_unit_nm(V)
    rates = np.array([-0.8, 0.6, -0.5])                   # the setpoint is level and still
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.THR] = HOVER_N
    w = np.empty(4)
    for _ in range(3):
        control.attitude_control(np.zeros(3), rates, g, V, ctrl, 0.002, w)
        u = rotor_forces(w, V)
        tau = np.array([u[1] * V.arm_length_m, u[2] * V.arm_length_m, u[3]])
        expected = ref.update(rates, np.zeros(3), np.zeros(3), 0.002) * scale
        assert tau == pytest.approx(expected, rel=1e-9)
        assert ctrl[control.I_RATE:control.I_RATE + 3] == pytest.approx(ref.integral, rel=1e-12)


def test_rate_limits_cap_the_body_rate_setpoint_as_px4s_attitude_control():
    """MC_ROLLRATE_MAX, MC_PITCHRATE_MAX and MC_YAWRATE_MAX limit the body rate setpoint, after
    the yaw rate is fed forward about the world z axis (AttitudeControl::update). Rolled 0.5,
    nose up 0.6 and turning at 1.4 rad/s on the attitude setpoint, the body rates asked are
    (-0.79, 0.55, 1.01) rad/s, each beyond its limit (0.5, 0.4, 0.9), while the Euler roll and
    pitch rates asked are 0."""
    g = DEFAULT_GAINS._replace(rate_i_roll=0.0, rate_i_pitch=0.0, rate_i_yaw=0.0,
                               rate_d_roll=0.0, rate_d_pitch=0.0, rate_max_radps=0.5,
                               pitch_rate_max_radps=0.4, yaw_rate_max_radps=0.9)
    euler = (0.5, 0.6, 0.3)
    q = px4.from_euler(*euler)
    limits = (g.rate_max_radps, g.pitch_rate_max_radps, g.yaw_rate_max_radps)
    rate_sp = px4.attitude_rate_setpoint(q, q, (g.k_att, g.k_att_pitch, g.k_att_yaw), 1.4, limits)
    assert list(np.abs(rate_sp)) == pytest.approx(limits)
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.THR] = HOVER_N
    ctrl[[control.PHI_D, control.THETA_D, control.PSI_D, control.PSI_RATE_D]] = (*euler, 1.4)
    w = np.empty(4)
    control.attitude_control(np.array(euler), np.zeros(3), g, V, ctrl, 0.002, w)
    u = rotor_forces(w, V)
    kp = np.array([g.rate_k_roll * g.rate_p_roll, g.rate_k_pitch * g.rate_p_pitch,
                   g.rate_k_yaw * g.rate_p_yaw])
    assert np.array([u[1] * V.arm_length_m, u[2] * V.arm_length_m, u[3]]) == pytest.approx(
        kp * rate_sp * px4.torque_per_unit_nm(V), rel=1e-9)


def _roll_step(gains):
    """A 0.3 rad roll step from hover: (time to 63 %, overshoot fraction, last 0.5 s spread)."""
    core = FlightCore((0.0, 0.0, -50.0), 0.0, sensing="ideal", gains=gains, seed=1)
    sd = np.zeros((200, 11))
    sd[:, 2] = -50.0
    log = core.advance(sd, attitude_sp=np.array([0.3, 0.0, 0.0, HOVER_N / math.cos(0.3)]))
    t = log[:, 0] - log[0, 0]
    phi = log[:, LOG_COLUMNS.index("true_phi")]
    tail = phi[t > t[-1] - 0.5]
    return t[np.argmax(phi > 0.63 * 0.3)], phi.max() / 0.3 - 1.0, tail.max() - tail.min()


@pytest.mark.parametrize("roll_p", [6.5, 4.0])     # PX4 v1.16's MC_ROLL_P, and main's
def test_px4_default_gains_fly_well_damped(roll_p):
    """PX4's defaults, as a fresh param store holds them: a roll step is fast, overshoots
    little and settles."""
    store = ParamStore()
    store.set("MC_ROLL_P", roll_p)
    t63, overshoot, spread = _roll_step(store.controller_gains())
    assert t63 < 0.3
    assert overshoot < 0.1
    assert spread < 0.01
