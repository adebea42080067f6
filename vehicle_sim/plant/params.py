"""Vehicle, sensor, estimator, controller and environment parameters: every number in one place.

The paper gives neither the vehicle's parameters nor its gains. The vehicle is a quadrocopter of
the paper's class modelled on the 3DR Iris as PX4's Gazebo SITL describes it (1.5 kg, rotors
0.255 m from the centre, motor constant 5.84e-6 N/(rad/s)^2, moment constant 0.06 m, 1100 rad/s
maximum rotor speed, motor time constants 12.5 ms up / 25 ms down), flown in the paper's "+"
configuration so that eq. (1)'s ``l * u2`` is the roll torque. Drag coefficients are those of a
0.04 m^2 frontal area with C_D ~ 1 (c = rho C_D A / 2). The gains were tuned on the headless
simulator against the figures in issue 2 (README, "How the numbers were chosen").

All parameter sets are ``typing.NamedTuple`` so that numba-compiled loops read them by name.
Units are SI and in the names; angles in radians; frames: NED (north, east, down) for the world,
FRD (forward, right, down) for the body.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from flightplan.physics import GRAVITY_MPS2  # noqa: F401  (one g for both sides)

CONTROLLER_MODES = ("paper", "feedforward")
SENSING_MODES = ("ideal", "full", "shadow")


class VehicleParams(NamedTuple):
    """Rigid body, rotors and drag of eq. (1)-(2)."""

    mass_kg: float = 1.5
    arm_length_m: float = 0.255            # l
    i_xx_kgm2: float = 0.029125
    i_yy_kgm2: float = 0.029125
    i_zz_kgm2: float = 0.055225
    i_rot_kgm2: float = 2.7e-5             # I_z^rot of one rotor (5 g, 0.256 m propeller)
    k_thrust_n_per_rad2s2: float = 5.84e-6  # T_i = k w_i^2
    k_moment_m: float = 0.06               # Q_i = k_moment * T_i
    rotor_speed_min_radps: float = 100.0
    rotor_speed_max_radps: float = 1100.0
    motor_tau_up_s: float = 0.0125
    motor_tau_down_s: float = 0.025
    c_d1: float = 0.03                     # N/(m/s)^2, north (x_g)
    c_d2: float = 0.03                     # N/(m/s)^2, east (y_g)
    c_d3: float = 0.05                     # N/(m/s)^2, down (z_g)
    c_d4: float = 2.0e-3                   # N s^2 (roll rate drag, times l)
    c_d5: float = 2.0e-3                   # N s^2 (pitch rate drag, times l; yaw uses it too)
    coriolis_terms: float = 0.0            # 1.0 adds eq. (2)'s printed -(w x v) terms
    ground_down_m: float = 0.0             # ground level in NED (home altitude)


class WindParams(NamedTuple):
    """Steady wind plus first-order Gauss-Markov gusts (NED, m/s)."""

    steady_n_mps: float = 0.0
    steady_e_mps: float = 0.0
    steady_d_mps: float = 0.0
    gust_sigma_mps: float = 0.0
    gust_tau_s: float = 2.0


class SensorParams(NamedTuple):
    """Noise densities are per sample at the stated rates (white noise sigma)."""

    gyro_noise_radps: float = 0.003
    gyro_bias_init_radps: float = 0.002
    gyro_bias_walk_radps_sqrt_s: float = 1.0e-4
    accel_noise_mps2: float = 0.03
    accel_bias_init_mps2: float = 0.03
    accel_bias_walk_mps2_sqrt_s: float = 3.0e-4
    mag_noise_gauss: float = 0.002
    mag_field_n_gauss: float = 0.19        # Oldenburg-like field, NED
    mag_field_e_gauss: float = 0.006
    mag_field_d_gauss: float = 0.46
    baro_noise_m: float = 0.1
    gps_rate_hz: float = 5.0
    gps_latency_s: float = 0.5             # t_p = t_g + t_c
    gps_pos_noise_m: float = 0.5           # horizontal and vertical sigma
    gps_vel_noise_mps: float = 0.1


class EstimatorParams(NamedTuple):
    """Attitude complementary filter and the delayed-GPS Kalman filter of section V."""

    att_k_acc: float = 0.2                 # rad/s per unit tilt error
    att_k_mag: float = 0.3
    att_k_bias: float = 0.1                # gyro bias learning gain (x att_k_acc: 0.02 /s^2,
    #                                        the bias loop damped at 0.7)
    acc_noise_psd: float = 0.05            # (m/s^2)^2/Hz process noise for the KF
    acc_bias_walk_psd: float = 1.0e-4
    gps_pos_sigma_m: float = 0.5
    gps_vel_sigma_mps: float = 0.1
    baro_sigma_m: float = 0.15
    baro_lp_tau_s: float = 0.05
    delay_compensation: float = 1.0        # 0.0 = naive filter that ignores t_p
    out_tau_pos_s: float = 0.08            # output predictor: position time constant
    out_tau_vel_s: float = 0.08            # output predictor: velocity time constant
    gps_pos_gate_sd: float = 5.0           # GPS position innovation gate, SD (EKF2_GPS_P_GATE)
    gps_vel_gate_sd: float = 5.0           # GPS velocity innovation gate, SD (EKF2_GPS_V_GATE)
    noaid_timeout_s: float = 5.0           # dead reckoning without aiding this long: the
    #                                        horizontal position is invalid (EKF2_NOAID_TOUT)
    att_k_drag: float = 0.05               # rad/s per unit error: in flight without GPS, the
    #                                        tilt kept to the airframe's drag model (weakly)
    rest_gyro_tau_s: float = 10.0          # at rest the gyro bias is its mean reading over
    #                                        the rest so far, then over this time constant


class ControllerGains(NamedTuple):
    """Trajectory controller (100 Hz, section VI) and attitude controller (500 Hz) gains.

    Angles produced by the position controller are radians; thrust terms are newtons.
    """

    # VI.A position control. The horizontal gains (k_p_xy, k_ih, k_il, i_xy_limit_rad, k_v, k_a)
    # were searched (Nelder-Mead, ideal sensing) so that section VII's findings hold over the
    # flight with margin (the jump ramp's error >= 2.2x the continuous ramps', the error falling
    # by >= 3 % per step as t_alter grows 2..12 s, theta_d smooth for x^3/cos and stepping for
    # x/x^2, the circle worse than the line) while the cos ramp's mean error is near Table 1's
    # 0.32 m: tests/unit/vehicle_sim/test_reproduce.py, benchmarks/bench_paper.py
    k_p_xy: float = 0.198                  # rad/m
    k_p_z: float = 4.0                     # N/m
    k_ih: float = 0.033                    # rad/(m s), moving away from the target
    k_il: float = 0.003                    # rad/(m s), approaching it
    k_ih_z: float = 3.0                    # N/(m s)
    k_il_z: float = 0.8                    # N/(m s)
    i_xy_limit_rad: float = 0.16
    i_z_limit_n: float = 5.0
    # VI.B velocity and acceleration damping
    k_v: float = 0.144                     # rad/(m/s)
    k_a: float = 0.124                     # rad/(m/s^2)
    k_v_z: float = 5.0                     # N/(m/s)
    k_a_z: float = 0.5                     # N/(m/s^2)
    alpha_max_rad: float = math.radians(45.0)
    thr_min_n: float = 2.0
    thr_max_n: float = 26.0
    e_z_err_m: float = 1.0                 # z_loss threshold e_z^err
    # feedforward mode (beyond the paper)
    ff_k_p_xy: float = 4.0                 # 1/s^2
    ff_k_v_xy: float = 4.5                 # 1/s
    ff_k_i_xy: float = 1.5                 # 1/s^3
    ff_k_p_z: float = 3.0
    ff_k_v_z: float = 4.0
    ff_k_i_z: float = 1.0
    ff_i_limit_mps2: float = 2.0
    # attitude and rate control (500 Hz), in PX4's units and with PX4's defaults (v1.16;
    # mc_att_control_params, mc_rate_control_params): the angle gains MC_*_P map an angle error
    # (rad) to a rate command (rad/s); the rate loop's output is PX4's normalized torque, which
    # ``control.torque_scale_nm`` turns into N m the way PX4's control allocation does
    k_att: float = 6.5                     # 1/s, MC_ROLL_P
    k_att_pitch: float = 6.5               # 1/s, MC_PITCH_P
    k_att_yaw: float = 2.8                 # 1/s, MC_YAW_P
    rate_p_roll: float = 0.15              # normalized torque per rad/s, MC_ROLLRATE_P
    rate_i_roll: float = 0.2               # per rad, MC_ROLLRATE_I
    rate_d_roll: float = 0.003             # per rad/s^2, MC_ROLLRATE_D
    rate_k_roll: float = 1.0               # MC_ROLLRATE_K, scales P, I and D
    rate_p_pitch: float = 0.15             # MC_PITCHRATE_P
    rate_i_pitch: float = 0.2              # MC_PITCHRATE_I
    rate_d_pitch: float = 0.003            # MC_PITCHRATE_D
    rate_k_pitch: float = 1.0              # MC_PITCHRATE_K
    rate_p_yaw: float = 0.2                # MC_YAWRATE_P
    rate_i_yaw: float = 0.1                # MC_YAWRATE_I
    rate_k_yaw: float = 1.0                # MC_YAWRATE_K
    rate_max_radps: float = math.radians(220.0)        # MC_ROLLRATE_MAX
    pitch_rate_max_radps: float = math.radians(220.0)  # MC_PITCHRATE_MAX
    yaw_rate_max_radps: float = math.radians(200.0)    # MC_YAWRATE_MAX

DEFAULT_VEHICLE = VehicleParams()
DEFAULT_SENSORS = SensorParams()
DEFAULT_ESTIMATOR = EstimatorParams()
DEFAULT_GAINS = ControllerGains()
NO_WIND = WindParams()


def hover_rotor_speed_radps(p: VehicleParams) -> float:
    """Rotor speed at which the four rotors carry the vehicle's weight."""
    return math.sqrt(p.mass_kg * GRAVITY_MPS2 / (4.0 * p.k_thrust_n_per_rad2s2))


def check_finite_params(params: NamedTuple, name: str) -> None:
    """Raise ValueError naming the first non-finite field of a parameter set."""
    for field, value in zip(params._fields, params, strict=True):
        if not math.isfinite(float(value)):
            raise ValueError(f"{name}.{field}: must be finite (got {value!r})")
