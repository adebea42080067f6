"""Reading a PX4 ULog file (``.ulg``, the log PX4's logger writes onboard; pyulog parses it)
into the same ``FlightLog`` series a ``.tlog`` gives, so ``gcs report`` makes the same figures
and plots from either.

PX4 topic -> series (times: the topic's ``timestamp``, microseconds since boot -> s):

* ``vehicle_local_position`` x/y/z, vx/vy/vz -> the estimate (``est_*``);
* ``vehicle_attitude`` q -> ``euler``;
* ``trajectory_setpoint`` (``position[3]``... or the older x/y/z...; else
  ``vehicle_local_position_setpoint``) -> S_d (``sd_*``);
* ``vehicle_attitude_setpoint`` q_d, -thrust_body[2] -> ``att_target_euler``, ``thrust``;
* ``vehicle_global_position`` -> ``global_*``; ``home_position`` -> ``home``;
* ``vehicle_*_groundtruth`` (PX4 SITL, vehicle-sim) -> ground truth (``true_*``);
* ``vehicle_status`` arming_state, nav_state -> ``armed``, ``mode`` (the HEARTBEAT custom mode
  PX4 reports for that nav_state);
* ``vehicle_land_detected`` landed -> ``landed_state`` (ON_GROUND / IN_AIR);
* ``mission_result`` -> ``mission_*`` (seq_current, seq_total; finished with items ->
  COMPLETE) and
  ``reached`` (seq_reached as it changes);
* logged strings (PX4_INFO, STATUSTEXT) -> ``texts``.

A ULog holds no ground-station traffic: ``uploaded_items``, ``offboard_setpoints`` and
``gcs_commands`` stay empty.  Fields PX4 left NaN (uncontrolled setpoint axes) stay NaN.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan.angles import quat_to_euler
from flightplan.geodesy import geodetic_array_to_ned, ned_array_to_geodetic
from flightplan.px4_nav_state import ARMING_STATE_ARMED, custom_mode_of_nav_state

from .events import StatusText
from .series import interp_angle

if TYPE_CHECKING:
    from .flightlog import FlightLog

__all__ = ["ULOG_MAGIC", "is_ulog", "read_ulog", "UlogError"]

#: the first 7 bytes of every ULog file (PX4 docs/en/dev_log/ulog_file_format.md)
ULOG_MAGIC = b"ULog\x01\x12\x35"
_HEADER_LEN = 16                   # magic, version, start timestamp
_MSG_HEADER = struct.Struct("<HB")  # msg_size, msg_type
_S_PER_US = 1e-6
_LOG_LEVEL_0 = ord("0")            # logged strings carry the severity as '0'..'7'
#: the same reference point within this (deg, m): one local frame
_SAME_REF_DEG, _SAME_REF_M = 1e-7, 0.01
#: a truth origin this far (m) from the estimator's in altitude is not AMSL
_TRUTH_ALT_MISMATCH_M = 100.0

TOPICS = ("vehicle_local_position", "vehicle_attitude", "trajectory_setpoint",
          "vehicle_local_position_setpoint", "vehicle_attitude_setpoint",
          "vehicle_global_position", "home_position", "vehicle_status", "vehicle_land_detected",
          "mission_result", "vehicle_local_position_groundtruth",
          "vehicle_attitude_groundtruth", "vehicle_global_position_groundtruth")


class UlogError(ValueError):
    """The file is no ULog pyulog can read (the message says why)."""


def is_ulog(head: bytes) -> bool:
    """Whether a file that starts with ``head`` is a ULog."""
    return head[:len(ULOG_MAGIC)] == ULOG_MAGIC


def _cut_short(data: bytes) -> bool:
    """True if the last ULog message runs past the end of the file (a log cut mid-message:
    the logger stopped without closing it)."""
    i, n = _HEADER_LEN, len(data)
    while i + _MSG_HEADER.size <= n:
        size, _ = _MSG_HEADER.unpack_from(data, i)
        i += _MSG_HEADER.size + size
    return i != n


class _Topics:
    """The first instance of each logged topic as {field: array}; empty dict if not logged."""

    def __init__(self, ulog) -> None:
        self._by_name: dict[str, dict[str, np.ndarray]] = {}
        for d in ulog.data_list:
            if d.multi_id == 0 and d.name not in self._by_name:
                self._by_name[d.name] = d.data

    def get(self, name: str) -> dict[str, np.ndarray]:
        return self._by_name.get(name, {})

    @staticmethod
    def t_s(d: dict[str, np.ndarray]) -> np.ndarray:
        return d["timestamp"].astype(float) * _S_PER_US if d else np.zeros(0)

    @staticmethod
    def vec(d: dict[str, np.ndarray], *names: str) -> np.ndarray:
        """Columns ``names`` as an (N, k) float array; NaN for a field the log lacks."""
        n = d["timestamp"].size if d else 0
        return np.column_stack([d[k].astype(float) if k in d else np.full(n, np.nan)
                                for k in names]) if names else np.zeros((n, 0))

    @classmethod
    def arr(cls, d: dict[str, np.ndarray], name: str, k: int) -> np.ndarray:
        """A PX4 array field ``name[0..k-1]`` as (N, k)."""
        return cls.vec(d, *(f"{name}[{i}]" for i in range(k)))

    @classmethod
    def first_of(cls, d: dict[str, np.ndarray], *candidates: tuple[str, ...]) -> np.ndarray:
        """The first of several field layouts PX4 used over its versions that the log has."""
        for names in candidates:
            if all(k in d for k in names):
                return cls.vec(d, *names)
        return cls.vec(d, *candidates[0])


def _xyz(d: dict, name: str, old: tuple[str, str, str]) -> np.ndarray:
    """``name[3]`` (PX4 >= 1.14) or the older three scalar fields."""
    return _Topics.first_of(d, tuple(f"{name}[{i}]" for i in range(3)), old)


def _home(tp: _Topics, arm_t_s: float | None) -> tuple | None:
    """(lat, lon, alt), (x, y, z) of the home in force at the first arming (else the first)."""
    d = tp.get("home_position")
    if not d:
        return None
    t = _Topics.t_s(d)
    lla = _Topics.vec(d, "lat", "lon", "alt")
    xyz = _Topics.vec(d, "x", "y", "z")
    ok = np.all(np.isfinite(lla), axis=1)
    if "valid_hpos" in d:
        ok &= d["valid_hpos"].astype(bool)
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        return None
    before = idx[t[idx] <= arm_t_s] if arm_t_s is not None else idx[:1]
    k = int(before[-1]) if before.size else int(idx[0])
    local = tuple(float(v) if np.isfinite(v) else 0.0 for v in xyz[k])
    return tuple(float(v) for v in lla[k]), local


def _ref(d: dict) -> tuple[float, float, float] | None:
    """The local frame's reference point (lat, lon, alt) of a local-position topic, if set."""
    if not d or "ref_lat" not in d or d["timestamp"].size == 0:
        return None
    if "xy_global" in d and not bool(d["xy_global"][-1]):
        return None
    return float(d["ref_lat"][-1]), float(d["ref_lon"][-1]), float(d["ref_alt"][-1])


