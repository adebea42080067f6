"""Controllers: the paper's 100 Hz trajectory controller (section VI.A/VI.B), a feedforward variant
that goes beyond the paper, and the 500 Hz attitude/rate controller with the motor mixer.

Sign conventions. The simulator uses NED and aerospace angles (roll phi > 0 right side down, pitch
theta > 0 nose up, yaw psi compass). The paper's formulas are implemented exactly as printed; with
compass bearings omega and yaw psi_c they yield angles whose signs are the opposite of NED's for
both roll and pitch (the paper's theta_d > 0 flies forward, i.e. nose down), so
``paper_trajectory_control`` returns ``(-phi_d, -theta_d)``. The altitude error e_z = z_d - z_c is
taken with z up (altitude), as in the paper.

Controller state (``ctrl``, float64, length ``N_CTRL``): 0:3 the integrals I_x, I_y, I_z of VI.A
(rad, rad, N); 3:6 feedforward-mode integrals (m/s^2, NED); 6:9 rate-loop integrals (normalized
torque); 9 phi_d, 10 theta_d (rad, NED convention), 11 thr (N), 12 psi_d (rad), 13 psi_dot_d
(rad/s): the outputs handed to the attitude controller; 14 z_loss; 15 alpha before limiting (rad);
16:18 the roll and pitch rates of the previous 500 Hz step (rad/s), 18:20 their derivative,
low-passed (rad/s^2, the rate loop's D input), 20 1.0 once 16:18 hold a sample.

Desired-state row (``sd``, length 11): position NED (3), velocity NED (3), acceleration NED (3), yaw
(rad), yaw rate (rad/s).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from vehicle_sim.autopilot.geo import bearing_distance_fast, ned_to_geodetic_fast
from vehicle_sim.plant.params import GRAVITY_MPS2, ControllerGains, VehicleParams

N_CTRL = 21
I_XYZ, I_FF, I_RATE, PHI_D, THETA_D, THR, PSI_D, PSI_RATE_D, Z_LOSS, ALPHA = (
    0, 3, 6, 9, 10, 11, 12, 13, 14, 15)
LAST_RATE, ANG_ACC, D_VALID = 16, 18, 20
N_SD = 11
DGYRO_CUTOFF_HZ = 30.0     # low-pass of the rate derivative (PX4's IMU_DGYRO_CUTOFF default)
RATE_INT_LIM = 0.3         # rate integrator limit, normalized torque (PX4's MC_RR_INT_LIM,
#                            MC_PR_INT_LIM, MC_YR_INT_LIM defaults)
RATE_I_ERR_RADPS = math.radians(400.0)  # rate error at which PX4 stops integrating


@njit(cache=True)
def wrap_pi(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


@njit(cache=True)
def limit_tilt(phi: float, theta: float, alpha_max: float) -> tuple[float, float, float]:
    """Scale (phi, theta) so that alpha = |(phi, theta)| <= alpha_max, keeping the direction.

    Returns (phi, theta, alpha_before).
    """
    alpha = math.sqrt(phi * phi + theta * theta)
    if alpha > alpha_max and alpha > 0.0:
        s = alpha_max / alpha
        return phi * s, theta * s, alpha
    return phi, theta, alpha


@njit(cache=True)
def z_loss_factor(e_z: float, e_z_err: float) -> float:
    """The paper's z_loss: 1/(e_z - (e_z^err - 1)) when the vehicle is e_z > e_z^err too low."""
    if e_z > e_z_err:
        return 1.0 / (e_z - (e_z_err - 1.0))
    return 1.0


@njit(cache=True)
def asymmetric_integral_rate(d: float, v: float, k_ih: float, k_il: float) -> float:
    """g(t) of VI.A: k_ih * d when moving away from the target (d * v < 0), else k_il * d."""
    if d * v < 0.0:
        return k_ih * d
    return k_il * d


@njit(cache=True)
def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else (hi if v > hi else v)


