"""The parameter values of the simulated vehicle, persisted in a state directory.

The MAVLink parameter protocol (PARAM_REQUEST_LIST, PARAM_REQUEST_READ by name or index,
PARAM_SET) is served from a ``ParamStore`` (``vehicle_sim.mavlink``); this module itself is
pure (no MAVLink I/O). The definitions are ``vehicle_sim.params.table``; the wire encoding of
PARAM_VALUE.param_value (INT32 bit-cast into the float field) is ``flightplan.wire``.

``ParamStore``: the current values, validation, change listeners, atomic JSON persistence
(``<state_dir>/params.json``, only values that differ from the default are written, as PX4
does) and the mapping into the simulator's parameter sets.

REAL32 values are held in double precision, but the wire carries float32: a REAL32 value that
is indistinguishable in float32 from the current value, the default or a bound is taken to be
exactly that value, so writing back what a ground station read never changes anything.
"""

from __future__ import annotations

import contextlib
import json
import math
import numbers
import struct
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from vehicle_sim.params.table import (
    INT32,
    ORDERED_GROUPS,
    PARAM_DEFS,
    PARAM_INDEX,
    REAL32,
    Number,
    ParamDef,
)
from vehicle_sim.persist import read_with_fallback, write_atomic
from vehicle_sim.plant.params import (
    DEFAULT_ESTIMATOR,
    DEFAULT_GAINS,
    DEFAULT_SENSORS,
    ControllerGains,
    EstimatorParams,
    SensorParams,
)

__all__ = ["PARAMS_FILE", "ParamError", "ParamStore"]

PARAMS_FILE = "params.json"
FILE_FORMAT = 1

Listener = Callable[[str, Number], None]


class ParamError(ValueError):
    """A parameter name, index or value was rejected; the message names the parameter."""


# --------------------------------------------------------------------------------------
# wire encoding
# --------------------------------------------------------------------------------------
def _f32(x: float) -> float:
    """``x`` rounded to float32 (itself if out of float32 range)."""
    try:
        return struct.unpack("<f", struct.pack("<f", x))[0]
    except OverflowError:
        return x


# --------------------------------------------------------------------------------------
# the store
# --------------------------------------------------------------------------------------
def _lookup(name: str) -> int:
    try:
        return PARAM_INDEX[name]
    except (KeyError, TypeError):
        raise ParamError(f"{name!r}: unknown parameter") from None