def _same_ref(a: tuple | None, b: tuple | None) -> bool:
    return (a is not None and b is not None and abs(a[0] - b[0]) < _SAME_REF_DEG
            and abs(a[1] - b[1]) < _SAME_REF_DEG and abs(a[2] - b[2]) < _SAME_REF_M)


def _texts(ulog) -> list[StatusText]:
    msgs = [(m.timestamp, m.log_level, m.message) for m in ulog.logged_messages]
    for tagged in ulog.logged_messages_tagged.values():
        msgs += [(m.timestamp, m.log_level, m.message) for m in tagged]
    msgs.sort(key=lambda m: m[0])
    return [StatusText(t * _S_PER_US, int(np.clip(lvl - _LOG_LEVEL_0, 0, 7)), text)
            for t, lvl, text in msgs]


def _mission(log: FlightLog, d: dict) -> None:
    if not d:
        return
    t = _Topics.t_s(d)
    log.mission_t_s = t
    log.mission_seq = d["seq_current"].astype(int) if "seq_current" in d else np.zeros(t.size, int)
    log.mission_total = d["seq_total"].astype(int) if "seq_total" in d else np.zeros(t.size, int)
    finished = d["finished"].astype(bool) if "finished" in d else np.zeros(t.size, bool)
    # as PX4's MISSION_CURRENT.mission_state: no items -> NO_MISSION (a takeoff or RTL
    # "finishes" too), finished -> COMPLETE, else ACTIVE (PAUSED / NOT_STARTED untold)
    log.mission_state = np.where(log.mission_total <= 0, mavlink.MISSION_STATE_NO_MISSION,
                                 np.where(finished, mavlink.MISSION_STATE_COMPLETE,
                                          mavlink.MISSION_STATE_ACTIVE)).astype(int)
    if "seq_reached" in d:
        r = d["seq_reached"].astype(int)
        new = np.r_[True, r[1:] != r[:-1]] & (r >= 0)
        log.reached_t_s, log.reached_seq = t[new], r[new]