@njit(cache=True)
def paper_trajectory_control(pos: np.ndarray, vel: np.ndarray, acc: np.ndarray,
                             euler: np.ndarray, sd: np.ndarray, home: np.ndarray,
                             g: ControllerGains, vp: VehicleParams, ctrl: np.ndarray,
                             dt_s: float) -> None:
    """One 100 Hz cycle of the paper's trajectory controller; outputs into ``ctrl``.

    pos/vel/acc: current state S_c (NED m, m/s, m/s^2); euler: (phi_c, theta_c, psi_c) rad;
    home: (lat0 rad, lon0 rad, alt0 m) of the local frame.
    """
    lat_c, lon_c, alt_c = ned_to_geodetic_fast(pos[0], pos[1], pos[2], home[0], home[1], home[2])
    lat_d, lon_d, alt_d = ned_to_geodetic_fast(sd[0], sd[1], sd[2], home[0], home[1], home[2])
    omega, d = bearing_distance_fast(lat_c, lon_c, lat_d, lon_d)
    d_x = math.cos(omega) * d
    d_y = math.sin(omega) * d
    psi_c = euler[2]
    omega_psi = psi_c - omega
    e_z = alt_d - alt_c
    # integral parts with the two gains k_ih / k_il chosen by the movement direction
    climb_c = -vel[2]
    ctrl[I_XYZ] = _clip(ctrl[I_XYZ] + asymmetric_integral_rate(d_x, vel[0], g.k_ih, g.k_il) * dt_s,
                        -g.i_xy_limit_rad, g.i_xy_limit_rad)
    ctrl[I_XYZ + 1] = _clip(
        ctrl[I_XYZ + 1] + asymmetric_integral_rate(d_y, vel[1], g.k_ih, g.k_il) * dt_s,
        -g.i_xy_limit_rad, g.i_xy_limit_rad)
    ctrl[I_XYZ + 2] = _clip(
        ctrl[I_XYZ + 2] + asymmetric_integral_rate(e_z, climb_c, g.k_ih_z, g.k_il_z) * dt_s,
        -g.i_z_limit_n, g.i_z_limit_n)
    i_x, i_y, i_z = ctrl[I_XYZ], ctrl[I_XYZ + 1], ctrl[I_XYZ + 2]
    s_psi, c_psi = math.sin(psi_c), math.cos(psi_c)
    phi_pi = math.sin(omega_psi) * g.k_p_xy * d + s_psi * i_x - c_psi * i_y
    theta_pi = math.cos(omega_psi) * g.k_p_xy * d + c_psi * i_x + s_psi * i_y
    thr_pi = g.k_p_z * e_z + i_z
    # VI.B velocity damping VD and acceleration damping AD
    vd_x, vd_y = g.k_v * (sd[3] - vel[0]), g.k_v * (sd[4] - vel[1])
    ad_x, ad_y = g.k_a * (sd[6] - acc[0]), g.k_a * (sd[7] - acc[1])
    vd_z = g.k_v_z * (-sd[5] - climb_c)
    ad_z = g.k_a_z * (-sd[8] + acc[2])
    phi_d = phi_pi + (s_psi * vd_x - c_psi * vd_y) + (s_psi * ad_x - c_psi * ad_y)
    theta_d = theta_pi + (c_psi * vd_x + s_psi * vd_y) + (c_psi * ad_x + s_psi * ad_y)
    # thrust around the hover operating point m g, tilt-compensated
    thr = vp.mass_kg * GRAVITY_MPS2 + thr_pi + vd_z + ad_z
    thr = thr / max(0.2, math.cos(euler[0]) * math.cos(euler[1]))
    phi_d, theta_d, alpha = limit_tilt(phi_d, theta_d, g.alpha_max_rad)
    thr = _clip(thr, g.thr_min_n, g.thr_max_n)
    zl = z_loss_factor(e_z, g.e_z_err_m)
    phi_d *= zl
    theta_d *= zl
    ctrl[PHI_D] = -phi_d
    ctrl[THETA_D] = -theta_d
    ctrl[THR] = thr
    ctrl[PSI_D] = sd[9]
    ctrl[PSI_RATE_D] = 0.0
    ctrl[Z_LOSS] = zl
    ctrl[ALPHA] = alpha


