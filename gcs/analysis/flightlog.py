"""Read a MAVLink telemetry log (``.tlog``) into numpy time series.

A ``.tlog`` is a sequence of records, each an 8-byte big-endian Unix timestamp in
microseconds (the ground station's wall clock when the frame arrived or left) followed by one
raw MAVLink v1 or v2 frame.  Logs hold both directions: what the vehicle sent (its system id,
1 by default) and what the ground station sent (system id 255: mission uploads, offboard
setpoints, commands).

Conventions
-----------
* Times ``*_t_s`` are seconds in the **vehicle's clock** (``time_boot_ms`` / ``time_usec`` of
  its messages, i.e. simulated time for ``vehicle-sim``).  Messages without a timestamp of
  their own (HEARTBEAT, MISSION_CURRENT, STATUSTEXT, everything the GCS sent...) get the
  vehicle time interpolated, in log time, between the nearest vehicle-timed messages around
  them, so this stays right when the vehicle runs faster than wall time (``--speed``).
  ``*_t_log_s`` are the log's Unix timestamps (s).
* Positions are local NED metres relative to home (x north, y east, z down), velocities
  m/s in NED, angles radians (Euler roll, pitch, yaw, ZYX; yaw compass style, 0 = north,
  clockwise positive, wrapped to (-pi, pi]).
* A stream that is absent gives empty arrays of the right trailing shape, never ``None``.

A log cut short mid-record (a crash) is read up to its last complete record and flagged with
``truncated``; one that ends with the vehicle still armed says so with ``ended_armed``; corrupt
frames are skipped and counted.  Reading never raises on bad content.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from flightplan.angles import quat_to_euler, wrap_angle  # noqa: E402
from flightplan.geodesy import geodetic_array_to_ned  # noqa: E402
from flightplan.mission import MissionItem  # noqa: E402
from flightplan.px4 import px4_mode_name  # noqa: E402
from flightplan.wire import decode_mission_xy  # noqa: E402

__all__ = [
    "FlightLog",
    "Resampled",
    "StatusText",
    "OffboardSetpoint",
    "GcsCommand",
    "LANDED_ON_GROUND",
    "LANDED_IN_AIR",
    "LANDED_TAKEOFF",
    "LANDED_LANDING",
    "MISSION_STATE_COMPLETE",
    "interp",
    "interp_angle",
    "step_at",
]

LANDED_ON_GROUND = 1
LANDED_IN_AIR = 2
LANDED_TAKEOFF = 3
LANDED_LANDING = 4
MISSION_STATE_COMPLETE = 5

_ARMED_FLAG = mavlink.MAV_MODE_FLAG_SAFETY_ARMED  # 128
_V1, _V2 = 0xFE, 0xFD
_MAX_CLOCK_JUMP_S = 86400.0  # a "timestamp" further than this from its neighbour is garbage



class StatusText(NamedTuple):
    """A STATUSTEXT of the vehicle (chunks joined): vehicle time (s), MAV_SEVERITY, text."""

    t_s: float
    severity: int
    text: str


class OffboardSetpoint(NamedTuple):
    """A SET_POSITION_TARGET_LOCAL_NED the GCS sent: log time (Unix s), vehicle time (s),
    MAV_FRAME, POSITION_TARGET_TYPEMASK, position (NED m), velocity (NED m/s), acceleration
    (NED m/s^2), yaw (rad), yaw rate (rad/s).  Ignored fields are as sent (often 0 or NaN)."""

    t_log_s: float
    t_s: float
    frame: int
    type_mask: int
    pos_ned: tuple[float, float, float]
    vel_ned: tuple[float, float, float]
    acc_ned: tuple[float, float, float]
    yaw: float
    yaw_rate: float


class GcsCommand(NamedTuple):
    """A COMMAND_LONG / COMMAND_INT the GCS sent: log time (Unix s), vehicle time (s), MAV_CMD
    and its seven parameters (COMMAND_INT: x, y as sent, integers)."""

    t_log_s: float
    t_s: float
    command: int
    params: tuple[float, ...]


def interp(
    t_src: np.ndarray, y_src: np.ndarray, t_dst: np.ndarray, max_gap_s: float = 1.0
) -> np.ndarray:
    """Linear interpolation of ``y_src`` (N,) or (N, k) sampled at ``t_src`` (s, ascending)
    onto ``t_dst`` (s).  NaN outside [t_src[0], t_src[-1]] and inside gaps between source
    samples longer than ``max_gap_s`` (s): no stream is invented where it was not sent."""
    t_src = np.asarray(t_src, dtype=float)
    y = np.asarray(y_src, dtype=float)
    t_dst = np.asarray(t_dst, dtype=float)
    trailing = y.shape[1:]
    out = np.full((t_dst.size, *trailing), np.nan)
    if t_src.size == 0 or t_dst.size == 0:
        return out
    y2 = y.reshape(t_src.size, -1)
    o2 = out.reshape(t_dst.size, -1)
    for k in range(y2.shape[1]):
        o2[:, k] = np.interp(t_dst, t_src, y2[:, k])
    inside = (t_dst >= t_src[0]) & (t_dst <= t_src[-1])
    if t_src.size > 1:
        j = np.clip(np.searchsorted(t_src, t_dst, side="right"), 1, t_src.size - 1)
        gap = t_src[j] - t_src[j - 1]
        exact = np.isin(t_dst, t_src)
        inside &= (gap <= max_gap_s) | exact
    o2[~inside] = np.nan
    return o2.reshape(out.shape)


def interp_angle(
    t_src: np.ndarray, a_src: np.ndarray, t_dst: np.ndarray, max_gap_s: float = 1.0
) -> np.ndarray:
    """``interp`` for angles (rad): interpolated on the unwrapped angle, result wrapped to
    (-pi, pi]."""
    a = np.asarray(a_src, dtype=float)
    if a.size == 0:
        return interp(t_src, a, t_dst, max_gap_s)
    return wrap_angle(interp(t_src, np.unwrap(a, axis=0), t_dst, max_gap_s))


def step_at(t_src: np.ndarray, v_src: np.ndarray, t_dst: np.ndarray, default=0) -> np.ndarray:
    """Zero-order hold: the last value of ``v_src`` sent at or before each ``t_dst`` (s);
    ``default`` before the first sample (or everywhere if the stream is empty)."""
    t_src = np.asarray(t_src, dtype=float)
    v = np.asarray(v_src)
    t_dst = np.asarray(t_dst, dtype=float)
    if t_src.size == 0:
        return np.full(t_dst.shape, default, dtype=np.result_type(v.dtype, type(default)))
    i = np.searchsorted(t_src, t_dst, side="right") - 1
    out = np.where(i >= 0, v[np.clip(i, 0, None)], default)
    return out


@dataclass
class Resampled:
    """Streams of a ``FlightLog`` aligned on one time base ``t_s`` (vehicle clock, s).  Each
    array has NaN where its stream was not sent (see ``interp``); ``armed``, ``mode`` and
    ``mission_seq`` are zero-order held (False / 0 / -1 before the first message)."""

    t_s: np.ndarray
    est_pos_ned: np.ndarray
    est_vel_ned: np.ndarray
    true_pos_ned: np.ndarray
    true_vel_ned: np.ndarray
    true_yaw: np.ndarray
    sd_pos_ned: np.ndarray
    sd_vel_ned: np.ndarray
    sd_yaw: np.ndarray
    euler: np.ndarray
    att_target_euler: np.ndarray
    thrust: np.ndarray
    armed: np.ndarray
    mode: np.ndarray
    mission_seq: np.ndarray
    landed_state: np.ndarray


def _e(*shape: int) -> np.ndarray:
    return np.zeros((0, *shape)) if shape else np.zeros(0)


@dataclass
class FlightLog:
    """A flight log as numpy time series (see the module docstring for frames and clocks).

    Vehicle streams (each with its own time array ``*_t_s``, vehicle clock, s):

    * ``est_pos_ned`` (N, 3) m, ``est_vel_ned`` (N, 3) m/s: LOCAL_POSITION_NED, the estimate;
    * ``true_pos_ned`` (N, 3) m, ``true_vel_ned`` (N, 3) m/s, ``true_euler`` (N, 3) rad,
      ``true_yaw`` (N,) rad: HIL_STATE_QUATERNION (ground truth), lat/lon/alt converted to
      NED relative to ``home``;
    * ``global_lla`` (N, 3) (lat deg, lon deg, alt m AMSL), ``global_rel_alt_m`` (N,):
      GLOBAL_POSITION_INT;
    * ``sd_pos_ned`` (N, 3) m, ``sd_vel_ned`` (N, 3) m/s, ``sd_acc_ned`` (N, 3) m/s^2,
      ``sd_yaw`` (N,) rad, ``sd_yaw_rate`` (N,) rad/s: POSITION_TARGET_LOCAL_NED, the
      desired state S_d the vehicle flies;
    * ``euler`` (N, 3) rad: ATTITUDE (roll, pitch, yaw);
    * ``att_target_euler`` (N, 3) rad, ``thrust`` (N,) 0..1: ATTITUDE_TARGET (phi_d,
      theta_d, psi_d of the controller);
    * ``mission_seq``, ``mission_total``, ``mission_state`` (N,) int: MISSION_CURRENT;
    * ``reached_seq`` (N,) int: MISSION_ITEM_REACHED (``reached``: list of (t_s, seq));
    * ``armed`` (N,) bool, ``mode`` (N,) int PX4 custom mode: HEARTBEAT (``hb_t_s``);
    * ``landed_state`` (N,) int MAV_LANDED_STATE: EXTENDED_SYS_STATE;
    * ``texts``: STATUSTEXT list.

    Ground-station side: ``uploaded_items`` (the last complete mission upload, not rejected
    by the vehicle; ``uploaded_t_s`` when it completed), ``offboard_setpoints``,
    ``gcs_commands``.  ``home`` = (lat deg, lon deg, alt m AMSL) or None; ``truncated``:
    the file ended inside a record; ``n_records`` read, ``n_bad`` frames skipped.
    """

    path: Path | None = None
    sysid: int = 1
    est_t_s: np.ndarray = field(default_factory=_e)
    est_pos_ned: np.ndarray = field(default_factory=lambda: _e(3))
    est_vel_ned: np.ndarray = field(default_factory=lambda: _e(3))
    true_t_s: np.ndarray = field(default_factory=_e)
    true_pos_ned: np.ndarray = field(default_factory=lambda: _e(3))
    true_vel_ned: np.ndarray = field(default_factory=lambda: _e(3))
    true_euler: np.ndarray = field(default_factory=lambda: _e(3))
    true_yaw: np.ndarray = field(default_factory=_e)
    global_t_s: np.ndarray = field(default_factory=_e)
    global_lla: np.ndarray = field(default_factory=lambda: _e(3))
    global_rel_alt_m: np.ndarray = field(default_factory=_e)
    sd_t_s: np.ndarray = field(default_factory=_e)
    sd_pos_ned: np.ndarray = field(default_factory=lambda: _e(3))
    sd_vel_ned: np.ndarray = field(default_factory=lambda: _e(3))
    sd_acc_ned: np.ndarray = field(default_factory=lambda: _e(3))
    sd_yaw: np.ndarray = field(default_factory=_e)
    sd_yaw_rate: np.ndarray = field(default_factory=_e)
    att_t_s: np.ndarray = field(default_factory=_e)
    euler: np.ndarray = field(default_factory=lambda: _e(3))
    att_target_t_s: np.ndarray = field(default_factory=_e)
    att_target_euler: np.ndarray = field(default_factory=lambda: _e(3))
    thrust: np.ndarray = field(default_factory=_e)
    mission_t_s: np.ndarray = field(default_factory=_e)
    mission_seq: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    mission_total: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    mission_state: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    reached_t_s: np.ndarray = field(default_factory=_e)
    reached_seq: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    hb_t_s: np.ndarray = field(default_factory=_e)
    armed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    mode: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    landed_t_s: np.ndarray = field(default_factory=_e)
    landed_state: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    texts: list[StatusText] = field(default_factory=list)
    uploaded_items: list[MissionItem] = field(default_factory=list)
    uploaded_t_s: float | None = None
    offboard_setpoints: list[OffboardSetpoint] = field(default_factory=list)
    gcs_commands: list[GcsCommand] = field(default_factory=list)
    home: tuple[float, float, float] | None = None
    home_local_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)   # home in the local frame
    truncated: bool = False
    n_records: int = 0
    n_bad: int = 0
    n_known: int = 0          # records decoded as messages of the common dialect

    @property
    def ended_armed(self) -> bool:
        """True if the vehicle armed and the log ends before its next disarm (a crash, a lost
        link, a recording cut off): ``truncated`` only tells of a file cut mid-record."""
        iv = self.armed_intervals()
        return bool(iv) and iv[-1][1] is None

    # ------------------------------------------------------------------ convenience
    @property
    def reached(self) -> list[tuple[float, int]]:
        """MISSION_ITEM_REACHED as (vehicle time s, seq) pairs."""
        return [(float(t), int(s)) for t, s in zip(self.reached_t_s, self.reached_seq, strict=True)]

    @property
    def mode_names(self) -> list[str]:
        """PX4 mode name of every HEARTBEAT (aligned with ``hb_t_s``)."""
        return [px4_mode_name(m) for m in self.mode]

    @property
    def has_ground_truth(self) -> bool:
        """True if HIL_STATE_QUATERNION (ground truth) was logged."""
        return self.true_t_s.size > 0

    def armed_intervals(self) -> list[tuple[float, float | None]]:
        """(armed at, disarmed at) vehicle times (s) from the HEARTBEATs; ``None`` for a log
        that ends armed."""
        out: list[tuple[float, float | None]] = []
        start: float | None = None
        for t, a in zip(self.hb_t_s, self.armed, strict=True):
            if a and start is None:
                start = float(t)
            elif not a and start is not None:
                out.append((start, float(t)))
                start = None
        if start is not None:
            out.append((start, None))
        return out

    def time_range(self) -> tuple[float, float] | None:
        """First and last vehicle time (s) of any vehicle stream, or None for an empty log."""
        ts = [a for a in (self.est_t_s, self.true_t_s, self.sd_t_s, self.att_t_s,
                          self.global_t_s, self.hb_t_s) if a.size]
        if not ts:
            return None
        return float(min(a[0] for a in ts)), float(max(a[-1] for a in ts))

    def resample(
        self, rate_hz: float = 10.0, t_s: np.ndarray | None = None, max_gap_s: float = 1.0
    ) -> Resampled:
        """Align the streams onto one time base: ``t_s`` if given, else every 1/``rate_hz``
        s over ``time_range()``.  Continuous streams are interpolated linearly (angles on
        the unwrapped angle), NaN where a stream is missing or has a gap > ``max_gap_s``."""
        if t_s is None:
            if not rate_hz > 0:
                raise ValueError(f"rate_hz: must be > 0 (got {rate_hz})")
            rng = self.time_range()
            if rng is None:
                t = np.zeros(0)
            else:
                n = int(math.floor((rng[1] - rng[0]) * rate_hz + 1e-9)) + 1
                t = rng[0] + np.arange(n) / rate_hz
        else:
            t = np.asarray(t_s, dtype=float)
        g = max_gap_s
        return Resampled(
            t_s=t,
            est_pos_ned=interp(self.est_t_s, self.est_pos_ned, t, g),
            est_vel_ned=interp(self.est_t_s, self.est_vel_ned, t, g),
            true_pos_ned=interp(self.true_t_s, self.true_pos_ned, t, g),
            true_vel_ned=interp(self.true_t_s, self.true_vel_ned, t, g),
            true_yaw=interp_angle(self.true_t_s, self.true_yaw, t, g),
            sd_pos_ned=interp(self.sd_t_s, self.sd_pos_ned, t, g),
            sd_vel_ned=interp(self.sd_t_s, self.sd_vel_ned, t, g),
            sd_yaw=interp_angle(self.sd_t_s, self.sd_yaw, t, g),
            euler=interp_angle(self.att_t_s, self.euler, t, g),
            att_target_euler=interp_angle(self.att_target_t_s, self.att_target_euler, t, g),
            thrust=interp(self.att_target_t_s, self.thrust, t, g),
            armed=step_at(self.hb_t_s, self.armed, t, False).astype(bool),
            mode=step_at(self.hb_t_s, self.mode, t, 0),
            mission_seq=step_at(self.mission_t_s, self.mission_seq, t, -1),
            landed_state=step_at(self.landed_t_s, self.landed_state, t, 0),
        )

    # ------------------------------------------------------------------ reading
    @classmethod
    def read(cls, path: str | os.PathLike, sysid: int = 1,
             home: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
             ) -> FlightLog:
        """Read ``path`` (a .tlog) for the vehicle with MAVLink system id ``sysid``. Positions
        are referred to ``home`` ((lat deg, lon deg, alt m AMSL), (x, y, z) m in the vehicle's
        local frame) if given, else to the home in force at the first arming.

        Raises only for an unreadable file (``OSError``); truncated or corrupt content is
        read as far as it goes (``truncated``, ``n_bad``)."""
        p = Path(path)
        data = p.read_bytes()
        records, truncated, n_bad = _split_records(data)
        log = cls(path=p, sysid=sysid, truncated=truncated, n_bad=n_bad)
        _Builder(log, home).build(records)
        return log


# ----------------------------------------------------------------------------------------
# record splitting
# ----------------------------------------------------------------------------------------
def _frame_len(data: bytes, i: int) -> int | None:
    """Length of the MAVLink frame starting at ``data[i]`` (its magic byte), or None if the
    header itself is cut off."""
    magic = data[i]
    if i + 2 > len(data):
        return None
    plen = data[i + 1]
    if magic == _V1:
        return 6 + plen + 2
    if i + 3 > len(data):
        return None
    signed = data[i + 2] & 0x01
    return 10 + plen + 2 + (13 if signed else 0)


def _split_records(data: bytes) -> tuple[list[tuple[float, bytes]], bool, int]:
    """Split a tlog into (Unix time s, frame bytes); returns (records, truncated, skipped).

    A record whose magic byte is wrong (corruption) makes the reader resynchronise on the
    next position that looks like a record start with a plausible timestamp."""
    out: list[tuple[float, bytes]] = []
    n = len(data)
    i = 0
    truncated = False
    bad = 0
    last_ts: float | None = None
    while i < n:
        if i + 9 > n:
            truncated = True
            break
        ts = int.from_bytes(data[i:i + 8], "big") * 1e-6
        j = i + 8
        plausible = last_ts is None or abs(ts - last_ts) < _MAX_CLOCK_JUMP_S
        if data[j] in (_V1, _V2) and plausible:
            flen = _frame_len(data, j)
            if flen is None or j + flen > n:
                truncated = True
                break
            out.append((ts, data[j:j + flen]))
            last_ts = ts
            i = j + flen
            continue
        # resynchronise: next magic byte with 8 bytes of timestamp before it
        bad += 1
        k = i + 1
        while k + 8 < n:
            if data[k + 8] in (_V1, _V2):
                ts2 = int.from_bytes(data[k:k + 8], "big") * 1e-6
                if last_ts is None or abs(ts2 - last_ts) < _MAX_CLOCK_JUMP_S:
                    break
            k += 1
        if k + 8 >= n:
            break
        i = k
    return out, truncated, bad


# ----------------------------------------------------------------------------------------
# message -> series
# ----------------------------------------------------------------------------------------
def _text(b: bytes | str) -> str:
    if isinstance(b, bytes | bytearray):
        b = bytes(b).decode("ascii", "replace")
    return b.split("\x00", 1)[0]


class _Builder:
    """Collects the decoded messages of one log into a ``FlightLog``."""

    def __init__(self, log: FlightLog, home: tuple | None = None) -> None:
        self.log = log
        self.home_override = home
        self.sysid = log.sysid
        self.rows: dict[str, list] = {}
        # untimed events: (order index, name, payload); vehicle time filled in afterwards
        self.timed_log_t: list[float] = []
        self.timed_vt: list[float] = []
        self.untimed: list[tuple[int, float, str, tuple]] = []
        self.upload_count: int | None = None
        self.upload_items: dict[int, MissionItem] = {}
        # a complete upload waiting for the vehicle's MISSION_ACK: (items, log time, order)
        self.upload_done: tuple[list[MissionItem], float, int] | None = None
        self.accepted: tuple[list[MissionItem], float, int] | None = None

    # ---- clock
    def _timed(self, name: str, t_log: float, vt: float, row: tuple) -> None:
        self.timed_log_t.append(t_log)
        self.timed_vt.append(vt)
        self.rows.setdefault(name, []).append((vt, *row))

    def _event(self, t_log: float, name: str, row: tuple) -> None:
        self.untimed.append((len(self.timed_vt), t_log, name, row))

    def build(self, records: list[tuple[float, bytes]]) -> None:
        mav = mavlink.MAVLink(None)
        log = self.log
        for t_log, frame in records:
            try:
                msg = mav.decode(bytearray(frame))
            except Exception:  # any undecodable frame is skipped, whatever pymavlink raises
                log.n_bad += 1
                continue
            log.n_records += 1
            if isinstance(msg, mavlink.MAVLink_unknown):
                continue
            log.n_known += 1
            try:
                if msg.get_srcSystem() == self.sysid:
                    self._vehicle(msg, t_log)
                else:
                    self._gcs(msg, t_log)
            except (AttributeError, TypeError, ValueError, OverflowError):
                log.n_bad += 1
        self._finish()

    # ---- vehicle messages
    def _vehicle(self, msg, t: float) -> None:
        mid = msg.get_msgId()
        M = mavlink
        if mid == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
            self._timed("est", t, msg.time_boot_ms * 1e-3,
                        (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz))
        elif mid == M.MAVLINK_MSG_ID_ATTITUDE:
            self._timed("att", t, msg.time_boot_ms * 1e-3, (msg.roll, msg.pitch, msg.yaw))
        elif mid == M.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED:
            self._timed("sd", t, msg.time_boot_ms * 1e-3,
                        (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz, msg.afx, msg.afy,
                         msg.afz, msg.yaw, msg.yaw_rate))
        elif mid == M.MAVLINK_MSG_ID_ATTITUDE_TARGET:
            self._timed("att_target", t, msg.time_boot_ms * 1e-3, (*msg.q, msg.thrust))
        elif mid == M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            row = (msg.lat * 1e-7, msg.lon * 1e-7, msg.alt * 1e-3, msg.relative_alt * 1e-3)
            self._timed("global", t, msg.time_boot_ms * 1e-3, row)
        elif mid == M.MAVLINK_MSG_ID_HIL_STATE_QUATERNION:
            row = (*msg.attitude_quaternion, msg.lat * 1e-7, msg.lon * 1e-7, msg.alt * 1e-3,
                   msg.vx * 1e-2, msg.vy * 1e-2, msg.vz * 1e-2)
            if msg.time_usec < 1e14:  # boot time (not Unix time): the vehicle clock
                self._timed("true", t, msg.time_usec * 1e-6, row)
            else:
                self._event(t, "true", row)
        elif mid == M.MAVLINK_MSG_ID_HOME_POSITION:
            home = (msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude * 1e-3)
            xyz = (msg.x, msg.y, msg.z)
            self._event(t, "home", (home, xyz if all(map(math.isfinite, xyz)) else (0., 0., 0.)))
        elif mid == M.MAVLINK_MSG_ID_HEARTBEAT:
            if msg.type in (M.MAV_TYPE_GCS, M.MAV_TYPE_ONBOARD_CONTROLLER) or \
                    msg.autopilot == M.MAV_AUTOPILOT_INVALID:
                return
            self._event(t, "hb", (bool(msg.base_mode & _ARMED_FLAG), int(msg.custom_mode)))
        elif mid == M.MAVLINK_MSG_ID_MISSION_CURRENT:
            self._event(t, "mission", (int(msg.seq), int(getattr(msg, "total", 0)),
                                       int(getattr(msg, "mission_state", 0))))
        elif mid == M.MAVLINK_MSG_ID_MISSION_ITEM_REACHED:
            self._event(t, "reached", (int(msg.seq),))
        elif mid == M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE:
            self._event(t, "landed", (int(msg.landed_state),))
        elif mid == M.MAVLINK_MSG_ID_STATUSTEXT:
            self._event(t, "text", (int(msg.severity), _text(msg.text),
                                    int(getattr(msg, "id", 0)), int(getattr(msg, "chunk_seq", 0))))
        elif mid == M.MAVLINK_MSG_ID_MISSION_ACK:
            if getattr(msg, "mission_type", 0) == M.MAV_MISSION_TYPE_MISSION:
                self._mission_ack(int(msg.type))

    # ---- ground-station messages
    def _for_us(self, msg) -> bool:
        return getattr(msg, "target_system", 0) in (0, self.sysid)

    def _gcs(self, msg, t: float) -> None:
        mid = msg.get_msgId()
        M = mavlink
        if not self._for_us(msg):
            return
        if mid == M.MAVLINK_MSG_ID_SET_POSITION_TARGET_LOCAL_NED:
            self._event(t, "offboard", (int(msg.coordinate_frame), int(msg.type_mask),
                                        (msg.x, msg.y, msg.z), (msg.vx, msg.vy, msg.vz),
                                        (msg.afx, msg.afy, msg.afz), msg.yaw, msg.yaw_rate))
        elif mid == M.MAVLINK_MSG_ID_COMMAND_LONG:
            self._event(t, "command", (int(msg.command), (msg.param1, msg.param2, msg.param3,
                                                         msg.param4, msg.param5, msg.param6,
                                                         msg.param7)))
        elif mid == M.MAVLINK_MSG_ID_COMMAND_INT:
            self._event(t, "command", (int(msg.command), (msg.param1, msg.param2, msg.param3,
                                                         msg.param4, float(msg.x),
                                                         float(msg.y), msg.z)))
        elif getattr(msg, "mission_type", 0) != M.MAV_MISSION_TYPE_MISSION:
            return
        elif mid == M.MAVLINK_MSG_ID_MISSION_COUNT:
            self.upload_count = int(msg.count)
            self.upload_items = {}
            self.upload_done = None
            if self.upload_count == 0:
                self.upload_done = ([], t, len(self.timed_vt))
        elif mid in (M.MAVLINK_MSG_ID_MISSION_ITEM_INT, M.MAVLINK_MSG_ID_MISSION_ITEM):
            if self.upload_count is None or not 0 <= msg.seq < self.upload_count:
                return
            if mid == M.MAVLINK_MSG_ID_MISSION_ITEM_INT:
                lat, lon = decode_mission_xy(msg.frame, msg.x, msg.y)
            else:
                lat, lon = float(msg.x), float(msg.y)
            self.upload_items[int(msg.seq)] = MissionItem(
                int(msg.seq), int(msg.command), int(msg.frame), float(msg.param1),
                float(msg.param2), float(msg.param3), float(msg.param4), lat, lon,
                float(msg.z), bool(msg.autocontinue))
            if len(self.upload_items) == self.upload_count:
                items = [self.upload_items[k] for k in range(self.upload_count)]
                self.upload_done = (items, t, len(self.timed_vt))
        elif mid == M.MAVLINK_MSG_ID_MISSION_CLEAR_ALL:
            self.upload_count = None
            self.upload_done = ([], t, len(self.timed_vt))

    def _mission_ack(self, code: int) -> None:
        """The vehicle's verdict on the upload in progress (ACCEPTED keeps it)."""
        if self.upload_done is not None and code == mavlink.MAV_MISSION_ACCEPTED:
            self.accepted = self.upload_done
        self.upload_done = None
        self.upload_count = None
        self.upload_items = {}

    # ---- assembly
    def _finish(self) -> None:
        log = self.log
        lt = np.maximum.accumulate(np.asarray(self.timed_log_t, dtype=float)) \
            if self.timed_log_t else np.zeros(0)
        vt = np.maximum.accumulate(np.asarray(self.timed_vt, dtype=float)) \
            if self.timed_vt else np.zeros(0)

        def vclock(order: int, t_log: float) -> float:
            if vt.size == 0:
                return t_log  # no vehicle clock in the log: fall back to the log clock
            if order <= 0:
                return float(vt[0] - max(0.0, lt[0] - t_log))
            a = order - 1
            if order >= vt.size:
                return float(vt[-1] + max(0.0, t_log - lt[-1]))
            dl = lt[order] - lt[a]
            if dl <= 0:
                return float(vt[a])
            f = min(1.0, max(0.0, (t_log - lt[a]) / dl))
            return float(vt[a] + f * (vt[order] - vt[a]))

        chunks: dict[int, int] = {}
        home_at_arm: tuple | None = None            # ((lat, lon, alt), (x, y, z) local)
        first_home: tuple | None = None
        armed_seen = False
        for order, t_log, name, row in self.untimed:
            t = vclock(order, t_log)
            if name == "text":
                sev, text, tid, _chunk = row
                if tid and tid in chunks and log.texts[chunks[tid]].severity == sev:
                    k = chunks[tid]
                    old = log.texts[k]
                    log.texts[k] = StatusText(old.t_s, old.severity, old.text + text)
                else:
                    log.texts.append(StatusText(t, sev, text))
                    if tid:
                        chunks[tid] = len(log.texts) - 1
            elif name == "offboard":
                log.offboard_setpoints.append(OffboardSetpoint(t_log, t, *row))
            elif name == "command":
                log.gcs_commands.append(GcsCommand(t_log, t, *row))
            elif name == "home":
                if first_home is None:
                    first_home = row
                if not armed_seen:
                    home_at_arm = row
            else:
                if name == "hb" and row[0]:
                    armed_seen = True
                self.rows.setdefault(name, []).append((t, *row))
        chosen = self.home_override or home_at_arm or first_home
        if chosen is not None:
            log.home, log.home_local_ned = chosen[0], tuple(float(v) for v in chosen[1])
        if self.upload_done is not None:  # log ended before the vehicle answered
            self.accepted = self.upload_done
        if self.accepted is not None:
            items, t_log, order = self.accepted
            log.uploaded_items = items
            log.uploaded_t_s = vclock(order, t_log)

        def arr(name: str, ncol: int) -> np.ndarray:
            rows = self.rows.get(name, [])
            if not rows:
                return np.zeros((0, ncol))
            a = np.asarray(rows, dtype=float)
            order = np.argsort(a[:, 0], kind="stable")
            return a[order]

        a = arr("est", 7)
        # The vehicle's local frame keeps its origin where it started while home moves:
        # positions are referred to home here, as the ground truth and the plan are.
        shift = np.asarray(log.home_local_ned, dtype=float)
        log.est_t_s, log.est_pos_ned, log.est_vel_ned = a[:, 0], a[:, 1:4] - shift, a[:, 4:7]
        a = arr("att", 4)
        log.att_t_s, log.euler = a[:, 0], a[:, 1:4]
        a = arr("sd", 12)
        log.sd_t_s, log.sd_pos_ned, log.sd_vel_ned = a[:, 0], a[:, 1:4] - shift, a[:, 4:7]
        log.sd_acc_ned, log.sd_yaw, log.sd_yaw_rate = a[:, 7:10], a[:, 10], a[:, 11]
        a = arr("att_target", 6)
        log.att_target_t_s, log.thrust = a[:, 0], a[:, 5]
        log.att_target_euler = quat_to_euler(a[:, 1:5]) if a.size else np.zeros((0, 3))
        a = arr("global", 5)
        log.global_t_s, log.global_lla, log.global_rel_alt_m = a[:, 0], a[:, 1:4], a[:, 4]
        a = arr("hb", 3)
        log.hb_t_s, log.armed, log.mode = a[:, 0], a[:, 1].astype(bool), a[:, 2].astype(np.int64)
        a = arr("mission", 4)
        log.mission_t_s = a[:, 0]
        log.mission_seq, log.mission_total = a[:, 1].astype(int), a[:, 2].astype(int)
        log.mission_state = a[:, 3].astype(int)
        a = arr("reached", 2)
        log.reached_t_s, log.reached_seq = a[:, 0], a[:, 1].astype(int)
        a = arr("landed", 2)
        log.landed_t_s, log.landed_state = a[:, 0], a[:, 1].astype(int)

        if log.home is None and log.global_lla.size:
            on_ground = np.flatnonzero(np.abs(log.global_rel_alt_m) < 0.5)
            k = int(on_ground[0]) if on_ground.size else 0
            lat, lon, alt = log.global_lla[k]
            log.home = (float(lat), float(lon), float(alt - log.global_rel_alt_m[k]))

        a = arr("true", 11)
        log.true_t_s = a[:, 0]
        log.true_vel_ned = a[:, 8:11]
        log.true_euler = quat_to_euler(a[:, 1:5]) if a.size else np.zeros((0, 3))
        log.true_yaw = log.true_euler[:, 2].copy()
        if a.size and log.home is not None:
            h = log.home
            log.true_pos_ned = geodetic_array_to_ned(a[:, 5:8], h[0], h[1], h[2])
        else:  # no home to refer the truth to: ground truth unusable
            log.true_t_s = np.zeros(0)
            log.true_pos_ned = np.zeros((0, 3))
            log.true_vel_ned = np.zeros((0, 3))
            log.true_euler = np.zeros((0, 3))
            log.true_yaw = np.zeros(0)
