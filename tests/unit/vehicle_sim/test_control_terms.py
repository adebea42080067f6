"""Every term of the controllers (vehicle_sim/autopilot/control.py), each checked on its own.

Each test sets the inputs a term acts on to non-zero values (tilted attitudes, a yaw that is
not north, velocities and accelerations on every axis) and compares the controller's output
with the value worked out here from the paper's equations (section VI.A/B), from the
physics (the thrust vector, the Euler-angle kinematics) or, for the 500 Hz attitude and rate
loop, from PX4's formulas (``px4_reference``), not from the controller's code.
``benchmarks/bench_mutation.py`` deletes the terms one at a time and checks that a test here,
in test_control.py or in test_rate_control.py fails for each.
"""

import math

import numpy as np
import pytest

from vehicle_sim.autopilot import control
from vehicle_sim.plant.dynamics import rotor_forces
from vehicle_sim.plant.params import DEFAULT_GAINS, DEFAULT_VEHICLE, GRAVITY_MPS2

from . import px4_reference as px4

HOME = np.array([math.radians(53.1467), math.radians(8.1811), 10.0])
G = DEFAULT_GAINS
VP = DEFAULT_VEHICLE
M_KG = VP.mass_kg
W_N = M_KG * GRAVITY_MPS2
DT_S = 0.01
# the paper's controller with no integration and no limit in the way of the term under test
OPEN = G._replace(k_ih=0.0, k_il=0.0, k_ih_z=0.0, k_il_z=0.0, alpha_max_rad=1.5,
                  thr_min_n=0.0, thr_max_n=1000.0, e_z_err_m=100.0)
GEO_REL = 1e-4      # d and e_z come through latitude/longitude: metres agree to ~1e-5


def paper(pos, sd_pos, vel=(0.0, 0.0, 0.0), acc=(0.0, 0.0, 0.0), sd_vel=(0.0, 0.0, 0.0),
          sd_acc=(0.0, 0.0, 0.0), euler=(0.0, 0.0, 0.0), sd_yaw=None, gains=OPEN, ctrl=None):
    ctrl = np.zeros(control.N_CTRL) if ctrl is None else ctrl
    yaw = euler[2] if sd_yaw is None else sd_yaw
    sd = np.array([*sd_pos, *sd_vel, *sd_acc, yaw, 0.0], float)
    control.paper_trajectory_control(np.array(pos, float), np.array(vel, float),
                                 np.array(acc, float), np.array(euler, float), sd, HOME, gains,
                                 VP, ctrl, DT_S)
    return ctrl


def body_forward_right(north: float, east: float, psi: float) -> tuple[float, float]:
    """A horizontal NED vector seen from a vehicle with yaw ``psi``: (forward, right)."""
    return (math.cos(psi) * north + math.sin(psi) * east,
            -math.sin(psi) * north + math.cos(psi) * east)


# ------------------------------------------------------------------ the paper's controller

def test_paper_integrals_take_d_x_d_y_from_the_bearing_and_k_ih_k_il_from_the_motion():
    """I_x, I_y, I_z of VI.A after one 100 Hz step: d = 5 m toward bearing atan2(4, 3) splits
    into d_x = 3 m north, d_y = 4 m east; moving away north (k_ih), toward the target east
    (k_il), sinking while 2 m too low (k_ih_z)."""
    g = OPEN._replace(k_ih=0.05, k_il=0.01, k_ih_z=3.0, k_il_z=0.8, i_xy_limit_rad=1.0,
                      i_z_limit_n=10.0)
    c = paper(pos=(0.0, 0.0, -8.0), sd_pos=(3.0, 4.0, -10.0), vel=(-1.0, 2.0, 0.5), gains=g)
    assert c[control.I_XYZ] == pytest.approx(0.05 * 3.0 * DT_S, rel=GEO_REL)
    assert c[control.I_XYZ + 1] == pytest.approx(0.01 * 4.0 * DT_S, rel=GEO_REL)
    assert c[control.I_XYZ + 2] == pytest.approx(3.0 * 2.0 * DT_S, rel=GEO_REL)


def test_paper_integrals_are_limited_on_every_axis():
    g = OPEN._replace(k_ih=1.0, k_il=1.0, k_ih_z=1.0, k_il_z=1.0, i_xy_limit_rad=0.1,
                      i_z_limit_n=2.0)
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.I_XYZ:control.I_XYZ + 3] = (0.099, -0.099, 1.99)
    # target 50 m north, 50 m west and 20 m up: every integral grows by far more than the room
    paper(pos=(0.0, 0.0, -10.0), sd_pos=(50.0, -50.0, -30.0), gains=g, ctrl=ctrl)
    assert list(ctrl[control.I_XYZ:control.I_XYZ + 3]) == [0.1, -0.1, 2.0]