@njit(cache=True)
def feedforward_trajectory_control(pos: np.ndarray, vel: np.ndarray, acc: np.ndarray,
                                   euler: np.ndarray, sd: np.ndarray, home: np.ndarray,
                                   g: ControllerGains, vp: VehicleParams, ctrl: np.ndarray,
                                   dt_s: float) -> None:
    """Feedforward mode: the desired acceleration of S_d (with the centripetal v^2/r of curves),
    drag compensation at the desired velocity and the yaw rate are fed forward; PID feedback on
    position and velocity in NED; the thrust vector is inverted exactly into (phi_d, theta_d,
    thr) for the current yaw, then the paper's tilt limit, thrust limits and z_loss apply.
    """
    m = vp.mass_kg
    a_cmd = np.empty(3)
    kp = (g.ff_k_p_xy, g.ff_k_p_xy, g.ff_k_p_z)
    kv = (g.ff_k_v_xy, g.ff_k_v_xy, g.ff_k_v_z)
    ki = (g.ff_k_i_xy, g.ff_k_i_xy, g.ff_k_i_z)
    cd = (vp.c_d1, vp.c_d2, vp.c_d3)
    for i in range(3):
        e = sd[i] - pos[i]
        ctrl[I_FF + i] = _clip(ctrl[I_FF + i] + ki[i] * e * dt_s,
                               -g.ff_i_limit_mps2, g.ff_i_limit_mps2)
        drag = cd[i] * sd[3 + i] * abs(sd[3 + i]) / m
        a_cmd[i] = sd[6 + i] + drag + kp[i] * e + kv[i] * (sd[3 + i] - vel[i]) + ctrl[I_FF + i]
    # thrust vector F = m (a - g); body z axis opposite to it
    fn, fe, fd = m * a_cmd[0], m * a_cmd[1], m * (a_cmd[2] - GRAVITY_MPS2)
    if fd > -0.1 * m * GRAVITY_MPS2:
        fd = -0.1 * m * GRAVITY_MPS2          # never ask to be pulled down
    thr = math.sqrt(fn * fn + fe * fe + fd * fd)
    psi = euler[2]
    c, s = math.cos(psi), math.sin(psi)
    zx, zy, zz = -fn / thr, -fe / thr, -fd / thr          # R e3 in NED
    ax = c * zx + s * zy                                  # rotate by -psi
    ay = -s * zx + c * zy
    phi_d = math.asin(_clip(-ay, -1.0, 1.0))
    theta_d = math.atan2(ax, zz)
    phi_d, theta_d, alpha = limit_tilt(phi_d, theta_d, g.alpha_max_rad)
    if alpha > g.alpha_max_rad:
        # the tilt was cut: keep the vertical component of the thrust (altitude first), so a
        # large horizontal demand can never turn into a climb
        thr = min(thr, -fd / max(0.2, math.cos(phi_d) * math.cos(theta_d)))
    thr = _clip(thr, g.thr_min_n, g.thr_max_n)
    # the paper's e_z = z_d - z_c with z up (altitude): positive when the vehicle is too low
    e_z = pos[2] - sd[2]
    zl = z_loss_factor(e_z, g.e_z_err_m)
    ctrl[PHI_D] = phi_d * zl
    ctrl[THETA_D] = theta_d * zl
    ctrl[THR] = thr
    ctrl[PSI_D] = sd[9]
    ctrl[PSI_RATE_D] = sd[10]
    ctrl[Z_LOSS] = zl
    ctrl[ALPHA] = alpha


@njit(cache=True)
def torque_scale_nm(vp: VehicleParams) -> tuple[float, float]:
    """(roll/pitch, yaw) torque in N m of one unit of PX4's normalized torque on this vehicle.

    PX4's rate controller outputs a normalized torque that its control allocation turns into
    actuator outputs through the pseudo-inverse of the effectiveness matrix, normalized so that
    the roll and pitch columns have the scale sqrt(|col|^2 / (n/2)) over the n rotors that act
    and the yaw column's largest entry is 1 (ControlAllocationPseudoInverse.cpp,
    updateControlAllocationMatrixScale): for this "+" quadrocopter one unit of roll or pitch
    moves its two rotors by -+1/sqrt(2) of an actuator output, one unit of yaw all four by -+1.
    An actuator output u (0..1) commands the rotor speed linearly between the motor limits,
    w = w_min + u (w_max - w_min), as PX4 SITL's ESC model (SIM_GZ_EC_MIN/MAX) and an ESC do,
    so about hover (w_h, all rotors carrying m g) u changes a rotor's thrust by
    dT/du = 2 k w_h (w_max - w_min). Roll/pitch: sqrt(2) l dT/du; yaw: 4 k_m dT/du.
    """
    kf = vp.k_thrust_n_per_rad2s2
    w_hover = math.sqrt(vp.mass_kg * GRAVITY_MPS2 / (4.0 * kf))
    dthrust_du = 2.0 * kf * w_hover * (vp.rotor_speed_max_radps - vp.rotor_speed_min_radps)
    return math.sqrt(2.0) * vp.arm_length_m * dthrust_du, 4.0 * vp.k_moment_m * dthrust_du


@njit(cache=True)
def _i_factor(err_radps: float) -> float:
    """PX4's integrator scaling: less integration for large rate errors (RateControl.cpp)."""
    r = err_radps / RATE_I_ERR_RADPS
    return max(0.0, 1.0 - r * r)