def read_ulog(log: FlightLog, home: tuple | None = None) -> None:
    """Fill ``log`` (whose ``path`` is a ULog file) from the file; ``home`` as
    ``FlightLog.read``'s. Raises ``OSError`` (unreadable) or ``UlogError`` (not parsable)."""
    from pyulog import ULog

    path = Path(log.path)
    data = path.read_bytes()
    try:
        ulog = ULog(str(path), TOPICS)
    except Exception as exc:  # pyulog's own and any other it lets through: content is bad
        raise UlogError(f"not a readable ULog file: {exc}") from None
    log.truncated = _cut_short(data)
    log.n_bad = int(bool(ulog.file_corruption))
    tp = _Topics(ulog)
    log.stream_names = {"att": "vehicle_attitude", "att_target": "vehicle_attitude_setpoint",
                        "sd": "trajectory_setpoint"}
    log.n_records = log.n_known = sum(d["timestamp"].size for d in tp._by_name.values())

    st = tp.get("vehicle_status")
    if st:
        log.hb_t_s = _Topics.t_s(st)
        log.armed = st["arming_state"].astype(int) == ARMING_STATE_ARMED
        log.mode = np.array([custom_mode_of_nav_state(int(v)) for v in st["nav_state"]],
                            dtype=np.int64)
    arm_t = float(log.hb_t_s[np.argmax(log.armed)]) if log.armed.any() else None
    lp = tp.get("vehicle_local_position")
    # no valid home (no GPS fix yet): the estimator's origin stands in, as the local frame's
    chosen = home or _home(tp, arm_t) or (
        (_ref(lp), (0.0, 0.0, 0.0)) if _ref(lp) is not None else None)
    if chosen is not None:
        log.home, log.home_local_ned = chosen[0], tuple(float(v) for v in chosen[1])
    shift = np.asarray(log.home_local_ned, dtype=float)

    if lp:
        log.est_t_s = _Topics.t_s(lp)
        log.est_pos_ned = _Topics.vec(lp, "x", "y", "z") - shift
        log.est_vel_ned = _Topics.vec(lp, "vx", "vy", "vz")
    at = tp.get("vehicle_attitude")
    if at:
        log.att_t_s = _Topics.t_s(at)
        log.euler = quat_to_euler(_Topics.arr(at, "q", 4))
    sp = tp.get("trajectory_setpoint")
    if not sp and tp.get("vehicle_local_position_setpoint"):
        sp = tp.get("vehicle_local_position_setpoint")
        log.stream_names["sd"] = "vehicle_local_position_setpoint"
    if sp:
        log.sd_t_s = _Topics.t_s(sp)
        log.sd_pos_ned = _xyz(sp, "position", ("x", "y", "z")) - shift
        log.sd_vel_ned = _xyz(sp, "velocity", ("vx", "vy", "vz"))
        log.sd_acc_ned = _xyz(sp, "acceleration", ("acc_x", "acc_y", "acc_z"))
        log.sd_yaw = _Topics.vec(sp, "yaw")[:, 0]
        log.sd_yaw_rate = _Topics.vec(sp, "yawspeed")[:, 0]
    asp = tp.get("vehicle_attitude_setpoint")
    if asp:
        log.att_target_t_s = _Topics.t_s(asp)
        log.att_target_euler = quat_to_euler(_Topics.arr(asp, "q_d", 4))
        log.thrust = (-_Topics.vec(asp, "thrust_body[2]")[:, 0] if "thrust_body[2]" in asp
                      else _Topics.vec(asp, "thrust")[:, 0])
    gp = tp.get("vehicle_global_position")
    if gp:
        log.global_t_s = _Topics.t_s(gp)
        log.global_lla = _Topics.vec(gp, "lat", "lon", "alt")
        alt0 = log.home[2] if log.home is not None else log.global_lla[0, 2]
        log.global_rel_alt_m = log.global_lla[:, 2] - alt0
    ld = tp.get("vehicle_land_detected")
    if ld:
        log.landed_t_s = _Topics.t_s(ld)
        log.landed_state = np.where(ld["landed"].astype(bool), mavlink.MAV_LANDED_STATE_ON_GROUND,
                                    mavlink.MAV_LANDED_STATE_IN_AIR).astype(int)
    _mission(log, tp.get("mission_result"))
    log.texts = _texts(ulog)
    _ground_truth(log, tp, _ref(lp))


def _ground_truth(log: FlightLog, tp: _Topics, est_ref: tuple | None) -> None:
    """``true_*`` from PX4's *_groundtruth topics, positions referred to home as the tlog's
    HIL_STATE_QUATERNION ones are."""
    lg = tp.get("vehicle_local_position_groundtruth")
    ag = tp.get("vehicle_attitude_groundtruth")
    if not lg or log.home is None:
        return
    t = _Topics.t_s(lg)
    xyz = _Topics.vec(lg, "x", "y", "z")
    ref = _ref(lg)
    if ref is None or _same_ref(ref, est_ref):
        pos = xyz - np.asarray(log.home_local_ned, dtype=float)
    else:                       # its own origin: through WGS84 to home
        if est_ref is not None and abs(ref[2] - est_ref[2]) > _TRUTH_ALT_MISMATCH_M:
            # PX4 SITL's truth altitude is over the simulated world's origin (ref_alt 0),
            # which lies at the estimator's origin: refer it to that
            ref = (ref[0], ref[1], est_ref[2])
        h = log.home
        pos = geodetic_array_to_ned(ned_array_to_geodetic(xyz, *ref), h[0], h[1], h[2])
    log.true_t_s, log.true_pos_ned = t, pos
    log.true_vel_ned = _Topics.vec(lg, "vx", "vy", "vz")
    # the attitude's own samples onto the position's (no attitude truth: the estimate's)
    ta, e = (_Topics.t_s(ag), quat_to_euler(_Topics.arr(ag, "q", 4))) if ag else \
        (log.att_t_s, log.euler)
    log.true_euler = np.column_stack([interp_angle(ta, e[:, k], t) for k in range(3)]) \
        if ta.size else np.full((t.size, 3), np.nan)
    log.true_yaw = log.true_euler[:, 2].copy()
