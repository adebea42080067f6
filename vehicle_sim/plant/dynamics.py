"""Quadrocopter rigid-body model of the paper's eq. (1) (rotation) and eq. (2) (translation).

State vector ``x`` (float64, length ``N_STATE``), NED world frame, Euler angles ZYX:

====== ======================================== ======
index  quantity                                  unit
====== ======================================== ======
0:3    position north, east, down                m
3:6    velocity NED                              m/s
6:9    roll phi, pitch theta, yaw psi            rad
9:12   Euler rates phi_dot, theta_dot, psi_dot   rad/s
12:16  rotor speeds w1..w4 (front, right, back,  rad/s
       left; 1 and 3 spin clockwise from above)
====== ======================================== ======

Inputs: rotor speed commands (rad/s) and the wind (NED m/s). Eq. (1) is written in Euler rates, as
the paper does; its cross-coupling terms are those of Euler's rigid-body equations (the printed
subscripts of the roll and pitch lines are transposed: roll has (I_yy - I_zz) psi_dot theta_dot,
pitch (I_zz - I_xx) phi_dot psi_dot) plus the rotor gyroscopic term I_z^rot * Omega_z.
Eq. (2) uses the ZYX rotation's thrust direction (the printed y line has the sin/cos of psi
swapped) with quadratic drag on the air-relative velocity. The printed -(w x v) terms of eq. (2)
belong to a body-frame derivation and vanish in the inertial frame; ``coriolis_terms = 1`` adds
them as printed for researchers who want the paper's equations literally.

The motors are first-order lags of the rotor speed (different time constants up and down) with
saturation. Ground contact is a unilateral constraint: the vehicle cannot go below
``ground_down_m``; while its thrust is below its weight it rests there level, without bouncing.
Integration is classical RK4 at the simulator's 500 Hz step (error measured in
``tests/unit/vehicle_sim/test_dynamics.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from vehicle_sim.plant.params import GRAVITY_MPS2, VehicleParams

N_STATE = 16
POS, VEL, ATT, RATE, ROTOR = 0, 3, 6, 9, 12


def initial_state(
    pos_ned_m: tuple[float, float, float], yaw_rad: float, rotor_speed_radps: float
) -> np.ndarray:
    """A state at rest at a position and yaw, with all rotors at one speed."""
    x = np.zeros(N_STATE)
    x[POS:POS + 3] = pos_ned_m
    x[ATT + 2] = yaw_rad
    x[ROTOR:ROTOR + 4] = rotor_speed_radps
    return x


@njit(cache=True)
def rotor_forces(w: np.ndarray, p: VehicleParams) -> tuple[float, float, float, float]:
    """Rotor speeds -> (u1 thrust N, u2 roll force N, u3 pitch force N, u4 yaw torque N m)."""
    t1 = p.k_thrust_n_per_rad2s2 * w[0] * w[0]
    t2 = p.k_thrust_n_per_rad2s2 * w[1] * w[1]
    t3 = p.k_thrust_n_per_rad2s2 * w[2] * w[2]
    t4 = p.k_thrust_n_per_rad2s2 * w[3] * w[3]
    u1 = t1 + t2 + t3 + t4
    u2 = t4 - t2                      # left up, right down: roll right (+phi)
    u3 = t1 - t3                      # front up: pitch up (+theta)
    u4 = p.k_moment_m * (t2 + t4 - t1 - t3)   # reaction torques of the clockwise rotors 1, 3
    return u1, u2, u3, u4


@njit(cache=True)
def derivatives(x: np.ndarray, w_cmd: np.ndarray, wind_ned: np.ndarray, p: VehicleParams,
                dx: np.ndarray) -> None:
    """Time derivative of the state (written into ``dx``) for given rotor commands and wind."""
    phi, theta, psi = x[6], x[7], x[8]
    dphi, dtheta, dpsi = x[9], x[10], x[11]
    u1, u2, u3, u4 = rotor_forces(x[12:16], p)
    omega_z = x[12] - x[13] + x[14] - x[15]        # net rotor angular rate (gyroscopic term)
    l = p.arm_length_m
    ixx, iyy, izz, irot = p.i_xx_kgm2, p.i_yy_kgm2, p.i_zz_kgm2, p.i_rot_kgm2
    # eq. (1): rotation
    ddphi = (l * (u2 - p.c_d4 * dphi * abs(dphi)) + (iyy - izz) * dtheta * dpsi
             - dtheta * irot * omega_z) / ixx
    ddtheta = (l * (u3 - p.c_d5 * dtheta * abs(dtheta)) + (izz - ixx) * dpsi * dphi
               + dphi * irot * omega_z) / iyy
    ddpsi = (u4 - p.c_d5 * dpsi * abs(dpsi) + (ixx - iyy) * dphi * dtheta) / izz
    # eq. (2): translation, thrust along -z_body
    cph, sph = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cps, sps = math.cos(psi), math.sin(psi)
    m = p.mass_kg
    vn, ve, vd = x[3], x[4], x[5]
    rn, re, rd = vn - wind_ned[0], ve - wind_ned[1], vd - wind_ned[2]
    an = (-u1 * (cph * sth * cps + sph * sps) - p.c_d1 * rn * abs(rn)) / m
    ae = (-u1 * (cph * sth * sps - sph * cps) - p.c_d2 * re * abs(re)) / m
    ad = (-u1 * (cph * cth) - p.c_d3 * rd * abs(rd)) / m + GRAVITY_MPS2
    if p.coriolis_terms != 0.0:
        # as printed in eq. (2), with the paper's z up: w x v of body rates and velocities
        wx, wy, wz = dphi, dtheta, dpsi
        vx, vy, vz = vn, ve, -vd
        an -= p.coriolis_terms * (wy * vz - wz * vy) / m
        ae -= p.coriolis_terms * (wz * vx - wx * vz) / m
        ad += p.coriolis_terms * (wx * vy - wy * vx) / m
    dx[0], dx[1], dx[2] = vn, ve, vd
    dx[3], dx[4], dx[5] = an, ae, ad
    dx[6], dx[7], dx[8] = dphi, dtheta, dpsi
    dx[9], dx[10], dx[11] = ddphi, ddtheta, ddpsi
    for i in range(4):
        err = w_cmd[i] - x[12 + i]
        tau = p.motor_tau_up_s if err > 0.0 else p.motor_tau_down_s
        dx[12 + i] = err / tau


@njit(cache=True)
def clamp_rotor_commands(w_cmd: np.ndarray, p: VehicleParams) -> None:
    """Saturate rotor speed commands to the motor's range, in place."""
    for i in range(4):
        w = w_cmd[i]
        if not (w >= p.rotor_speed_min_radps):      # also catches NaN
            w = p.rotor_speed_min_radps
        elif w > p.rotor_speed_max_radps:
            w = p.rotor_speed_max_radps
        w_cmd[i] = w


