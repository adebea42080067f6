"""Decoding a flight log's MAVLink messages into the ``FlightLog``'s series: the vehicle's
messages by type, the ground station's (setpoints, commands, the last accepted mission upload),
the vehicle clock given to untimed messages (one time line across autopilot restarts:
``boot_clock``), and home (the one in force at the first arming)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan.angles import quat_to_euler
from flightplan.geodesy import geodetic_array_to_ned
from flightplan.mission import MissionItem
from flightplan.wire import decode_mission_xy

from .boot_clock import continuous_clock
from .events import GcsCommand, OffboardSetpoint, StatusText

if TYPE_CHECKING:
    from .flightlog import FlightLog

__all__ = ["LogBuilder"]

_ARMED_FLAG = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
# the units of the messages' integer fields
_S_PER_MS, _S_PER_US = 1e-3, 1e-6
_DEG_PER_DEGE7 = 1e-7
_M_PER_MM = 1e-3
_MPS_PER_CMPS = 1e-2
#: a time_usec at least this large is Unix time (after 1973), smaller ones are time since boot
_UNIX_TIME_MIN_US = 1e14


def _text(b: bytes | str) -> str:
    if isinstance(b, bytes | bytearray):
        b = bytes(b).decode("ascii", "replace")
    return b.split("\x00", 1)[0]


class LogBuilder:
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
        # the row keeps the sample's index: its time is set once restarts are known (_finish)
        self.rows.setdefault(name, []).append((len(self.timed_vt), *row))
        self.timed_log_t.append(t_log)
        self.timed_vt.append(vt)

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
            self._timed("est", t, msg.time_boot_ms * _S_PER_MS,
                        (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz))
        elif mid == M.MAVLINK_MSG_ID_ATTITUDE:
            self._timed("att", t, msg.time_boot_ms * _S_PER_MS, (msg.roll, msg.pitch, msg.yaw))
        elif mid == M.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED:
            self._timed("sd", t, msg.time_boot_ms * _S_PER_MS,
                        (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz, msg.afx, msg.afy,
                         msg.afz, msg.yaw, msg.yaw_rate))
        elif mid == M.MAVLINK_MSG_ID_ATTITUDE_TARGET:
            self._timed("att_target", t, msg.time_boot_ms * _S_PER_MS, (*msg.q, msg.thrust))
        elif mid == M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            row = (msg.lat * _DEG_PER_DEGE7, msg.lon * _DEG_PER_DEGE7, msg.alt * _M_PER_MM,
                   msg.relative_alt * _M_PER_MM)
            self._timed("global", t, msg.time_boot_ms * _S_PER_MS, row)
        elif mid == M.MAVLINK_MSG_ID_HIL_STATE_QUATERNION:
            row = (*msg.attitude_quaternion, msg.lat * _DEG_PER_DEGE7, msg.lon * _DEG_PER_DEGE7,
                   msg.alt * _M_PER_MM,
                   msg.vx * _MPS_PER_CMPS, msg.vy * _MPS_PER_CMPS, msg.vz * _MPS_PER_CMPS)
            if msg.time_usec < _UNIX_TIME_MIN_US:  # boot time (not Unix time): the vehicle clock
                self._timed("true", t, msg.time_usec * _S_PER_US, row)
            else:
                self._event(t, "true", row)
        elif mid == M.MAVLINK_MSG_ID_HOME_POSITION:
            home = (msg.latitude * _DEG_PER_DEGE7, msg.longitude * _DEG_PER_DEGE7,
                    msg.altitude * _M_PER_MM)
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
        vt_joined, restarts = continuous_clock(np.asarray(self.timed_log_t, dtype=float),
                                               np.asarray(self.timed_vt, dtype=float))
        log.clock_restarts_t_s = [float(vt_joined[i]) for i in restarts]
        for rows in self.rows.values():      # timed rows: sample index -> vehicle time
            rows[:] = [(float(vt_joined[r[0]]), *r[1:]) for r in rows]
        lt = np.maximum.accumulate(np.asarray(self.timed_log_t, dtype=float)) \
            if self.timed_log_t else np.zeros(0)
        vt = np.maximum.accumulate(vt_joined) if vt_joined.size else np.zeros(0)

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