@njit(cache=True)
def attitude_control(euler: np.ndarray, rates: np.ndarray, g: ControllerGains,
                     vp: VehicleParams, ctrl: np.ndarray, dt_s: float,
                     w_cmd: np.ndarray) -> None:
    """500 Hz attitude (P on angles -> Euler-rate commands -> body rates, each within its
    MC_*RATE_MAX) and rate control, then the "+" mixer from (u1, u2, u3, u4) to rotor speed
    commands (rad/s) with saturation.

    The rate loop is PX4's (RateControl.cpp): per axis K (P e + I_int - D dw/dt) in normalized
    torque, the integral I_int = sum of K I e dt (scaled down for large errors) of the steps
    before this one, kept within +-RATE_INT_LIM, D (MC_ROLLRATE_D, MC_PITCHRATE_D) on the
    measured angular acceleration, i.e. the derivative of the rate low-passed at
    ``DGYRO_CUTOFF_HZ``, so a setpoint step gives no derivative kick; ``torque_scale_nm`` turns
    it into N m.
    """
    phi, theta, psi = euler[0], euler[1], euler[2]
    dphi_c = g.k_att * (ctrl[PHI_D] - phi)
    dtheta_c = g.k_att_pitch * (ctrl[THETA_D] - theta)
    dpsi_c = g.k_att_yaw * wrap_pi(ctrl[PSI_D] - psi) + ctrl[PSI_RATE_D]
    cph, sph = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    # body rates; MC_*RATE_MAX limit them, the yaw rate fed forward included
    # (AttitudeControl::update)
    p_c = _clip(dphi_c - sth * dpsi_c, -g.rate_max_radps, g.rate_max_radps)
    q_c = _clip(cph * dtheta_c + sph * cth * dpsi_c, -g.pitch_rate_max_radps,
                g.pitch_rate_max_radps)
    r_c = _clip(-sph * dtheta_c + cph * cth * dpsi_c, -g.yaw_rate_max_radps,
                g.yaw_rate_max_radps)
    ep, eq, er = p_c - rates[0], q_c - rates[1], r_c - rates[2]
    kp = (g.rate_k_roll * g.rate_p_roll, g.rate_k_pitch * g.rate_p_pitch,
          g.rate_k_yaw * g.rate_p_yaw)
    ki = (g.rate_k_roll * g.rate_i_roll, g.rate_k_pitch * g.rate_i_pitch,
          g.rate_k_yaw * g.rate_i_yaw)
    if ctrl[D_VALID] != 0.0:
        a_lp = dt_s / (dt_s + 1.0 / (2.0 * math.pi * DGYRO_CUTOFF_HZ))
        for i in range(2):
            raw = (rates[i] - ctrl[LAST_RATE + i]) / dt_s
            ctrl[ANG_ACC + i] += a_lp * (raw - ctrl[ANG_ACC + i])
    ctrl[LAST_RATE] = rates[0]
    ctrl[LAST_RATE + 1] = rates[1]
    ctrl[D_VALID] = 1.0
    u_roll = kp[0] * ep + ctrl[I_RATE] - g.rate_k_roll * g.rate_d_roll * ctrl[ANG_ACC]
    u_pitch = kp[1] * eq + ctrl[I_RATE + 1] - g.rate_k_pitch * g.rate_d_pitch * ctrl[ANG_ACC + 1]
    u_yaw = kp[2] * er + ctrl[I_RATE + 2]
    # the integral takes this step's error after the torque (RateControl::update)
    errs = (ep, eq, er)
    for i in range(3):
        ctrl[I_RATE + i] = _clip(ctrl[I_RATE + i] + _i_factor(errs[i]) * ki[i] * errs[i] * dt_s,
                                 -RATE_INT_LIM, RATE_INT_LIM)
    s_rp, s_yaw = torque_scale_nm(vp)
    tau_x, tau_y, tau_z = u_roll * s_rp, u_pitch * s_rp, u_yaw * s_yaw
    mix(ctrl[THR], tau_x / vp.arm_length_m, tau_y / vp.arm_length_m, tau_z, vp, w_cmd)


@njit(cache=True)
def mix(u1: float, u2: float, u3: float, u4: float, vp: VehicleParams, w_cmd: np.ndarray) -> None:
    """Invert ``dynamics.rotor_forces`` for the "+" layout; rotor thrusts are saturated to the
    motors' range (yaw is given up first: its share is clipped to what the thrusts allow).
    """
    kf = vp.k_thrust_n_per_rad2s2
    t_min = kf * vp.rotor_speed_min_radps**2
    t_max = kf * vp.rotor_speed_max_radps**2
    base = u1 / 4.0
    yaw = u4 / (4.0 * vp.k_moment_m)
    # roll/pitch first, then as much yaw as fits
    t1 = base + u3 / 2.0
    t3 = base - u3 / 2.0
    t2 = base - u2 / 2.0
    t4 = base + u2 / 2.0
    room_up = min(t_max - t2, t_max - t4, t1 - t_min, t3 - t_min)
    room_dn = min(t2 - t_min, t4 - t_min, t_max - t1, t_max - t3)
    if yaw > 0.0:
        yaw = min(yaw, max(0.0, room_up))
    else:
        yaw = max(yaw, -max(0.0, room_dn))
    t = (t1 - yaw, t2 + yaw, t3 - yaw, t4 + yaw)
    for i in range(4):
        ti = _clip(t[i], t_min, t_max)
        w_cmd[i] = math.sqrt(ti / kf)
