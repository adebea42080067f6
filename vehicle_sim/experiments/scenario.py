"""Headless API: a scenario (vehicle, wind, sensing, controller mode, trajectory) flown by the
deterministic scheduler of ``autopilot.core.FlightCore`` from one seed, in one process, with no
network.

``run_scenario(Scenario(...))`` returns a ``SimResult`` of time series at the controller rate.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from flightplan.geodesy import DEFAULT_HOME
from flightplan.trajectory import DesiredState, Trajectory
from vehicle_sim.autopilot.core import (
    CONTROL_DIVIDER,
    CONTROL_DT_S,
    LOG_COLUMNS,
    PHYSICS_RATE_HZ,
    FlightCore,
    sd_rows,
)
from vehicle_sim.plant.params import (
    CONTROLLER_MODES,
    DEFAULT_ESTIMATOR,
    DEFAULT_GAINS,
    DEFAULT_SENSORS,
    DEFAULT_VEHICLE,
    NO_WIND,
    SENSING_MODES,
    ControllerGains,
    EstimatorParams,
    SensorParams,
    VehicleParams,
    WindParams,
    check_finite_params,
)

__all__ = ["LOG_COLUMNS", "Scenario", "SimResult", "run_scenario"]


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
            raise ValueError("trajectory: must be a flightplan.trajectory.Trajectory")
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


def run_scenario(scenario: Scenario) -> SimResult:
    """Fly a scenario headless and return its time series."""
    scenario.validate()
    wall0 = time.perf_counter()
    traj = scenario.trajectory
    total_s = scenario.t_pre_s + traj.duration_s + scenario.t_post_s
    n_ctrl = int(math.ceil(total_s / CONTROL_DT_S)) + 1
    t_ctrl = np.arange(n_ctrl) * CONTROL_DT_S
    sd_state = traj.sample(t_ctrl - scenario.t_pre_s)
    sd = sd_rows(sd_state.pos_ned, sd_state.vel_ned, sd_state.acc_ned, sd_state.yaw_rad,
                 sd_state.yaw_rate_radps)
    if not np.all(np.isfinite(sd)):
        raise ValueError("trajectory: produced a non-finite desired state")
    core = FlightCore(tuple(sd[0, 0:3]), float(sd[0, 9]), controller=scenario.controller,
                      sensing=scenario.sensing, vehicle=scenario.vehicle, gains=scenario.gains,
                      sensors=scenario.sensors, estimator=scenario.estimator,
                      wind=scenario.wind, seed=scenario.seed, home=scenario.home)
    log = core.advance(sd)
    if not np.all(np.isfinite(log)):
        raise FloatingPointError("simulation diverged: non-finite state in the log")
    return SimResult(scenario, log, sd_state, scenario.t_pre_s, time.perf_counter() - wall0,
                     core.kf.fused)
