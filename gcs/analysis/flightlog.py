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
  When the autopilot restarts (``time_boot_ms`` starts again) the times go on from the
  previous boot's last time plus the receive time in between (``clock_restarts_t_s``: where
  each later boot begins), so a log that spans a reboot keeps one time line.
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

import numpy as np

from flightplan.mission import MissionItem  # noqa: E402

from .decode import LogBuilder  # noqa: E402
from .events import GcsCommand, OffboardSetpoint, StatusText  # noqa: E402
from .series import interp, interp_angle, step_at  # noqa: E402
from .tlog_records import split_records  # noqa: E402
from .ulog_reader import is_ulog, read_ulog  # noqa: E402

__all__ = [
    "FlightLog",
    "Resampled",
    "StatusText",
    "OffboardSetpoint",
    "GcsCommand",
    "interp",
    "interp_angle",
    "step_at",
]


#: where a tlog's streams come from (``FlightLog.stream_names``)
TLOG_STREAMS = {"sd": "POSITION_TARGET_LOCAL_NED", "att": "ATTITUDE",
                "att_target": "ATTITUDE_TARGET"}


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


def _series(ncol: int = 0, dtype: type = float):
    """A dataclass field defaulting to an empty stream: (0,) or (0, ``ncol``) of ``dtype``."""
    shape = (0, ncol) if ncol else (0,)
    return field(default_factory=lambda: np.zeros(shape, dtype=dtype))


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
    the file ended inside a record; ``n_records`` read, ``n_bad`` frames skipped;
    ``clock_restarts_t_s``: vehicle times (s) at which the autopilot's clock restarted.
    """

    path: Path | None = None
    sysid: int = 1
    est_t_s: np.ndarray = _series()
    est_pos_ned: np.ndarray = _series(3)
    est_vel_ned: np.ndarray = _series(3)
    true_t_s: np.ndarray = _series()
    true_pos_ned: np.ndarray = _series(3)
    true_vel_ned: np.ndarray = _series(3)
    true_euler: np.ndarray = _series(3)
    true_yaw: np.ndarray = _series()
    global_t_s: np.ndarray = _series()
    global_lla: np.ndarray = _series(3)
    global_rel_alt_m: np.ndarray = _series()
    sd_t_s: np.ndarray = _series()
    sd_pos_ned: np.ndarray = _series(3)
    sd_vel_ned: np.ndarray = _series(3)
    sd_acc_ned: np.ndarray = _series(3)
    sd_yaw: np.ndarray = _series()
    sd_yaw_rate: np.ndarray = _series()
    att_t_s: np.ndarray = _series()
    euler: np.ndarray = _series(3)
    att_target_t_s: np.ndarray = _series()
    att_target_euler: np.ndarray = _series(3)
    thrust: np.ndarray = _series()
    mission_t_s: np.ndarray = _series()
    mission_seq: np.ndarray = _series(dtype=int)
    mission_total: np.ndarray = _series(dtype=int)
    mission_state: np.ndarray = _series(dtype=int)
    reached_t_s: np.ndarray = _series()
    reached_seq: np.ndarray = _series(dtype=int)
    hb_t_s: np.ndarray = _series()
    armed: np.ndarray = _series(dtype=bool)
    mode: np.ndarray = _series(dtype=np.int64)
    landed_t_s: np.ndarray = _series()
    landed_state: np.ndarray = _series(dtype=int)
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
    clock_restarts_t_s: list[float] = field(default_factory=list)   # autopilot reboots
    source: str = "tlog"      # the file's format: "tlog" or "ulog"
    #: the messages (tlog) or topics (ULog) the streams came from, as plots name them
    stream_names: dict[str, str] = field(default_factory=lambda: dict(TLOG_STREAMS))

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
        """Read ``path`` (a .tlog, or a PX4 ULog ``.ulg``: told apart by its first bytes, see
        ``ulog_reader``) for the vehicle with MAVLink system id ``sysid`` (a tlog's). Positions
        are referred to ``home`` ((lat deg, lon deg, alt m AMSL), (x, y, z) m in the vehicle's
        local frame) if given, else to the home in force at the first arming.

        Raises only for an unreadable file (``OSError``) or a ULog pyulog cannot parse
        (``UlogError``, a ``ValueError``); truncated or corrupt tlog content is read as far as
        it goes (``truncated``, ``n_bad``), as is a ULog cut mid-message."""
        p = Path(path)
        data = p.read_bytes()
        if is_ulog(data):
            log = cls(path=p, sysid=sysid, source="ulog")
            read_ulog(log, home)
            return log
        records, truncated, n_bad = split_records(data)
        log = cls(path=p, sysid=sysid, truncated=truncated, n_bad=n_bad)
        LogBuilder(log, home).build(records)
        return log
