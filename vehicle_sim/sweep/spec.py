"""A sweep's specification (a TOML file) and the runs it expands to.

    [sweep]
    name = "line_100m_wind"      # names the output folder (default: the file's stem)
    seed = 7                     # seeds the random draws (default 0)
    samples = 1000               # random draws per grid point (default 1)

    [scenario]                   # the base flight: every parameter not varied
    flight = "line"              # line | altitude | circle (the paper's flights)
    sensing = "full"
    "wind.gust_sigma_mps" = 0.5

    [grid]                       # every combination of these lists
    ramp = ["jump", "x", "cos"]
    t_alter_s = [2, 6, 12]

    [random]                     # drawn per run: uniform, normal, loguniform, integers, choice
    "wind.steady_n_mps" = { uniform = [-3.0, 3.0] }
    seed = { integers = [0, 1000000] }

Parameter names: the flight's own (``FLIGHT_DEFAULTS``), the scenario's (``controller``,
``sensing``, ``seed``, ``t_pre_s``, ``t_post_s``) and any field of the vehicle, gains,
sensors, estimator and wind parameter sets as ``group.field`` (``gains.k_p_xy``,
``wind.steady_n_mps``: ``GROUPS``). A run's parameters are a pure function of the spec and
the run's index (its random draws come from ``SeedSequence([seed, index])``), so the same
spec gives the same runs on any number of workers and machines.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from flightplan import checks
from flightplan.trajectory import RAMP_TYPES
from vehicle_sim.plant.params import (
    CONTROLLER_MODES,
    DEFAULT_ESTIMATOR,
    DEFAULT_GAINS,
    DEFAULT_SENSORS,
    DEFAULT_VEHICLE,
    NO_WIND,
    SENSING_MODES,
)

__all__ = ["SpecError", "SweepSpec", "FLIGHT_DEFAULTS", "GROUPS", "load_spec", "parse_spec"]

#: The paper's flights (section VII) and their parameters with the reproduction's values.
FLIGHT_DEFAULTS: dict[str, dict[str, Any]] = {
    "line": {"length_m": 100.0, "v_cr_mps": 5.0, "ramp": "cos", "t_alter_s": 6.0},
    "altitude": {"climb_m": 30.0, "climb_rate_mps": 3.0, "ramp": "x2", "t_alter_up_s": 3.0,
                 "t_alter_down_s": 6.0},
    "circle": {"radius_m": 25.0, "v_cr_mps": 5.0, "ramp": "cos", "t_alter_s": 18.0,
               "turns": 1.0, "dir": 1},
}
SCENARIO_DEFAULTS: dict[str, Any] = {"flight": "line", "controller": "paper",
                                     "sensing": "full", "seed": 0, "t_pre_s": 3.0,
                                     "t_post_s": 5.0}
#: ``group.field`` parameters: the NamedTuple each group's fields come from
GROUPS = {"vehicle": DEFAULT_VEHICLE, "gains": DEFAULT_GAINS, "sensors": DEFAULT_SENSORS,
          "estimator": DEFAULT_ESTIMATOR, "wind": NO_WIND}
DISTRIBUTIONS = ("uniform", "normal", "loguniform", "integers", "choice")
CHOICES = {"flight": tuple(FLIGHT_DEFAULTS), "controller": CONTROLLER_MODES,
           "sensing": SENSING_MODES, "ramp": RAMP_TYPES}
INT_KEYS = ("seed", "dir")
MAX_RUNS = 10_000_000


class SpecError(ValueError):
    """A sweep spec that cannot be run; the message names the key and what is wrong."""


def _known_names() -> set[str]:
    names = set(SCENARIO_DEFAULTS)
    for flight in FLIGHT_DEFAULTS.values():
        names.update(flight)
    for group, base in GROUPS.items():
        names.update(f"{group}.{f}" for f in base._fields)
    return names


KNOWN_NAMES = frozenset(_known_names())


def _flatten(table: dict, where: str, prefix: str = "") -> dict[str, Any]:
    """TOML dotted keys (``wind.steady_n_mps = 1``) come as nested tables: flatten them,
    but keep a distribution (``{uniform = [..]}``) whole."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict) and not (set(v) & set(DISTRIBUTIONS)):
            out.update(_flatten(v, where, name + "."))
        else:
            out[name] = v
    return out