def test_paper_position_term_acts_along_the_bearing_seen_from_the_yaw():
    """phi^PI, theta^PI = k_p d (sin, cos)(psi_c - omega): the target's right and forward
    distance from a vehicle facing 0.5 rad; forward is nose down, right is right side down."""
    g = OPEN._replace(k_p_xy=0.05)
    psi = 0.5
    c = paper(pos=(0.0, 0.0, -10.0), sd_pos=(3.0, 4.0, -10.0), euler=(0.0, 0.0, psi), gains=g)
    fwd, right = body_forward_right(3.0, 4.0, psi)
    assert c[control.THETA_D] == pytest.approx(-0.05 * fwd, rel=GEO_REL)
    assert c[control.PHI_D] == pytest.approx(0.05 * right, rel=GEO_REL)


def test_paper_integral_parts_are_rotated_by_the_yaw_and_i_z_adds_thrust():
    """sin/cos(psi_c) I_x -/+ cos/sin(psi_c) I_y: the integrals (north, east) seen from the
    vehicle; I_z (N) adds to the hover thrust. The vehicle is on its target (d = 0, e_z = 0)."""
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.I_XYZ:control.I_XYZ + 3] = (0.05, -0.03, 1.5)
    psi = 0.6
    paper(pos=(1.0, 2.0, -10.0), sd_pos=(1.0, 2.0, -10.0), euler=(0.0, 0.0, psi), ctrl=ctrl)
    fwd, right = body_forward_right(0.05, -0.03, psi)
    assert ctrl[control.THETA_D] == pytest.approx(-fwd, abs=1e-12)
    assert ctrl[control.PHI_D] == pytest.approx(right, abs=1e-12)
    assert ctrl[control.THR] == pytest.approx(W_N + 1.5, abs=1e-9)


def test_paper_altitude_term_k_p_z_e_z():
    c = paper(pos=(0.0, 0.0, -8.0), sd_pos=(0.0, 0.0, -10.0), gains=OPEN._replace(k_p_z=4.0))
    assert c[control.THR] == pytest.approx(W_N + 4.0 * 2.0, rel=1e-6)


def test_paper_velocity_and_acceleration_damping_on_every_axis_rotated_by_the_yaw():
    """VI.B: VD = k_v (v_d - v_c), AD = k_a (a_d - a_c) per axis (z up for the thrust), the
    horizontal parts seen from the vehicle's yaw; desired and current values all non-zero."""
    g = OPEN._replace(k_v=0.1, k_a=0.05, k_v_z=2.0, k_a_z=0.5)
    psi = 0.6
    vel, sd_vel = (0.4, -0.7, 0.3), (1.0, 0.5, -0.8)
    acc, sd_acc = (0.2, -0.3, 0.5), (0.6, 0.1, -0.4)
    c = paper(pos=(0.0, 0.0, -10.0), sd_pos=(0.0, 0.0, -10.0), vel=vel, acc=acc,
              sd_vel=sd_vel, sd_acc=sd_acc, euler=(0.0, 0.0, psi), gains=g)
    north = 0.1 * (sd_vel[0] - vel[0]) + 0.05 * (sd_acc[0] - acc[0])
    east = 0.1 * (sd_vel[1] - vel[1]) + 0.05 * (sd_acc[1] - acc[1])
    fwd, right = body_forward_right(north, east, psi)
    assert c[control.THETA_D] == pytest.approx(-fwd, abs=1e-12)
    assert c[control.PHI_D] == pytest.approx(right, abs=1e-12)
    climb_d, climb_c = -sd_vel[2], -vel[2]
    climb_acc_d, climb_acc_c = -sd_acc[2], -acc[2]
    assert c[control.THR] == pytest.approx(
        W_N + 2.0 * (climb_d - climb_c) + 0.5 * (climb_acc_d - climb_acc_c), abs=1e-9)


def test_paper_thrust_tilt_compensation_with_roll_and_pitch():
    """thr^new = thr / (cos phi_c cos theta_c), with the vehicle rolled and pitched."""
    level = paper(pos=(0.0, 0.0, -10.0), sd_pos=(0.0, 0.0, -10.0))
    tilted = paper(pos=(0.0, 0.0, -10.0), sd_pos=(0.0, 0.0, -10.0), euler=(0.3, -0.2, 0.4))
    assert level[control.THR] == pytest.approx(W_N, rel=1e-12)
    assert tilted[control.THR] == pytest.approx(W_N / (math.cos(0.3) * math.cos(-0.2)), rel=1e-12)


