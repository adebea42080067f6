"""Deterministic scheduler and headless API: runs physics (500 Hz), sensors (500 Hz IMU, 5 Hz
GPS with latency), the estimator and both control loops (500 Hz attitude, 100 Hz trajectory)
from one seed, in one process, with no network.

The 500 Hz chain runs in compiled blocks between discrete events (a GPS measurement or a GPS fix
arriving); the events, the Kalman update (filterpy) and the noise generation run in Python. All
noise comes from one ``numpy.random.Generator`` seeded by ``Scenario.seed``, drawn in the same
order every run, so a seed fixes a flight bit for bit.

``run_scenario(Scenario(...))`` returns a ``SimResult`` of time series at the controller rate.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from . import control as ctl
from . import dynamics as dyn
from . import estimation as est_mod
from .params import (
    CONTROLLER_MODES,
    DEFAULT_ESTIMATOR,
    DEFAULT_GAINS,
    DEFAULT_SENSORS,
    DEFAULT_VEHICLE,
    GRAVITY_MPS2,
    NO_WIND,
    SENSING_MODES,
    ControllerGains,
    EstimatorParams,
    SensorParams,
    VehicleParams,
    WindParams,
    check_finite_params,
    hover_rotor_speed_radps,
)
from .sensors import N_IMU, N_IMU_NOISE, GpsReceiver, initial_sensor_state, sample_imu
from .trajectory import DesiredState, Trajectory

PHYSICS_RATE_HZ = 500
CONTROL_DIVIDER = 5            # 100 Hz trajectory controller
N_NOISE = N_IMU_NOISE + 3      # + wind gust
DEFAULT_HOME = (53.1467, 8.1811, 10.0)   # WGS84 deg, deg, m (Oldenburg, the paper's OFFIS)

# log columns (one row per 100 Hz controller cycle, taken at the cycle's start)
LOG_COLUMNS = (
    "t_s",
    "true_n", "true_e", "true_d", "true_vn", "true_ve", "true_vd",
    "true_phi", "true_theta", "true_psi",
    "est_n", "est_e", "est_d", "est_vn", "est_ve", "est_vd",
    "est_phi", "est_theta", "est_psi",
    "phi_d", "theta_d", "thr", "psi_d", "z_loss",
    "wind_n", "wind_e", "wind_d",
)
N_LOG = len(LOG_COLUMNS)
MODE_PAPER, MODE_FEEDFORWARD = 0, 1


@dataclass
class Scenario:
    """One headless flight: the trajectory S_d(t) plus everything that flies it.

    The trajectory starts after ``t_pre_s`` of hovering at its start point and the run ends
    ``t_post_s`` after it. ``sensing="ideal"`` feeds the controllers the true state (as the
    paper's simulations); ``"full"`` puts the estimator with noisy, delayed GPS in the loop;
    ``"shadow"`` runs the full sensors and estimator alongside while the controllers still see
    the true state, so two filters can be judged on exactly the same flight.
    """

    trajectory: Trajectory
    controller: str = "paper"
    sensing: str = "full"
    vehicle: VehicleParams = DEFAULT_VEHICLE
    gains: ControllerGains = DEFAULT_GAINS
    sensors: SensorParams = DEFAULT_SENSORS
    estimator: EstimatorParams = DEFAULT_ESTIMATOR
    wind: WindParams = NO_WIND
    seed: int = 0
    home: tuple[float, float, float] = DEFAULT_HOME
    t_pre_s: float = 3.0
    t_post_s: float = 5.0

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        if not isinstance(self.trajectory, Trajectory):
            raise ValueError("trajectory: must be a vehicle_sim.trajectory.Trajectory")
        if self.controller not in CONTROLLER_MODES:
            raise ValueError(f"controller: unknown mode {self.controller!r}; expected one of "
                             f"{', '.join(CONTROLLER_MODES)}")
        if self.sensing not in SENSING_MODES:
            raise ValueError(f"sensing: unknown mode {self.sensing!r}; expected one of "
                             f"{', '.join(SENSING_MODES)}")
        if not isinstance(self.seed, int | np.integer) or isinstance(self.seed, bool):
            raise ValueError(f"seed: must be an integer (got {self.seed!r})")
        for name in ("t_pre_s", "t_post_s"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0:
                raise ValueError(f"{name}: must be finite and >= 0 (got {v!r})")
        lat, lon, alt = self.home
        if not (math.isfinite(lat) and -90 <= lat <= 90):
            raise ValueError(f"home: latitude must be in [-90, 90] (got {lat!r})")
        if not (math.isfinite(lon) and -180 <= lon <= 180):
            raise ValueError(f"home: longitude must be in [-180, 180] (got {lon!r})")
        if not math.isfinite(alt):
            raise ValueError(f"home: altitude must be finite (got {alt!r})")
        for name in ("vehicle", "gains", "sensors", "estimator", "wind"):
            check_finite_params(getattr(self, name), name)
        if self.vehicle.mass_kg <= 0:
            raise ValueError(f"vehicle.mass_kg: must be > 0 (got {self.vehicle.mass_kg})")
        if self.gains.alpha_max_rad <= 0 or self.gains.alpha_max_rad >= math.pi / 2:
            raise ValueError("gains.alpha_max_rad: must be in (0, pi/2)")
        if self.gains.thr_min_n >= self.gains.thr_max_n:
            raise ValueError("gains.thr_min_n: must be below gains.thr_max_n")


@dataclass
class SimResult:
    """Time series of one run at the 100 Hz controller rate, plus the desired state S_d.

    ``t_s`` is simulated time from the start of the run; the trajectory starts at
    ``t_traj0_s``. Arrays are (N,) or (N, 3); frames NED, angles rad (roll/pitch NED sign).
    """

    scenario: Scenario
    log: np.ndarray
    sd: DesiredState
    t_traj0_s: float
    wall_time_s: float
    gps_fixes_fused: int
    extra: dict = field(default_factory=dict)

    def col(self, name: str) -> np.ndarray:
        return self.log[:, LOG_COLUMNS.index(name)]

    @property
    def t_s(self) -> np.ndarray:
        return self.col("t_s")

    @property
    def true_pos(self) -> np.ndarray:
        return self.log[:, 1:4]

    @property
    def true_vel(self) -> np.ndarray:
        return self.log[:, 4:7]

    @property
    def true_euler(self) -> np.ndarray:
        return self.log[:, 7:10]

    @property
    def est_pos(self) -> np.ndarray:
        return self.log[:, 10:13]

    @property
    def est_vel(self) -> np.ndarray:
        return self.log[:, 13:16]

    @property
    def est_euler(self) -> np.ndarray:
        return self.log[:, 16:19]

    @property
    def theta_d(self) -> np.ndarray:
        return self.col("theta_d")

    @property
    def phi_d(self) -> np.ndarray:
        return self.col("phi_d")

    @property
    def thr(self) -> np.ndarray:
        return self.col("thr")

    @property
    def simulated_s(self) -> float:
        return float(self.t_s[-1] + 1.0 / (PHYSICS_RATE_HZ / CONTROL_DIVIDER))

    @property
    def real_time_factor(self) -> float:
        return self.simulated_s / max(self.wall_time_s, 1e-9)

    def during_trajectory(self, settle_s: float | None = None) -> np.ndarray:
        """Boolean mask of the samples from the start of S_d to ``settle_s`` after its end
        (default: to the end of the run, i.e. ``t_post_s``): the whole flight, including the
        arrival at the end point."""
        t = self.t_s - self.t_traj0_s
        if settle_s is None:
            settle_s = self.scenario.t_post_s
        return (t >= 0.0) & (t <= self.scenario.trajectory.duration_s + settle_s)

    def position_error(self) -> np.ndarray:
        """|true position - desired position| (m), 3D."""
        return np.linalg.norm(self.true_pos - self.sd.pos_ned, axis=1)

    def speed_error(self) -> np.ndarray:
        return np.linalg.norm(self.true_vel - self.sd.vel_ned, axis=1)

    def estimation_error(self) -> np.ndarray:
        return np.linalg.norm(self.est_pos - self.true_pos, axis=1)


@njit(cache=True)
def _run_block(step0: int, step1: int, mode: int, ideal: bool, run_est: bool, dt_s: float,
               x: np.ndarray, w_cmd: np.ndarray, gust: np.ndarray, sens: np.ndarray,
               est: np.ndarray, buf: np.ndarray, ctrl: np.ndarray, sd: np.ndarray,
               log: np.ndarray, noise: np.ndarray, home: np.ndarray,
               vp: VehicleParams, sp: SensorParams, ep: EstimatorParams,
               g: ControllerGains, wp: WindParams) -> None:
    """Advance from ``step0`` to ``step1`` (500 Hz steps). State arrays are updated in place."""
    work = np.empty((5, dyn.N_STATE))
    dx = np.empty(dyn.N_STATE)
    imu = np.empty(N_IMU)
    scratch = np.empty(3)
    rmat = np.empty((3, 3))
    wind = np.empty(3)
    pos = np.empty(3)
    vel = np.empty(3)
    acc = np.empty(3)
    euler = np.empty(3)
    rates = np.empty(3)
    ctrl_dt = dt_s * CONTROL_DIVIDER
    a_gust = math.exp(-dt_s / wp.gust_tau_s)
    b_gust = wp.gust_sigma_mps * math.sqrt(1.0 - a_gust * a_gust)
    for s in range(step0, step1):
        nz = noise[s - step0]
        wind[0] = wp.steady_n_mps + gust[0]
        wind[1] = wp.steady_e_mps + gust[1]
        wind[2] = wp.steady_d_mps + gust[2]
        # --- what the controllers see
        if ideal:
            dyn.derivatives(x, w_cmd, wind, vp, dx)
            dyn.body_rates(x, rates)
            for i in range(3):
                pos[i] = x[i]
                vel[i] = x[3 + i]
                acc[i] = dx[3 + i]
                euler[i] = x[6 + i]
        else:
            for i in range(3):
                pos[i] = est[est_mod.P + i]
                vel[i] = est[est_mod.V + i]
                acc[i] = est[est_mod.ACC + i]
                euler[i] = est[est_mod.EULER + i]
                rates[i] = est[est_mod.RATES + i]
        # --- 100 Hz trajectory controller
        if s % CONTROL_DIVIDER == 0:
            k = s // CONTROL_DIVIDER
            if k >= sd.shape[0]:
                k = sd.shape[0] - 1
            row = sd[k]
            if mode == MODE_PAPER:
                ctl.paper_trajectory_control(pos, vel, acc, euler, row, home, g, vp, ctrl,
                                             ctrl_dt)
            else:
                ctl.feedforward_trajectory_control(pos, vel, acc, euler, row, home, g, vp,
                                                   ctrl, ctrl_dt)
            if k < log.shape[0]:
                lg = log[k]
                lg[0] = s * dt_s
                for i in range(9):
                    lg[1 + i] = x[i]
                for i in range(3):
                    if run_est:
                        lg[10 + i] = est[est_mod.P + i]
                        lg[13 + i] = est[est_mod.V + i]
                        lg[16 + i] = est[est_mod.EULER + i]
                    else:
                        lg[10 + i] = pos[i]
                        lg[13 + i] = vel[i]
                        lg[16 + i] = euler[i]
                    lg[24 + i] = wind[i]
                lg[19] = ctrl[ctl.PHI_D]
                lg[20] = ctrl[ctl.THETA_D]
                lg[21] = ctrl[ctl.THR]
                lg[22] = ctrl[ctl.PSI_D]
                lg[23] = ctrl[ctl.Z_LOSS]
        # --- 500 Hz attitude controller, physics, wind
        ctl.attitude_control(euler, rates, g, vp, ctrl, dt_s, w_cmd)
        dyn.clamp_rotor_commands(w_cmd, vp)
        dyn.rk4_step(x, w_cmd, wind, vp, dt_s, work)
        for i in range(3):
            gust[i] = a_gust * gust[i] + b_gust * nz[N_IMU_NOISE + i]
        # --- sensors and estimator
        if run_est:
            sample_imu(x, wind, vp, sp, sens, nz, dt_s, imu, scratch)
            est_mod.propagate(est, buf, s + 1, imu, ep, sp, dt_s, rmat)


def run_scenario(scenario: Scenario) -> SimResult:
    """Fly a scenario headless and return its time series."""
    scenario.validate()
    wall0 = time.perf_counter()
    dt = 1.0 / PHYSICS_RATE_HZ
    ctrl_dt = dt * CONTROL_DIVIDER
    traj = scenario.trajectory
    total_s = scenario.t_pre_s + traj.duration_s + scenario.t_post_s
    n_ctrl = int(math.ceil(total_s / ctrl_dt)) + 1
    n_steps = (n_ctrl - 1) * CONTROL_DIVIDER + 1
    t_ctrl = np.arange(n_ctrl) * ctrl_dt
    sd_state = traj.sample(t_ctrl - scenario.t_pre_s)
    sd = np.column_stack([sd_state.pos_ned, sd_state.vel_ned, sd_state.acc_ned,
                          sd_state.yaw_rad, sd_state.yaw_rate_radps])
    sd = np.ascontiguousarray(sd, dtype=np.float64)
    if not np.all(np.isfinite(sd)):
        raise ValueError("trajectory: produced a non-finite desired state")

    rng = np.random.default_rng(scenario.seed)
    vp, sp, ep, g, wp = (scenario.vehicle, scenario.sensors, scenario.estimator,
                         scenario.gains, scenario.wind)
    x = dyn.initial_state(tuple(sd[0, 0:3]), float(sd[0, 9]), hover_rotor_speed_radps(vp))
    if x[2] >= vp.ground_down_m:                       # starting on the ground: rotors idle
        x[2] = vp.ground_down_m
        x[dyn.ROTOR:dyn.ROTOR + 4] = vp.rotor_speed_min_radps
    w_cmd = x[dyn.ROTOR:dyn.ROTOR + 4].copy()
    gust = rng.normal(0.0, wp.gust_sigma_mps, 3) if wp.gust_sigma_mps > 0 else np.zeros(3)
    sens = initial_sensor_state(sp, rng)
    buf = np.zeros((est_mod.buffer_length(sp.gps_latency_s, dt), est_mod.N_BUF_COLS))
    est = est_mod.initial_estimate(x[0:3].copy(), np.zeros(3), x[6:9].copy(), buf)
    ctrl = np.zeros(ctl.N_CTRL)
    ctrl[ctl.THR] = vp.mass_kg * GRAVITY_MPS2
    ctrl[ctl.PSI_D] = sd[0, 9]
    log = np.zeros((n_ctrl, N_LOG))
    lat0, lon0, alt0 = scenario.home
    home = np.array([math.radians(lat0), math.radians(lon0), alt0])
    ideal = scenario.sensing in ("ideal", "shadow")        # controllers fed the true state
    run_est = scenario.sensing in ("full", "shadow")       # sensors and estimator running
    mode = MODE_PAPER if scenario.controller == "paper" else MODE_FEEDFORWARD
    gps = GpsReceiver(sp, dt, scenario.home, rng)
    kf = est_mod.DelayedGpsFilter(ep, dt, scenario.home)

    step = 0
    while step < n_steps:
        nxt = n_steps
        if run_est:
            nxt = min(nxt, gps.next_sample_step(step) if gps.next_sample_step(step) > step
                      else step + gps.period_steps)
            arr = gps.next_arrival_step()
            if arr is not None and arr > step:
                nxt = min(nxt, arr)
        noise = rng.standard_normal((nxt - step, N_NOISE))
        _run_block(step, nxt, mode, ideal, run_est, dt, x, w_cmd, gust, sens, est, buf, ctrl,
                   sd, log, noise, home, vp, sp, ep, g, wp)
        step = nxt
        if run_est:
            for fix in gps.pop_arrived(step):
                kf.fuse(fix, est, buf, step)
            if step % gps.period_steps == 0:
                gps.measure(step, x[0:3].copy(), x[3:6].copy())
    if not np.all(np.isfinite(log)):
        raise FloatingPointError("simulation diverged: non-finite state in the log")
    return SimResult(scenario, log, sd_state, scenario.t_pre_s, time.perf_counter() - wall0,
                     kf.fused)
