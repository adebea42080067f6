"""PX4's multicopter attitude control, rate control and control allocation, written out here
from PX4's sources as the reference the 500 Hz loop's tests compare vehicle-sim against.

Nothing here imports ``vehicle_sim/autopilot/control.py``: a term deleted there cannot change a
value computed here. The vehicle's side (which rotor moves which way, the thrust of a rotor
speed) comes from the plant alone (``vehicle_sim.plant.dynamics.rotor_forces``).

PX4-Autopilot sources (v1.16):

- ``src/modules/mc_att_control/AttitudeControl/AttitudeControl.cpp``: ``update`` (the reduced
  attitude with the yaw weight, the quaternion error times MC_*_P, the yaw rate fed forward
  about the world z axis, the rate limits MC_*RATE_MAX on the body rates) and
  ``setProportionalGain`` (the yaw gain divided by the yaw weight);
- ``src/lib/rate_control/rate_control.cpp``: ``update`` (P e + integral - D angular
  acceleration, with the integral of the previous steps) and ``updateIntegral`` (i_factor
  1 - (e / 400 deg/s)^2, at least 0, then the limit MC_*R_INT_LIM);
- ``src/modules/mc_rate_control/MulticopterRateControl.cpp``: MC_*RATE_K times P, I and D;
- ``src/modules/sensors/vehicle_angular_velocity/VehicleAngularVelocity.cpp`` and
  ``src/lib/mathlib/math/filter/AlphaFilter.hpp``: the D input, the difference of two rate
  samples over dt, low-passed with alpha = dt / (dt + 1 / (2 pi IMU_DGYRO_CUTOFF)), reset (no
  derivative) on the first sample;
- ``src/lib/control_allocation/control_allocation/ControlAllocationPseudoInverse.cpp``: the
  pseudo-inverse of the effectiveness, its roll and pitch columns divided by the larger of
  sqrt(|col|^2 / (n / 2)) over the n actuators the column moves, its yaw column by its
  largest entry.
"""

from __future__ import annotations

import math

import numpy as np

from vehicle_sim.plant.dynamics import rotor_forces
from vehicle_sim.plant.params import GRAVITY_MPS2, VehicleParams

RATE_INT_LIM = 0.3                       # MC_RR_INT_LIM, MC_PR_INT_LIM, MC_YR_INT_LIM defaults
I_FACTOR_RATE_RADPS = math.radians(400.0)
IMU_DGYRO_CUTOFF_HZ = 30.0               # v1.16's default
MC_YAW_WEIGHT = 0.4                      # v1.16's default


# ------------------------------------------------------------------ quaternions (w, x, y, z)

def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a b."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


def qinv(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]]) / float(np.dot(q, q))


def canonical(q: np.ndarray) -> np.ndarray:
    """The one of q and -q with w >= 0."""
    return -q if q[0] < 0.0 else q


def from_euler(phi: float, theta: float, psi: float) -> np.ndarray:
    """The attitude of ZYX Euler angles (body to NED)."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def dcm_z(q: np.ndarray) -> np.ndarray:
    """The third column of the rotation matrix of q: the body z axis in the world frame."""
    w, x, y, z = q
    return np.array([2 * (w * y + x * z), 2 * (y * z - w * x), w * w - x * x - y * y + z * z])


def from_two_vectors(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The shortest rotation taking unit vector ``src`` to unit vector ``dst``."""
    q = np.array([1.0 + float(np.dot(src, dst)), *np.cross(src, dst)])
    return q / np.linalg.norm(q)


def attitude_rate_setpoint(q: np.ndarray, qd: np.ndarray, gains_p: tuple[float, float, float],
                           yawspeed_radps: float, rate_limit_radps: tuple[float, float, float],
                           yaw_weight: float = MC_YAW_WEIGHT) -> np.ndarray:
    """PX4's AttitudeControl::update: body rate setpoint (rad/s) from the attitude q, the
    setpoint qd, MC_ROLL_P / MC_PITCH_P / MC_YAW_P and the yaw rate setpoint (world z)."""
    p = np.array(gains_p, float)
    p[2] /= yaw_weight                                       # setProportionalGain
    qd_red = qmul(from_two_vectors(dcm_z(q), dcm_z(qd)), q)  # tilt first
    dyaw = canonical(qmul(qinv(qd_red), qd))
    w_part = math.cos(yaw_weight * math.acos(min(1.0, max(-1.0, dyaw[0]))))
    z_part = math.sin(yaw_weight * math.asin(min(1.0, max(-1.0, dyaw[3]))))
    qd_w = qmul(qd_red, np.array([w_part, 0.0, 0.0, z_part]))
    eq = 2.0 * canonical(qmul(qinv(q), qd_w))[1:]
    rate_sp = eq * p + dcm_z(qinv(q)) * yawspeed_radps
    lim = np.array(rate_limit_radps, float)
    return np.clip(rate_sp, -lim, lim)


