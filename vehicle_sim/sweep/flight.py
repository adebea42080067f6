"""One run of a sweep: its parameters as a headless scenario, flown, reduced to figures.

Figures are over the flight (from the start of S_d to its end, as the reproduction's), on the
controller clock, from ground truth:

* ``tracking_err_*_m``: |true position - S_d(t)|, 3D (the paper's position error);
* ``path_err_*_m``: distance to the desired path near S_d(t) (``PATH_WINDOW_S`` either side),
  so a vehicle late on its path but on it has no path error;
* ``heading_err_*_deg``: |yaw - desired yaw|, wrapped;
* ``est_err_*_m``: |estimated - true position| (NaN with ideal sensing);
* ``peak_tilt_deg``: the largest tilt of the body z axis from the vertical;
* ``theta_d_max_step_deg``: the largest step of theta_d between two controller cycles,
  including the steps into and out of the flight;
* ``duration_s``: the trajectory's duration.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flightplan.angles import wrap_angle
from flightplan.path_error import distance_to_path_near
from vehicle_sim.autopilot.core import CONTROL_DT_S
from vehicle_sim.experiments.reproduce import Experiment
from vehicle_sim.experiments.scenario import Scenario, SimResult, run_scenario
from vehicle_sim.sweep.spec import FLIGHT_DEFAULTS, GROUPS

__all__ = ["FIGURES", "PATH_WINDOW_S", "scenario_for", "flight_figures", "run_one"]

PATH_WINDOW_S = 1.0
FIGURES = ("tracking_err_mean_m", "tracking_err_rms_m", "tracking_err_max_m",
           "path_err_mean_m", "path_err_rms_m", "path_err_max_m",
           "heading_err_mean_deg", "heading_err_max_deg",
           "est_err_mean_m", "est_err_rms_m", "est_err_max_m",
           "peak_tilt_deg", "theta_d_max_step_deg", "duration_s")


def scenario_for(params: dict[str, Any]) -> Scenario:
    """The headless scenario of one run's parameters (``spec.SweepSpec.run_params``)."""
    flight = params["flight"]
    exp = Experiment(f"sweep_{flight}", flight,
                     {k: params[k] for k in FLIGHT_DEFAULTS[flight]})
    groups = {}
    for group, base in GROUPS.items():
        over = {k.split(".", 1)[1]: v for k, v in params.items() if k.startswith(group + ".")}
        groups[group] = base._replace(**over) if over else base
    return Scenario(exp.trajectory(), controller=params["controller"],
                    sensing=params["sensing"], vehicle=groups["vehicle"],
                    gains=groups["gains"], sensors=groups["sensors"],
                    estimator=groups["estimator"], wind=groups["wind"],
                    seed=int(params["seed"]), t_pre_s=float(params["t_pre_s"]),
                    t_post_s=float(params["t_post_s"]))


def _stats(prefix: str, e: np.ndarray, rms: bool = True) -> dict[str, float]:
    out = {f"{prefix}_mean": float(np.mean(e)), f"{prefix}_max": float(np.max(e))}
    if rms:
        out[f"{prefix}_rms"] = float(np.sqrt(np.mean(e ** 2)))
    return out


def flight_figures(res: SimResult) -> dict[str, float]:
    """The run's figures (``FIGURES``), over the flight."""
    m = res.during_trajectory(settle_s=0.0)
    idx = np.flatnonzero(m)
    window = int(round(PATH_WINDOW_S / CONTROL_DT_S))
    path_err = distance_to_path_near(res.true_pos, res.sd.pos_ned, window)[m]
    head = np.degrees(np.abs(wrap_angle(res.true_euler[m, 2] - res.sd.yaw_rad[m])))
    roll, pitch = res.true_euler[m, 0], res.true_euler[m, 1]
    tilt = np.degrees(np.arccos(np.clip(np.cos(roll) * np.cos(pitch), -1.0, 1.0)))
    edges = res.theta_d[max(idx[0] - 1, 0):idx[-1] + 2]
    out: dict[str, float] = {}
    out.update({k + "_m": v for k, v in _stats("tracking_err", res.position_error()[m]).items()})
    out.update({k + "_m": v for k, v in _stats("path_err", path_err).items()})
    out.update({k + "_deg": v for k, v in _stats("heading_err", head, rms=False).items()})
    if res.scenario.sensing == "full":
        est = res.estimation_error()[m]
        out.update({k + "_m": v for k, v in _stats("est_err", est).items()})
    else:
        out.update({f"est_err_{s}_m": math.nan for s in ("mean", "rms", "max")})
    out["peak_tilt_deg"] = float(np.max(tilt))
    out["theta_d_max_step_deg"] = float(np.degrees(np.max(np.abs(np.diff(edges)))))
    out["duration_s"] = float(res.scenario.trajectory.duration_s)
    return {k: out[k] for k in FIGURES}


def run_one(params: dict[str, Any]) -> dict[str, Any]:
    """Fly one run; its figures, or NaN figures and ``error`` when the flight cannot be
    built or diverges (the same error for the same parameters, so a table stays
    deterministic)."""
    try:
        figures: dict[str, Any] = flight_figures(run_scenario(scenario_for(params)))
        figures["error"] = ""
    except (ValueError, FloatingPointError) as exc:
        figures = {k: math.nan for k in FIGURES}
        figures["error"] = str(exc)
    return figures