def test_paper_tilt_compensation_is_at_most_five_times():
    """Near 90 degrees of tilt 1/(cos phi cos theta) has no bound: the controller takes at most
    1/0.2 (cos(1.3) cos(0.9) = 0.166 here)."""
    c = paper(pos=(0.0, 0.0, -10.0), sd_pos=(0.0, 0.0, -10.0), euler=(1.3, 0.9, 0.0))
    assert math.cos(1.3) * math.cos(0.9) < 0.2
    assert c[control.THR] == pytest.approx(W_N / 0.2, rel=1e-12)


def test_paper_thrust_is_limited_at_both_ends():
    g = G._replace(thr_min_n=3.0, thr_max_n=20.0)
    too_high = paper(pos=(0.0, 0.0, -60.0), sd_pos=(0.0, 0.0, -10.0), gains=g)
    too_low = paper(pos=(0.0, 0.0, 40.0), sd_pos=(0.0, 0.0, -10.0), gains=g)
    assert too_high[control.THR] == 3.0
    assert too_low[control.THR] == 20.0


def test_paper_tilt_limit_keeps_the_direction_of_a_diagonal_demand():
    g = OPEN._replace(alpha_max_rad=0.3, k_p_xy=0.1)
    c = paper(pos=(0.0, 0.0, -10.0), sd_pos=(30.0, -40.0, -10.0), gains=g)
    fwd, right = body_forward_right(30.0, -40.0, 0.0)
    assert c[control.ALPHA] == pytest.approx(0.1 * 50.0, rel=GEO_REL)       # before the limit
    assert math.hypot(c[control.PHI_D], c[control.THETA_D]) == pytest.approx(0.3, rel=1e-9)
    assert math.atan2(c[control.PHI_D], -c[control.THETA_D]) == pytest.approx(math.atan2(right,
                                                                                         fwd),
                                                                      rel=GEO_REL)


@pytest.mark.parametrize("e_z_err_m", [1.0, 2.0])
def test_paper_z_loss_scales_roll_and_pitch(e_z_err_m):
    """3 m too low: z_loss = 1 / (e_z - (e_z^err - 1)) on both angles."""
    g = OPEN._replace(k_p_xy=0.05, e_z_err_m=e_z_err_m)
    level = paper(pos=(0.0, 0.0, -10.0), sd_pos=(3.0, 4.0, -10.0), gains=g)
    low = paper(pos=(0.0, 0.0, -7.0), sd_pos=(3.0, 4.0, -10.0), gains=g)
    z_loss = 1.0 / (3.0 - (e_z_err_m - 1.0))
    assert low[control.Z_LOSS] == pytest.approx(z_loss, rel=GEO_REL)
    assert low[control.PHI_D] == pytest.approx(level[control.PHI_D] * z_loss, rel=GEO_REL)
    assert low[control.THETA_D] == pytest.approx(level[control.THETA_D] * z_loss, rel=GEO_REL)


def test_paper_yaw_setpoint_is_the_trajectory_yaw():
    c = paper(pos=(0.0, 0.0, -10.0), sd_pos=(0.0, 0.0, -10.0), euler=(0.0, 0.0, 0.3),
              sd_yaw=1.2)
    assert c[control.PSI_D] == 1.2
    assert c[control.PSI_RATE_D] == 0.0


# ------------------------------------------------------------------ the feedforward controller

FF = G._replace(ff_k_i_xy=0.0, ff_k_i_z=0.0, alpha_max_rad=1.0, thr_min_n=0.0,
                thr_max_n=1000.0, e_z_err_m=100.0)
NO_DRAG = VP._replace(c_d1=0.0, c_d2=0.0, c_d3=0.0)


def feedforward(pos=(0.0, 0.0, -10.0), vel=(0.0, 0.0, 0.0), sd_pos=(0.0, 0.0, -10.0),
                sd_vel=(0.0, 0.0, 0.0), sd_acc=(0.0, 0.0, 0.0), euler=(0.0, 0.0, 0.0),
                sd_yaw=0.0, sd_yaw_rate=0.0, gains=FF, vp=VP, ctrl=None):
    ctrl = np.zeros(control.N_CTRL) if ctrl is None else ctrl
    sd = np.array([*sd_pos, *sd_vel, *sd_acc, sd_yaw, sd_yaw_rate], float)
    control.feedforward_trajectory_control(np.array(pos, float), np.array(vel, float), np.zeros(3),
                                       np.array(euler, float), sd, HOME, gains, vp, ctrl, DT_S)
    return ctrl


