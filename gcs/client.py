"""MAVLink client of the ground station: one vehicle over a pymavlink connection.

* connection by pymavlink URL (default ``udpin:0.0.0.0:14550``, as MAVProxy's ``--master``);
* a HEARTBEAT from the ground station at 1 Hz with its own sysid;
* a vehicle state model fed by telemetry (``VehicleState``), with waits on conditions;
* commands (COMMAND_LONG) with ACK handling and retransmission;
* the param protocol (PX4's bitwise INT32 encoding);
* the mission protocol for mission, fence and rally: upload, download, clear, set current, with
  the spec's timeouts and retries, falling back to MISSION_REQUEST/MISSION_ITEM for autopilots
  that do not send MISSION_REQUEST_INT;
* every frame in both directions recorded to a .tlog when one is given.

Timeouts are wall-clock seconds (the protocol's); waits for flight progress can be given in the
vehicle's own clock (``wait_until(..., vehicle_s=...)``), so a simulator running at --speed 10
finishes the same flight ten times sooner.
"""

from __future__ import annotations

import math
import os
import queue
import struct
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

from flightplan.mission import MissionItem  # noqa: E402

from .tlog import TlogWriter  # noqa: E402

M = mavutil.mavlink
DEFAULT_URL = "udpin:0.0.0.0:14550"
PX4_MODES = {
    "MANUAL": (1, 0), "ALTCTL": (2, 0), "POSCTL": (3, 0), "ORBIT": (3, 1),
    "READY": (4, 1), "TAKEOFF": (4, 2), "HOLD": (4, 3), "LOITER": (4, 3), "MISSION": (4, 4),
    "RTL": (4, 5), "LAND": (4, 6), "OFFBOARD": (6, 0), "STABILIZED": (7, 0),
}
MODE_NAMES = {v: k for k, v in PX4_MODES.items() if k != "LOITER"}
RESULT_NAMES = {getattr(M, n): n[len("MAV_RESULT_"):] for n in dir(M)
                if n.startswith("MAV_RESULT_") and not n.endswith("ENUM_END")}
MISSION_RESULT_NAMES = {getattr(M, n): n[len("MAV_MISSION_"):] for n in dir(M)
                        if n.startswith("MAV_MISSION_") and not n.startswith("MAV_MISSION_TYPE")
                        and isinstance(getattr(M, n), int) and not n.endswith("ENUM_END")}
MISSION_MSGS = ("MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK", "MISSION_COUNT",
                "MISSION_ITEM_INT", "MISSION_ITEM")
# mission protocol timeouts (MAVLink devguide, services/mission)
DEFAULT_TIMEOUT_S = 1.5
ITEM_TIMEOUT_S = 0.25
MAX_RETRIES = 5


class LinkError(RuntimeError):
    """No vehicle, or the vehicle stopped answering."""


class CommandError(RuntimeError):
    """A command was refused or never acknowledged."""


class MissionError(RuntimeError):
    """A mission transfer failed (with the MAV_MISSION_* reason)."""


class ParamError(RuntimeError):
    """A param could not be read or written."""


@dataclass
class VehicleState:
    """What the ground station knows of the vehicle (updated by the receiver thread)."""

    sysid: int = 0
    last_heartbeat_wall: float = 0.0
    armed: bool = False
    custom_mode: int = 0
    base_mode: int = 0
    system_status: int = 0
    vehicle_time_s: float = 0.0          # from time_boot_ms / time_usec of its messages
    vehicle_time_wall: float = 0.0       # wall clock when vehicle_time_s arrived
    lat_deg: float = math.nan
    lon_deg: float = math.nan
    alt_amsl_m: float = math.nan
    rel_alt_m: float = math.nan
    local_ned: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    local_vel: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    heading_deg: float = math.nan
    sd_ned: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    landed_state: int = 0
    health_ok: bool = False
    prearm_ok: bool = False
    battery_remaining: float = math.nan
    mission_seq: int = -1
    mission_total: int = 0
    mission_state: int = 0
    reached: set = field(default_factory=set)
    home: tuple[float, float, float] | None = None
    # home in the vehicle's local NED frame (HOME_POSITION x/y/z, m): the local origin stays
    # where the vehicle started while home moves (re-set at arming, DO_SET_HOME), as in PX4
    home_local_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    texts: deque = field(default_factory=lambda: deque(maxlen=200))
    speed_factor: float = 1.0            # vehicle seconds per wall second (measured)

    @property
    def mode(self) -> str:
        main, sub = (self.custom_mode >> 16) & 0xFF, (self.custom_mode >> 24) & 0xFF
        return MODE_NAMES.get((main, sub), f"{main}/{sub}")


