"""`vehicle-sim tune SPEC.toml`: optimise controller gains on a set of flights for one figure.

    [tune]
    name = "feedforward"
    controller = "feedforward"            # the controller whose gains are tuned
    sensing = "ideal"
    flights = ["line_cos", "altitude_change", "geocentric_circle"]   # the reproduction's keys
    seeds = [1]                           # each flight flown once per sensor seed
    check_seeds = [3, 4]                  # held out: the result judged on other seeds too
    figure = "tracking_err_mean_m"        # any sweep figure; the mean over the flights
    method = "Powell"                     # scipy.optimize.minimize: Powell, Nelder-Mead, ...
    max_evals = 200

    [tune.gains]                          # the gains to tune, as [low, high] bounds
    ff_k_p_xy = [1.0, 12.0]
    ff_k_v_xy = [1.0, 12.0]

The search starts at the default gains. The result is written as a QGroundControl param file
(the gains under their param names and units: ``vehicle-sim --param-file`` and ``gcs param
load`` take it) and a JSON report with the figure per flight before and after.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flightplan.param_file import ParamEntry, write_param_file
from vehicle_sim.experiments.reproduce import experiments
from vehicle_sim.experiments.scenario import Scenario, run_scenario
from vehicle_sim.params.table import PARAM_DEFS
from vehicle_sim.plant.params import CONTROLLER_MODES, DEFAULT_GAINS, SENSING_MODES
from vehicle_sim.sweep.flight import FIGURES, flight_figures
from vehicle_sim.sweep.spec import SpecError, load_toml_spec

__all__ = ["TuneSpec", "TuneResult", "load_tune_spec", "parse_tune_spec", "tune"]

METHODS = ("Powell", "Nelder-Mead", "L-BFGS-B", "TNC", "COBYQA", "trust-constr")
FLIGHTS = {e.key: e for e in experiments()}
#: ControllerGains field -> the param that sets it
GAIN_PARAMS = {d.target.split(".", 1)[1]: d for d in PARAM_DEFS
               if d.target.startswith("ControllerGains.")}


@dataclass(frozen=True)
class TuneSpec:
    """A checked tuning job."""

    name: str
    controller: str
    sensing: str
    flights: tuple[str, ...]
    seeds: tuple[int, ...]
    check_seeds: tuple[int, ...]
    figure: str
    method: str
    max_evals: int
    bounds: dict[str, tuple[float, float]]


def parse_tune_spec(doc: dict, name: str = "tune") -> TuneSpec:
    """Check a tune spec document; SpecError naming the first fault."""
    t = doc.get("tune") if isinstance(doc, dict) else None
    if not isinstance(t, dict):
        raise SpecError("tune: the spec needs a [tune] table")
    known = {"name", "controller", "sensing", "flights", "seeds", "check_seeds", "figure",
             "method", "max_evals", "gains"}
    bad = set(t) - known
    if bad:
        raise SpecError(f"tune: unknown key(s) {', '.join(sorted(bad))}; expected "
                        f"{', '.join(sorted(known))}")
    controller = t.get("controller", "feedforward")
    if controller not in CONTROLLER_MODES:
        raise SpecError(f"tune.controller: {controller!r} is not one of "
                        f"{', '.join(CONTROLLER_MODES)}")
    sensing = t.get("sensing", "ideal")
    if sensing not in SENSING_MODES:
        raise SpecError(f"tune.sensing: {sensing!r} is not one of {', '.join(SENSING_MODES)}")
    flights = t.get("flights", ["line_cos", "altitude_change", "geocentric_circle"])
    if not isinstance(flights, list) or not flights:
        raise SpecError("tune.flights: must be a non-empty list of flight keys")
    for f in flights:
        if f not in FLIGHTS:
            raise SpecError(f"tune.flights: unknown flight {f!r}; expected one of "
                            f"{', '.join(FLIGHTS)}")
    seeds = t.get("seeds", [1])
    check_seeds = t.get("check_seeds", [])
    for key, val, empty_ok in (("seeds", seeds, False), ("check_seeds", check_seeds, True)):
        if not isinstance(val, list) or (not val and not empty_ok) or not all(
                isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in val):
            raise SpecError(f"tune.{key}: must be a {'' if empty_ok else 'non-empty '}list "
                            "of integers >= 0")
    if set(seeds) & set(check_seeds):
        raise SpecError("tune.check_seeds: must not repeat the seeds tuned on")
    figure = t.get("figure", "tracking_err_mean_m")
    if figure not in FIGURES or figure == "duration_s":
        raise SpecError(f"tune.figure: {figure!r} is not a figure to minimise; expected one "
                        f"of {', '.join(f for f in FIGURES if f != 'duration_s')}")
    method = t.get("method", "Powell")
    if method not in METHODS:
        raise SpecError(f"tune.method: {method!r} is not one of {', '.join(METHODS)}")
    max_evals = t.get("max_evals", 200)
    if isinstance(max_evals, bool) or not isinstance(max_evals, int) or max_evals < 1:
        raise SpecError(f"tune.max_evals: must be an integer >= 1 (got {max_evals!r})")
    gains = t.get("gains")
    if not isinstance(gains, dict) or not gains:
        raise SpecError("tune.gains: give the gains to tune as name = [low, high]")
    bounds: dict[str, tuple[float, float]] = {}
    for g, b in gains.items():
        if g not in GAIN_PARAMS:
            raise SpecError(f"tune.gains.{g}: not a gain that a param sets; expected one of "
                            f"{', '.join(sorted(GAIN_PARAMS))}")
        ok = isinstance(b, list) and len(b) == 2 and all(
            isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
            for x in b)
        if not ok or not b[0] < b[1]:
            raise SpecError(f"tune.gains.{g}: must be [low, high] with low < high (got {b!r})")
        start = getattr(DEFAULT_GAINS, g)
        if not b[0] <= start <= b[1]:
            raise SpecError(f"tune.gains.{g}: the bounds {b} must hold the default {start:g}")
        bounds[g] = (float(b[0]), float(b[1]))
    tune_name = t.get("name", name)
    if not isinstance(tune_name, str) or not tune_name or "/" in tune_name:
        raise SpecError(f"tune.name: must be a non-empty name without '/' (got {tune_name!r})")
    return TuneSpec(tune_name, controller, sensing, tuple(flights), tuple(seeds),
                    tuple(check_seeds), figure, method, max_evals, bounds)


def load_tune_spec(path: str | Path) -> TuneSpec:
    """Read and check a tune spec file."""
    return load_toml_spec(path, parse_tune_spec)


def _fly(args: tuple[TuneSpec, str, int, dict[str, float]]) -> float:
    """The figure of one flight with ``gains`` (inf when it diverges)."""
    spec, key, seed, gains = args
    sc = Scenario(FLIGHTS[key].trajectory(), controller=spec.controller, sensing=spec.sensing,
                  gains=DEFAULT_GAINS._replace(**gains), seed=seed)
    try:
        v = flight_figures(run_scenario(sc))[spec.figure]
    except (ValueError, FloatingPointError):
        return math.inf
    return v if math.isfinite(v) else math.inf


@dataclass
class TuneResult:
    """The tuned gains and the figure per flight before and after."""

    spec: TuneSpec
    gains: dict[str, float]
    before: dict[str, float]
    after: dict[str, float]
    evals: int
    wall_s: float
    check_before: dict[str, float] | None = None
    check_after: dict[str, float] | None = None

    @property
    def mean_before(self) -> float:
        return float(np.mean(list(self.before.values())))

    @property
    def mean_after(self) -> float:
        return float(np.mean(list(self.after.values())))

    @property
    def improvement_pct(self) -> float:
        return 100.0 * (1.0 - self.mean_after / self.mean_before)

    @property
    def check_improvement_pct(self) -> float | None:
        """The improvement on the held-out seeds (None: none given)."""
        if not self.check_before or not self.check_after:
            return None
        b = float(np.mean(list(self.check_before.values())))
        a = float(np.mean(list(self.check_after.values())))
        return 100.0 * (1.0 - a / b)

    def params(self) -> list[ParamEntry]:
        """The tuned gains as params, in their units."""
        out = []
        for g, v in self.gains.items():
            d = GAIN_PARAMS[g]
            out.append(ParamEntry(d.name, float(np.float32(d.from_sim(v))), d.mav_type))
        return out

    def report(self) -> dict[str, Any]:
        s = self.spec
        return {"name": s.name, "controller": s.controller, "sensing": s.sensing,
                "figure": s.figure, "method": s.method, "evals": self.evals,
                "wall_s": round(self.wall_s, 2), "flights": list(s.flights),
                "seeds": list(s.seeds),
                "default_gains": {g: getattr(DEFAULT_GAINS, g) for g in self.gains},
                "gains": self.gains,
                "params": {p.name: p.value for p in self.params()},
                "before": self.before, "after": self.after,
                "mean_before": self.mean_before, "mean_after": self.mean_after,
                "improvement_pct": self.improvement_pct,
                "check_seeds": list(s.check_seeds), "check_before": self.check_before,
                "check_after": self.check_after,
                "check_improvement_pct": self.check_improvement_pct}


def tune(spec: TuneSpec, workers: int = 1, log=print) -> TuneResult:
    """Minimise the mean of ``spec.figure`` over the flights and seeds, from the defaults,
    within the bounds (the gains are searched scaled to [0, 1])."""
    from scipy.optimize import minimize

    names = list(spec.bounds)
    lo = np.array([spec.bounds[g][0] for g in names])
    hi = np.array([spec.bounds[g][1] for g in names])
    x0 = (np.array([getattr(DEFAULT_GAINS, g) for g in names]) - lo) / (hi - lo)
    pool = None
    if workers > 1:
        pool = ProcessPoolExecutor(max_workers=workers,
                                   mp_context=multiprocessing.get_context("fork"))

    def per_flight(gains: dict[str, float], seeds: tuple[int, ...] = spec.seeds
                   ) -> dict[str, float]:
        cases = [(k, s) for k in spec.flights for s in seeds]
        jobs = [(spec, k, s, gains) for k, s in cases]
        values = list(pool.map(_fly, jobs)) if pool is not None else [_fly(j) for j in jobs]
        by: dict[str, list[float]] = {}
        for (k, _), v in zip(cases, values, strict=True):
            by.setdefault(k, []).append(v)
        return {k: float(np.mean(v)) for k, v in by.items()}

    evals = 0
    best = (math.inf, x0)

    def objective(x: np.ndarray) -> float:
        nonlocal evals, best
        x = np.clip(x, 0.0, 1.0)
        evals += 1
        value = float(np.mean(list(per_flight(dict(zip(names, lo + x * (hi - lo),
                                                          strict=True))).values())))
        if value < best[0]:
            if value < 0.99 * best[0]:        # say so when it is better by 1 % or more
                log(f"tune: eval {evals}: {spec.figure} {value:.4f}")
            best = (value, x.copy())
        return value

    t0 = time.monotonic()
    try:
        _fly((spec, spec.flights[0], spec.seeds[0], {}))       # warm the flight stack
        before = per_flight({})
        objective(x0)
        minimize(objective, x0, method=spec.method, bounds=list(zip([0.0] * len(names),
                                                                    [1.0] * len(names),
                                                                    strict=True)),
                 options={"maxfev": spec.max_evals} if spec.method in ("Powell", "Nelder-Mead")
                 else {"maxiter": spec.max_evals})
        gains = {g: float(v) for g, v in zip(names, lo + best[1] * (hi - lo), strict=True)}
        # the gains as the param file gives them (float32), flown once more for the report
        rounded = {g: GAIN_PARAMS[g].to_sim(float(np.float32(GAIN_PARAMS[g].from_sim(v))))
                   for g, v in gains.items()}
        after = per_flight(rounded)
        check_before = check_after = None
        if spec.check_seeds:
            check_before = per_flight({}, spec.check_seeds)
            check_after = per_flight(rounded, spec.check_seeds)
    finally:
        if pool is not None:
            pool.shutdown()
    return TuneResult(spec, rounded, before, after, evals, time.monotonic() - t0,
                      check_before, check_after)


def write_result(result: TuneResult, out_dir: Path) -> list[Path]:
    """``<name>.params`` (QGroundControl format) and ``<name>.json`` in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    s = result.spec
    comment = (f"vehicle-sim tune {s.name}: {s.controller} controller, {s.figure} over "
               f"{', '.join(s.flights)} ({s.sensing} sensing)\n"
               f"mean {result.mean_before:.4f} -> {result.mean_after:.4f} "
               f"({result.improvement_pct:.1f} % better than the defaults)")
    if result.check_improvement_pct is not None:
        comment += (f"\non the held-out seeds {list(s.check_seeds)}: "
                    f"{result.check_improvement_pct:.1f} % better")
    params = write_param_file(out_dir / f"{s.name}.params", result.params(), comment=comment)
    report = out_dir / f"{s.name}.json"
    report.write_text(json.dumps(result.report(), indent=2) + "\n")
    return [params, report]
