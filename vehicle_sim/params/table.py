"""The PX4-style parameter table of the simulated vehicle: every parameter's definition.

``PARAM_DEFS``: every parameter as a frozen ``ParamDef``, sorted by name; a parameter's MAVLink
index is its position in that order. A param with a PX4 name has PX4's meaning, unit, type, default
and range (PX4 v1.16's parameter metadata; the default a PX4 multicopter gets where ROMFS
rc.mc_defaults or PX4 SITL's start script sets one, each said in its description); the project's own
params are ``TRJ_*`` (the paper's trajectory controller and generator) and ``QT_*`` (the rest), and
say "not in PX4". A bound PX4 does not give is infinite. Each definition says where its value goes
(``target``, e.g. ``"ControllerGains.alpha_max_rad"``) and how its unit is converted on the way
(``convert``, e.g. degrees -> radians). Defaults of mapped parameters are derived from
``vehicle_sim.plant.params`` so that a fresh store reproduces ``DEFAULT_GAINS``, ``DEFAULT_SENSORS``
and ``DEFAULT_ESTIMATOR`` exactly. The navigation parameters come from ``flightplan.nav_params``
(the ground station reads the same table). Pure: no MAVLink I/O.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from flightplan.nav_params import (
    INT32,
    NAV_PARAMS,
    PROJECT_NOTE,
    PROJECT_PREFIXES,
    REAL32,
    NavParam,
)
from flightplan.trajectory import RAMP_TYPES
from flightplan.wire import MAV_PARAM_TYPE, PARAM_TYPES
from vehicle_sim.plant.params import (
    CONTROLLER_MODES,
    DEFAULT_ESTIMATOR,
    DEFAULT_GAINS,
    DEFAULT_SENSORS,
)

__all__ = [
    "REAL32",
    "INT32",
    "MAX_NAME_LEN",
    "ParamDef",
    "PARAM_DEFS",
    "NAV_KEYS",
    "ORDERED_GROUPS",
    "PARAM_INDEX",
]

MAX_NAME_LEN = 16  # PARAM_VALUE.param_id is char[16]
#: a bound PX4's metadata does not give (no min or no max): not served, not enforced
_UNBOUNDED = math.inf

#: Keys of ``ParamStore.nav_settings()`` (the fields of ``NavigatorSettings`` params carry).
NAV_KEYS: tuple[str, ...] = (
    "v_cr_mps", "climb_rate_mps", "sink_rate_mps", "land_speed_mps", "ramp", "t_alter_s",
    "takeoff_alt_m", "rtl_return_alt_m", "acceptance_radius_m",
)

Number = int | float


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
    "us2s": lambda v: float(v) / 1.0e6,   # us -> s
    "ramp_name": _ramp_name,            # index -> trajectory.RAMP_TYPES name
    "mode_name": _mode_name,            # index -> params.CONTROLLER_MODES name
}
_FROM_SIM: dict[str, Callable[[float], float]] = {
    "": _identity,
    "deg2rad": math.degrees,
    "ms2s": lambda v: float(v) * 1000.0,
    "us2s": lambda v: float(v) * 1.0e6,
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
            unbounded = (label == "min" and v == -math.inf) or (label == "max" and v == math.inf)
            if isinstance(v, bool) or not (math.isfinite(v) or
                                           (unbounded and self.type == REAL32)):
                raise ValueError(f"{self.name}: {label} must be a finite number (got {v!r})")
            if self.type == INT32 and not isinstance(v, int):
                raise ValueError(f"{self.name}: INT32 {label} must be an int (got {v!r})")
        if self.project != (PROJECT_NOTE in self.description):
            raise ValueError(f"{self.name}: a {'/'.join(PROJECT_PREFIXES)} param, and only such "
                             f"a param, says {PROJECT_NOTE!r} in its description")
        if not self.min <= self.default <= self.max:
            raise ValueError(
                f"{self.name}: default {self.default} outside [{self.min}, {self.max}]")

    @property
    def project(self) -> bool:
        """True for this project's own params (``TRJ_``, ``QT_``: not in PX4)."""
        return self.name.startswith(PROJECT_PREFIXES)

    @property
    def mav_type(self) -> int:
        """The MAVLink MAV_PARAM_TYPE value (6 INT32, 9 REAL32)."""
        return MAV_PARAM_TYPE[self.type]

    def to_sim(self, value: Number) -> Any:
        """Convert a value of this parameter (in ``unit``) into the simulator's unit."""
        return _TO_SIM[self.convert](value)

    def from_sim(self, value: float) -> float:
        """Convert a simulator value (SI units) into this parameter's unit."""
        if self.convert not in _FROM_SIM:
            raise ValueError(f"{self.name}: a {self.convert} value has no numeric inverse")
        return _FROM_SIM[self.convert](value)


