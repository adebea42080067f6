"""PX4-style parameter table for the simulated vehicle, persisted in a state directory.

The MAVLink parameter protocol (PARAM_REQUEST_LIST, PARAM_REQUEST_READ by name or index,
PARAM_SET) is served from a ``ParamStore``; this module itself is pure (no MAVLink imports).

* ``PARAM_DEFS``: every parameter as a frozen ``ParamDef``, sorted by name; a parameter's
  MAVLink index is its position in that order. Names follow PX4 where PX4 has the concept and
  use ``TRJ_*`` for the paper's own trajectory-controller settings. Each definition says where
  its value goes (``target``, e.g. ``"ControllerGains.alpha_max_rad"``) and how its unit is
  converted on the way (``convert``, e.g. degrees -> radians). Defaults of mapped parameters are
  derived from ``params.py`` so that a fresh store reproduces ``DEFAULT_GAINS``,
  ``DEFAULT_SENSORS`` and ``DEFAULT_ESTIMATOR`` exactly.
* ``ParamStore``: the current values, validation, change listeners, atomic JSON persistence
  (``<state_dir>/params.json``, only values that differ from the default are written, as PX4
  does) and the mapping into the simulator's parameter sets.
* ``encode_value`` / ``decode_value``: PX4's wire encoding of PARAM_VALUE.param_value. REAL32
  travels as a float; INT32 travels bit-for-bit in the float field (MAVLink's bytewise
  encoding), so an INT32 value may look like any float on the wire, NaN included.
  ``encode_bytes`` / ``decode_bytes`` do the same on the raw 4 bytes.

REAL32 values are held in double precision, but the wire carries float32: a REAL32 value that
is indistinguishable in float32 from the current value, the default or a bound is taken to be
exactly that value, so writing back what a ground station read never changes anything.
"""

from __future__ import annotations

import contextlib
import json
import math
import numbers
import os
import struct
import tempfile
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flightplan.nav_params import INT32, NAV_PARAMS, REAL32, NavParam
from flightplan.trajectory import RAMP_TYPES
from flightplan.wire import MAV_PARAM_TYPE, PARAM_TYPES
from vehicle_sim.plant.params import (
    CONTROLLER_MODES,
    DEFAULT_ESTIMATOR,
    DEFAULT_GAINS,
    DEFAULT_SENSORS,
    ControllerGains,
    EstimatorParams,
    SensorParams,
)

__all__ = [
    "REAL32",
    "INT32",
    "MAX_NAME_LEN",
    "PARAMS_FILE",
    "ParamError",
    "ParamDef",
    "PARAM_DEFS",
    "NAV_KEYS",
    "ParamStore",
]

MAX_NAME_LEN = 16  # PARAM_VALUE.param_id is char[16]
PARAMS_FILE = "params.json"
FILE_FORMAT = 1

#: Keys of ``ParamStore.nav_settings()``.
NAV_KEYS: tuple[str, ...] = (
    "v_cr_mps", "climb_rate_mps", "sink_rate_mps", "land_speed_mps", "ramp", "t_alter_s",
    "takeoff_alt_m", "rtl_return_alt_m", "acceptance_radius_m",
)

Number = int | float
Listener = Callable[[str, Number], None]


class ParamError(ValueError):
    """A parameter name, index or value was rejected; the message names the parameter."""


# --------------------------------------------------------------------------------------
# unit conversions: parameter unit -> simulator unit, and back
# --------------------------------------------------------------------------------------
def _identity(v: float) -> float:
    return float(v)


def _ramp_name(v: float) -> str:
    return RAMP_TYPES[int(v)]


def _mode_name(v: float) -> str:
    return CONTROLLER_MODES[int(v)]


_TO_SIM: dict[str, Callable[[float], Any]] = {
    "": _identity,
    "deg2rad": math.radians,            # deg -> rad, deg/s -> rad/s
    "ms2s": lambda v: float(v) / 1000.0,  # ms -> s
    "ramp_name": _ramp_name,            # index -> trajectory.RAMP_TYPES name
    "mode_name": _mode_name,            # index -> params.CONTROLLER_MODES name
}
_FROM_SIM: dict[str, Callable[[float], float]] = {
    "": _identity,
    "deg2rad": math.degrees,
    "ms2s": lambda v: float(v) * 1000.0,
}