def body_z_ned(phi: float, theta: float, psi: float) -> np.ndarray:
    """R e3 of the ZYX Euler angles: the body's down axis in NED."""
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))
    rz = np.array([[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]])
    return rz @ ry @ rx @ np.array([0.0, 0.0, 1.0])


def thrust_force_ned(c: np.ndarray, psi: float) -> np.ndarray:
    """The force (N, NED) the rotors give at the commanded attitude and thrust."""
    return -c[control.THR] * body_z_ned(c[control.PHI_D], c[control.THETA_D], psi)


def weight_free(a_ned) -> np.ndarray:
    """The thrust force that gives the acceleration ``a_ned`` against gravity: m (a - g)."""
    return M_KG * (np.array(a_ned, float) - np.array([0.0, 0.0, GRAVITY_MPS2]))


def test_ff_thrust_vector_gives_the_desired_acceleration_at_any_yaw():
    a = (1.5, -2.0, -0.5)
    psi = 0.7
    c = feedforward(sd_acc=a, euler=(0.0, 0.0, psi), sd_yaw=0.9)
    assert thrust_force_ned(c, psi) == pytest.approx(weight_free(a), abs=1e-9)
    assert c[control.PSI_D] == 0.9


def test_ff_drag_is_compensated_at_the_desired_velocity():
    v = (4.0, -3.0, 1.0)
    c = feedforward(vel=v, sd_vel=v, euler=(0.0, 0.0, 0.2))
    drag_acc = [cd * vi * abs(vi) / M_KG for cd, vi in zip((VP.c_d1, VP.c_d2, VP.c_d3), v,
                                                           strict=True)]
    assert thrust_force_ned(c, 0.2) == pytest.approx(weight_free(drag_acc), abs=1e-9)


def test_ff_pid_feedback_on_position_velocity_and_integral_per_axis():
    g = FF._replace(ff_k_p_xy=2.0, ff_k_p_z=3.0, ff_k_v_xy=1.5, ff_k_v_z=2.5, ff_k_i_xy=0.7,
                    ff_k_i_z=0.9, ff_i_limit_mps2=2.0)
    pos, sd_pos = (1.0, 2.0, -10.0), (2.0, 1.5, -10.4)
    vel, sd_vel = (0.5, -0.4, 0.2), (0.3, 0.2, -0.1)
    i0 = np.array([0.1, -0.2, 0.05])
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.I_FF:control.I_FF + 3] = i0
    psi = -0.4
    feedforward(pos=pos, vel=vel, sd_pos=sd_pos, sd_vel=sd_vel, euler=(0.0, 0.0, psi),
                gains=g, vp=NO_DRAG, ctrl=ctrl)
    e = np.subtract(sd_pos, pos)
    kp, kv, ki = np.array([2.0, 2.0, 3.0]), np.array([1.5, 1.5, 2.5]), np.array([0.7, 0.7, 0.9])
    i1 = i0 + ki * e * DT_S
    a = kp * e + kv * np.subtract(sd_vel, vel) + i1
    assert ctrl[control.I_FF:control.I_FF + 3] == pytest.approx(i1, abs=1e-12)
    assert thrust_force_ned(ctrl, psi) == pytest.approx(weight_free(a), abs=1e-9)


def test_ff_integral_is_limited():
    g = FF._replace(ff_k_i_xy=1.0, ff_k_i_z=1.0, ff_i_limit_mps2=2.0)
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.I_FF:control.I_FF + 3] = (1.99, -1.99, 1.99)
    feedforward(pos=(0.0, 0.0, -10.0), sd_pos=(10.0, -10.0, 0.0), gains=g, ctrl=ctrl)
    assert list(ctrl[control.I_FF:control.I_FF + 3]) == [2.0, -2.0, 2.0]


def test_ff_never_asks_to_be_pulled_down():
    """A desired acceleration of more than g downward: the rotors cannot pull, so the vehicle
    stays level with a tenth of its weight instead of turning over."""
    c = feedforward(sd_acc=(0.0, 0.0, 15.0))
    assert c[control.THR] == pytest.approx(0.1 * W_N, rel=1e-12)
    assert c[control.PHI_D] == 0.0 and c[control.THETA_D] == 0.0