@njit(cache=True)
def rk4_step(x: np.ndarray, w_cmd: np.ndarray, wind_ned: np.ndarray, p: VehicleParams,
             dt_s: float, work: np.ndarray) -> None:
    """Advance the state by ``dt_s`` in place (classical RK4), then apply ground contact.

    ``work`` is scratch space of shape (5, N_STATE).
    """
    k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
    derivatives(x, w_cmd, wind_ned, p, k1)
    for i in range(N_STATE):
        xt[i] = x[i] + 0.5 * dt_s * k1[i]
    derivatives(xt, w_cmd, wind_ned, p, k2)
    for i in range(N_STATE):
        xt[i] = x[i] + 0.5 * dt_s * k2[i]
    derivatives(xt, w_cmd, wind_ned, p, k3)
    for i in range(N_STATE):
        xt[i] = x[i] + dt_s * k3[i]
    derivatives(xt, w_cmd, wind_ned, p, k4)
    for i in range(N_STATE):
        x[i] += dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    ground_contact(x, p)


@njit(cache=True)
def on_ground(x: np.ndarray, p: VehicleParams) -> bool:
    """True when the vehicle rests on the ground (at ground level, thrust below weight)."""
    if x[2] < p.ground_down_m - 1e-6:
        return False
    u1 = 0.0
    for i in range(4):
        u1 += p.k_thrust_n_per_rad2s2 * x[12 + i] * x[12 + i]
    return u1 * math.cos(x[6]) * math.cos(x[7]) <= p.mass_kg * GRAVITY_MPS2


@njit(cache=True)
def ground_contact(x: np.ndarray, p: VehicleParams) -> None:
    """Unilateral ground constraint with zero restitution and static friction."""
    if x[2] >= p.ground_down_m:
        x[2] = p.ground_down_m
        if x[5] > 0.0:
            x[5] = 0.0
        if on_ground(x, p):
            # resting on the landing gear: level, no sliding, no spinning
            x[3] = 0.0
            x[4] = 0.0
            x[5] = 0.0
            x[6] = 0.0
            x[7] = 0.0
            x[9] = 0.0
            x[10] = 0.0
            x[11] = 0.0


@njit(cache=True)
def specific_force_body(x: np.ndarray, wind_ned: np.ndarray, p: VehicleParams,
                        out: np.ndarray) -> None:
    """What an ideal accelerometer measures (m/s^2, body FRD): non-gravitational force / mass."""
    phi, theta, psi = x[6], x[7], x[8]
    cph, sph = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cps, sps = math.cos(psi), math.sin(psi)
    if on_ground(x, p):
        # the ground carries the weight: specific force is -g along the world down axis
        fn, fe, fd = 0.0, 0.0, -GRAVITY_MPS2
    else:
        m = p.mass_kg
        rn, re, rd = x[3] - wind_ned[0], x[4] - wind_ned[1], x[5] - wind_ned[2]
        u1 = rotor_forces(x[12:16], p)[0]
        fn = (-u1 * (cph * sth * cps + sph * sps) - p.c_d1 * rn * abs(rn)) / m
        fe = (-u1 * (cph * sth * sps - sph * cps) - p.c_d2 * re * abs(re)) / m
        fd = (-u1 * (cph * cth) - p.c_d3 * rd * abs(rd)) / m
    world_to_body(x, fn, fe, fd, out)


@njit(cache=True)
def body_rates(x: np.ndarray, out: np.ndarray) -> None:
    """Euler rates -> body angular rates p, q, r (rad/s, FRD) as a gyroscope measures them."""
    phi, theta = x[6], x[7]
    cph, sph = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    out[0] = x[9] - sth * x[11]
    out[1] = cph * x[10] + sph * cth * x[11]
    out[2] = -sph * x[10] + cph * cth * x[11]


@njit(cache=True)
def world_to_body(x: np.ndarray, vn: float, ve: float, vd: float, out: np.ndarray) -> None:
    """Rotate a NED vector into the body frame (FRD) of state ``x``: out = R^T v."""
    cph, sph = math.cos(x[6]), math.sin(x[6])
    cth, sth = math.cos(x[7]), math.sin(x[7])
    cps, sps = math.cos(x[8]), math.sin(x[8])
    out[0] = cth * cps * vn + cth * sps * ve - sth * vd
    out[1] = ((sph * sth * cps - cph * sps) * vn + (sph * sth * sps + cph * cps) * ve
              + sph * cth * vd)
    out[2] = ((cph * sth * cps + sph * sps) * vn + (cph * sth * sps - sph * cps) * ve
              + cph * cth * vd)