class VehicleLink:
    """A connection to one vehicle. Use as a context manager or call ``close()``."""

    def __init__(self, url: str = DEFAULT_URL, target_sysid: int = 1, gcs_sysid: int = 255,
                 gcs_compid: int = 190, tlog: str | None = None) -> None:
        self.url = url
        self.target_sysid = target_sysid
        try:
            self.conn = mavutil.mavlink_connection(url, source_system=gcs_sysid,
                                                   source_component=gcs_compid,
                                                   dialect="common", autoreconnect=True)
        except Exception as exc:  # noqa: BLE001 - pymavlink raises many kinds
            raise LinkError(f"cannot open {url!r}: {exc}") from exc
        self.mav = self.conn.mav
        self.state = VehicleState()
        self.tlog = TlogWriter(tlog) if tlog else None
        self._send_lock = threading.Lock()
        self._cond = threading.Condition()
        self._acks: queue.Queue = queue.Queue()
        self._params: queue.Queue = queue.Queue()
        self._mission: queue.Queue = queue.Queue()
        self._listeners: list[Callable] = []
        self._running = True
        self._clock_ref: tuple[float, float] | None = None
        self._clock_measured = False
        self._clock_lock = threading.Lock()
        self._last_now = 0.0
        if self.tlog is not None:
            self.mav.set_send_callback(self._record_sent)
        self._rx = threading.Thread(target=self._receive, name="gcs-rx", daemon=True)
        self._hb = threading.Thread(target=self._heartbeats, name="gcs-hb", daemon=True)
        self._rx.start()
        self._hb.start()

    # ------------------------------------------------------------------ plumbing
    def __enter__(self) -> VehicleLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._running = False
        self._rx.join(timeout=2)
        self._hb.join(timeout=2)
        try:
            self.conn.close()
        except OSError:
            pass
        if self.tlog is not None:
            self.tlog.close()

    def _record_sent(self, msg, *args) -> None:
        if self.tlog is not None:
            self.tlog.write(msg.get_msgbuf())

    def send(self, msg) -> None:
        """Send an encoded message (thread-safe)."""
        with self._send_lock:
            self.mav.send(msg)

    def add_listener(self, fn: Callable) -> None:
        """Call ``fn(msg)`` for every message from the vehicle (from the receiver thread)."""
        self._listeners.append(fn)

    def _heartbeats(self) -> None:
        while self._running:
            try:
                self.send(self.mav.heartbeat_encode(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID,
                                                    0, 0, M.MAV_STATE_ACTIVE))
            except OSError:
                pass
            for _ in range(10):
                if not self._running:
                    return
                time.sleep(0.1)

    def _receive(self) -> None:
        while self._running:
            try:
                msg = self.conn.recv_match(blocking=True, timeout=0.1)
            except (OSError, ValueError):
                time.sleep(0.05)
                continue
            if msg is None:
                continue
            t = msg.get_type()
            if t == "BAD_DATA":
                continue
            if self.tlog is not None:
                self.tlog.write(msg.get_msgbuf())
            if msg.get_srcSystem() != self.target_sysid:
                continue
            self._update(msg, t)
            for fn in self._listeners:
                fn(msg)
            with self._cond:
                self._cond.notify_all()

    def _vehicle_clock(self, seconds: float) -> None:
        s = self.state
        now = time.monotonic()
        if self._clock_ref is None:
            self._clock_ref = (seconds, now)
        else:
            v0, w0 = self._clock_ref
            if now - w0 > 0.5:
                measured = max(1e-3, (seconds - v0) / (now - w0))
                first = not self._clock_measured
                s.speed_factor = measured if first else 0.7 * s.speed_factor + 0.3 * measured
                self._clock_measured = True
                self._clock_ref = (seconds, now)
        s.vehicle_time_s = seconds
        s.vehicle_time_wall = now

    def _update(self, msg, t: str) -> None:
        s = self.state
        if t == "HEARTBEAT":
            if msg.get_srcComponent() != 1 and msg.autopilot == M.MAV_AUTOPILOT_INVALID:
                return
            s.sysid = msg.get_srcSystem()
            s.last_heartbeat_wall = time.monotonic()
            s.armed = bool(msg.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
            s.custom_mode, s.base_mode = msg.custom_mode, msg.base_mode
            s.system_status = msg.system_status
        elif t == "COMMAND_ACK":
            self._acks.put(msg)
        elif t == "PARAM_VALUE":
            self._params.put(msg)
        elif t in MISSION_MSGS:
            self._mission.put(msg)
        elif t == "GLOBAL_POSITION_INT":
            self._vehicle_clock(msg.time_boot_ms / 1000.0)
            s.lat_deg, s.lon_deg = msg.lat / 1e7, msg.lon / 1e7
            s.alt_amsl_m, s.rel_alt_m = msg.alt / 1000.0, msg.relative_alt / 1000.0
            s.heading_deg = msg.hdg / 100.0 if msg.hdg != 65535 else math.nan
        elif t == "LOCAL_POSITION_NED":
            self._vehicle_clock(msg.time_boot_ms / 1000.0)
            s.local_ned = (msg.x, msg.y, msg.z)
            s.local_vel = (msg.vx, msg.vy, msg.vz)
        elif t == "ATTITUDE":
            self._vehicle_clock(msg.time_boot_ms / 1000.0)
        elif t == "POSITION_TARGET_LOCAL_NED":
            s.sd_ned = (msg.x, msg.y, msg.z)
        elif t == "EXTENDED_SYS_STATE":
            s.landed_state = msg.landed_state
        elif t == "SYS_STATUS":
            need = (M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
                    | M.MAV_SYS_STATUS_SENSOR_GPS)
            s.health_ok = (msg.onboard_control_sensors_health & need) == need
            s.prearm_ok = bool(msg.onboard_control_sensors_health
                               & M.MAV_SYS_STATUS_PREARM_CHECK)
            s.battery_remaining = msg.battery_remaining / 100.0
        elif t == "MISSION_CURRENT":
            s.mission_seq, s.mission_total = msg.seq, msg.total
            s.mission_state = getattr(msg, "mission_state", 0)
        elif t == "MISSION_ITEM_REACHED":
            s.reached.add(msg.seq)
        elif t == "HOME_POSITION":
            s.home = (msg.latitude / 1e7, msg.longitude / 1e7, msg.altitude / 1000.0)
            if all(math.isfinite(v) for v in (msg.x, msg.y, msg.z)):
                s.home_local_ned = (float(msg.x), float(msg.y), float(msg.z))
        elif t == "STATUSTEXT":
            s.texts.append(msg.text)

    # ------------------------------------------------------------------ waiting
    def vehicle_now(self) -> float:
        """The vehicle's clock now (s): its last timestamp, extrapolated at the measured speed
        factor by at most 0.5 s, and never running backwards."""
        s = self.state
        if s.vehicle_time_wall == 0.0:
            return 0.0
        ahead = min(0.5, (time.monotonic() - s.vehicle_time_wall) * s.speed_factor)
        with self._clock_lock:
            self._last_now = max(self._last_now, s.vehicle_time_s + ahead)
            return self._last_now

    def wait_until(self, pred: Callable[[VehicleState], bool], wall_s: float | None = None,
                   vehicle_s: float | None = None, what: str = "condition") -> None:
        """Block until ``pred(state)``; raise LinkError on timeout (wall or vehicle seconds)
        or when the vehicle's heartbeats stop for 3 s."""
        w0 = time.monotonic()
        v0 = self.vehicle_now()
        with self._cond:
            while not pred(self.state):
                now = time.monotonic()
                if wall_s is not None and now - w0 > wall_s:
                    raise LinkError(f"timed out after {wall_s:.0f} s waiting for {what}")
                if vehicle_s is not None and self.vehicle_now() - v0 > vehicle_s:
                    raise LinkError(f"timed out after {vehicle_s:.0f} s (vehicle time) "
                                    f"waiting for {what}")
                hb = self.state.last_heartbeat_wall
                if hb and now - hb > 3.0:
                    raise LinkError(f"vehicle heartbeats stopped while waiting for {what}")
                self._cond.wait(0.1)

    @property
    def clock_known(self) -> bool:
        """True once the vehicle's clock rate (its --speed) has been measured."""
        return self._clock_measured

    def pause(self, wall_s: float) -> None:
        """Sleep up to ``wall_s`` (woken by telemetry); LinkError if the vehicle went silent."""
        with self._cond:
            self._cond.wait(wall_s)
        hb = self.state.last_heartbeat_wall
        if hb and time.monotonic() - hb > 3.0:
            raise LinkError("vehicle heartbeats stopped")

    def connect(self, timeout_s: float = 15.0) -> VehicleState:
        """Wait for the vehicle's heartbeat and first position."""
        try:
            self.wait_until(lambda s: s.last_heartbeat_wall > 0, wall_s=timeout_s,
                            what=f"a heartbeat from sysid {self.target_sysid} on {self.url}")
        except LinkError:
            raise LinkError(f"no vehicle (sysid {self.target_sysid}) heard on {self.url} within"
                            f" {timeout_s:.0f} s: is vehicle-sim running, and sending there?")\
                from None
        return self.state

    # ------------------------------------------------------------------ commands
    def command(self, command: int, *params: float, retries: int = 3, timeout_s: float = 1.0,
                check: bool = True) -> int:
        """COMMAND_LONG with retransmission until its COMMAND_ACK; returns the MAV_RESULT.

        ``check``: raise CommandError unless ACCEPTED.
        """
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        self._drain(self._acks)
        for attempt in range(retries + 1):
            self.send(self.mav.command_long_encode(self.target_sysid, 1, command, attempt, *p))
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline:
                try:
                    ack = self._acks.get(timeout=max(0.01, deadline - time.monotonic()))
                except queue.Empty:
                    break
                if ack.command != command:
                    continue
                if ack.result == M.MAV_RESULT_IN_PROGRESS:
                    deadline = time.monotonic() + 3.0
                    continue
                if check and ack.result != M.MAV_RESULT_ACCEPTED:
                    raise CommandError(f"{_cmd_name(command)} refused: "
                                       f"{RESULT_NAMES.get(ack.result, ack.result)}"
                                       f"{self._last_text()}")
                return ack.result
        raise CommandError(f"{_cmd_name(command)}: no COMMAND_ACK after {retries + 1} tries")

    def _last_text(self) -> str:
        return f" ({self.state.texts[-1]})" if self.state.texts else ""

    def set_mode(self, name: str) -> None:
        key = name.upper()
        if key not in PX4_MODES:
            raise CommandError(f"unknown mode {name!r}; one of {', '.join(sorted(PX4_MODES))}")
        main, sub = PX4_MODES[key]
        base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (
            M.MAV_MODE_FLAG_SAFETY_ARMED if self.state.armed else 0)
        self.command(M.MAV_CMD_DO_SET_MODE, base, main, sub)

    def arm(self, force: bool = False) -> None:
        self.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1, 21196 if force else 0)

    def disarm(self, force: bool = False) -> None:
        self.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 21196 if force else 0)

    def takeoff(self, alt_above_home_m: float | None = None) -> None:
        alt = math.nan
        if alt_above_home_m is not None and self.state.home is not None:
            alt = self.state.home[2] + alt_above_home_m
        self.command(M.MAV_CMD_NAV_TAKEOFF, math.nan, 0, 0, math.nan, math.nan, math.nan, alt)

    def land(self) -> None:
        self.command(M.MAV_CMD_NAV_LAND, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)

    def rtl(self) -> None:
        self.command(M.MAV_CMD_NAV_RETURN_TO_LAUNCH)

    def hold(self) -> None:
        self.set_mode("HOLD")

    def request_message_interval(self, msg_id: int, rate_hz: float) -> None:
        self.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, 1e6 / rate_hz if rate_hz > 0
                     else -1)

    @staticmethod
    def _drain(q: queue.Queue) -> None:
        while True:
            try:
                q.get_nowait()
            except queue.Empty:
                return

    # ------------------------------------------------------------------ params
    @staticmethod
    def decode_param(msg) -> int | float:
        if msg.param_type in (M.MAV_PARAM_TYPE_INT32, M.MAV_PARAM_TYPE_UINT32,
                              M.MAV_PARAM_TYPE_INT16, M.MAV_PARAM_TYPE_INT8,
                              M.MAV_PARAM_TYPE_UINT8, M.MAV_PARAM_TYPE_UINT16):
            return struct.unpack("<i", struct.pack("<f", msg.param_value))[0]
        return float(msg.param_value)

    def _param_exchange(self, name: str, request, retries: int, timeout_s: float):
        """Send ``request`` until a PARAM_VALUE for ``name`` comes back (or None)."""
        self._drain(self._params)
        for _ in range(retries + 1):
            self.send(request)
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline:
                try:
                    m = self._params.get(timeout=max(0.01, deadline - time.monotonic()))
                except queue.Empty:
                    break
                if m.param_id == name:
                    return m
        return None

    def param_get(self, name: str, retries: int = 3, timeout_s: float = 0.5):
        """(value, MAV_PARAM_TYPE) of a param; ParamError if the vehicle has none."""
        m = self._param_exchange(name, self.mav.param_request_read_encode(
            self.target_sysid, 1, name.encode(), -1), retries, timeout_s)
        if m is None:
            raise ParamError(f"param {name}: the vehicle did not answer (it may not have it)")
        return self.decode_param(m), m.param_type

    def param_set(self, name: str, value: float, param_type: int | None = None,
                  retries: int = 3, timeout_s: float = 0.5):
        """Set a param and return the value the vehicle echoed."""
        if param_type is None:
            _, param_type = self.param_get(name)
        if param_type == M.MAV_PARAM_TYPE_REAL32:
            wire = float(value)
        else:
            if float(value) != int(value):
                raise ParamError(f"param {name}: integer param, got {value}")
            wire = struct.unpack("<f", struct.pack("<i", int(value)))[0]
        m = self._param_exchange(name, self.mav.param_set_encode(
            self.target_sysid, 1, name.encode(), wire, param_type), retries, timeout_s)
        if m is None:
            raise ParamError(f"param {name}: no answer to PARAM_SET")
        got = self.decode_param(m)
        if not math.isclose(float(got), float(value), rel_tol=1e-6, abs_tol=1e-6):
            raise ParamError(f"param {name}: the vehicle kept {got} "
                             f"(refused {value}){self._last_text()}")
        return got

    def param_list(self, timeout_s: float = 5.0) -> dict[str, int | float]:
        """All params (re-asking by index for any that went missing)."""
        self._drain(self._params)
        self.send(self.mav.param_request_list_encode(self.target_sysid, 1))
        got: dict[int, object] = {}
        total = None
        deadline = time.monotonic() + timeout_s
        last_rx = time.monotonic()
        while time.monotonic() < deadline:
            try:
                m = self._params.get(timeout=0.2)
            except queue.Empty:
                if total is not None and time.monotonic() - last_rx > 0.5:
                    missing = [i for i in range(total) if i not in got]
                    if not missing:
                        break
                    for i in missing[:20]:
                        self.send(self.mav.param_request_read_encode(self.target_sysid, 1,
                                                                     b"", i))
                    last_rx = time.monotonic()
                continue
            last_rx = time.monotonic()
            total = m.param_count
            got[m.param_index] = m
            if len(got) >= total:
                break
        if total is None:
            raise ParamError("param list: the vehicle sent no params")
        if len(got) < total:
            raise ParamError(f"param list: got {len(got)} of {total} params")
        return {m.param_id: self.decode_param(m) for _, m in sorted(got.items())}

    # ------------------------------------------------------------------ missions
    def _item_msg(self, it: MissionItem, mission_type: int, as_int: bool):
        if as_int:
            scale = 1e4 if it.frame == M.MAV_FRAME_LOCAL_NED else 1e7
            x = int(round(it.lat_deg * scale)) if math.isfinite(it.lat_deg) else 0
            y = int(round(it.lon_deg * scale)) if math.isfinite(it.lon_deg) else 0
            return self.mav.mission_item_int_encode(
                self.target_sysid, 1, it.seq, it.frame, it.command, 0,
                int(it.autocontinue), it.param1, it.param2, it.param3, it.param4, x, y,
                it.alt_m, mission_type)
        return self.mav.mission_item_encode(
            self.target_sysid, 1, it.seq, it.frame, it.command, 0,
            int(it.autocontinue), it.param1, it.param2, it.param3, it.param4, it.lat_deg,
            it.lon_deg, it.alt_m, mission_type)

    def upload(self, items: list[MissionItem], mission_type: int = 0,
               progress: Callable[[int, int], None] | None = None) -> None:
        """Upload a mission (or fence / rally list); MissionError on any failure."""
        self._drain(self._mission)
        n = len(items)
        count_msg = self.mav.mission_count_encode(self.target_sysid, 1, n, mission_type)
        self.send(count_msg)
        last_sent = count_msg
        timeout = DEFAULT_TIMEOUT_S
        retries = 0
        while True:
            try:
                m = self._mission.get(timeout=timeout)
            except queue.Empty:
                retries += 1
                if retries > MAX_RETRIES:
                    raise MissionError(f"upload: no answer from the vehicle after "
                                       f"{MAX_RETRIES} retries") from None
                self.send(last_sent)
                continue
            t = m.get_type()
            if getattr(m, "mission_type", 0) != mission_type:
                continue
            if t == "MISSION_ACK":
                if m.type == M.MAV_MISSION_ACCEPTED:
                    if progress:
                        progress(n, n)
                    return
                raise MissionError(f"upload refused: MAV_MISSION_"
                                   f"{MISSION_RESULT_NAMES.get(m.type, m.type)}"
                                   f"{self._last_text()}")
            if t in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
                if not 0 <= m.seq < n:
                    raise MissionError(f"upload: vehicle asked for item {m.seq} of {n}")
                last_sent = self._item_msg(items[m.seq], mission_type,
                                           as_int=(t == "MISSION_REQUEST_INT"))
                self.send(last_sent)
                retries = 0
                timeout = DEFAULT_TIMEOUT_S
                if progress:
                    progress(m.seq, n)

    def download(self, mission_type: int = 0) -> list[MissionItem]:
        """Download a mission (or fence / rally list)."""
        self._drain(self._mission)
        req = self.mav.mission_request_list_encode(self.target_sysid, 1, mission_type)
        count = None
        for _ in range(MAX_RETRIES + 1):
            self.send(req)
            try:
                m = self._wait_mission("MISSION_COUNT", mission_type, DEFAULT_TIMEOUT_S)
                count = m.count
                break
            except queue.Empty:
                continue
        if count is None:
            raise MissionError("download: the vehicle sent no MISSION_COUNT")
        out: list[MissionItem] = []
        use_int = True
        for seq in range(count):
            item = None
            for attempt in range(MAX_RETRIES + 1):
                if use_int:
                    self.send(self.mav.mission_request_int_encode(self.target_sysid, 1, seq,
                                                                  mission_type))
                else:
                    self.send(self.mav.mission_request_encode(self.target_sysid, 1, seq,
                                                              mission_type))
                try:
                    m = self._wait_mission(("MISSION_ITEM_INT", "MISSION_ITEM"), mission_type,
                                           ITEM_TIMEOUT_S * 4, seq=seq)
                except queue.Empty:
                    if attempt == 1:
                        use_int = not use_int          # fall back to the float protocol
                    continue
                item = m
                break
            if item is None:
                raise MissionError(f"download: item {seq} never arrived")
            if item.get_type() == "MISSION_ITEM_INT":
                scale = 1e4 if item.frame == M.MAV_FRAME_LOCAL_NED else 1e7
                lat, lon = item.x / scale, item.y / scale
            else:
                lat, lon = item.x, item.y
            out.append(MissionItem(item.seq, item.command, item.frame, item.param1, item.param2,
                                   item.param3, item.param4, lat, lon, item.z,
                                   bool(item.autocontinue)))
        self.send(self.mav.mission_ack_encode(self.target_sysid, 1, M.MAV_MISSION_ACCEPTED,
                                              mission_type))
        return out

    def _wait_mission(self, types, mission_type: int, timeout_s: float, seq: int | None = None):
        if isinstance(types, str):
            types = (types,)
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise queue.Empty
            m = self._mission.get(timeout=left)
            if m.get_type() == "MISSION_ACK" and m.type != M.MAV_MISSION_ACCEPTED and \
                    getattr(m, "mission_type", 0) == mission_type:
                raise MissionError(f"vehicle refused: MAV_MISSION_"
                                   f"{MISSION_RESULT_NAMES.get(m.type, m.type)}")
            if m.get_type() in types and getattr(m, "mission_type", 0) == mission_type and \
                    (seq is None or m.seq == seq):
                return m

    def clear(self, mission_type: int = 0) -> None:
        self._drain(self._mission)
        for _ in range(MAX_RETRIES + 1):
            self.send(self.mav.mission_clear_all_encode(self.target_sysid, 1, mission_type))
            try:
                self._wait_mission("MISSION_ACK", mission_type, DEFAULT_TIMEOUT_S)
                return
            except queue.Empty:
                continue
        raise MissionError("clear: no MISSION_ACK")

    def set_current(self, seq: int) -> None:
        self.command(M.MAV_CMD_DO_SET_MISSION_CURRENT, seq)


def _cmd_name(command: int) -> str:
    for n in dir(M):
        if n.startswith("MAV_CMD_") and getattr(M, n) == command:
            return n[len("MAV_CMD_"):]
    return f"command {command}"