def test_ff_altitude_first_when_the_tilt_is_cut():
    """A horizontal demand beyond alpha_max: the tilt is cut to alpha_max in the demand's
    direction and the thrust keeps the weight carried (vertical thrust = m g), no climb."""
    g = FF._replace(alpha_max_rad=math.radians(30.0))
    psi = 0.3
    c = feedforward(sd_acc=(20.0, 10.0, 0.0), euler=(0.0, 0.0, psi), gains=g)
    f = thrust_force_ned(c, psi)
    assert c[control.ALPHA] > g.alpha_max_rad
    assert math.hypot(c[control.PHI_D], c[control.THETA_D]) == pytest.approx(g.alpha_max_rad,
                                                                             rel=1e-9)
    assert -f[2] == pytest.approx(W_N, rel=1e-9)
    # the limit scales (phi, theta) together: the force turns by 0.03 rad from the demand
    assert math.atan2(f[1], f[0]) == pytest.approx(math.atan2(10.0, 20.0), abs=0.05)


def test_ff_altitude_first_thrust_is_at_most_five_times_the_weight():
    """At alpha_max = 83 degrees, cos(83) = 0.12: holding the weight would take 8 m g; the cap
    takes 1/0.2."""
    g = FF._replace(alpha_max_rad=math.radians(83.0))
    c = feedforward(sd_acc=(200.0, 0.0, 0.0), gains=g)
    assert c[control.THR] == pytest.approx(W_N / 0.2, rel=1e-9)


def test_ff_thrust_is_limited_at_both_ends():
    g = FF._replace(thr_min_n=3.0, thr_max_n=20.0)
    assert feedforward(sd_acc=(0.0, 0.0, 15.0), gains=g)[control.THR] == 3.0      # 0.1 m g below
    assert feedforward(sd_acc=(0.0, 0.0, -30.0), gains=g)[control.THR] == 20.0


def test_ff_z_loss_scales_roll_and_pitch():
    a = (2.0, 1.5, 0.0)
    full = feedforward(pos=(0.0, 0.0, -7.0), sd_acc=a, euler=(0.0, 0.0, 0.5))
    low = feedforward(pos=(0.0, 0.0, -7.0), sd_acc=a, euler=(0.0, 0.0, 0.5),
                      gains=FF._replace(e_z_err_m=1.0))
    assert low[control.Z_LOSS] == pytest.approx(1.0 / 3.0)
    assert full[control.PHI_D] != 0.0 and full[control.THETA_D] != 0.0
    assert low[control.PHI_D] == pytest.approx(full[control.PHI_D] / 3.0, rel=1e-12)
    assert low[control.THETA_D] == pytest.approx(full[control.THETA_D] / 3.0, rel=1e-12)


# ------------------------------------------------------------------ 500 Hz attitude and rates
# The expected values come from PX4's formulas (px4_reference: AttitudeControl.cpp,
# rate_control.cpp, MulticopterRateControl.cpp, the AlphaFilter D input and the normalized
# allocation with the plant's rotor forces), never from control.py. Every gain and limit differs
# from the others, so a term that takes another axis's gain is seen.

ATT = G._replace(k_att=7.0, k_att_pitch=5.0, k_att_yaw=2.5,
                 rate_p_roll=0.15, rate_i_roll=0.3, rate_d_roll=0.004, rate_k_roll=1.2,
                 rate_p_pitch=0.11, rate_i_pitch=0.25, rate_d_pitch=0.002, rate_k_pitch=0.8,
                 rate_p_yaw=0.22, rate_i_yaw=0.15, rate_k_yaw=1.5,
                 rate_max_radps=3.5, pitch_rate_max_radps=3.0, yaw_rate_max_radps=1.5)
P_ONLY = ATT._replace(rate_i_roll=0.0, rate_i_pitch=0.0, rate_i_yaw=0.0, rate_d_roll=0.0,
                      rate_d_pitch=0.0)
DT_ATT_S = 0.002
TORQUE_PER_UNIT_NM = px4.torque_per_unit_nm(VP)
LEVEL_STILL = (0.0, 0.0, 0.0, 0.0)


