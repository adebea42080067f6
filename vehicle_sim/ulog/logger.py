"""The vehicle's onboard log, as PX4's logger keeps it with its default SDLOG_MODE 0: one ULog
file per flight, opened when the vehicle arms and closed when it disarms, at
``<log dir>/YYYY-MM-DD/HH_MM_SS.ulg`` (UTC wall clock at arming; PX4
src/modules/logger/logger.cpp names its files the same way).

It is fed from the 100 Hz side of the process (``update`` after each simulation block, with the
telemetry snapshot the MAVLink streams are sent from), never from the 500 Hz compiled loop, and
logs each topic at most once per block at the intervals of PX4's default logging profile (PX4
src/modules/logger/logged_topics.cpp).  State topics (status, land detector, home, mission) are
logged when they change (seen at the next periodic sample, within 50 ms) and at least every
second.
The vehicle's STATUSTEXTs become logged strings, parameter changes parameter messages.
"""

from __future__ import annotations

import math
import platform
import struct
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path
from typing import BinaryIO

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan.px4_nav_state import (
    ARMING_STATE_ARMED,
    ARMING_STATE_DISARMED,
    NAV_STATE_MAIN_SUB,
    nav_state_of_main_sub,
)
from vehicle_sim.mavlink.telemetry import Telemetry

from .topics import TOPICS
from .writer import UlogWriter

__all__ = ["FlightLogger", "INTERVALS_S", "STATE_REFRESH_S"]

_US_PER_S = 1e6
#: logging interval (s) of the periodic topics: PX4's default profile (logged_topics.cpp);
#: the ground truth at its estimate's interval (PX4 SITL logs it faster: 10, 20, 100 ms)
INTERVALS_S = {
    "vehicle_attitude": 0.05, "vehicle_attitude_setpoint": 0.05,
    "vehicle_local_position": 0.1, "vehicle_global_position": 0.2, "trajectory_setpoint": 0.2,
    "vehicle_attitude_groundtruth": 0.05, "vehicle_local_position_groundtruth": 0.1,
    "vehicle_global_position_groundtruth": 0.2,
}
#: the state topics are logged on change and at least this often (s)
STATE_REFRESH_S = 1.0
_SYNC_INTERVAL_S = 1.0
_WRITE_ERRORS = (OSError, ValueError, OverflowError, struct.error)
_INF = float("inf")
_NAN = float("nan")
_VEHICLE_TYPE_ROTARY_WING = 1      # vehicle_status.VEHICLE_TYPE_ROTARY_WING
_NAV_STATES_MASK = sum(1 << ns for ns in NAV_STATE_MAIN_SUB)


def _q(v) -> list[float]:
    return [float(x) for x in v]