# --------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------
_SETS: dict[str, Any] = {
    "ControllerGains": DEFAULT_GAINS,
    "SensorParams": DEFAULT_SENSORS,
    "EstimatorParams": DEFAULT_ESTIMATOR,
}


def _desc(name: str, desc: str) -> str:
    """``desc``, for a project param (TRJ_, QT_) with the note that PX4 has no such param."""
    if name.startswith(PROJECT_PREFIXES) and PROJECT_NOTE not in desc:
        return f"{desc}; {PROJECT_NOTE}"
    return desc


def _real(name: str, default: float, lo: float, hi: float, unit: str, desc: str,
          target: str = "", convert: str = "") -> ParamDef:
    return ParamDef(name, REAL32, float(default), float(lo), float(hi), unit, _desc(name, desc),
                    target, convert)


def _int(name: str, default: int, lo: int, hi: int, unit: str, desc: str, target: str = "",
         convert: str = "") -> ParamDef:
    return ParamDef(name, INT32, default, lo, hi, unit, _desc(name, desc), target, convert)


def _mapped(name: str, target: str, lo: float, hi: float, unit: str, desc: str,
            convert: str = "") -> ParamDef:
    """A REAL32 whose default is the plant.params default of ``target`` in the parameter's unit."""
    cls, field = target.split(".")
    default = _param_unit_default(getattr(_SETS[cls], field), convert)
    return _real(name, default, lo, hi, unit, desc, target, convert)