def _param_unit_default(sim_value: float, convert: str) -> float:
    """The shortest decimal in the parameter's unit that converts back to ``sim_value`` exactly
    (so 30 deg rather than 29.999999999999996 deg for radians(30))."""
    to_sim, from_sim = _TO_SIM[convert], _FROM_SIM[convert]
    raw = from_sim(sim_value)
    for digits in range(16):
        candidate = round(raw, digits)
        if to_sim(candidate) == sim_value:
            return candidate
    if to_sim(raw) != sim_value:
        raise ValueError(f"conversion {convert!r} cannot represent {sim_value!r} exactly")
    return raw


@dataclass(frozen=True)
class ParamDef:
    """One parameter: its wire name and type, default and bounds (in ``unit``), meaning, and
    where its value goes in the simulator.

    ``target`` is ``"<ParamSetClass>.<field>"`` (``ControllerGains``, ``SensorParams``,
    ``EstimatorParams``), ``"nav.<key>"`` for ``ParamStore.nav_settings()``, ``"mode"`` for
    ``ParamStore.controller_mode()``, or ``""`` for parameters read by name elsewhere (failsafe
    and battery logic). ``convert`` names the unit conversion applied on the way
    (``""`` none, ``"deg2rad"``, ``"ms2s"``, ``"ramp_name"``, ``"mode_name"``).
    """

    name: str
    type: str
    default: Number
    min: Number
    max: Number
    unit: str
    description: str
    target: str = ""
    convert: str = ""

    def __post_init__(self) -> None:
        if not (0 < len(self.name) <= MAX_NAME_LEN) or not all(
            c.isascii() and (c.isupper() or c.isdigit() or c == "_") for c in self.name
        ):
            raise ValueError(f"{self.name!r}: name must be 1-{MAX_NAME_LEN} of A-Z, 0-9, _")
        if self.type not in PARAM_TYPES:
            raise ValueError(f"{self.name}: type must be one of {PARAM_TYPES} (got {self.type!r})")
        if self.convert not in _TO_SIM:
            raise ValueError(f"{self.name}: unknown conversion {self.convert!r}")
        for label, v in (("default", self.default), ("min", self.min), ("max", self.max)):
            if isinstance(v, bool) or not math.isfinite(v):
                raise ValueError(f"{self.name}: {label} must be a finite number (got {v!r})")
            if self.type == INT32 and not isinstance(v, int):
                raise ValueError(f"{self.name}: INT32 {label} must be an int (got {v!r})")
        if not self.min <= self.default <= self.max:
            raise ValueError(
                f"{self.name}: default {self.default} outside [{self.min}, {self.max}]")

    @property
    def mav_type(self) -> int:
        """The MAVLink MAV_PARAM_TYPE value (6 INT32, 9 REAL32)."""
        return MAV_PARAM_TYPE[self.type]

    def to_sim(self, value: Number) -> Any:
        """Convert a value of this parameter (in ``unit``) into the simulator's unit."""
        return _TO_SIM[self.convert](value)


# --------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------
_SETS: dict[str, Any] = {
    "ControllerGains": DEFAULT_GAINS,
    "SensorParams": DEFAULT_SENSORS,
    "EstimatorParams": DEFAULT_ESTIMATOR,
}


def _real(name: str, default: float, lo: float, hi: float, unit: str, desc: str,
          target: str = "", convert: str = "") -> ParamDef:
    return ParamDef(name, REAL32, float(default), float(lo), float(hi), unit, desc, target,
                    convert)


def _int(name: str, default: int, lo: int, hi: int, unit: str, desc: str, target: str = "",
         convert: str = "") -> ParamDef:
    return ParamDef(name, INT32, default, lo, hi, unit, desc, target, convert)


def _mapped(name: str, target: str, lo: float, hi: float, unit: str, desc: str,
            convert: str = "") -> ParamDef:
    """A REAL32 whose default is the params.py default of ``target`` in the parameter's unit."""
    cls, field = target.split(".")
    default = _param_unit_default(getattr(_SETS[cls], field), convert)
    return _real(name, default, lo, hi, unit, desc, target, convert)