def _check_value(where: str, name: str, v: Any) -> Any:
    """One parameter value, checked for its name: a known choice, an integer, or a finite
    number."""
    if name not in KNOWN_NAMES:
        close = sorted(n for n in KNOWN_NAMES if n.split(".")[-1] == name.split(".")[-1])
        hint = f" (did you mean {', '.join(close)}?)" if close else ""
        raise SpecError(f"{where}: unknown parameter {name!r}{hint}; see the sweep spec's "
                        "parameter names in the README")
    if name in CHOICES:
        if v not in CHOICES[name]:
            raise SpecError(f"{where}.{name}: {v!r} is not one of "
                            f"{', '.join(map(str, CHOICES[name]))}")
        return v
    try:
        value = checks.finite(f"{where}.{name}", v, strict=True)
    except ValueError as exc:
        raise SpecError(str(exc)) from None
    if name in INT_KEYS:
        if value != int(value):
            raise SpecError(f"{where}.{name}: must be an integer (got {v!r})")
        return int(value)
    return value


@dataclass(frozen=True)
class Distribution:
    """How one parameter is drawn per run."""

    name: str
    kind: str
    args: tuple

    def draw(self, rng: np.random.Generator) -> Any:
        if self.kind == "uniform":
            return float(rng.uniform(*self.args))
        if self.kind == "normal":
            return float(rng.normal(*self.args))
        if self.kind == "loguniform":
            lo, hi = self.args
            return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        if self.kind == "integers":
            return int(rng.integers(self.args[0], self.args[1], endpoint=True))
        return self.args[int(rng.integers(0, len(self.args)))]


