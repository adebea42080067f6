"""Sensors, all driven by seeded noise: 500 Hz gyroscope, accelerometer, magnetometer and
barometer sampled inside the compiled loop, and the 5 Hz GPS whose fixes reach the estimator
``gps_latency_s`` late (the paper's t_p = t_g + t_c, 500 ms by default).

Noise is never drawn inside compiled code: the scheduler draws it from a seeded
``numpy.random.Generator`` block by block and passes it in, so a seed fixes a whole flight.

IMU sample layout (``imu``, float64, length ``N_IMU``): gyro p, q, r (rad/s, body FRD),
accelerometer (m/s^2, body FRD, specific force), magnetometer (gauss, body FRD), barometric
altitude (m above home).
Sensor state (``sens``, length ``N_SENS``): gyro bias (3), accelerometer bias (3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from vehicle_sim.plant.dynamics import body_rates, specific_force_body, world_to_body
from vehicle_sim.plant.params import SensorParams, VehicleParams

N_IMU = 10
N_SENS = 6
N_IMU_NOISE = 16     # gyro 3, accel 3, mag 3, baro 1, gyro bias walk 3, accel bias walk 3


def initial_sensor_state(sp: SensorParams, rng: np.random.Generator) -> np.ndarray:
    """Turn-on biases drawn from the seeded generator."""
    sens = np.zeros(N_SENS)
    sens[0:3] = rng.normal(0.0, sp.gyro_bias_init_radps, 3)
    sens[3:6] = rng.normal(0.0, sp.accel_bias_init_mps2, 3)
    return sens


@njit(cache=True)
def sample_imu(x: np.ndarray, wind_ned: np.ndarray, vp: VehicleParams, sp: SensorParams,
               sens: np.ndarray, noise: np.ndarray, dt_s: float, imu: np.ndarray,
               scratch: np.ndarray) -> None:
    """One 500 Hz sample of gyro, accelerometer, magnetometer and barometer into ``imu``.

    ``noise`` holds N_IMU_NOISE standard normals; biases random-walk in ``sens``.
    """
    sq = math.sqrt(dt_s)
    for i in range(3):
        sens[i] += sp.gyro_bias_walk_radps_sqrt_s * sq * noise[10 + i]
        sens[3 + i] += sp.accel_bias_walk_mps2_sqrt_s * sq * noise[13 + i]
    body_rates(x, scratch)
    for i in range(3):
        imu[i] = scratch[i] + sens[i] + sp.gyro_noise_radps * noise[i]
    specific_force_body(x, wind_ned, vp, scratch)
    for i in range(3):
        imu[3 + i] = scratch[i] + sens[3 + i] + sp.accel_noise_mps2 * noise[3 + i]
    world_to_body(x, sp.mag_field_n_gauss, sp.mag_field_e_gauss, sp.mag_field_d_gauss,
                  scratch)
    for i in range(3):
        imu[6 + i] = scratch[i] + sp.mag_noise_gauss * noise[6 + i]
    imu[9] = -x[2] + sp.baro_noise_m * noise[9]      # altitude above home (NED origin)


@dataclass
class GpsFix:
    """One GPS fix: when it was measured, when it reaches the estimator, and what it says.

    ``pos_ned_m`` is the fix converted to the local NED frame; ``lat_deg``/``lon_deg``/``alt_m``
    are what the receiver reports (WGS84).
    """

    t_measured_s: float
    t_arrival_s: float
    step_measured: int
    step_arrival: int
    lat_deg: float
    lon_deg: float
    alt_m: float
    pos_ned_m: np.ndarray
    vel_ned_mps: np.ndarray


class GpsReceiver:
    """5 Hz GPS with white position/velocity noise and a fixed latency, delivered in order."""

    def __init__(self, sp: SensorParams, dt_s: float, home: tuple[float, float, float],
                 rng: np.random.Generator) -> None:
        if sp.gps_rate_hz <= 0:
            raise ValueError(f"gps_rate_hz: must be > 0 (got {sp.gps_rate_hz})")
        if sp.gps_latency_s < 0:
            raise ValueError(f"gps_latency_s: must be >= 0 (got {sp.gps_latency_s})")
        self.sp = sp
        self.period_steps = max(1, round(1.0 / (sp.gps_rate_hz * dt_s)))
        self.latency_steps = round(sp.gps_latency_s / dt_s)
        self.dt_s = dt_s
        self.home = home
        self.rng = rng
        self.in_flight: list[GpsFix] = []
        # injected faults (plain data, set by the vehicle process): a receiver that is off
        # measures nothing; a position offset (NED m) is added to every fix it measures
        self.off = False
        self.offset_ned_m = np.zeros(3)

    def next_sample_step(self, step: int) -> int:
        """First step >= ``step`` at which the receiver measures."""
        return -(-step // self.period_steps) * self.period_steps

    def measure(self, step: int, pos_ned_m: np.ndarray, vel_ned_mps: np.ndarray
                ) -> GpsFix | None:
        """Measure the true state now; the fix is queued until its arrival step. A receiver
        that is ``off`` measures nothing (None); the noise is drawn all the same, so a fault
        does not reshuffle the seeded noise of the rest of the flight."""
        from vehicle_sim.autopilot.geo import ned_to_geodetic_fast

        sp = self.sp
        noisy_pos = pos_ned_m + self.rng.normal(0.0, sp.gps_pos_noise_m, 3)
        noisy_vel = vel_ned_mps + self.rng.normal(0.0, sp.gps_vel_noise_mps, 3)
        if self.off:
            return None
        noisy_pos = noisy_pos + self.offset_ned_m
        lat0, lon0, alt0 = self.home
        lat, lon, alt = ned_to_geodetic_fast(noisy_pos[0], noisy_pos[1], noisy_pos[2],
                                             math.radians(lat0), math.radians(lon0), alt0)
        fix = GpsFix(step * self.dt_s, (step + self.latency_steps) * self.dt_s, step,
                     step + self.latency_steps, math.degrees(lat), math.degrees(lon), alt,
                     noisy_pos, noisy_vel)
        self.in_flight.append(fix)
        return fix

    def next_arrival_step(self) -> int | None:
        return self.in_flight[0].step_arrival if self.in_flight else None

    def pop_arrived(self, step: int) -> list[GpsFix]:
        """Fixes whose arrival step has come, oldest first."""
        out = []
        while self.in_flight and self.in_flight[0].step_arrival <= step:
            out.append(self.in_flight.pop(0))
        return out