def _nav_def(p: NavParam) -> ParamDef:
    """The store's entry for a navigation parameter of ``flightplan.nav_params``."""
    return ParamDef(p.name, p.type, p.default, p.min, p.max, p.unit, p.description,
                    "nav." + p.nav_key if p.nav_key else "",
                    "ramp_name" if p.nav_key == "ramp" else "")


_G = "ControllerGains."
_E = "EstimatorParams."
_S = "SensorParams."

_UNSORTED: tuple[ParamDef, ...] = (
    # --- navigation and trajectory generation -------------------------------------------
    *(_nav_def(p) for p in NAV_PARAMS),
    _int("TRJ_CTRL_MODE", CONTROLLER_MODES.index("feedforward"), 0, len(CONTROLLER_MODES) - 1,
         "", "Trajectory controller: 0 paper (section VI), 1 feedforward", "mode", "mode_name"),
    # --- trajectory controller, section VI.A/B -----------------------------------------
    _mapped("MPC_TILTMAX_AIR", _G + "alpha_max_rad", 1.0, 89.0, "deg",
            "Maximum tilt alpha_max", "deg2rad"),
    _mapped("TRJ_THR_MIN", _G + "thr_min_n", 0.0, 100.0, "N", "Minimum collective thrust"),
    _mapped("TRJ_THR_MAX", _G + "thr_max_n", 0.0, 100.0, "N", "Maximum collective thrust"),
    _mapped("TRJ_KP_XY", _G + "k_p_xy", 0.0, 10.0, "rad/m", "Horizontal position gain k_p"),
    _mapped("TRJ_KP_Z", _G + "k_p_z", 0.0, 100.0, "N/m", "Vertical position gain"),
    _mapped("TRJ_KIH", _G + "k_ih", 0.0, 10.0, "rad/(m s)",
            "Horizontal integral gain k_ih, moving away from the target"),
    _mapped("TRJ_KIL", _G + "k_il", 0.0, 10.0, "rad/(m s)",
            "Horizontal integral gain k_il, approaching the target"),
    _mapped("TRJ_KIH_Z", _G + "k_ih_z", 0.0, 100.0, "N/(m s)",
            "Vertical integral gain, moving away from the target"),
    _mapped("TRJ_KIL_Z", _G + "k_il_z", 0.0, 100.0, "N/(m s)",
            "Vertical integral gain, approaching the target"),
    _mapped("TRJ_I_XY_LIM", _G + "i_xy_limit_rad", 0.0, 1.5, "rad",
            "Horizontal integrator limit"),
    _mapped("TRJ_I_Z_LIM", _G + "i_z_limit_n", 0.0, 100.0, "N", "Vertical integrator limit"),
    _mapped("TRJ_KV", _G + "k_v", 0.0, 10.0, "rad/(m/s)", "Horizontal velocity damping k_v"),
    _mapped("TRJ_KA", _G + "k_a", 0.0, 10.0, "rad/(m/s^2)",
            "Horizontal acceleration damping k_a"),
    _mapped("TRJ_KV_Z", _G + "k_v_z", 0.0, 100.0, "N/(m/s)", "Vertical velocity damping"),
    _mapped("TRJ_KA_Z", _G + "k_a_z", 0.0, 100.0, "N/(m/s^2)", "Vertical acceleration damping"),
    _mapped("TRJ_EZ_ERR", _G + "e_z_err_m", 0.01, 100.0, "m",
            "Altitude-loss threshold e_z^err (z_loss)"),
    # --- feedforward controller (beyond the paper) ---------------------------------------
    _mapped("TRJ_FF_KP_XY", _G + "ff_k_p_xy", 0.0, 50.0, "1/s^2",
            "Feedforward mode horizontal position gain"),
    _mapped("TRJ_FF_KV_XY", _G + "ff_k_v_xy", 0.0, 50.0, "1/s",
            "Feedforward mode horizontal velocity gain"),
    _mapped("TRJ_FF_KI_XY", _G + "ff_k_i_xy", 0.0, 50.0, "1/s^3",
            "Feedforward mode horizontal integral gain"),
    _mapped("TRJ_FF_KP_Z", _G + "ff_k_p_z", 0.0, 50.0, "1/s^2",
            "Feedforward mode vertical position gain"),
    _mapped("TRJ_FF_KV_Z", _G + "ff_k_v_z", 0.0, 50.0, "1/s",
            "Feedforward mode vertical velocity gain"),
    _mapped("TRJ_FF_KI_Z", _G + "ff_k_i_z", 0.0, 50.0, "1/s^3",
            "Feedforward mode vertical integral gain"),
    _mapped("TRJ_FF_I_LIM", _G + "ff_i_limit_mps2", 0.0, 20.0, "m/s^2",
            "Feedforward mode integrator limit"),
    # --- attitude and rate control (500 Hz); roll gains apply to pitch as well -----------
    _mapped("MC_ROLL_P", _G + "k_att", 0.0, 50.0, "1/s",
            "Roll and pitch angle gain (angle error -> rate command)"),
    _mapped("MC_YAW_P", _G + "k_att_yaw", 0.0, 50.0, "1/s", "Yaw angle gain"),
    _mapped("MC_ROLLRATE_P", _G + "k_rate", 0.0, 500.0, "1/s",
            "Roll and pitch rate gain (times inertia -> torque)"),
    _mapped("MC_ROLLRATE_I", _G + "k_rate_i", 0.0, 500.0, "1/s^2",
            "Roll and pitch rate integral gain"),
    _mapped("MC_ROLLRATE_D", _G + "k_rate_d", 0.0, 50.0, "",
            "Roll and pitch rate derivative gain"),
    _mapped("MC_YAWRATE_P", _G + "k_rate_yaw", 0.0, 200.0, "1/s", "Yaw rate gain"),
    _mapped("MC_ROLLRATE_MAX", _G + "rate_max_radps", 1.0, 1800.0, "deg/s",
            "Maximum roll and pitch rate", "deg2rad"),
    _mapped("MC_YAWRATE_MAX", _G + "yaw_rate_max_radps", 1.0, 1800.0, "deg/s",
            "Maximum yaw rate", "deg2rad"),
    # --- estimator -----------------------------------------------------------------------
    _mapped("EKF2_GPS_DELAY", _S + "gps_latency_s", 0.0, 2000.0, "ms",
            "GPS delay t_p: the simulated GPS latency, which the delayed-GPS filter "
            "looks back by (its ring buffer is sized from it)", "ms2s"),
    _mapped("EKF2_GPS_P_NOISE", _E + "gps_pos_sigma_m", 0.01, 10.0, "m",
            "GPS position measurement noise assumed by the filter (1 sigma)"),
    _mapped("EKF2_GPS_V_NOISE", _E + "gps_vel_sigma_mps", 0.01, 5.0, "m/s",
            "GPS velocity measurement noise assumed by the filter (1 sigma)"),
    _mapped("EKF2_BARO_NOISE", _E + "baro_sigma_m", 0.01, 15.0, "m",
            "Barometric altitude noise assumed by the filter (1 sigma)"),
    _mapped("EKF2_ACC_NOISE", _E + "acc_noise_psd", 1.0e-6, 10.0, "(m/s^2)^2/Hz",
            "Acceleration process noise PSD of the filter (a PSD, not PX4's amplitude)"),
    _int("EKF2_DELAY_COMP", int(DEFAULT_ESTIMATOR.delay_compensation), 0, 1, "",
         "1: fuse GPS against the buffered state of its own time; 0: naive filter",
         _E + "delay_compensation"),
    # --- failsafes (PX4 names, numbering and defaults; see vehicle_sim.commander.failsafe) --------
    _real("COM_OF_LOSS_T", 1.0, 0.0, 60.0, "s", "Offboard setpoint loss time before the "
          "COM_OBL_RC_ACT failsafe"),
    _int("COM_OBL_RC_ACT", 0, 0, 7, "", "Offboard loss action: 0 position, 1 altitude, "
         "2 stabilized (all three: position hold, no RC here), 3 return, 4 land, 5 hold, "
         "6 terminate, 7 disarm"),
    _real("COM_DISARM_LAND", 2.0, -1.0, 20.0, "s",
          "Auto-disarm time after a landing (any mode, after a takeoff); <= 0: off"),
    _real("COM_DISARM_PRFLT", 10.0, -1.0, 60.0, "s",
          "Auto-disarm time when armed on the ground without taking off; <= 0: off"),
    _int("COM_LOW_BAT_ACT", 3, 0, 3, "", "Battery failsafe: 0 warning, 1 return (deprecated), "
         "2 land at critical, 3 return at critical and land at emergency"),
    _real("BAT_LOW_THR", 0.15, 0.12, 0.5, "", "Low battery threshold (remaining, 0..1)"),
    _real("BAT_CRIT_THR", 0.07, 0.05, 0.25, "", "Critical battery threshold (remaining, 0..1)"),
    _real("BAT_EMERGEN_THR", 0.05, 0.03, 0.1, "",
          "Emergency battery threshold (remaining, 0..1)"),
    _int("GF_ACTION", 2, 0, 5, "", "Geofence action: 0 none, 1 warning, 2 hold, 3 return, "
         "4 terminate, 5 land"),
    _real("GF_MAX_HOR_DIST", 0.0, 0.0, 10000.0, "m", "Geofence horizontal radius; 0: off"),
    _real("GF_MAX_VER_DIST", 0.0, 0.0, 10000.0, "m", "Geofence height above home; 0: off"),
    _int("COM_DL_LOSS_T", 10, 5, 300, "s", "GCS heartbeat loss time before NAV_DLL_ACT"),
    _int("NAV_DLL_ACT", 0, 0, 6, "", "GCS link loss action: 0 disabled, 1 hold, 2 return, "
         "3 land, 5 terminate, 6 disarm (4 is not used: taken as hold)"),
    # --- battery and system --------------------------------------------------------------
    _real("BAT1_CAPACITY", 5000.0, 100.0, 100000.0, "mAh", "Battery capacity"),
    _int("BAT1_N_CELLS", 4, 1, 16, "", "Number of cells in series"),
    _real("BAT1_R_INTERNAL", 0.02, 0.0, 1.0, "Ohm", "Battery pack internal resistance"),
    _int("MAV_SYS_ID", 1, 1, 254, "", "MAVLink system ID, from the next start (--sysid "
         "other than 1 overrides it)"),
)