class FlightLogger:
    """One ULog file per armed period under ``log_dir``.  ``origin`` is the local frame's
    origin (lat deg, lon deg, alt m AMSL); ``mode_main_sub`` maps the commander's mode value to
    PX4's (main, sub) mode; ``params`` (optional) is the ParamStore whose values and defaults
    each file records; ``warn`` reports a file that cannot be written (the flight goes on)."""

    def __init__(self, log_dir: str | Path, origin: tuple[float, float, float], sysid: int,
                 mode_main_sub: Callable[[str], tuple[int, int]], params=None,
                 info: dict[str, str] | None = None,
                 warn: Callable[[str], None] = lambda s: None) -> None:
        self.log_dir = Path(log_dir)
        self.origin = tuple(float(v) for v in origin)
        self.sysid = int(sysid)
        self.mode_main_sub = mode_main_sub
        self.params = params
        self.info = dict(info or {})
        self.warn = warn
        self.files: list[Path] = []          # every file written, the current one last
        self._out: BinaryIO | None = None
        self._w: UlogWriter | None = None
        self._t_us = 0
        self._next_due: dict[str, float] = {}
        self._state: dict[str, tuple] = {}
        self._armed_us = self._takeoff_us = self._nav_us = 0
        self._nav_state = -1
        self._reached = -1
        self._home_count = 0
        self._home_key: tuple | None = None
        self._next_sync_s = 0.0
        self._next_any_s = -_INF
        self._skip_flight = False            # this flight's file could not be written
        if params is not None:
            params.on_change(self.param_changed)

    @property
    def active(self) -> bool:
        """True while a file is open (the vehicle is armed)."""
        return self._w is not None

    # ------------------------------------------------------------------ events
    def due(self, t_s: float, armed: bool) -> bool:
        """Whether ``update`` has anything to do at simulated time ``t_s`` (s): a file to open
        or close, or a topic due (the caller builds its telemetry snapshot only then)."""
        if self._w is None:                  # open at arming; after a failed file, wait
            return armed != self._skip_flight   # for the disarm before the next try
        return not armed or t_s + 1e-9 >= self._next_any_s

    def update(self, tel: Telemetry, true_pos_ned: np.ndarray) -> None:
        """Log what is due at the end of a simulation block (``tel``: its snapshot;
        ``true_pos_ned``: the true position, m NED from ``origin``)."""
        t_s = float(tel.time_s)
        if not tel.armed:
            self._skip_flight = False
        elif self._w is None and not self._skip_flight:
            self._open(tel)
        if self._w is None:
            return
        self._t_us = int(t_s * _US_PER_S)
        try:
            self._log_due(tel, np.asarray(true_pos_ned, dtype=float), t_s)
            self._next_any_s = min(self._next_due.values())
            if not tel.armed:                # disarmed: the last state samples, then close
                self._close()
        except _WRITE_ERRORS as exc:         # a full disk, a value no field holds: the log
            self._fail(exc)                  # stops, the flight goes on

    def text(self, severity: int, text: str) -> None:
        """A STATUSTEXT of the vehicle: a logged string in the open file."""
        if self._w is not None:
            try:
                self._w.log(severity, self._t_us, text)
            except _WRITE_ERRORS as exc:
                self._fail(exc)

    def reached(self, seq: int) -> None:
        """A mission item reached (mission_result.seq_reached)."""
        self._reached = int(seq)

    def param_changed(self, name: str, value) -> None:
        """A parameter set during the flight: a parameter message in the data section."""
        if self._w is None or self.params is None:
            return
        try:
            self._w.param(name, value, self.params.definition(name).type == "INT32")
        except _WRITE_ERRORS as exc:
            self._fail(exc)

    def close(self) -> None:
        """Close the open file (the process stops while the vehicle is armed)."""
        if self._w is not None:
            self._close()

    # ------------------------------------------------------------------ files
    def _path(self) -> Path:
        now = datetime.now(timezone.utc)
        folder = self.log_dir / now.strftime("%Y-%m-%d")
        stem = now.strftime("%H_%M_%S")
        path, k = folder / f"{stem}.ulg", 1
        while path.exists():                 # two flights within a second (--speed)
            path, k = folder / f"{stem}_{k}.ulg", k + 1
        return path

    def _open(self, tel: Telemetry) -> None:
        path = self._path()
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            self._out = open(path, "wb")     # noqa: SIM115 (closed at disarm / shutdown)
            self._w = UlogWriter(self._out)
            self._definitions(int(tel.time_s * _US_PER_S))
        except _WRITE_ERRORS as exc:
            self._fail(exc, path)
            return
        self.files.append(path)
        self._next_due = {}
        self._state = {}
        self._armed_us = self._takeoff_us = 0
        self._next_sync_s = float(tel.time_s)

    def _definitions(self, start_us: int) -> None:
        w = self._w
        params = list(self.params.items()) if self.params is not None else []
        changed = [(d, v) for _, d, v in params if v != d.default]
        w.header(start_us, default_params=bool(changed))
        for tp in TOPICS:
            w.format(tp)
        for k, v in {"sys_name": "vehicle-sim", "ver_hw": "VEHICLE_SIM",
                     "sys_os_name": platform.system(), "sys_toolchain": "CPython",
                     "sys_toolchain_ver": platform.python_version(), **self.info}.items():
            w.info(k, v)
        w.info("time_ref_utc", 0)            # int32: the UTC offset (s) of local times
        for _, d, v in params:
            w.param(d.name, v, d.type == "INT32")
        for d, _ in changed:
            w.default(d.name, d.default, d.type == "INT32")
        for tp in TOPICS:
            w.subscribe(tp.name)

    def _close(self) -> None:
        out, self._out, self._w = self._out, None, None
        try:
            if out is not None:
                out.close()
        except OSError as exc:
            self.warn(f"ULog: could not close {self.files[-1]}: {exc}")

    def _fail(self, exc: Exception, path: Path | None = None) -> None:
        where = path or (self.files[-1] if self.files else self.log_dir)
        self.warn(f"ULog: cannot write {where}: {exc}; this flight is not logged further")
        self._skip_flight = True
        out, self._out, self._w = self._out, None, None
        if out is not None:
            try:
                out.close()
            except OSError:
                pass

    # ------------------------------------------------------------------ topics
    def _due(self, name: str, t_s: float) -> bool:
        if t_s + 1e-9 < self._next_due.get(name, -_INF):
            return False
        self._next_due[name] = t_s + INTERVALS_S[name]
        return True

    def _changed(self, name: str, key: tuple, t_s: float) -> bool:
        """A state topic is due when ``key`` changed or it was last logged a second ago."""
        last = self._state.get(name)
        if last is not None and last[0] == key and t_s < last[1] + STATE_REFRESH_S - 1e-9:
            return False
        self._state[name] = (key, t_s)
        return True

    def _log_due(self, tel: Telemetry, true_pos: np.ndarray, t_s: float) -> None:
        w, t = self._w, self._t_us
        if t_s + 1e-9 >= self._next_sync_s:
            w.sync()
            self._next_sync_s = t_s + _SYNC_INTERVAL_S
        self._status(tel, t_s)
        landed = tel.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND
        if self._changed("vehicle_land_detected", (landed,), t_s):
            w.data("vehicle_land_detected", {"timestamp": t, "landed": landed,
                                             "maybe_landed": landed, "ground_contact": landed,
                                             "at_rest": landed and not tel.armed})
        home = (tel.home_lat_deg, tel.home_lon_deg, tel.home_alt_m)
        if tel.home_valid and self._changed("home_position", home, t_s):
            if home != self._home_key:
                self._home_count, self._home_key = self._home_count + 1, home
            h = tel.home_ned_m
            w.data("home_position", {
                "timestamp": t, "lat": tel.home_lat_deg, "lon": tel.home_lon_deg,
                "alt": tel.home_alt_m, "x": h[0], "y": h[1], "z": h[2], "yaw": tel.home_yaw_rad,
                "valid_alt": True, "valid_hpos": True, "valid_lpos": True,
                "update_count": self._home_count})
        finished = tel.mission_state == mavlink.MISSION_STATE_COMPLETE
        if self._changed("mission_result", (tel.mission_seq, tel.mission_total, finished,
                                            self._reached), t_s):
            w.data("mission_result", {
                "timestamp": t, "seq_reached": self._reached, "seq_current": tel.mission_seq,
                "seq_total": tel.mission_total, "valid": tel.mission_total > 0,
                "finished": finished})
        ok = bool(tel.estimator_ok)
        if self._due("vehicle_local_position", t_s):
            p, v = tel.pos_ned_m, tel.vel_ned_mps
            w.data("vehicle_local_position", self._local(
                t, p, v, tel.acc_ned_mps2, float(tel.euler_rad[2]), ok, tel))
        if self._due("vehicle_local_position_groundtruth", t_s):
            yaw = float(_yaw_of(tel.true_quaternion))
            w.data("vehicle_local_position_groundtruth", self._local(
                t, true_pos, tel.true_vel_ned_mps, (_NAN, _NAN, _NAN), yaw, True, tel))
        if self._due("vehicle_attitude", t_s):
            w.data("vehicle_attitude", {"timestamp": t, "timestamp_sample": t,
                                        "q": _q(tel.quaternion), "delta_q_reset": (0, 0, 0, 0)})
        if self._due("vehicle_attitude_groundtruth", t_s):
            w.data("vehicle_attitude_groundtruth", {
                "timestamp": t, "timestamp_sample": t, "q": _q(tel.true_quaternion),
                "delta_q_reset": (0, 0, 0, 0)})
        if self._due("vehicle_global_position", t_s):
            w.data("vehicle_global_position", self._global(
                t, tel.lat_deg, tel.lon_deg, tel.alt_amsl_m, ok, tel))
        if self._due("vehicle_global_position_groundtruth", t_s):
            w.data("vehicle_global_position_groundtruth", self._global(
                t, tel.true_lat_deg, tel.true_lon_deg, tel.true_alt_amsl_m, True, tel))
        if self._due("trajectory_setpoint", t_s):
            w.data("trajectory_setpoint", {
                "timestamp": t, "position": _q(tel.sd_pos_ned_m),
                "velocity": _q(tel.sd_vel_ned_mps), "acceleration": _q(tel.sd_acc_ned_mps2),
                "jerk": (_NAN, _NAN, _NAN), "yaw": tel.sd_yaw_rad,
                "yawspeed": tel.sd_yaw_rate_radps})
        if self._due("vehicle_attitude_setpoint", t_s):
            w.data("vehicle_attitude_setpoint", {
                "timestamp": t, "yaw_sp_move_rate": tel.sd_yaw_rate_radps,
                "q_d": _q(tel.att_sp_q), "thrust_body": (0.0, 0.0, -float(tel.thrust_sp))})

    def _status(self, tel: Telemetry, t_s: float) -> None:
        t = self._t_us
        nav = nav_state_of_main_sub(*self.mode_main_sub(tel.mode))
        if nav != self._nav_state:
            self._nav_state, self._nav_us = nav, t
        if tel.armed and not self._armed_us:
            self._armed_us = t
        if tel.armed and not self._takeoff_us and \
                tel.landed_state != mavlink.MAV_LANDED_STATE_ON_GROUND:
            self._takeoff_us = t
        arming = ARMING_STATE_ARMED if tel.armed else ARMING_STATE_DISARMED
        if not self._changed("vehicle_status", (arming, nav, bool(tel.prearm_ok)), t_s):
            return
        self._w.data("vehicle_status", {
            "timestamp": t, "armed_time": self._armed_us, "takeoff_time": self._takeoff_us,
            "arming_state": arming, "nav_state_timestamp": self._nav_us,
            "nav_state_user_intention": nav, "nav_state": nav,
            "valid_nav_states_mask": _NAV_STATES_MASK, "can_set_nav_states_mask": _NAV_STATES_MASK,
            "vehicle_type": _VEHICLE_TYPE_ROTARY_WING, "system_type": mavlink.MAV_TYPE_QUADROTOR,
            "system_id": self.sysid, "component_id": mavlink.MAV_COMP_ID_AUTOPILOT1,
            "safety_off": True, "power_input_valid": True,
            "pre_flight_checks_pass": bool(tel.prearm_ok)})

    def _local(self, t: int, p, v, a, heading: float, ok: bool, tel: Telemetry) -> dict:
        o = self.origin
        return {
            "timestamp": t, "timestamp_sample": t, "xy_valid": ok, "z_valid": ok,
            "v_xy_valid": ok, "v_z_valid": ok, "x": p[0], "y": p[1], "z": p[2],
            "delta_xy": (0.0, 0.0), "vx": v[0], "vy": v[1], "vz": v[2], "z_deriv": v[2],
            "delta_vxy": (0.0, 0.0), "ax": a[0], "ay": a[1], "az": a[2], "heading": heading,
            "heading_var": _NAN, "unaided_heading": _NAN, "heading_good_for_control": ok,
            "tilt_var": _NAN, "xy_global": True, "z_global": True, "ref_lat": o[0],
            "ref_lon": o[1], "ref_alt": o[2], "dist_bottom": float(tel.home_ned_m[2] - p[2]),
            "dist_bottom_var": _NAN, "eph": tel.gps_eph_m, "epv": tel.gps_epv_m,
            "evh": tel.gps_vel_acc_mps, "evv": tel.gps_vel_acc_mps, "vxy_max": _INF,
            "vz_max": _INF, "hagl_min": _INF, "hagl_max_z": _INF, "hagl_max_xy": _INF}

    @staticmethod
    def _global(t: int, lat: float, lon: float, alt: float, ok: bool, tel: Telemetry) -> dict:
        return {"timestamp": t, "timestamp_sample": t, "lat": lat, "lon": lon, "alt": alt,
                "alt_ellipsoid": alt, "lat_lon_valid": ok, "alt_valid": ok,
                "eph": tel.gps_eph_m, "epv": tel.gps_epv_m, "terrain_alt": _NAN}


def _yaw_of(q) -> float:
    """Yaw (rad) of a (w, x, y, z) quaternion."""
    w, x, y, z = (float(v) for v in q)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