def _distribution(name: str, spec: Any) -> Distribution:
    where = f"random.{name}"
    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
        raise SpecError(f"{where}: must be one of {{{' | '.join(DISTRIBUTIONS)} = [...]}} "
                        f"(got {spec!r})")
    kind, args = next(iter(spec.items()))
    if not isinstance(args, list) or not args:
        raise SpecError(f"{where}.{kind}: must be a non-empty list (got {args!r})")
    if kind == "choice":
        return Distribution(name, kind, tuple(_check_value(where, name, a) for a in args))
    if name in CHOICES:
        raise SpecError(f"{where}: {name} takes a choice = [...], not {kind}")
    if len(args) != 2:
        raise SpecError(f"{where}.{kind}: must be [low, high] (or [mean, sigma]) "
                        f"(got {args!r})")
    if name in INT_KEYS and kind != "integers":
        raise SpecError(f"{where}: {name} is an integer; draw it with integers = [lo, hi]")
    a, b = (_check_value(where, name, x) for x in args)
    if kind == "integers" and not all(float(x) == int(x) for x in (a, b)):
        raise SpecError(f"{where}.integers: bounds must be integers (got {args!r})")
    if kind == "normal" and b < 0:
        raise SpecError(f"{where}.normal: sigma must be >= 0 (got {b!r})")
    if kind != "normal" and b < a:
        raise SpecError(f"{where}.{kind}: high must be >= low (got {args!r})")
    if kind == "loguniform" and a <= 0:
        raise SpecError(f"{where}.loguniform: bounds must be > 0 (got {args!r})")
    return Distribution(name, kind, (int(a), int(b)) if kind == "integers" else (a, b))


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, checked sweep: the base scenario, the grid and the random draws."""

    name: str
    seed: int
    samples: int
    base: dict[str, Any]
    grid: dict[str, tuple]
    random: tuple[Distribution, ...]
    source: dict = field(default_factory=dict, compare=False)

    @property
    def grid_points(self) -> list[dict[str, Any]]:
        keys = list(self.grid)
        return [dict(zip(keys, combo, strict=True))
                for combo in itertools.product(*(self.grid[k] for k in keys))]

    @property
    def n_runs(self) -> int:
        n = self.samples
        for values in self.grid.values():
            n *= len(values)
        return n

    @property
    def varied(self) -> list[str]:
        """The parameters that change between runs, grid first."""
        return [*self.grid, *(d.name for d in self.random if d.name not in self.grid)]

    def run_params(self, index: int) -> dict[str, Any]:
        """Every parameter of run ``index`` (0-based): base, then its grid point, then its
        draws. Grid points are in row-major order, each repeated ``samples`` times."""
        if not 0 <= index < self.n_runs:
            raise IndexError(f"run {index}: the sweep has {self.n_runs} runs")
        params = dict(self.base)
        point, _ = divmod(index, self.samples)
        rest = point
        for key in reversed(list(self.grid)):     # row-major: the last key changes fastest
            values = self.grid[key]
            rest, i = divmod(rest, len(values))
            params[key] = values[i]
        if self.random:
            rng = np.random.default_rng(np.random.SeedSequence([self.seed, index]))
            for d in self.random:
                params[d.name] = d.draw(rng)
        return params

    def digest(self) -> str:
        """A hash of what the runs depend on (not the name): an output folder holds the
        results of one spec only."""
        canon = json.dumps({"seed": self.seed, "samples": self.samples, "base": self.base,
                            "grid": {k: list(v) for k, v in self.grid.items()},
                            "random": [[d.name, d.kind, list(d.args)] for d in self.random]},
                           sort_keys=True)
        return hashlib.sha256(canon.encode()).hexdigest()[:16]


def parse_spec(doc: dict, name: str = "sweep") -> SweepSpec:
    """Check a spec document (as TOML gives it) and return the sweep; SpecError naming the
    first thing that is wrong."""
    if not isinstance(doc, dict):
        raise SpecError("spec: must be a table")
    unknown = set(doc) - {"sweep", "scenario", "grid", "random", "tune"}
    if unknown:
        raise SpecError(f"spec: unknown table(s) {', '.join(sorted(unknown))}; expected "
                        "[sweep], [scenario], [grid], [random] (and [tune] for tune)")
    head = doc.get("sweep", {})
    if not isinstance(head, dict):
        raise SpecError("sweep: must be a table")
    bad = set(head) - {"name", "seed", "samples"}
    if bad:
        raise SpecError(f"sweep: unknown key(s) {', '.join(sorted(bad))}; expected name, "
                        "seed, samples")
    sweep_name = head.get("name", name)
    if not isinstance(sweep_name, str) or not sweep_name or "/" in sweep_name:
        raise SpecError(f"sweep.name: must be a non-empty name without '/' (got {sweep_name!r})")
    seed = head.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"sweep.seed: must be an integer >= 0 (got {seed!r})")
    samples = head.get("samples", 1)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise SpecError(f"sweep.samples: must be an integer >= 1 (got {samples!r})")

    for table in ("scenario", "grid", "random"):
        if not isinstance(doc.get(table, {}), dict):
            raise SpecError(f"{table}: must be a table")
    given = {k: _check_value("scenario", k, v)
             for k, v in _flatten(doc.get("scenario", {}), "scenario").items()}
    grid: dict[str, tuple] = {}
    for k, v in _flatten(doc.get("grid", {}), "grid").items():
        if not isinstance(v, list) or not v:
            raise SpecError(f"grid.{k}: must be a non-empty list of values (got {v!r})")
        grid[k] = tuple(_check_value("grid", k, x) for x in v)
        if len(set(grid[k])) != len(grid[k]):
            raise SpecError(f"grid.{k}: has repeated values")
    random = tuple(_distribution(k, v)
                   for k, v in _flatten(doc.get("random", {}), "random").items())
    both = set(grid) & {d.name for d in random}
    if both:
        raise SpecError(f"grid and random: {', '.join(sorted(both))} is in both")
    base = dict(SCENARIO_DEFAULTS)
    base.update(given)
    flights = {base["flight"], *grid.get("flight", ())}
    for d in random:
        if d.name == "flight":
            flights.update(d.args)
    allowed = set(SCENARIO_DEFAULTS) | {n for n in KNOWN_NAMES if "." in n}
    for f in flights:
        allowed |= set(FLIGHT_DEFAULTS[f])
    for key in [*given, *grid, *(d.name for d in random)]:
        if key not in allowed:
            own = sorted(set().union(*(FLIGHT_DEFAULTS[f] for f in flights)))
            raise SpecError(f"{key}: not a parameter of the {'/'.join(sorted(flights))} "
                            f"flight (its parameters: {', '.join(own)})")
    for f in sorted(flights):
        for k, v in FLIGHT_DEFAULTS[f].items():
            base.setdefault(k, v)
    spec = SweepSpec(sweep_name, seed, samples, base, grid, random, source=doc)
    if spec.n_runs > MAX_RUNS:
        raise SpecError(f"sweep: {spec.n_runs} runs is more than {MAX_RUNS}")
    return spec


def load_toml_spec(path: str | Path, parse):
    """Read a spec file and check it with ``parse(doc, name=stem)`` (sweep and tune specs);
    SpecError (a ValueError) naming the file and the fault."""
    p = Path(path)
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise SpecError(f"{p}: no such file") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"{p}: cannot read ({exc})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{p}: not valid TOML ({exc})") from exc
    try:
        return parse(doc, name=p.stem)
    except SpecError as exc:
        raise SpecError(f"{p}: {exc}") from exc


def load_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec file."""
    return load_toml_spec(path, parse_spec)