def attitude_steps(steps, gains=ATT, ctrl=None):
    """500 Hz steps, each (euler, rates, setpoint (phi_d, theta_d, psi_d, psi_rate_d)): the
    torques (N m about x, y, z) the rotors give after each step, the last thrust (N), ctrl."""
    ctrl = np.zeros(control.N_CTRL) if ctrl is None else ctrl
    torques, w = [], np.empty(4)
    for euler, rates, setpoint in steps:
        ctrl[[control.PHI_D, control.THETA_D, control.PSI_D, control.PSI_RATE_D]] = setpoint
        ctrl[control.THR] = W_N
        control.attitude_control(np.array(euler, float), np.array(rates, float), gains, VP, ctrl,
                             DT_ATT_S, w)
        u1, u2, u3, u4 = rotor_forces(w, VP)
        torques.append(np.array([u2 * VP.arm_length_m, u3 * VP.arm_length_m, u4]))
    return torques, u1, ctrl


def px4_rate_control(gains) -> px4.RateControl:
    return px4.RateControl(p=(gains.rate_p_roll, gains.rate_p_pitch, gains.rate_p_yaw),
                           i=(gains.rate_i_roll, gains.rate_i_pitch, gains.rate_i_yaw),
                           d=(gains.rate_d_roll, gains.rate_d_pitch, 0.0),
                           k=(gains.rate_k_roll, gains.rate_k_pitch, gains.rate_k_yaw))


def rate_limits(gains) -> tuple[float, float, float]:
    return gains.rate_max_radps, gains.pitch_rate_max_radps, gains.yaw_rate_max_radps


def euler_rates_to_body(euler, euler_rates) -> np.ndarray:
    """(p, q, r) of ZYX Euler-angle rates (the standard kinematic matrix)."""
    phi, theta = euler[0], euler[1]
    w = np.array([[1.0, 0.0, -math.sin(theta)],
                  [0.0, math.cos(phi), math.sin(phi) * math.cos(theta)],
                  [0.0, -math.sin(phi), math.cos(phi) * math.cos(theta)]])
    return w @ np.array(euler_rates, float)


def test_attitude_p_per_axis_is_px4s_attitude_control_near_level():
    """MC_ROLL_P, MC_PITCH_P, MC_YAW_P: for small errors from a level attitude (yaw 0.7 rad)
    the rate setpoint is PX4's quaternion law with the yaw weight MC_YAW_WEIGHT 0.4 and the yaw
    gain divided by it, i.e. MC_*_P times each axis's error (vehicle-sim has no yaw weight:
    its Euler-angle P agrees to first order)."""
    euler, sp = (0.0, 0.0, 0.7), (0.001, -0.0015, 0.702, 0.0)
    rate_sp = px4.attitude_rate_setpoint(px4.from_euler(*euler), px4.from_euler(*sp[:3]),
                                         (P_ONLY.k_att, P_ONLY.k_att_pitch, P_ONLY.k_att_yaw),
                                         0.0, rate_limits(P_ONLY))
    (tau,), _, _ = attitude_steps([(euler, (0.0, 0.0, 0.0), sp)], gains=P_ONLY)
    assert tau == pytest.approx(px4_rate_control(P_ONLY).gain_p * rate_sp * TORQUE_PER_UNIT_NM,
                                rel=1e-2)


def test_attitude_and_rate_loop_tilted_and_turning():
    """Angle errors times MC_*_P -> Euler-rate commands (the yaw rate fed forward) -> body rates
    at the current roll and pitch -> PX4's rate loop, all axes at once. The first step from rest
    has no I part (the integral is of the steps before) and no D part (no previous rate); the
    integral then holds K I e dt."""
    euler, rates = (0.2, -0.15, 0.4), (0.05, -0.02, 0.03)
    sp = (0.25, -0.1, 0.6, 0.1)
    (tau,), thrust, ctrl = attitude_steps([(euler, rates, sp)])
    rate_sp = euler_rates_to_body(euler, (7.0 * 0.05, 5.0 * 0.05, 2.5 * 0.2 + 0.1))
    ref = px4_rate_control(ATT)
    expected = ref.update(rates, rate_sp, np.zeros(3), DT_ATT_S) * TORQUE_PER_UNIT_NM
    assert tau == pytest.approx(expected, rel=1e-9)
    assert ctrl[control.I_RATE:control.I_RATE + 3] == pytest.approx(ref.integral, rel=1e-12)
    assert thrust == pytest.approx(W_N, rel=1e-9)


