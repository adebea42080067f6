"""The flight stack in one object: physics (500 Hz), sensors (500 Hz IMU, 5 Hz GPS with
latency), the estimator and both control loops (500 Hz attitude, 100 Hz trajectory), advanced
deterministically from one seed.

``FlightCore.advance(sd_rows, armed)`` flies as many 100 Hz controller cycles as S_d rows are
given. The 500 Hz chain runs in compiled blocks between discrete events (a GPS measurement or a
GPS fix arriving); the events, the Kalman update (filterpy) and the noise generation run in
Python. All noise comes from one ``numpy.random.Generator``, drawn in the same order every run.
The headless API (``experiments.scenario.run_scenario``) and the MAVLink vehicle process both
fly this object.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from flightplan.geodesy import DEFAULT_HOME
from vehicle_sim.autopilot import control
from vehicle_sim.autopilot import estimation as est_mod
from vehicle_sim.plant import dynamics
from vehicle_sim.plant.params import (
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
    hover_rotor_speed_radps,
)
from vehicle_sim.plant.sensors import (
    N_IMU,
    N_IMU_NOISE,
    GpsFix,
    GpsReceiver,
    initial_sensor_state,
    sample_imu,
)

PHYSICS_RATE_HZ = 500
CONTROL_DIVIDER = 5            # 100 Hz trajectory controller
CONTROL_DT_S = CONTROL_DIVIDER / PHYSICS_RATE_HZ
N_NOISE = N_IMU_NOISE + 3      # + wind gust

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


def sd_rows(pos_ned: np.ndarray, vel_ned: np.ndarray, acc_ned: np.ndarray, yaw_rad: np.ndarray,
            yaw_rate_radps: np.ndarray) -> np.ndarray:
    """Pack a desired state into the (N, 11) rows the compiled loop reads."""
    rows = np.column_stack([pos_ned, vel_ned, acc_ned, yaw_rad, yaw_rate_radps])
    return np.ascontiguousarray(rows, dtype=np.float64)


@njit(cache=True)
def _run_block(step0: int, step1: int, k0: int, mode: int, ideal: bool, run_est: bool,
               armed: bool, reset_integrators: bool, att_override: bool, att_sp: np.ndarray,
               free_xy: bool, dt_s: float,
               x: np.ndarray, w_cmd: np.ndarray, gust: np.ndarray, sens: np.ndarray,
               est: np.ndarray, buf: np.ndarray, ctrl: np.ndarray, sd: np.ndarray,
               log: np.ndarray, noise: np.ndarray, home: np.ndarray,
               vp: VehicleParams, sp: SensorParams, ep: EstimatorParams,
               g: ControllerGains, wp: WindParams) -> None:
    """Advance from ``step0`` to ``step1`` (500 Hz steps); state arrays are updated in place.

    ``sd`` and ``log`` rows belong to controller cycles ``k0, k0 + 1, ...``. Disarmed, the
    rotors are stopped and the controllers idle; ``reset_integrators`` keeps every integral at
    zero (the vehicle rests on the ground); ``free_xy`` keeps the horizontal position integrals
    at zero (Altitude mode: the horizontal channel flies the S_d acceleration alone).
    """
    work = np.empty((5, dynamics.N_STATE))
    dx = np.empty(dynamics.N_STATE)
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
            dynamics.body_rates(x, rates)
            for i in range(3):
                pos[i] = x[i]
                vel[i] = x[3 + i]
                euler[i] = x[6 + i]
        else:
            for i in range(3):
                pos[i] = est[est_mod.OUT_P + i]
                vel[i] = est[est_mod.OUT_V + i]
                acc[i] = est[est_mod.ACC + i]
                euler[i] = est[est_mod.EULER + i]
                rates[i] = est[est_mod.RATES + i]
        # --- 100 Hz trajectory controller
        if s % CONTROL_DIVIDER == 0:
            if ideal:
                # the true acceleration is read only here, at 100 Hz
                dynamics.derivatives(x, w_cmd, wind, vp, dx)
                for i in range(3):
                    acc[i] = dx[3 + i]
            k = s // CONTROL_DIVIDER - k0
            if k >= sd.shape[0]:
                k = sd.shape[0] - 1
            row = sd[k]
            if reset_integrators or not armed:
                for i in range(9):
                    ctrl[i] = 0.0
            if free_xy:
                for i in (control.I_XYZ, control.I_XYZ + 1, control.I_FF, control.I_FF + 1):
                    ctrl[i] = 0.0
            if not armed:
                pass
            elif att_override:
                # offboard attitude setpoint: roll, pitch, yaw (rad), thrust (N)
                ctrl[control.PHI_D] = att_sp[0]
                ctrl[control.THETA_D] = att_sp[1]
                ctrl[control.PSI_D] = att_sp[2]
                ctrl[control.THR] = att_sp[3]
                ctrl[control.PSI_RATE_D] = 0.0
            elif mode == MODE_PAPER:
                control.paper_trajectory_control(pos, vel, acc, euler, row, home, g, vp, ctrl,
                                             ctrl_dt)
            else:
                control.feedforward_trajectory_control(pos, vel, acc, euler, row, home, g, vp,
                                                   ctrl, ctrl_dt)
            if armed and reset_integrators and not att_override:
                # resting on the ground (waiting to climb, or touched down): level, idle
                ctrl[control.PHI_D] = 0.0
                ctrl[control.THETA_D] = 0.0
                ctrl[control.THR] = g.thr_min_n
            if k < log.shape[0]:
                lg = log[k]
                lg[0] = s * dt_s
                for i in range(9):
                    lg[1 + i] = x[i]
                for i in range(3):
                    if run_est:
                        lg[10 + i] = est[est_mod.OUT_P + i]
                        lg[13 + i] = est[est_mod.OUT_V + i]
                        lg[16 + i] = est[est_mod.EULER + i]
                    else:
                        lg[10 + i] = pos[i]
                        lg[13 + i] = vel[i]
                        lg[16 + i] = euler[i]
                    lg[24 + i] = wind[i]
                lg[19] = ctrl[control.PHI_D]
                lg[20] = ctrl[control.THETA_D]
                lg[21] = ctrl[control.THR]
                lg[22] = ctrl[control.PSI_D]
                lg[23] = ctrl[control.Z_LOSS]
        # --- 500 Hz attitude controller, physics, wind
        if armed:
            control.attitude_control(euler, rates, g, vp, ctrl, dt_s, w_cmd)
            dynamics.clamp_rotor_commands(w_cmd, vp)
        else:
            for i in range(4):
                w_cmd[i] = 0.0
            ctrl[control.D_VALID] = 0.0          # the rate derivative starts afresh when armed
        dynamics.rk4_step(x, w_cmd, wind, vp, dt_s, work)
        for i in range(3):
            gust[i] = a_gust * gust[i] + b_gust * nz[N_IMU_NOISE + i]
        # --- sensors and estimator
        if run_est:
            sample_imu(x, wind, vp, sp, sens, nz, dt_s, imu, scratch)
            est_mod.propagate(est, buf, s + 1, imu, ep, sp, vp, not armed, dt_s, rmat)



class FlightCore:
    """The simulated vehicle and its flight stack, advanced in 100 Hz controller cycles.

    ``controller`` is "paper" or "feedforward"; ``sensing`` "ideal" (controllers see the true
    state), "full" (estimator in the loop) or "shadow" (estimator alongside, truth in the loop).
    Positions are NED metres relative to ``home`` (WGS84 lat deg, lon deg, alt m AMSL).
    """

    def __init__(self, start_pos_ned: tuple[float, float, float], start_yaw_rad: float, *,
                 controller: str = "paper", sensing: str = "full",
                 vehicle: VehicleParams = DEFAULT_VEHICLE,
                 gains: ControllerGains = DEFAULT_GAINS,
                 sensors: SensorParams = DEFAULT_SENSORS,
                 estimator: EstimatorParams = DEFAULT_ESTIMATOR,
                 wind: WindParams = NO_WIND, seed: int = 0,
                 home: tuple[float, float, float] = DEFAULT_HOME) -> None:
        if controller not in CONTROLLER_MODES:
            raise ValueError(f"controller: unknown mode {controller!r}")
        if sensing not in SENSING_MODES:
            raise ValueError(f"sensing: unknown mode {sensing!r}")
        self.dt_s = 1.0 / PHYSICS_RATE_HZ
        self.rng = np.random.default_rng(seed)
        self.vehicle, self.gains, self.sensors, self.estimator, self.wind = (
            vehicle, gains, sensors, estimator, wind)
        self.home = home
        lat0, lon0, alt0 = home
        self.home_rad = np.array([math.radians(lat0), math.radians(lon0), alt0])
        self.sensing = sensing
        self.ideal = sensing in ("ideal", "shadow")      # controllers fed the true state
        self.run_est = sensing in ("full", "shadow")     # sensors and estimator running
        self.set_controller(controller)
        vp = vehicle
        self.x = dynamics.initial_state(start_pos_ned, start_yaw_rad, hover_rotor_speed_radps(vp))
        self.on_ground_start = self.x[2] >= vp.ground_down_m
        if self.on_ground_start:                          # on the ground: rotors stopped
            self.x[2] = vp.ground_down_m
            self.x[dynamics.ROTOR:dynamics.ROTOR + 4] = 0.0
        self.w_cmd = self.x[dynamics.ROTOR:dynamics.ROTOR + 4].copy()
        self.gust = (self.rng.normal(0.0, wind.gust_sigma_mps, 3) if wind.gust_sigma_mps > 0
                     else np.zeros(3))
        self.sens = initial_sensor_state(sensors, self.rng)
        self.buf = np.zeros((est_mod.buffer_length(sensors.gps_latency_s, self.dt_s),
                             est_mod.N_BUF_COLS))
        self.est = est_mod.initial_estimate(self.x[0:3].copy(), np.zeros(3), self.x[6:9].copy(),
                                            self.buf)
        self.ctrl = np.zeros(control.N_CTRL)
        self.ctrl[control.THR] = vp.mass_kg * GRAVITY_MPS2
        self.ctrl[control.PSI_D] = start_yaw_rad
        self.gps = GpsReceiver(sensors, self.dt_s, home, self.rng)
        self.kf = est_mod.DelayedGpsFilter(estimator, self.dt_s, home)
        self.step = 0
        self.last_fix: GpsFix | None = None

    def set_controller(self, controller: str) -> None:
        """Switch the trajectory controller mode ("paper" or "feedforward")."""
        if controller not in CONTROLLER_MODES:
            raise ValueError(f"controller: unknown mode {controller!r}")
        self.controller = controller
        self.mode = MODE_PAPER if controller == "paper" else MODE_FEEDFORWARD

    @property
    def t_s(self) -> float:
        """Simulated time (s) since the core was created."""
        return self.step * self.dt_s

    @property
    def cycle(self) -> int:
        """Index of the next 100 Hz controller cycle."""
        return -(-self.step // CONTROL_DIVIDER)

    def advance(self, sd: np.ndarray, armed: bool = True, reset_integrators: bool = False,
                log: np.ndarray | None = None,
                attitude_sp: np.ndarray | None = None, free_xy: bool = False) -> np.ndarray:
        """Fly ``len(sd)`` controller cycles (S_d rows from ``sd_rows``); returns their log rows.

        ``attitude_sp`` = (roll rad, pitch rad, yaw rad, thrust N) bypasses the trajectory
        controller (offboard attitude control); the attitude controller flies it.
        ``free_xy``: no horizontal integral action (Altitude mode, no position hold).
        """
        att_override = attitude_sp is not None
        att = np.zeros(4) if attitude_sp is None else np.asarray(attitude_sp, dtype=np.float64)
        n = sd.shape[0]
        if log is None:
            log = np.zeros((n, N_LOG))
        k0 = self.cycle
        end = (k0 + n) * CONTROL_DIVIDER
        gps = self.gps
        while self.step < end:
            step = self.step
            nxt = end
            if self.run_est:
                ns = gps.next_sample_step(step)
                nxt = min(nxt, ns if ns > step else step + gps.period_steps)
                arr = gps.next_arrival_step()
                if arr is not None and arr > step:
                    nxt = min(nxt, arr)
            noise = self.rng.standard_normal((nxt - step, N_NOISE))
            _run_block(step, nxt, k0, self.mode, self.ideal, self.run_est, armed,
                       reset_integrators, att_override, att, free_xy, self.dt_s, self.x,
                       self.w_cmd,
                       self.gust, self.sens, self.est, self.buf, self.ctrl, sd, log, noise,
                       self.home_rad, self.vehicle, self.sensors, self.estimator, self.gains,
                       self.wind)
            self.step = nxt
            if self.run_est:
                for fix in gps.pop_arrived(nxt):
                    self.kf.fuse(fix, self.est, self.buf, nxt)
                    self.last_fix = fix
                if nxt % gps.period_steps == 0:
                    fix = gps.measure(nxt, self.x[0:3].copy(), self.x[3:6].copy())
                    if fix is None and not gps.in_flight:
                        # the receiver is off: the barometer alone keeps the height aided
                        self.kf.fuse_baro(self.est, self.buf, nxt - gps.latency_steps, nxt)
        return log

    # --- views of the state (copies, NED / rad) -------------------------------------------
    def true_position_ned(self) -> np.ndarray:
        return self.x[0:3].copy()

    def true_velocity_ned(self) -> np.ndarray:
        return self.x[3:6].copy()

    def true_euler(self) -> np.ndarray:
        return self.x[6:9].copy()

    def position_ned(self) -> np.ndarray:
        """What the vehicle believes (estimate, or truth with ideal sensing)."""
        if not self.run_est:
            return self.x[0:3].copy()
        return self.est[est_mod.OUT_P:est_mod.OUT_P + 3].copy()

    def velocity_ned(self) -> np.ndarray:
        if not self.run_est:
            return self.x[3:6].copy()
        return self.est[est_mod.OUT_V:est_mod.OUT_V + 3].copy()

    def euler(self) -> np.ndarray:
        if not self.run_est:
            return self.x[6:9].copy()
        return self.est[est_mod.EULER:est_mod.EULER + 3].copy()

    def body_rates(self) -> np.ndarray:
        out = np.empty(3)
        dynamics.body_rates(self.x, out)
        return out

    def estimated_body_rates(self) -> np.ndarray:
        """Body rates (p, q, r rad/s) as the estimator has them (truth with ideal sensing)."""
        if not self.run_est:
            return self.body_rates()
        return self.est[est_mod.RATES:est_mod.RATES + 3].copy()

    def on_ground(self) -> bool:
        return bool(dynamics.on_ground(self.x, self.vehicle))

    def rotor_speeds(self) -> np.ndarray:
        return self.x[dynamics.ROTOR:dynamics.ROTOR + 4].copy()

    def set_gps_latency(self, latency_s: float) -> None:
        """Change t_p (s): the receiver's latency and, if needed, the estimator's buffer."""
        self.sensors = self.sensors._replace(gps_latency_s=latency_s)
        self.gps.sp = self.sensors
        self.gps.latency_steps = round(latency_s / self.dt_s)
        need = est_mod.buffer_length(latency_s, self.dt_s)
        if need > self.buf.shape[0]:
            old = self.buf
            self.buf = np.zeros((need, est_mod.N_BUF_COLS))
            for j in range(max(0, self.step - old.shape[0] + 1), self.step + 1):
                self.buf[j % need] = old[j % old.shape[0]]

    def quaternion(self) -> np.ndarray:
        """Attitude estimate as a quaternion (w, x, y, z), body FRD -> NED."""
        if not self.run_est:
            return est_mod.euler_to_quat(self.x[6], self.x[7], self.x[8])
        return self.est[est_mod.Q0:est_mod.Q0 + 4].copy()

    def true_quaternion(self) -> np.ndarray:
        return est_mod.euler_to_quat(self.x[6], self.x[7], self.x[8])

    def estimator_converged(self) -> bool:
        """Pre-arm check: enough GPS fixes fused and the position uncertainty small."""
        if not self.run_est:
            return self.t_s >= 0.5
        return self.kf.fused >= 10 and self.kf.position_sigma_m() < 1.5

    def position_valid(self) -> bool:
        """Whether the horizontal position estimate is still aided: a GPS position or velocity
        fused within EKF2_NOAID_TOUT (PX4's ekf2 stops dead reckoning then and reports the
        position invalid). Always true when the controllers fly the true state."""
        if self.ideal:
            return True
        return self.kf.aid_age_s(self.step) <= self.estimator.noaid_timeout_s

    def position_eph_m(self) -> float:
        """1-sigma horizontal position uncertainty now (m), growing while dead reckoning;
        0 when the controllers fly the true state."""
        if self.ideal:
            return 0.0
        return self.kf.predicted_position_sigma_m(self.step)

    def gps_fix_age_s(self) -> float:
        """Time since the last GPS fix reached the estimator (s); inf before the first."""
        if self.last_fix is None:
            return math.inf
        return self.t_s - self.last_fix.t_arrival_s

    def attitude_setpoint(self) -> np.ndarray:
        """The trajectory controller's output (phi_d, theta_d, psi_d) in rad (NED sign)."""
        return np.array([self.ctrl[control.PHI_D], self.ctrl[control.THETA_D],
                         self.ctrl[control.PSI_D]])

    def thrust_n(self) -> float:
        return float(self.ctrl[control.THR])