# ------------------------------------------------------------------ rate control

class RateControl:
    """PX4's RateControl with MulticopterRateControl's gains: normalized torque per axis."""

    def __init__(self, p: tuple, i: tuple, d: tuple, k: tuple,
                 int_lim: float = RATE_INT_LIM) -> None:
        k = np.array(k, float)
        self.gain_p, self.gain_i, self.gain_d = k * p, k * i, k * d
        self.int_lim = int_lim
        self.integral = np.zeros(3)

    def update(self, rate: np.ndarray, rate_sp: np.ndarray, angular_accel: np.ndarray,
               dt_s: float) -> np.ndarray:
        err = np.asarray(rate_sp, float) - np.asarray(rate, float)
        torque = self.gain_p * err + self.integral - self.gain_d * angular_accel
        for i in range(3):
            f = max(0.0, 1.0 - (err[i] / I_FACTOR_RATE_RADPS) ** 2)
            self.integral[i] = min(self.int_lim, max(-self.int_lim, self.integral[i]
                                                     + f * self.gain_i[i] * err[i] * dt_s))
        return torque


class AngularAcceleration:
    """The rate controller's D input: the rate's difference quotient through PX4's AlphaFilter
    at IMU_DGYRO_CUTOFF; the first sample resets it (no derivative)."""

    def __init__(self, dt_s: float, cutoff_hz: float = IMU_DGYRO_CUTOFF_HZ) -> None:
        self.dt_s = dt_s
        self.alpha = dt_s / (dt_s + 1.0 / (2.0 * math.pi * cutoff_hz))
        self.prev: np.ndarray | None = None
        self.state = np.zeros(3)

    def update(self, rate: np.ndarray) -> np.ndarray:
        rate = np.asarray(rate, float)
        if self.prev is not None:
            self.state = self.state + self.alpha * ((rate - self.prev) / self.dt_s - self.state)
        self.prev = rate
        return self.state.copy()


# ------------------------------------------------------------------ control allocation

def actuator_effectiveness(vp: VehicleParams) -> np.ndarray:
    """d(roll, pitch, yaw torque N m, thrust N) / d(actuator output of each rotor) at hover, from
    the plant: an output u commands the rotor speed w_min + u (w_max - w_min) (the ESC model)."""
    kf, w_lo, w_hi = vp.k_thrust_n_per_rad2s2, vp.rotor_speed_min_radps, vp.rotor_speed_max_radps
    u_hover = (math.sqrt(vp.mass_kg * GRAVITY_MPS2 / (4.0 * kf)) - w_lo) / (w_hi - w_lo)

    def wrench(u: np.ndarray) -> np.ndarray:
        u1, u2, u3, u4 = rotor_forces(w_lo + u * (w_hi - w_lo), vp)
        return np.array([u2 * vp.arm_length_m, u3 * vp.arm_length_m, u4, u1])

    h = 1e-4                              # the thrust is quadratic in u: central differences
    eff = np.empty((4, 4))                # are exact but for rounding
    for j in range(4):
        du = np.zeros(4)
        du[j] = h
        eff[:, j] = (wrench(u_hover + du) - wrench(u_hover - du)) / (2 * h)
    return eff


def normalized_allocation(eff: np.ndarray) -> np.ndarray:
    """PX4's normalized pseudo-inverse of ``eff`` (columns roll, pitch, yaw, thrust)."""
    mix = np.linalg.pinv(eff)
    scales = []
    for j in (0, 1):
        n = int(np.count_nonzero(np.abs(mix[:, j]) > 1e-3 * np.abs(mix[:, j]).max()))
        scales.append(math.sqrt(float(np.sum(mix[:, j] ** 2)) / (n / 2.0)))
    mix[:, 0:2] /= max(scales)
    mix[:, 2] /= mix[:, 2].max()
    return mix


def torque_per_unit_nm(vp: VehicleParams) -> np.ndarray:
    """Torque (N m about x, y, z) of one unit of PX4's normalized roll, pitch, yaw torque."""
    eff = actuator_effectiveness(vp)
    wrench = eff @ normalized_allocation(eff)
    return np.array([wrench[0, 0], wrench[1, 1], wrench[2, 2]])