def test_attitude_yaw_rate_is_fed_forward_about_the_world_z_axis():
    """On its attitude setpoint and turning: the yaw rate setpoint is about the world z axis, so
    tilted it is q^-1 dcm_z times the rate in body axes (PX4: q.inversed().dcm_z())."""
    euler = (0.3, -0.4, 1.0)
    rate_sp = px4.attitude_rate_setpoint(px4.from_euler(*euler), px4.from_euler(*euler),
                                         (P_ONLY.k_att, P_ONLY.k_att_pitch, P_ONLY.k_att_yaw),
                                         0.8, rate_limits(P_ONLY))
    assert np.all(np.abs(rate_sp) > 0.2)
    (tau,), _, _ = attitude_steps([(euler, (0.0, 0.0, 0.0), (*euler, 0.8))], gains=P_ONLY)
    assert tau == pytest.approx(px4_rate_control(P_ONLY).gain_p * rate_sp * TORQUE_PER_UNIT_NM,
                                rel=1e-9)


def test_attitude_yaw_error_is_wrapped():
    """From -3.0 rad to 3.0 rad is 0.28 rad the short way (negative), not 6 rad."""
    (tau,), _, _ = attitude_steps([((0.0, 0.0, -3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 3.0, 0.0))],
                                  gains=P_ONLY)
    short = 6.0 - 2.0 * math.pi
    assert tau[2] == pytest.approx(1.5 * 0.22 * 2.5 * short * TORQUE_PER_UNIT_NM[2], rel=1e-9)


def test_rate_setpoints_are_limited_per_axis():
    """MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX, each its own: errors of 1 rad ask 7,
    -5 and 2.5 rad/s, the limits give 1.0, -0.8 and 0.5."""
    g = P_ONLY._replace(rate_max_radps=1.0, pitch_rate_max_radps=0.8, yaw_rate_max_radps=0.5)
    (tau,), _, _ = attitude_steps([((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, -1.0, 1.0, 0.0))],
                                  gains=g)
    limited = np.array([1.0, -0.8, 0.5])
    assert tau == pytest.approx(px4_rate_control(g).gain_p * limited * TORQUE_PER_UNIT_NM,
                                rel=1e-9)


def test_rate_p_is_k_times_p_per_axis():
    """MC_*RATE_P times MC_*RATE_K, normalized torque per rad/s of rate error, each axis its own
    gains (the first step: no integral yet, no derivative)."""
    rates = (0.3, -0.2, 0.1)
    (tau,), _, _ = attitude_steps([((0.0, 0.0, 0.0), rates, LEVEL_STILL)])
    expected = np.array([1.2 * 0.15, 0.8 * 0.11, 1.5 * 0.22]) * np.negative(rates)
    assert tau == pytest.approx(expected * TORQUE_PER_UNIT_NM, rel=1e-9)


def test_rate_integral_is_k_times_i_scaled_by_i_factor_and_used_from_the_next_step():
    """MC_*RATE_I times MC_*RATE_K times the error and dt, scaled by PX4's i_factor
    1 - (e / 400 deg/s)^2 (0.87, 0.92 and 0.95 here), each step's torque using the integral of
    the steps before (P and D off: the torque is the integral alone)."""
    g = ATT._replace(rate_p_roll=0.0, rate_p_pitch=0.0, rate_p_yaw=0.0, rate_d_roll=0.0,
                     rate_d_pitch=0.0)
    rates = (-2.5, 2.0, -1.5)
    torques, _, ctrl = attitude_steps([((0.0, 0.0, 0.0), rates, LEVEL_STILL)] * 3, gains=g)
    step = [k * i * (1.0 - (e / math.radians(400.0)) ** 2) * e * DT_ATT_S
            for k, i, e in zip((1.2, 0.8, 1.5), (0.3, 0.25, 0.15), np.negative(rates),
                               strict=True)]
    assert torques[0] == pytest.approx(np.zeros(3), abs=1e-12)
    for n in (1, 2):
        assert torques[n] == pytest.approx(n * np.array(step) * TORQUE_PER_UNIT_NM, rel=1e-9)
    assert ctrl[control.I_RATE:control.I_RATE + 3] == pytest.approx(3 * np.array(step), rel=1e-12)


def test_rate_integral_stops_beyond_400_deg_s():
    """i_factor is at least 0: an error beyond 400 deg/s (6.98 rad/s) leaves the integral as it
    is, it never integrates backwards."""
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.I_RATE:control.I_RATE + 3] = (0.1, -0.1, 0.05)
    attitude_steps([((0.0, 0.0, 0.0), (-8.0, 7.5, -9.0), LEVEL_STILL)], ctrl=ctrl)
    assert list(ctrl[control.I_RATE:control.I_RATE + 3]) == [0.1, -0.1, 0.05]