def _check_value(d: ParamDef, value: Any) -> Number:
    """``value`` validated for ``d`` (INT32 as int, REAL32 as float); raises ParamError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParamError(f"{d.name}: value must be a number (got {value!r})")
    if not math.isfinite(value):
        raise ParamError(f"{d.name}: value must be finite (got {value!r})")
    if d.type == INT32:
        if not isinstance(value, numbers.Integral) and value != math.floor(value):
            raise ParamError(f"{d.name}: INT32 value must be an integer (got {value!r})")
        v: Number = int(value)
    else:
        v = float(value)
        # float32 round trips of a bound are the bound
        if v < d.min and _f32(v) == _f32(d.min):
            v = float(d.min)
        elif v > d.max and _f32(v) == _f32(d.max):
            v = float(d.max)
    if not d.min <= v <= d.max:
        unit = f" {d.unit}" if d.unit else ""
        raise ParamError(f"{d.name}: {v!r} is outside [{d.min}, {d.max}]{unit}")
    return v


def _group_error(group: tuple[str, ...], values: dict[str, Number]) -> str | None:
    vals = [values[n] for n in group]
    if any(a >= b for a, b in zip(vals, vals[1:], strict=False)):
        return "must hold: " + " < ".join(f"{n} ({values[n]})" for n in group)
    return None


def _ordering_error(values: dict[str, Number]) -> str | None:
    for group in ORDERED_GROUPS:
        err = _group_error(group, values)
        if err is not None:
            return err
    return None


class ParamStore:
    """Current parameter values, persisted in ``<state_dir>/params.json``.

    Without a state dir the store lives in memory only. Loading never raises: an unreadable or
    corrupt file (renamed to ``params.json.corrupt``) gives way to the previous good copy
    ``params.json.prev`` if there is one, else to the defaults; unknown names and invalid values are
    reported in ``warnings`` and replaced by defaults. ``set`` and ``reset`` save automatically
    when a state dir is given; a failed automatic save is reported in ``warnings`` (the new
    value stays in effect) while an explicit ``save()`` raises OSError. Thread-safe.
    """

    def __init__(self, state_dir: str | Path | None = None) -> None:
        self._lock = threading.RLock()
        self._values: list[Number] = [d.default for d in PARAM_DEFS]
        self._listeners: list[Listener] = []
        self.warnings: list[str] = []
        self.state_dir: Path | None = Path(state_dir) if state_dir is not None else None
        self.path: Path | None = self.state_dir / PARAMS_FILE if self.state_dir else None
        if self.path is not None:
            self._load(self.path)

    # --- table access --------------------------------------------------------------------
    @property
    def count(self) -> int:
        """Number of parameters (PARAM_VALUE.param_count)."""
        return len(PARAM_DEFS)

    def names(self) -> list[str]:
        """All parameter names in index order (sorted)."""
        return [d.name for d in PARAM_DEFS]

    def index_of(self, name: str) -> int:
        """The MAVLink index of ``name``; ParamError if unknown."""
        return _lookup(name)

    def def_at(self, index: int) -> ParamDef:
        """The definition at MAVLink index ``index`` (0 .. count-1); ParamError otherwise."""
        if isinstance(index, bool) or not isinstance(index, numbers.Integral) or not (
            0 <= index < len(PARAM_DEFS)
        ):
            raise ParamError(f"index {index!r}: no such parameter (0..{len(PARAM_DEFS) - 1})")
        return PARAM_DEFS[int(index)]

    def definition(self, name: str) -> ParamDef:
        """The definition of ``name``; ParamError if unknown."""
        return PARAM_DEFS[_lookup(name)]

    def get(self, name: str) -> Number:
        """Current value of ``name`` (int for INT32, float for REAL32, in the param's unit)."""
        i = _lookup(name)
        with self._lock:
            return self._values[i]

    def snapshot(self) -> dict[str, Number]:
        """All current values by name."""
        with self._lock:
            return dict(zip(self.names(), self._values, strict=True))

    def items(self) -> Iterator[tuple[int, ParamDef, Number]]:
        """(index, definition, value) of every parameter, in index order (a snapshot)."""
        with self._lock:
            values = list(self._values)
        yield from zip(range(len(PARAM_DEFS)), PARAM_DEFS, values, strict=True)

    # --- changes -------------------------------------------------------------------------
    def set(self, name: str, value: Number) -> Number:
        """Validate and store ``value`` (in the parameter's unit) and return the stored value.

        Raises ParamError (naming the parameter) for an unknown name, a non-number, a
        non-finite value, a non-integer for INT32, a value outside [min, max], or one that
        breaks an ordering (TRJ_THR_MIN < TRJ_THR_MAX, BAT_EMERGEN_THR < BAT_CRIT_THR <
        BAT_LOW_THR). Listeners are called, and the store saved, only when the value changes.
        """
        i = _lookup(name)
        d = PARAM_DEFS[i]
        v = _check_value(d, value)
        with self._lock:
            old = self._values[i]
            if d.type == REAL32 and v != old:
                f = _f32(v)
                if f == _f32(old):
                    v = old
                elif f == _f32(d.default):
                    v = d.default
            if v == old:
                return old
            candidate = self.snapshot()
            candidate[name] = v
            err = _ordering_error(candidate)
            if err is not None:
                raise ParamError(f"{name}: {v!r} rejected, {err}")
            self._values[i] = v
            self._autosave()
        self._notify([(name, v)])
        return v

    def set_many(self, values: dict[str, Number]) -> dict[str, Number]:
        """Validate and store several values at once (a param file): each as ``set`` checks
        it, the orderings on the final values (so a file may raise BAT_CRIT_THR above the
        old BAT_LOW_THR along with BAT_LOW_THR); nothing is stored if any is refused
        (ParamError naming the first). Returns the stored values; one save, listeners
        called for each change."""
        checked: dict[str, Number] = {}
        for name, value in values.items():
            d = PARAM_DEFS[_lookup(name)]
            v = _check_value(d, value)
            if d.type == REAL32:
                old = self.get(name)
                if v != old and _f32(v) == _f32(old):
                    v = old
                elif v != d.default and _f32(v) == _f32(d.default):
                    v = d.default
            checked[name] = v
        changed: list[tuple[str, Number]] = []
        with self._lock:
            candidate = {**self.snapshot(), **checked}
            err = _ordering_error(candidate)
            if err is not None:
                raise ParamError(f"rejected, {err}")
            for name, v in checked.items():
                i = PARAM_INDEX[name]
                if self._values[i] != v:
                    self._values[i] = v
                    changed.append((name, v))
            if changed:
                self._autosave()
        self._notify(changed)
        return checked

    def reset(self, name: str | None = None) -> None:
        """Return one parameter (``name``) or all of them to their defaults."""
        indices = [_lookup(name)] if name is not None else range(len(PARAM_DEFS))
        changed: list[tuple[str, Number]] = []
        with self._lock:
            candidate = self.snapshot()
            for i in indices:
                candidate[PARAM_DEFS[i].name] = PARAM_DEFS[i].default
            err = _ordering_error(candidate)
            if err is not None:
                raise ParamError(f"{name}: reset to default rejected, {err}")
            for i in indices:
                d = PARAM_DEFS[i]
                if self._values[i] != d.default:
                    self._values[i] = d.default
                    changed.append((d.name, d.default))
            if changed:
                self._autosave()
        self._notify(changed)

    def on_change(self, callback: Listener) -> Callable[[], None]:
        """Call ``callback(name, value)`` after every change; returns an unsubscribe function.

        Listeners run after the value is stored and saved, outside the store's lock; an
        exception from a listener propagates to the caller of ``set``/``reset``.
        """
        with self._lock:
            self._listeners.append(callback)

        def unsubscribe() -> None:
            with self._lock, contextlib.suppress(ValueError):
                self._listeners.remove(callback)

        return unsubscribe

    def _notify(self, changes: list[tuple[str, Number]]) -> None:
        with self._lock:
            listeners = list(self._listeners)
        for name, value in changes:
            for cb in listeners:
                cb(name, value)

    # --- persistence ---------------------------------------------------------------------
    def save(self) -> Path | None:
        """Write the non-default values to ``<state_dir>/params.json`` atomically
        (``vehicle_sim.persist.write_atomic``: temp file, fsync, the old file kept as
        ``params.json.prev``, rename, fsync of the directory). Returns the path, or None without
        a state dir. Raises OSError if the file cannot be written."""
        if self.path is None or self.state_dir is None:
            return None
        with self._lock:
            changed = {d.name: v for d, v in zip(PARAM_DEFS, self._values, strict=True)
                       if v != d.default}
            payload = {"format": FILE_FORMAT, "params": changed}
            text = json.dumps(payload, indent=2, sort_keys=True) + "\n"
            return write_atomic(self.path, text.encode("utf-8"))

    def _autosave(self) -> None:
        if self.path is None:
            return
        try:
            self.save()
        except OSError as exc:
            self.warnings.append(f"{self.path}: could not save parameters ({exc})")

    def _load(self, path: Path) -> None:
        entries, warnings = read_with_fallback(path, _parse_entries)
        self.warnings.extend(w if entries is not None else f"{w}; using defaults"
                             for w in warnings)
        if entries is None:
            return
        for name, value in entries.items():
            if name not in PARAM_INDEX:
                self.warnings.append(f"{path}: unknown parameter {name!r} ignored")
                continue
            try:
                self._values[PARAM_INDEX[name]] = _check_value(PARAM_DEFS[PARAM_INDEX[name]], value)
            except ParamError as exc:
                self.warnings.append(f"{path}: {exc}; using the default")
        values = self.snapshot()
        for group in ORDERED_GROUPS:  # groups are disjoint, and their defaults are ordered
            err = _group_error(group, values)
            if err is not None:
                for n in group:
                    self._values[PARAM_INDEX[n]] = PARAM_DEFS[PARAM_INDEX[n]].default
                self.warnings.append(f"{path}: {err}; using the defaults for {', '.join(group)}")

    # --- mapping into the simulator ------------------------------------------------------
    def _mapped(self, prefix: str) -> dict[str, Any]:
        with self._lock:
            values = list(self._values)
        return {d.target[len(prefix):]: d.to_sim(v) for d, v in zip(PARAM_DEFS, values,
                                                                    strict=True)
                if d.target.startswith(prefix)}

    def controller_gains(self, base: ControllerGains = DEFAULT_GAINS) -> ControllerGains:
        """``base`` with every gain that a parameter maps to replaced (rad, N, SI units)."""
        return base._replace(**{k: float(v) for k, v in self._mapped("ControllerGains.").items()})

    def estimator_params(self, base: EstimatorParams = DEFAULT_ESTIMATOR) -> EstimatorParams:
        """``base`` with the EKF2_* settings applied."""
        return base._replace(**{k: float(v) for k, v in self._mapped("EstimatorParams.").items()})

    def sensor_params(self, base: SensorParams = DEFAULT_SENSORS) -> SensorParams:
        """``base`` with QT_GPS_DELAY applied as gps_latency_s (s)."""
        return base._replace(**{k: float(v) for k, v in self._mapped("SensorParams.").items()})

    def controller_mode(self) -> str:
        """``"paper"`` or ``"feedforward"`` (TRJ_CTRL_MODE)."""
        return PARAM_DEFS[PARAM_INDEX["TRJ_CTRL_MODE"]].to_sim(self.get("TRJ_CTRL_MODE"))

    def ramp(self) -> str:
        """The speed ramp name from ``trajectory.RAMP_TYPES`` (TRJ_RAMP)."""
        return PARAM_DEFS[PARAM_INDEX["TRJ_RAMP"]].to_sim(self.get("TRJ_RAMP"))

    def nav_settings(self) -> dict[str, Any]:
        """Trajectory-generation and mission settings: v_cr_mps, climb_rate_mps,
        sink_rate_mps, land_speed_mps (m/s), ramp (name), t_alter_s (s), takeoff_alt_m,
        rtl_return_alt_m (m above home), acceptance_radius_m (m)."""
        return self._mapped("nav.")

    def battery_settings(self) -> dict[str, Any]:
        """Keyword arguments for ``battery.Battery``: capacity_mah, n_cells,
        internal_resistance_ohm."""
        return {
            "capacity_mah": float(self.get("QT_BAT_CAPACITY")),
            "n_cells": int(self.get("BAT1_N_CELLS")),
            "internal_resistance_ohm": float(self.get("QT_BAT_R_PACK")),
        }


def _parse_entries(data: bytes) -> dict[str, Any]:
    """The {name: value} entries of a params file; ValueError if it is not one."""
    parsed = json.loads(data.decode("utf-8"))
    if not isinstance(parsed, dict):
        raise ValueError("not a JSON object")
    if "params" in parsed:
        if not isinstance(parsed["params"], dict):
            raise ValueError("'params' is not a JSON object")
        return parsed["params"]
    # tolerate a hand-written flat {name: value} file
    return {k: v for k, v in parsed.items() if k != "format"}