#: All parameters, sorted by name; the MAVLink index of a parameter is its position here.
PARAM_DEFS: tuple[ParamDef, ...] = tuple(sorted(_UNSORTED, key=lambda d: d.name))
_INDEX: dict[str, int] = {d.name: i for i, d in enumerate(PARAM_DEFS)}
if len(_INDEX) != len(PARAM_DEFS):  # pragma: no cover - table integrity
    raise RuntimeError("paramstore: duplicate parameter names")

#: Groups that must stay strictly increasing (checked on set and load).
_ORDERED: tuple[tuple[str, ...], ...] = (
    ("TRJ_THR_MIN", "TRJ_THR_MAX"),
    ("BAT_EMERGEN_THR", "BAT_CRIT_THR", "BAT_LOW_THR"),
)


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
        return _INDEX[name]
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
    for group in _ORDERED:
        err = _group_error(group, values)
        if err is not None:
            return err
    return None


class ParamStore:
    """Current parameter values, persisted in ``<state_dir>/params.json``.

    Without a state dir the store lives in memory only. Loading never raises: unreadable or
    corrupt files (renamed to ``params.json.corrupt``), unknown names and invalid values are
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
        """Write the non-default values to ``<state_dir>/params.json`` atomically (temp file in
        the same directory, fsync, os.replace). Returns the path, or None without a state dir.
        Raises OSError if the file cannot be written."""
        if self.path is None or self.state_dir is None:
            return None
        with self._lock:
            changed = {d.name: v for d, v in zip(PARAM_DEFS, self._values, strict=True)
                       if v != d.default}
            payload = {"format": FILE_FORMAT, "params": changed}
            self.state_dir.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=".params.", suffix=".tmp", dir=self.state_dir)
            try:
                with os.fdopen(fd, "w", encoding="utf-8") as f:
                    json.dump(payload, f, indent=2, sort_keys=True)
                    f.write("\n")
                    f.flush()
                    os.fsync(f.fileno())
                os.replace(tmp, self.path)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
                raise
            _fsync_dir(self.state_dir)
            return self.path

    def _autosave(self) -> None:
        if self.path is None:
            return
        try:
            self.save()
        except OSError as exc:
            self.warnings.append(f"{self.path}: could not save parameters ({exc})")

    def _load(self, path: Path) -> None:
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return
        except (OSError, UnicodeDecodeError) as exc:
            self.warnings.append(f"{path}: unreadable ({exc}); using defaults")
            return
        try:
            data = json.loads(text)
        except (ValueError, RecursionError) as exc:
            self._set_aside(path, f"corrupt JSON ({exc})")
            return
        if not isinstance(data, dict):
            self._set_aside(path, "not a JSON object")
            return
        if "params" in data:
            entries = data["params"]
            if not isinstance(entries, dict):
                self._set_aside(path, "'params' is not a JSON object")
                return
        else:  # tolerate a hand-written flat {name: value} file
            entries = {k: v for k, v in data.items() if k != "format"}
        for name, value in entries.items():
            if name not in _INDEX:
                self.warnings.append(f"{path}: unknown parameter {name!r} ignored")
                continue
            try:
                self._values[_INDEX[name]] = _check_value(PARAM_DEFS[_INDEX[name]], value)
            except ParamError as exc:
                self.warnings.append(f"{path}: {exc}; using the default")
        values = self.snapshot()
        for group in _ORDERED:  # groups are disjoint, and their defaults are ordered
            err = _group_error(group, values)
            if err is not None:
                for n in group:
                    self._values[_INDEX[n]] = PARAM_DEFS[_INDEX[n]].default
                self.warnings.append(f"{path}: {err}; using the defaults for {', '.join(group)}")

    def _set_aside(self, path: Path, why: str) -> None:
        """Record a warning and move an unusable file out of the way (so a later save does
        not silently destroy it)."""
        backup = path.with_name(path.name + ".corrupt")
        try:
            os.replace(path, backup)
            where = f"moved to {backup.name}"
        except OSError:
            where = "left in place"
        self.warnings.append(f"{path}: {why}; {where}; using defaults")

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
        """``base`` with EKF2_GPS_DELAY applied as gps_latency_s (s)."""
        return base._replace(**{k: float(v) for k, v in self._mapped("SensorParams.").items()})

    def controller_mode(self) -> str:
        """``"paper"`` or ``"feedforward"`` (TRJ_CTRL_MODE)."""
        return PARAM_DEFS[_INDEX["TRJ_CTRL_MODE"]].to_sim(self.get("TRJ_CTRL_MODE"))

    def ramp(self) -> str:
        """The speed ramp name from ``trajectory.RAMP_TYPES`` (TRJ_RAMP)."""
        return PARAM_DEFS[_INDEX["TRJ_RAMP"]].to_sim(self.get("TRJ_RAMP"))

    def nav_settings(self) -> dict[str, Any]:
        """Trajectory-generation and mission settings: v_cr_mps, climb_rate_mps,
        sink_rate_mps, land_speed_mps (m/s), ramp (name), t_alter_s (s), takeoff_alt_m,
        rtl_return_alt_m (m above home), acceptance_radius_m (m)."""
        return self._mapped("nav.")

    def battery_settings(self) -> dict[str, Any]:
        """Keyword arguments for ``battery.Battery``: capacity_mah, n_cells,
        internal_resistance_ohm."""
        return {
            "capacity_mah": float(self.get("BAT1_CAPACITY")),
            "n_cells": int(self.get("BAT1_N_CELLS")),
            "internal_resistance_ohm": float(self.get("BAT1_R_INTERNAL")),
        }


def _fsync_dir(directory: Path) -> None:
    """Best-effort fsync of a directory so a rename survives a power cut (POSIX only)."""
    flags = getattr(os, "O_DIRECTORY", None)
    if flags is None:  # pragma: no cover - Windows
        return
    try:
        fd = os.open(directory, os.O_RDONLY | flags)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