def test_rate_integrals_are_limited():
    """MC_RR_INT_LIM, MC_PR_INT_LIM, MC_YR_INT_LIM: PX4's default 0.3 normalized torque."""
    g = ATT._replace(rate_i_roll=50.0, rate_i_pitch=50.0, rate_i_yaw=50.0)
    ctrl = np.zeros(control.N_CTRL)
    ctrl[control.I_RATE:control.I_RATE + 3] = (0.29, -0.29, 0.29)
    attitude_steps([((0.0, 0.0, 0.0), (-1.0, 1.0, -1.0), LEVEL_STILL)], gains=g, ctrl=ctrl)
    assert list(ctrl[control.I_RATE:control.I_RATE + 3]) == [px4.RATE_INT_LIM, -px4.RATE_INT_LIM,
                                                     px4.RATE_INT_LIM]


def test_rate_d_term_on_the_low_passed_angular_acceleration_roll_and_pitch():
    """MC_ROLLRATE_D, MC_PITCHRATE_D (times K): -K D w_dot, w_dot the rate's difference quotient
    through PX4's AlphaFilter at IMU_DGYRO_CUTOFF 30 Hz; the first sample has no derivative (no
    kick); yaw has no D. Four steps with P and I on, against PX4's rate loop step by step."""
    seq = [(0.2, -0.1, 0.05), (0.25, -0.2, 0.08), (0.4, -0.05, 0.02), (0.4, -0.05, 0.02)]
    torques, _, ctrl = attitude_steps([((0.0, 0.0, 0.0), r, LEVEL_STILL) for r in seq])
    ref, acc = px4_rate_control(ATT), px4.AngularAcceleration(DT_ATT_S)
    for n, rates in enumerate(seq):
        w_dot = acc.update(rates)
        expected = ref.update(rates, np.zeros(3), w_dot, DT_ATT_S) * TORQUE_PER_UNIT_NM
        assert torques[n] == pytest.approx(expected, rel=1e-9), f"step {n}"
    assert list(px4.AngularAcceleration(DT_ATT_S).update(seq[0])) == [0.0, 0.0, 0.0]
    assert ctrl[control.ANG_ACC:control.ANG_ACC + 2] == pytest.approx(w_dot[:2], rel=1e-12)
    assert abs(w_dot[0]) > 5.0 and abs(w_dot[1]) > 5.0          # the D parts are not small


# ------------------------------------------------------------------ the mixer

T_MIN_N = VP.k_thrust_n_per_rad2s2 * VP.rotor_speed_min_radps ** 2
T_MAX_N = VP.k_thrust_n_per_rad2s2 * VP.rotor_speed_max_radps ** 2


@pytest.mark.parametrize("yaw_nm", [1.0, -1.0])
def test_mixer_gives_up_yaw_first(yaw_nm):
    """More yaw torque than the rotors' range allows: thrust, roll and pitch are kept exactly;
    the yaw share grows until the first rotor reaches its limit."""
    u1, u2, u3 = W_N, 2.0, -1.5
    w = np.empty(4)
    control.mix(u1, u2, u3, yaw_nm, VP, w)
    got = rotor_forces(w, VP)
    assert got[:3] == pytest.approx((u1, u2, u3), rel=1e-9)
    # rotor thrusts without yaw (rotor i carries u1/4, +-u3/2 on 1/3, -+u2/2 on 2/4); the yaw
    # share s is -s on rotors 1, 3 and +s on 2, 4; the largest s keeping all in range:
    t = (u1 / 4 + u3 / 2, u1 / 4 - u2 / 2, u1 / 4 - u3 / 2, u1 / 4 + u2 / 2)
    if yaw_nm > 0:
        s = min(T_MAX_N - t[1], T_MAX_N - t[3], t[0] - T_MIN_N, t[2] - T_MIN_N)
    else:
        s = -min(t[1] - T_MIN_N, t[3] - T_MIN_N, T_MAX_N - t[0], T_MAX_N - t[2])
    assert abs(yaw_nm) > abs(4 * VP.k_moment_m * s)                  # the limit acted
    assert got[3] == pytest.approx(4 * VP.k_moment_m * s, rel=1e-9)


@pytest.mark.parametrize("u1_n, speed_radps", [(100.0, VP.rotor_speed_max_radps),
                                               (0.0, VP.rotor_speed_min_radps)])
def test_mixer_saturates_rotor_speeds(u1_n, speed_radps):
    w = np.empty(4)
    control.mix(u1_n, 0.0, 0.0, 0.0, VP, w)
    assert list(w) == pytest.approx([speed_radps] * 4, rel=1e-12)