def _nav_def(p: NavParam) -> ParamDef:
    """The store's entry for a navigation parameter of ``flightplan.nav_params``."""
    return ParamDef(p.name, p.type, p.default, p.min, p.max, p.unit, _desc(p.name, p.description),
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
    _mapped("MPC_TILTMAX_AIR", _G + "alpha_max_rad", 20.0, 89.0, "deg",
            "Maximum tilt in the air: the paper's alpha_max", "deg2rad"),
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
    # --- attitude and rate control (500 Hz): PX4's params, units and defaults; the rate loop's
    #     output is PX4's normalized torque (control.torque_scale_nm) ---------------------
    _mapped("MC_ROLL_P", _G + "k_att", 0.0, 12.0, "1/s",
            "Roll P gain: rate command (rad/s) per rad of roll error"),
    _mapped("MC_PITCH_P", _G + "k_att_pitch", 0.0, 12.0, "1/s",
            "Pitch P gain: rate command (rad/s) per rad of pitch error"),
    _mapped("MC_YAW_P", _G + "k_att_yaw", 0.0, 5.0, "1/s",
            "Yaw P gain: rate command (rad/s) per rad of yaw error"),
    _mapped("MC_ROLLRATE_P", _G + "rate_p_roll", 0.01, 0.5, "",
            "Roll rate P gain: normalized torque per rad/s of rate error"),
    _mapped("MC_ROLLRATE_I", _G + "rate_i_roll", 0.0, _UNBOUNDED, "",
            "Roll rate I gain (the integral is held within +-0.3 normalized torque)"),
    _mapped("MC_ROLLRATE_D", _G + "rate_d_roll", 0.0, 0.01, "",
            "Roll rate D gain, on the measured angular acceleration"),
    _mapped("MC_ROLLRATE_K", _G + "rate_k_roll", 0.01, 5.0, "",
            "Roll rate controller gain: scales the P, I and D terms"),
    _mapped("MC_PITCHRATE_P", _G + "rate_p_pitch", 0.01, 0.6, "",
            "Pitch rate P gain: normalized torque per rad/s of rate error"),
    _mapped("MC_PITCHRATE_I", _G + "rate_i_pitch", 0.0, _UNBOUNDED, "",
            "Pitch rate I gain (the integral is held within +-0.3 normalized torque)"),
    _mapped("MC_PITCHRATE_D", _G + "rate_d_pitch", 0.0, _UNBOUNDED, "",
            "Pitch rate D gain, on the measured angular acceleration"),
    _mapped("MC_PITCHRATE_K", _G + "rate_k_pitch", 0.01, 5.0, "",
            "Pitch rate controller gain: scales the P, I and D terms"),
    _mapped("MC_YAWRATE_P", _G + "rate_p_yaw", 0.0, 0.6, "",
            "Yaw rate P gain: normalized torque per rad/s of rate error"),
    _mapped("MC_YAWRATE_I", _G + "rate_i_yaw", 0.0, _UNBOUNDED, "",
            "Yaw rate I gain (the integral is held within +-0.3 normalized torque)"),
    _mapped("MC_YAWRATE_K", _G + "rate_k_yaw", 0.01, 5.0, "",
            "Yaw rate controller gain: scales the P and I terms"),
    _mapped("MC_ROLLRATE_MAX", _G + "rate_max_radps", 0.0, 1800.0, "deg/s",
            "Maximum roll rate", "deg2rad"),
    _mapped("MC_PITCHRATE_MAX", _G + "pitch_rate_max_radps", 0.0, 1800.0, "deg/s",
            "Maximum pitch rate", "deg2rad"),
    _mapped("MC_YAWRATE_MAX", _G + "yaw_rate_max_radps", 0.0, 1800.0, "deg/s",
            "Maximum yaw rate", "deg2rad"),
    # --- estimator -----------------------------------------------------------------------
    _mapped("QT_GPS_DELAY", _S + "gps_latency_s", 0.0, 2000.0, "ms",
            "GPS delay t_p: the simulated GPS latency, which the delayed-GPS filter looks back "
            "by (its ring buffer is sized from it); not in PX4, whose EKF2_GPS_DELAY (at most "
            "300 ms) sets only the filter's assumed delay", "ms2s"),
    _mapped("EKF2_GPS_P_NOISE", _E + "gps_pos_sigma_m", 0.01, 10.0, "m",
            "Measurement noise for GNSS position assumed by the filter (1 sigma)"),
    _mapped("QT_GPS_V_NOISE", _E + "gps_vel_sigma_mps", 0.01, 5.0, "m/s",
            "GNSS velocity noise the delayed-GPS filter assumes (1 sigma), matched to the "
            "simulated receiver; not in PX4 (EKF2_GPS_V_NOISE, 0.3 m/s by default, tunes PX4's "
            "EKF2 for real receivers)"),
    _mapped("QT_BARO_NOISE", _E + "baro_sigma_m", 0.01, 15.0, "m",
            "Barometric altitude noise the delayed-GPS filter assumes (1 sigma), matched to "
            "the simulated barometer; not in PX4 (EKF2_BARO_NOISE, 3.5 m by default, tunes "
            "PX4's EKF2 for real barometers)"),
    _mapped("QT_KF_ACC_PSD", _E + "acc_noise_psd", 1.0e-6, 10.0, "(m/s^2)^2/Hz",
            "Acceleration process noise PSD of the delayed-GPS filter; not in PX4 (EKF2_ACC_NOISE "
            "is an IMU noise amplitude of another filter)"),
    _mapped("EKF2_GPS_P_GATE", _E + "gps_pos_gate_sd", 1.0, _UNBOUNDED, "SD",
            "Gate of the GPS position innovation (standard deviations): a fix further off "
            "is not fused (horizontal and vertical separately)"),
    _mapped("EKF2_GPS_V_GATE", _E + "gps_vel_gate_sd", 1.0, _UNBOUNDED, "SD",
            "Gate of the GPS velocity innovation (standard deviations)"),
    _int("EKF2_NOAID_TOUT", 5_000_000, 500_000, 10_000_000, "us",
         "Dead reckoning without GPS position or velocity for longer than this: the "
         "horizontal position is invalid (the position-loss failsafe lands)",
         _E + "noaid_timeout_s", "us2s"),
    _int("QT_DELAY_COMP", int(DEFAULT_ESTIMATOR.delay_compensation), 0, 1, "",
         "1: fuse GPS against the buffered state of its own time; 0: naive filter; not in PX4",
         _E + "delay_compensation"),
    # --- failsafes (PX4 names, numbering and defaults; see vehicle_sim.commander.failsafe) --------
    _real("COM_OF_LOSS_T", 1.0, 0.0, 60.0, "s", "Offboard setpoint loss time before the "
          "COM_OBL_RC_ACT failsafe"),
    _int("COM_OBL_RC_ACT", 0, 0, 7, "", "Offboard loss action: 0 position, 1 altitude, "
         "2 stabilized (all three: position hold, no RC here), 3 return, 4 land, 5 hold, "
         "6 terminate, 7 disarm"),
    _real("QT_OBL_LAND_T", 0.0, 0.0, 300.0, "s", "Offboard loss: land after this long in "
          "the COM_OBL_RC_ACT hold fallback; 0: hold until setpoints return or a mode "
          "change, as PX4 (whose fallback waits for RC); not in PX4"),
    _real("COM_POS_FS_EPH", 5.0, -1.0, 400.0, "m", "Horizontal position uncertainty above "
          "which the position estimate counts as lost (position-loss failsafe); -1: off"),
    _int("SYS_FAILURE_EN", 0, 0, 1, "", "1: accept MAV_CMD_INJECT_FAILURE (simulation only)"),
    _int("QT_FAIL_BAT_LVL", 2, 1, 3, "", "Battery warning level an injected battery "
         "FAILURE_TYPE_WRONG reports: 1 low, 2 critical, 3 emergency; not in PX4"),
    _real("QT_GPS_JUMP", 50.0, 0.0, 100000.0, "m", "Northward offset of every GPS fix "
          "while a GPS FAILURE_TYPE_WRONG is injected; not in PX4"),
    _real("COM_DISARM_LAND", 2.0, -_UNBOUNDED, _UNBOUNDED, "s",
          "Auto-disarm time after a landing (any mode, after a takeoff); <= 0: off"),
    _real("COM_DISARM_PRFLT", 10.0, -_UNBOUNDED, _UNBOUNDED, "s",
          "Auto-disarm time when armed on the ground without taking off; <= 0: off"),
    _int("COM_LOW_BAT_ACT", 3, 0, 3, "", "Battery failsafe: 0 warning, 1 return (deprecated), "
         "2 land at critical, 3 return at critical and land at emergency (3 as PX4 SITL "
         "sets it; PX4's metadata default is 0)"),
    _real("BAT_LOW_THR", 0.15, 0.12, 0.5, "", "Low battery threshold (remaining, 0..1)"),
    _real("BAT_CRIT_THR", 0.07, 0.05, 0.5, "", "Critical battery threshold (remaining, 0..1)"),
    _real("BAT_EMERGEN_THR", 0.05, 0.03, 0.5, "",
          "Emergency battery threshold (remaining, 0..1)"),
    _int("GF_ACTION", 2, 0, 5, "", "Geofence action: 0 none, 1 warning, 2 hold, 3 return, "
         "4 terminate, 5 land"),
    _real("GF_MAX_HOR_DIST", 0.0, 0.0, 10000.0, "m", "Geofence horizontal radius; 0: off"),
    _real("GF_MAX_VER_DIST", 0.0, 0.0, 10000.0, "m", "Geofence height above home; 0: off"),
    _int("COM_DL_LOSS_T", 10, 5, 300, "s", "GCS heartbeat loss time before NAV_DLL_ACT"),
    _int("NAV_DLL_ACT", 0, 0, 6, "", "GCS link loss action: 0 disabled, 1 hold, 2 return, "
         "3 land, 5 terminate, 6 disarm (4 is not used: taken as hold)"),
    # --- commands: orbit limits (PX4 names, units and defaults), COMMAND_INT frames ---------
    _real("MC_ORBIT_RAD_MAX", 1000.0, 1.0, 10000.0, "m", "DO_ORBIT: largest radius; a "
          "radius outside [1 m, this] is refused (\"Orbit radius limit exceeded\")"),
    _int("MC_ORBIT_YAW_MOD", 0, 0, 4, "", "DO_ORBIT yaw behaviour when an orbit starts: 0 "
         "front to centre, 1 hold initial heading, 2 uncontrolled, 3 front tangent, 4 RC"),
    _real("MPC_XY_VEL_MAX", 12.0, 0.0, 20.0, "m/s", "Maximum horizontal velocity (limits "
          "the DO_ORBIT speed)"),
    _int("QT_CMDINT_STRICT", 0, 0, 1, "", "COMMAND_INT frames: 0 the frame is ignored and z "
         "is AMSL (PX4 v1.14-v1.16); 1 any frame but GLOBAL_INT (5) is refused with "
         "COMMAND_UNSUPPORTED_MAV_FRAME (PX4 main). Not in PX4"),
    # --- manual control: MANUAL_CONTROL sticks in Position/Altitude mode and their loss, PX4's
    # names, units, defaults and ranges (vehicle_sim.commander.manual, docs/px4-manual-control.md)
    _real("MPC_VEL_MANUAL", 10.0, 3.0, 20.0, "m/s", "Position mode: horizontal speed at full "
          "stick"),
    _real("MPC_ACC_HOR", 3.0, 2.0, 15.0, "m/s^2", "Position mode: horizontal acceleration by "
          "stick (here manual modes only; auto modes ramp with TRJ_RAMP/TRJ_T_ALTER)"),
    _real("MPC_JERK_MAX", 8.0, 0.5, 500.0, "m/s^3", "Position/Altitude mode: jerk limit"),
    _real("MPC_Z_VEL_MAX_UP", 3.0, 0.5, 8.0, "m/s", "Position/Altitude mode: climb rate at "
          "full throttle stick"),
    _real("MPC_Z_VEL_MAX_DN", 1.5, 0.5, 4.0, "m/s", "Position/Altitude mode: descent rate at "
          "lowest throttle stick"),
    _real("MPC_ACC_UP_MAX", 4.0, 2.0, 15.0, "m/s^2", "Position/Altitude mode: upward "
          "acceleration limit"),
    _real("MPC_ACC_DOWN_MAX", 3.0, 2.0, 15.0, "m/s^2", "Position/Altitude mode: downward "
          "acceleration limit"),
    _real("MPC_MAN_Y_MAX", 150.0, 0.0, 400.0, "deg/s", "Yaw rate at full yaw stick"),
    _real("MPC_MAN_TILT_MAX", 35.0, 1.0, 70.0, "deg", "Altitude mode: tilt at full stick"),
    _real("MAN_DEADZONE", 0.1, 0.0, 1.0, "", "Stick deadzone around the centre (fraction "
          "of the travel; not for the Altitude mode tilt)"),
    _real("COM_RC_LOSS_T", 0.5, 0.0, 35.0, "s", "Manual control counts as lost after this "
          "long without MANUAL_CONTROL (wall time as well at --speed > 1, as PX4 SITL)"),
    _int("COM_RC_IN_MODE", 1, 0, 4, "", "Stick input: 0 RC only (none here: MANUAL_CONTROL "
         "ignored), 1 joystick only, 2 RC and joystick with fallback, 3 RC or joystick keep "
         "first, 4 stick input disabled (PX4 SITL's default 1)"),
    _int("NAV_RCL_ACT", 2, 1, 6, "", "Manual control loss action: 1 hold, 2 return, 3 land, "
         "5 terminate, 6 disarm (4 is not used: taken as hold)"),
    _int("COM_RCL_EXCEPT", 0, 0, 31, "", "Manual control loss ignored in: bit 0 Mission, "
         "bit 1 Hold (and Takeoff), bit 2 Offboard"),
    # --- battery and system --------------------------------------------------------------
    _real("QT_BAT_CAPACITY", 5000.0, 100.0, 100000.0, "mAh", "Capacity of the simulated "
          "pack; not in PX4 (BAT1_CAPACITY configures PX4's estimate of a real pack)"),
    _int("BAT1_N_CELLS", 4, 1, 16, "", "Number of cells in series (4 as PX4 SITL sets it)"),
    _real("QT_BAT_R_PACK", 0.02, 0.0, 1.0, "Ohm", "Internal resistance of the simulated "
          "pack; not in PX4 (BAT1_R_INTERNAL is PX4's per-cell estimate)"),
    _int("MAV_SYS_ID", 1, 1, 250, "", "MAVLink system ID, from the next start (--sysid "
         "other than 1 overrides it)"),
)

#: All parameters, sorted by name; the MAVLink index of a parameter is its position here.
PARAM_DEFS: tuple[ParamDef, ...] = tuple(sorted(_UNSORTED, key=lambda d: d.name))
#: A parameter's MAVLink index by name.
PARAM_INDEX: dict[str, int] = {d.name: i for i, d in enumerate(PARAM_DEFS)}
if len(PARAM_INDEX) != len(PARAM_DEFS):  # pragma: no cover - table integrity
    raise RuntimeError("param table: duplicate parameter names")

#: Groups that must stay strictly increasing (checked on set and load).
ORDERED_GROUPS: tuple[tuple[str, ...], ...] = (
    ("TRJ_THR_MIN", "TRJ_THR_MAX"),
    ("BAT_EMERGEN_THR", "BAT_CRIT_THR", "BAT_LOW_THR"),
)
