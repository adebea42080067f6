"""MAVLink 2 endpoint of the vehicle process: presents the simulated quadrocopter like PX4 SITL.

UDP links (one socket each) send to a default peer and answer whoever talks to them. Every
datagram is decoded by a fresh parser state (one malformed datagram cannot swallow the next),
and every float that is acted on is checked. This module only translates: MAVLink commands to
``Commander`` calls, the commander's results to MAV_RESULT codes, the ``Telemetry`` snapshot to
messages at per-link rates, the param table to the param protocol and mission items to the
mission protocol. It does no control math.
"""

from __future__ import annotations

import math
import os
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from flightplan import px4  # noqa: E402
from flightplan.mission import MissionItem, validate_mission  # noqa: E402
from flightplan.wire import (  # noqa: E402
    MISSION_DEFAULT_TIMEOUT_S,
    MISSION_ITEM_TIMEOUT_S,
    MISSION_MAX_RETRIES,
    decode_mission_xy,
    decode_value,
    encode_mission_xy,
    encode_value,
)
from vehicle_sim.commander.commander import Commander  # noqa: E402
from vehicle_sim.commander.types import CommandResult, Mode, OffboardSetpoint  # noqa: E402
from vehicle_sim.mavlink.commands import (  # noqa: E402
    GLOBAL_AMSL_FRAMES,
    GLOBAL_RELATIVE_FRAMES,
    MAV_RESULT_UNSUPPORTED_MAV_FRAME,
    Retransmissions,
    decode_command_int,
)
from vehicle_sim.mavlink.offboard import decode_local_ned  # noqa: E402
from vehicle_sim.mavlink.telemetry import Telemetry  # noqa: E402
from vehicle_sim.params.store import ParamError, ParamStore  # noqa: E402

M = mavlink
PX4_MODES: dict[Mode, tuple[int, int]] = {m: px4.PX4_MODES[m.name] for m in Mode}
MODE_OF_PX4 = {v: k for k, v in PX4_MODES.items()}
MODE_OF_PX4[px4.PX4_MODES["READY"]] = Mode.HOLD
MODE_OF_PX4[(4, 0)] = Mode.HOLD
RESULT_CODE = {
    CommandResult.ACCEPTED: M.MAV_RESULT_ACCEPTED,
    CommandResult.TEMPORARILY_REJECTED: M.MAV_RESULT_TEMPORARILY_REJECTED,
    CommandResult.DENIED: M.MAV_RESULT_DENIED,
    CommandResult.UNSUPPORTED: M.MAV_RESULT_UNSUPPORTED,
    CommandResult.FAILED: M.MAV_RESULT_FAILED,
}
SENSOR_BITS = (M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
               | M.MAV_SYS_STATUS_SENSOR_3D_MAG | M.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
               | M.MAV_SYS_STATUS_SENSOR_GPS | M.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
               | M.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
               | M.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
               | M.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL | M.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
               | M.MAV_SYS_STATUS_SENSOR_BATTERY | M.MAV_SYS_STATUS_AHRS)
PREARM_BIT = M.MAV_SYS_STATUS_PREARM_CHECK
CAPABILITIES = (M.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | M.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                | M.MAV_PROTOCOL_CAPABILITY_MISSION_INT | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | M.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
                | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
                | M.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
                | M.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY)
FLIGHT_SW_VERSION = (1 << 24) | (15 << 16) | (0 << 8) | 255
# default stream rates (Hz, simulated time) as PX4 SITL's links send them
DEFAULT_RATES_HZ = {
    "HEARTBEAT": 1.0, "SYS_STATUS": 2.0, "ATTITUDE": 20.0, "ATTITUDE_QUATERNION": 10.0,
    "LOCAL_POSITION_NED": 10.0, "GLOBAL_POSITION_INT": 10.0, "GPS_RAW_INT": 5.0,
    "HOME_POSITION": 0.5, "EXTENDED_SYS_STATE": 2.0, "BATTERY_STATUS": 1.0, "ALTITUDE": 5.0,
    "VFR_HUD": 4.0, "POSITION_TARGET_LOCAL_NED": 10.0, "MISSION_CURRENT": 1.0,
    "HIL_STATE_QUATERNION": 0.0, "TIMESYNC": 0.0, "ATTITUDE_TARGET": 10.0,
    "GIMBAL_DEVICE_ATTITUDE_STATUS": 5.0, "GIMBAL_MANAGER_STATUS": 1.0,
}
STREAM_IDS = {name: getattr(M, f"MAVLINK_MSG_ID_{name}") for name in DEFAULT_RATES_HZ}
STREAM_NAMES = {v: k for k, v in STREAM_IDS.items()}
MISSION_TYPES = (M.MAV_MISSION_TYPE_MISSION, M.MAV_MISSION_TYPE_FENCE, M.MAV_MISSION_TYPE_RALLY)
ITEM_TIMEOUT_S = MISSION_ITEM_TIMEOUT_S          # MAVLink mission protocol (flightplan.wire)
DEFAULT_TIMEOUT_S = MISSION_DEFAULT_TIMEOUT_S
MAX_RETRIES = MISSION_MAX_RETRIES
MAX_MISSION_ITEMS = 2000


def _finite(*vals: float) -> bool:
    return all(isinstance(v, int | float) and math.isfinite(v) for v in vals)


def _e7(deg: float) -> int:
    """Degrees as MAVLink degE7, rounded (truncation would bias positions by up to 1 cm)."""
    return int(round(deg * 1e7))


def _scaled(value: float, scale: float) -> int:
    """A value in MAVLink's integer units (mm, cm/s, ...), rounded."""
    return int(round(value * scale))


def _dop_x100(dop: float) -> int:
    """HDOP/VDOP as GPS_RAW_INT eph/epv (x100); UINT16_MAX when unknown."""
    return min(65535, int(round(dop * 100))) if math.isfinite(dop) else 65535


def _text(b: bytes | str) -> str:
    if isinstance(b, bytes):
        b = b.decode("ascii", "replace")
    return b.split("\x00", 1)[0]


@dataclass
class Peer:
    sysid: int
    compid: int


@dataclass
class Transfer:
    """An upload in progress (vehicle side)."""

    mission_type: int
    count: int
    peer: Peer
    link: Link
    items: list = field(default_factory=list)
    expected: int = 0
    last_request_wall: float = 0.0
    retries: int = 0


class Link:
    """One UDP socket with its peer address and per-message stream intervals."""

    def __init__(self, name: str, remote: tuple[str, int], bind_port: int = 0) -> None:
        self.name = name
        self.default_remote = remote
        self.remote = remote
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self.sock.bind(("0.0.0.0", bind_port))
        except OSError:
            self.sock.bind(("0.0.0.0", 0))
        self.sock.setblocking(False)
        self.rates_hz = dict(DEFAULT_RATES_HZ)
        self.next_due_s = {k: 0.0 for k in DEFAULT_RATES_HZ}
        self.last_rx_wall: float | None = None
        self.tx_errors = 0

    def send(self, data: bytes) -> None:
        try:
            self.sock.sendto(data, self.remote)
        except OSError:
            self.tx_errors += 1       # peer not up yet (ICMP refused): keep going

    def close(self) -> None:
        self.sock.close()


class MavlinkEndpoint:
    """The vehicle's MAVLink side. ``poll`` reads sockets, ``send_streams`` sends due messages."""

    def __init__(self, links: list[Link], sysid: int, commander: Commander, params: ParamStore,
                 telemetry: Callable[[], Telemetry], mission_store: Callable[[int, list], None],
                 stored_missions: dict[int, list], log: Callable[[str], None] = print) -> None:
        self.links = links
        self.sysid = sysid
        self.mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=1)
        self.commander = commander
        self.params = params
        self.telemetry = telemetry
        self.mission_store = mission_store
        self.missions = stored_missions            # mission_type -> list[MissionItem]
        self.log = log
        self.transfers: dict[int, Transfer] = {}
        self.retransmissions = Retransmissions()
        self.uid = 0x5155414431000000 + sysid     # non-zero, stable per sysid
        self.rx_count = 0
        self.rx_bad = 0
        self.last_mission_current: tuple | None = None
        self.offboard_count = 0
        # (command, params 1..7) -> handled? : the simulated camera and gimbal (process)
        self.payload_command: Callable[[int, tuple], bool] | None = None
        self.gcs_heartbeat_t_s: float | None = None      # last GCS HEARTBEAT, simulated s
        self.gcs_heartbeat_wall_s: float | None = None   # and wall (monotonic) s

    # ------------------------------------------------------------------ I/O
    def fileno_list(self) -> list[socket.socket]:
        return [ln.sock for ln in self.links]

    def _send(self, link: Link, msg) -> None:
        link.send(msg.pack(self.mav))

    def broadcast(self, msg) -> None:
        data = msg.pack(self.mav)
        for ln in self.links:
            ln.send(data)

    def poll(self, readable: list[socket.socket]) -> None:
        for ln in self.links:
            if ln.sock not in readable:
                continue
            for _ in range(256):
                try:
                    data, addr = ln.sock.recvfrom(65535)
                except (BlockingIOError, InterruptedError):
                    break
                except OSError:
                    break
                self._datagram(ln, data, addr)

    def _datagram(self, link: Link, data: bytes, addr: tuple) -> None:
        parser = mavlink.MAVLink(None, srcSystem=self.sysid, srcComponent=1)
        parser.robust_parsing = True
        try:
            msgs = parser.parse_buffer(data) or []
        except Exception:   # noqa: BLE001 - any malformed input is dropped, never fatal
            self.rx_bad += 1
            return
        for msg in msgs:
            if msg.get_type() == "BAD_DATA":
                self.rx_bad += 1
                continue
            src = msg.get_srcSystem()
            if src == self.sysid and msg.get_srcComponent() == 1:
                continue            # our own echo
            link.remote = addr      # answer whoever talks to us
            link.last_rx_wall = time.monotonic()
            self.rx_count += 1
            try:
                self._dispatch(link, msg, Peer(src, msg.get_srcComponent()), addr)
            except Exception as exc:  # noqa: BLE001 - a bad message must not kill the vehicle
                self.rx_bad += 1
                self.log(f"ignored malformed {msg.get_type()}: {exc}")

    def _for_us(self, msg) -> bool:
        ts = getattr(msg, "target_system", 0)
        tc = getattr(msg, "target_component", 0)
        return ts in (0, self.sysid) and tc in (0, 1)

    def _dispatch(self, link: Link, msg, peer: Peer, addr: tuple) -> None:
        t = msg.get_type()
        handler = getattr(self, f"_on_{t.lower()}", None)
        if handler is None:
            return
        if hasattr(msg, "target_system") and not self._for_us(msg):
            return
        handler(link, msg, peer)

    # ------------------------------------------------------------------ basics
    def _on_heartbeat(self, link: Link, msg, peer: Peer) -> None:
        if msg.type == M.MAV_TYPE_GCS:          # the data link is judged on these only
            self.gcs_heartbeat_t_s = self.telemetry().time_s
            self.gcs_heartbeat_wall_s = time.monotonic()

    def _on_timesync(self, link: Link, msg, peer: Peer) -> None:
        if msg.tc1 == 0:
            now_ns = int(self.telemetry().time_s * 1e9)
            self._send(link, self.mav.timesync_encode(now_ns, msg.ts1))

    # ------------------------------------------------------------------ commands
    def _on_command_long(self, link: Link, msg, peer: Peer) -> None:
        p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
        self._command(link, peer, msg.command, p, None, msg.confirmation)

    def _on_command_int(self, link: Link, msg, peer: Peer) -> None:
        d = decode_command_int(msg.command, msg.frame,
                               (msg.param1, msg.param2, msg.param3, msg.param4),
                               msg.x, msg.y, msg.z)
        if d.error:
            self.statustext(d.error, M.MAV_SEVERITY_WARNING)
            self._ack(link, peer, msg.command, MAV_RESULT_UNSUPPORTED_MAV_FRAME)
            return
        # COMMAND_INT has no confirmation field: every one is a fresh command
        self._command(link, peer, msg.command, d.params, d.frame, 0)

    def _ack(self, link: Link, peer: Peer, command: int, result: int) -> None:
        self._send(link, self.mav.command_ack_encode(command, result, 0, 0, peer.sysid,
                                                     peer.compid))

    def _command(self, link: Link, peer: Peer, command: int, p: tuple, frame: int | None,
                 confirmation: int) -> None:
        """Run one command and ACK it. A resend (``confirmation`` > 0) of a command that was
        just executed and ACCEPTED is only ACKed again; everything else runs (PX4 runs every
        command, so a fresh repeat of ARM while armed is simply ACCEPTED again)."""
        src = (peer.sysid, peer.compid)
        now = time.monotonic()
        if command != M.MAV_CMD_REQUEST_MESSAGE and self.retransmissions.is_resend(
                src, command, confirmation, p, now):
            self.retransmissions.answered(src, command, confirmation, p, True, now)
            self._ack(link, peer, command, M.MAV_RESULT_ACCEPTED)
            return
        try:
            result, text = self._execute(link, peer, command, p, frame)
        except (ValueError, TypeError, OverflowError) as exc:
            result, text = M.MAV_RESULT_DENIED, f"command {command} rejected: {exc}"
            self.log(text)
        except Exception as exc:  # noqa: BLE001 - answer every command, even on a bug
            result, text = M.MAV_RESULT_FAILED, f"command {command} failed: {exc}"
            self.log(text)
        if text:
            self.statustext(text, M.MAV_SEVERITY_WARNING if result != M.MAV_RESULT_ACCEPTED
                            else M.MAV_SEVERITY_INFO)
        self.retransmissions.answered(src, command, confirmation, p,
                                      result == M.MAV_RESULT_ACCEPTED, now)
        self._ack(link, peer, command, result)

    def _alt_to_ned_down(self, alt: float, frame: int | None) -> float:
        """Local down (m) of an altitude: above home in the relative frames, else AMSL."""
        tel = self.telemetry()
        if frame in GLOBAL_RELATIVE_FRAMES:
            return float(tel.home_ned_m[2]) - alt
        return -(alt - tel.origin_alt_m)

    def _position_param(self, p: tuple, frame: int | None, keep_alt: bool = True):
        """NED of (lat p5, lon p6, alt p7); NaN lat/lon keep the current position."""
        tel = self.telemetry()
        lat, lon, alt = p[4], p[5], p[6]
        cur = tel.pos_ned_m
        if _finite(lat, lon) and not (lat == 0 and lon == 0):
            if not (-90 <= lat <= 90 and -180 <= lon <= 180):
                raise ValueError("latitude/longitude out of range")
            ned = self.commander.ned_of(lat, lon, tel.origin_alt_m)
        else:
            ned = cur.copy()
        ned = ned.copy()
        if _finite(alt):
            ned[2] = self._alt_to_ned_down(alt, frame)
        elif keep_alt:
            ned[2] = cur[2]
        return ned

    def _execute(self, link: Link, peer: Peer, command: int, p: tuple,
                 frame: int | None) -> tuple[int, str]:
        c = self.commander
        R = RESULT_CODE
        if command == M.MAV_CMD_COMPONENT_ARM_DISARM:
            if not _finite(p[0]):
                return M.MAV_RESULT_DENIED, "arm: param1 must be 0 or 1"
            force = _finite(p[1]) and int(p[1]) == 21196
            res, text = c.arm(force) if p[0] >= 0.5 else c.disarm(force)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_NAV_TAKEOFF:
            alt = p[6]
            rel = None
            if _finite(alt):
                rel = alt - self.telemetry().home_alt_m if frame not in (
                    M.MAV_FRAME_GLOBAL_RELATIVE_ALT, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT) else alt
                if rel <= 0:
                    rel = None
            res, text = c.takeoff(rel)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_NAV_LAND:
            res, text = c.land()
            return R[res], ""
        if command == M.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            res, text = c.rtl()
            return R[res], ""
        if command == M.MAV_CMD_DO_SET_MODE:
            if not _finite(p[1], p[2]):
                return M.MAV_RESULT_DENIED, "set mode: invalid custom mode"
            main, sub = int(p[1]), int(p[2])
            mode = MODE_OF_PX4.get((main, sub))
            if mode is None and main == 4 and sub == 0:
                mode = Mode.HOLD
            if mode is None:
                return M.MAV_RESULT_UNSUPPORTED, f"mode {main}/{sub} not supported"
            res, text = c.set_mode(mode)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_MISSION_START:
            first = int(p[0]) if _finite(p[0]) and p[0] > 0 else None
            res, text = c.start_mission(first)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_DO_SET_MISSION_CURRENT:
            ok = _finite(p[0]) and c.set_mission_current(int(p[0]))
            return (M.MAV_RESULT_ACCEPTED if ok else M.MAV_RESULT_DENIED), ""
        if command == M.MAV_CMD_DO_REPOSITION:
            ned = self._position_param(p, frame)
            yaw = p[3] if _finite(p[3]) else None
            if _finite(p[1]) and int(p[1]) & 1 and c.mode not in (Mode.HOLD, Mode.POSCTL):
                c.set_mode(Mode.HOLD)
            res, text = c.reposition(ned, yaw)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_DO_CHANGE_SPEED:
            kind = int(p[0]) if _finite(p[0]) else 1
            res, text = c.change_speed(kind, p[1] if _finite(p[1]) else -1.0)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_DO_ORBIT:
            centre = self._position_param(p, frame)
            radius = p[0] if _finite(p[0]) else float("nan")
            speed = p[1] if _finite(p[1]) else float("nan")
            yaw_b = int(p[2]) if _finite(p[2]) else 0
            res, text = c.orbit(centre, radius, speed, yaw_b)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_DO_SET_ROI_LOCATION:
            res, _ = c.set_roi(self._position_param(p, frame))
            return R[res], ""
        if command == M.MAV_CMD_DO_SET_ROI_NONE:
            res, _ = c.set_roi(None)
            return R[res], ""
        if command == M.MAV_CMD_REQUEST_MESSAGE:
            return self._request_message(link, p), ""
        if command == M.MAV_CMD_SET_MESSAGE_INTERVAL:
            return self._set_interval(link, p), ""
        if command == M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            self._send(link, self._autopilot_version())
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_GET_HOME_POSITION:
            return self._request_message(link, (float(M.MAVLINK_MSG_ID_HOME_POSITION),)), ""
        if command == M.MAV_CMD_DO_SET_HOME:
            return self._set_home(p)
        if self.payload_command is not None and self.payload_command(command, p):
            return M.MAV_RESULT_ACCEPTED, ""
        return M.MAV_RESULT_UNSUPPORTED, ""

    def _set_home(self, p: tuple) -> tuple[int, str]:
        """DO_SET_HOME (179), as PX4: p1 = 1 the current position, else p5/p6/p7 (lat, lon,
        alt) must all be finite; p4 yaw (deg, NaN keeps it). No armed or landed check. p7 is
        AMSL whatever the COMMAND_INT frame: PX4 ignores the frame here, and MAVSDK's
        ``action.set_home`` relies on that (it sends frame 3 with an AMSL altitude)."""
        c = self.commander
        yaw = math.radians(p[3]) if _finite(p[3]) else None
        if _finite(p[0]) and p[0] > 0.5:
            res, text = c.set_home(None)
            if res == CommandResult.ACCEPTED and yaw is not None:
                c.home_yaw_rad = yaw
        else:
            lat, lon, alt = p[4], p[5], p[6]
            if not _finite(lat, lon, alt):
                return M.MAV_RESULT_DENIED, "Set home: latitude, longitude and altitude needed"
            if not (-90 <= lat <= 90 and -180 <= lon <= 180):
                return M.MAV_RESULT_DENIED, "Set home: latitude/longitude out of range"
            ned = c.ned_of(lat, lon, alt)
            res, text = c.set_home(ned, yaw)
        return RESULT_CODE[res], text if res != CommandResult.ACCEPTED else ""

    def _request_message(self, link: Link, p: tuple) -> int:
        if not _finite(p[0]):
            return M.MAV_RESULT_DENIED
        mid = int(p[0])
        if mid == M.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            self._send(link, self._autopilot_version())
            return M.MAV_RESULT_ACCEPTED
        name = STREAM_NAMES.get(mid)
        if name is None:
            return M.MAV_RESULT_UNSUPPORTED
        msg = self._msg(name, self.telemetry())
        if msg is None:
            return M.MAV_RESULT_FAILED
        self._send(link, msg)
        return M.MAV_RESULT_ACCEPTED

    def _set_interval(self, link: Link, p: tuple) -> int:
        if not _finite(p[0], p[1]):
            return M.MAV_RESULT_DENIED
        name = STREAM_NAMES.get(int(p[0]))
        if name is None:
            return M.MAV_RESULT_UNSUPPORTED
        interval_us = p[1]
        if interval_us == -1:
            link.rates_hz[name] = 0.0
        elif interval_us == 0:
            link.rates_hz[name] = DEFAULT_RATES_HZ[name]
        elif interval_us > 0:
            link.rates_hz[name] = min(250.0, 1e6 / interval_us)
        else:
            return M.MAV_RESULT_DENIED
        link.next_due_s[name] = 0.0
        return M.MAV_RESULT_ACCEPTED

    def _autopilot_version(self):
        return self.mav.autopilot_version_encode(
            CAPABILITIES, FLIGHT_SW_VERSION, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0x26ac, 0x11,
            self.uid)

    def camera_shot(self, t_s: float, lat_deg: float, lon_deg: float, alt_amsl_m: float,
                    rel_alt_m: float, q: tuple, index: int) -> None:
        """One image of the simulated camera: CAMERA_TRIGGER and CAMERA_IMAGE_CAPTURED, both
        from the autopilot component with camera_id 1, as PX4 sends them (camera_trigger,
        mavlink streams/CAMERA_IMAGE_CAPTURED.hpp: relative_alt = height above the ground)."""
        self.broadcast(self.mav.camera_trigger_encode(int(t_s * 1e6), index))
        self.broadcast(self.mav.camera_image_captured_encode(
            int(t_s * 1000) & 0xFFFFFFFF, 0, 1, int(round(lat_deg * 1e7)),
            int(round(lon_deg * 1e7)), int(round(alt_amsl_m * 1000)),
            int(round(rel_alt_m * 1000)), [float(v) for v in q], index, 1, b""))

    def statustext(self, text: str, severity: int = M.MAV_SEVERITY_INFO) -> None:
        data = text.encode("ascii", "replace")[:50]
        self.broadcast(self.mav.statustext_encode(severity, data))

    # ------------------------------------------------------------------ params
    def _param_msg(self, index: int):
        d = self.params.def_at(index)
        ptype = M.MAV_PARAM_TYPE_INT32 if d.type == "INT32" else M.MAV_PARAM_TYPE_REAL32
        return self.mav.param_value_encode(d.name.encode(), encode_value(d.type, self.params.get(
            d.name)), ptype, self.params.count, index)

    def _on_param_request_list(self, link: Link, msg, peer: Peer) -> None:
        for i in range(self.params.count):
            self._send(link, self._param_msg(i))

    def _on_param_request_read(self, link: Link, msg, peer: Peer) -> None:
        if msg.param_index >= 0:
            if msg.param_index < self.params.count:
                self._send(link, self._param_msg(msg.param_index))
            return
        name = _text(msg.param_id)
        try:
            self._send(link, self._param_msg(self.params.index_of(name)))
        except (KeyError, ParamError):
            pass                                   # PX4 stays silent on unknown names

    def _on_param_set(self, link: Link, msg, peer: Peer) -> None:
        name = _text(msg.param_id)
        try:
            idx = self.params.index_of(name)
        except (KeyError, ParamError):
            self.statustext(f"param {name} unknown", M.MAV_SEVERITY_WARNING)
            return
        d = self.params.def_at(idx)
        try:
            value = decode_value(d.type, msg.param_value)
            self.params.set(name, value)
        except (ParamError, ValueError, OverflowError) as exc:
            self.statustext(str(exc)[:50], M.MAV_SEVERITY_WARNING)
        # echo the (possibly unchanged) value with its own type, as PX4 does
        self.broadcast(self._param_msg(idx))

    # ------------------------------------------------------------------ missions
    def _mission_ack(self, link: Link, peer: Peer, code: int, mission_type: int) -> None:
        self._send(link, self.mav.mission_ack_encode(peer.sysid, peer.compid, code, mission_type))

    def _on_mission_count(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        if mt not in MISSION_TYPES:
            self._mission_ack(link, peer, M.MAV_MISSION_UNSUPPORTED, mt)
            return
        if msg.count > MAX_MISSION_ITEMS:
            self._mission_ack(link, peer, M.MAV_MISSION_NO_SPACE, mt)
            return
        if msg.count == 0:
            self._store(mt, [])
            self._mission_ack(link, peer, M.MAV_MISSION_ACCEPTED, mt)
            return
        tr = Transfer(mt, msg.count, peer, link)
        self.transfers[mt] = tr
        self._request_item(link, tr)

    def _request_item(self, link: Link, tr: Transfer) -> None:
        tr.last_request_wall = time.monotonic()
        self._send(link, self.mav.mission_request_int_encode(tr.peer.sysid, tr.peer.compid,
                                                             tr.expected, tr.mission_type))

    def _on_mission_item_int(self, link: Link, msg, peer: Peer) -> None:
        self._mission_item(link, msg, peer, *decode_mission_xy(msg.frame, msg.x, msg.y))

    def _on_mission_item(self, link: Link, msg, peer: Peer) -> None:
        self._mission_item(link, msg, peer, msg.x, msg.y)

    def _mission_item(self, link: Link, msg, peer: Peer, lat: float, lon: float) -> None:
        mt = getattr(msg, "mission_type", 0)
        tr = self.transfers.get(mt)
        if tr is None:
            return
        if msg.seq != tr.expected:
            if msg.seq > tr.expected:           # out of order: ask again for the expected one
                self._request_item(link, tr)
            return
        item = MissionItem(seq=msg.seq, command=msg.command, frame=msg.frame,
                           param1=msg.param1, param2=msg.param2, param3=msg.param3,
                           param4=msg.param4, lat_deg=lat, lon_deg=lon, alt_m=msg.z,
                           autocontinue=bool(msg.autocontinue))
        if mt != M.MAV_MISSION_TYPE_MISSION and not _finite(msg.param1, msg.param2, msg.param3,
                                                            msg.param4, msg.z):
            del self.transfers[mt]
            self._mission_ack(link, peer, M.MAV_MISSION_INVALID, mt)
            return
        tr.items.append(item)
        tr.expected += 1
        tr.retries = 0
        if tr.expected < tr.count:
            self._request_item(link, tr)
            return
        del self.transfers[mt]
        if mt == M.MAV_MISSION_TYPE_MISSION:
            errors = validate_mission(tr.items)
            if errors:
                seq, reason = errors[0][0], errors[0][1]
                self._mission_ack(link, peer, int(reason), mt)
                why = getattr(errors[0], "message", "") or getattr(reason, "name", "")
                self.statustext(f"Mission rejected: item {seq}: {why}"[:50],
                                M.MAV_SEVERITY_WARNING)
                return           # the stored mission stays as it was
        self._store(mt, tr.items)
        self._mission_ack(link, peer, M.MAV_MISSION_ACCEPTED, mt)

    def _store(self, mission_type: int, items: list) -> None:
        self.missions[mission_type] = list(items)
        self.mission_store(mission_type, list(items))

    def _on_mission_request_list(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        if mt not in MISSION_TYPES:
            self._mission_ack(link, peer, M.MAV_MISSION_UNSUPPORTED, mt)
            return
        self._send(link, self.mav.mission_count_encode(peer.sysid, peer.compid,
                                                       len(self.missions.get(mt, [])), mt))

    def _item_msg(self, peer: Peer, it: MissionItem, mission_type: int, as_int: bool):
        current = 1 if (mission_type == 0 and it.seq == self.commander.mission_current) else 0
        if as_int:
            x, y = encode_mission_xy(it.frame, it.lat_deg, it.lon_deg)
            return self.mav.mission_item_int_encode(
                peer.sysid, peer.compid, it.seq, it.frame, it.command, current,
                int(it.autocontinue), it.param1, it.param2, it.param3, it.param4, x, y,
                it.alt_m, mission_type)
        return self.mav.mission_item_encode(
            peer.sysid, peer.compid, it.seq, it.frame, it.command, current, int(it.autocontinue),
            it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m,
            mission_type)

    def _on_mission_request_int(self, link: Link, msg, peer: Peer) -> None:
        self._send_item(link, msg, peer, True)

    def _on_mission_request(self, link: Link, msg, peer: Peer) -> None:
        self._send_item(link, msg, peer, False)

    def _send_item(self, link: Link, msg, peer: Peer, as_int: bool) -> None:
        mt = getattr(msg, "mission_type", 0)
        items = self.missions.get(mt, [])
        if not 0 <= msg.seq < len(items):
            self._mission_ack(link, peer, M.MAV_MISSION_INVALID_SEQUENCE, mt)
            return
        self._send(link, self._item_msg(peer, items[msg.seq], mt, as_int))

    def _on_mission_ack(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        if msg.type != M.MAV_MISSION_ACCEPTED and mt in self.transfers:
            del self.transfers[mt]                 # the client cancelled its upload

    def _on_mission_clear_all(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        if mt == M.MAV_MISSION_TYPE_ALL:
            for t in MISSION_TYPES:
                self._store(t, [])
        elif mt in MISSION_TYPES:
            self._store(mt, [])
        else:
            self._mission_ack(link, peer, M.MAV_MISSION_UNSUPPORTED, mt)
            return
        self._mission_ack(link, peer, M.MAV_MISSION_ACCEPTED, mt)

    def _on_mission_set_current(self, link: Link, msg, peer: Peer) -> None:
        if self.commander.set_mission_current(msg.seq):
            self.send_mission_current()
        else:
            self._mission_ack(link, peer, M.MAV_MISSION_INVALID_SEQUENCE, 0)

    def service_transfers(self) -> None:
        """Re-request items whose answer is late; give up after MAX_RETRIES (spec timeouts)."""
        now = time.monotonic()
        for mt, tr in list(self.transfers.items()):
            timeout = ITEM_TIMEOUT_S if tr.expected > 0 else DEFAULT_TIMEOUT_S
            if now - tr.last_request_wall < timeout:
                continue
            link = tr.link
            if tr.retries >= MAX_RETRIES:
                del self.transfers[mt]
                self._mission_ack(link, tr.peer, M.MAV_MISSION_OPERATION_CANCELLED, mt)
                self.statustext("Mission upload timed out", M.MAV_SEVERITY_WARNING)
                continue
            tr.retries += 1
            self._request_item(link, tr)

    # ------------------------------------------------------------------ offboard
    def _on_set_position_target_local_ned(self, link: Link, msg, peer: Peer) -> None:
        """Frames and masks as PX4's receiver reads them (``offboard_frames``): LOCAL_NED and
        BODY_NED; other frames are refused with a STATUSTEXT (PX4 sends no ACK here)."""
        tel = self.telemetry()
        d = decode_local_ned(msg.coordinate_frame, msg.type_mask, (msg.x, msg.y, msg.z),
                             (msg.vx, msg.vy, msg.vz), (msg.afx, msg.afy, msg.afz), msg.yaw,
                             msg.yaw_rate, tuple(float(v) for v in tel.euler_rad))
        if d.error:
            self.statustext(d.error, M.MAV_SEVERITY_WARNING)
            return
        self.offboard_count += 1
        self.commander.offboard_setpoint(OffboardSetpoint(
            pos=d.pos_ned_m, vel=d.vel_ned_mps, acc=d.acc_ned_mps2, yaw=d.yaw_rad,
            yaw_rate=d.yaw_rate_radps, t_s=tel.time_s, wall_s=time.monotonic()))

    def _on_set_position_target_global_int(self, link: Link, msg, peer: Peer) -> None:
        """PX4 reads frames GLOBAL_INT and GLOBAL_RELATIVE_ALT_INT (and their newer non-INT
        numbers 0 and 3); terrain frames and the rest are refused with a STATUSTEXT."""
        if msg.coordinate_frame not in GLOBAL_AMSL_FRAMES + GLOBAL_RELATIVE_FRAMES:
            self.statustext(f"Offboard global: coordinate frame {msg.coordinate_frame} "
                            "unsupported", M.MAV_SEVERITY_WARNING)
            return
        m = msg.type_mask
        pos = None
        if not m & 0b111:
            lat, lon = msg.lat_int / 1e7, msg.lon_int / 1e7
            if not (-90 <= lat <= 90 and -180 <= lon <= 180) or not _finite(msg.alt):
                return
            ned = self.commander.ned_of(lat, lon, self.telemetry().origin_alt_m)
            ned[2] = self._alt_to_ned_down(msg.alt, msg.coordinate_frame)
            pos = tuple(ned)
        self._position_target(m | (0b111 if pos is None else 0), pos or (0.0, 0.0, 0.0),
                              (msg.vx, msg.vy, msg.vz), (msg.afx, msg.afy, msg.afz), msg.yaw,
                              msg.yaw_rate)

    def _position_target(self, m: int, pos, vel, acc, yaw, yaw_rate) -> None:
        """One SET_POSITION_TARGET_*: the fields the type_mask marks as used must be finite."""
        use_pos = not m & 0b111
        use_vel = not m & 0b111000
        use_acc = not m & 0b111000000
        use_yaw = not m & (1 << 10)
        use_rate = not m & (1 << 11)
        vals = []
        if use_pos:
            vals += list(pos)
        if use_vel:
            vals += list(vel)
        if use_acc:
            vals += list(acc)
        if use_yaw:
            vals.append(yaw)
        if use_rate:
            vals.append(yaw_rate)
        if not _finite(*vals) or any(abs(v) > 1e6 for v in vals):
            self.statustext("Offboard setpoint rejected: NaN or out of range",
                            M.MAV_SEVERITY_WARNING)
            return
        sp = OffboardSetpoint(
            pos=np.array(pos, dtype=float) if use_pos else None,
            vel=np.array(vel, dtype=float) if use_vel else None,
            acc=np.array(acc, dtype=float) if use_acc else None,
            yaw=float(yaw) if use_yaw else None,
            yaw_rate=float(yaw_rate) if use_rate else None,
            t_s=self.telemetry().time_s, wall_s=time.monotonic())
        self.offboard_count += 1
        self.commander.offboard_setpoint(sp)

    def _on_set_attitude_target(self, link: Link, msg, peer: Peer) -> None:
        """An attitude quaternion (or body rates, when the attitude is ignored) and thrust."""
        m = msg.type_mask
        use_att = not m & (1 << 7)
        use_rates = not m & 0b111
        use_thrust = not m & (1 << 6)
        vals = ([*msg.q] if use_att else []) + ([msg.thrust] if use_thrust else []) + (
            [msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate] if use_rates else [])
        if not _finite(*vals) or any(abs(v) > 1e3 for v in vals):
            self.statustext("Attitude setpoint rejected: NaN or out of range",
                            M.MAV_SEVERITY_WARNING)
            return
        thrust = min(1.0, max(0.0, msg.thrust)) if use_thrust else 0.5
        now, wall = self.telemetry().time_s, time.monotonic()
        if use_att:
            w, x, y, z = msg.q
            n = math.sqrt(w * w + x * x + y * y + z * z)
            if n < 1e-6:
                self.statustext("Attitude setpoint rejected: zero quaternion",
                                M.MAV_SEVERITY_WARNING)
                return
            w, x, y, z = w / n, x / n, y / n, z / n
            roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
            pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
            yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
            sp = OffboardSetpoint(t_s=now, attitude=(roll, pitch, yaw, thrust), wall_s=wall)
        elif use_rates:
            sp = OffboardSetpoint(t_s=now, wall_s=wall, attitude_rates=(
                msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate, thrust))
        else:
            return
        self.commander.offboard_setpoint(sp)

    # ------------------------------------------------------------------ streams
    def send_now(self, name: str) -> None:
        """Send one stream message on every link now (e.g. a HEARTBEAT after a mode change)."""
        msg = self._msg(name, self.telemetry())
        if msg is not None:
            self.broadcast(msg)

    def send_mission_current(self) -> None:
        tel = self.telemetry()
        self.broadcast(self._msg("MISSION_CURRENT", tel))

    def send_streams(self, t_s: float) -> None:
        tel = None
        for ln in self.links:
            for name, rate in ln.rates_hz.items():
                if rate <= 0:
                    continue
                if t_s + 1e-9 < ln.next_due_s[name]:
                    continue
                ln.next_due_s[name] = max(ln.next_due_s[name] + 1.0 / rate, t_s)
                if tel is None:
                    tel = self.telemetry()
                msg = self._msg(name, tel)
                if msg is not None:
                    self._send(ln, msg)
        key = (self.commander.mission_current, len(self.missions.get(0, [])),
               int(self.commander.mission_state))
        if key != self.last_mission_current:
            self.last_mission_current = key
            self.send_mission_current()

    def _msg(self, name: str, tel: Telemetry):
        mav = self.mav
        tb = int(tel.time_s * 1000) & 0xFFFFFFFF
        tu = int(tel.time_s * 1e6)
        if name == "HEARTBEAT":
            main, sub = PX4_MODES.get(Mode(tel.mode), (4, 3))
            base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | M.MAV_MODE_FLAG_STABILIZE_ENABLED \
                | M.MAV_MODE_FLAG_GUIDED_ENABLED
            if main == 4:
                base |= M.MAV_MODE_FLAG_AUTO_ENABLED
            if tel.armed:
                base |= M.MAV_MODE_FLAG_SAFETY_ARMED
            status = M.MAV_STATE_ACTIVE if tel.armed else M.MAV_STATE_STANDBY
            return mav.heartbeat_encode(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, base,
                                        px4.pack_custom_mode(main, sub), status)
        if name == "SYS_STATUS":
            # the health bits follow the arming checks (PX4 reports its health-and-arming
            # checks here): the GPS bit, which MAVSDK reads as global/local position OK, only
            # once the estimator has converged; PREARM_CHECK only when an arm would succeed
            health = SENSOR_BITS if tel.sensors_ok else 0
            if not tel.estimator_ok:
                health &= ~(M.MAV_SYS_STATUS_SENSOR_GPS
                            | M.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL)
            if not tel.battery_ok:
                health &= ~M.MAV_SYS_STATUS_SENSOR_BATTERY
            if tel.prearm_ok and not tel.armed:
                health |= PREARM_BIT
            present = SENSOR_BITS | PREARM_BIT
            return mav.sys_status_encode(present, present, health, 250,
                                         int(tel.battery_voltage_v * 1000),
                                         int(tel.battery_current_a * 100),
                                         int(tel.battery_remaining * 100), 0, 0, 0, 0, 0, 0)
        if name == "ATTITUDE":
            e, r = tel.euler_rad, tel.rates_radps
            return mav.attitude_encode(tb, e[0], e[1], e[2], r[0], r[1], r[2])
        if name == "ATTITUDE_QUATERNION":
            q, r = tel.quaternion, tel.rates_radps
            return mav.attitude_quaternion_encode(tb, q[0], q[1], q[2], q[3], r[0], r[1], r[2])
        if name == "LOCAL_POSITION_NED":
            p, v = tel.pos_ned_m, tel.vel_ned_mps
            return mav.local_position_ned_encode(tb, p[0], p[1], p[2], v[0], v[1], v[2])
        if name == "GLOBAL_POSITION_INT":
            v = tel.vel_ned_mps
            hdg = int(round(math.degrees(tel.euler_rad[2]) % 360.0 * 100)) % 36000
            return mav.global_position_int_encode(
                tb, _e7(tel.lat_deg), _e7(tel.lon_deg), _scaled(tel.alt_amsl_m, 1000),
                _scaled(tel.alt_above_home_m, 1000), _scaled(v[0], 100), _scaled(v[1], 100),
                _scaled(v[2], 100), hdg)
        if name == "GPS_RAW_INT":
            # PX4 (GPS_RAW_INT.hpp): eph/epv are HDOP/VDOP x100; the accuracies travel in
            # h_acc/v_acc (mm) and vel_acc (mm/s); no fix: eph/epv/vel/cog unknown
            gv = tel.gps_vel_ned_mps
            fix = tel.gps_fix_type >= 2
            vel = _scaled(math.hypot(gv[0], gv[1]), 100) if fix else 65535
            cog = (int(round(math.degrees(math.atan2(gv[1], gv[0])) % 360.0 * 100)) % 36000
                   if fix else 65535)
            return mav.gps_raw_int_encode(
                tu, tel.gps_fix_type, _e7(tel.gps_lat_deg), _e7(tel.gps_lon_deg),
                _scaled(tel.gps_alt_m, 1000), _dop_x100(tel.gps_hdop), _dop_x100(tel.gps_vdop),
                vel, cog, tel.gps_satellites, _scaled(tel.gps_alt_m, 1000),
                _scaled(tel.gps_eph_m, 1000) if fix else 0,
                _scaled(tel.gps_epv_m, 1000) if fix else 0,
                _scaled(tel.gps_vel_acc_mps, 1000) if fix else 0, 0, 0)
        if name == "HOME_POSITION":
            if not tel.home_valid:
                return None                      # PX4 sends it only once home is valid
            h, hy = tel.home_ned_m, tel.home_yaw_rad
            q = [math.cos(hy / 2.0), 0.0, 0.0, math.sin(hy / 2.0)]    # yaw only (v1.14-1.16)
            return mav.home_position_encode(_e7(tel.home_lat_deg), _e7(tel.home_lon_deg),
                                            _scaled(tel.home_alt_m, 1000), float(h[0]),
                                            float(h[1]), float(h[2]), q, 0.0, 0.0, 0.0, tu)
        if name == "EXTENDED_SYS_STATE":
            return mav.extended_sys_state_encode(M.MAV_VTOL_STATE_UNDEFINED, tel.landed_state)
        if name == "BATTERY_STATUS":
            cells = [int(tel.battery_voltage_v / tel.n_cells * 1000)] * tel.n_cells
            cells += [65535] * (10 - len(cells))
            return mav.battery_status_encode(0, M.MAV_BATTERY_FUNCTION_ALL,
                                             M.MAV_BATTERY_TYPE_LIPO, 2500, cells,
                                             int(tel.battery_current_a * 100),
                                             int(tel.battery_consumed_mah), -1,
                                             int(tel.battery_remaining * 100), 0,
                                             tel.battery_charge_state)
        if name == "ALTITUDE":
            return mav.altitude_encode(tu, tel.alt_amsl_m, tel.alt_amsl_m, -tel.pos_ned_m[2],
                                       tel.alt_above_home_m, float("nan"), float("nan"))
        if name == "VFR_HUD":
            v = tel.vel_ned_mps
            gs = math.hypot(v[0], v[1])
            hdg = int(math.degrees(tel.euler_rad[2]) % 360.0)
            return mav.vfr_hud_encode(gs, gs, hdg, int(tel.throttle * 100), tel.alt_amsl_m,
                                      -v[2])
        if name == "POSITION_TARGET_LOCAL_NED":
            p, v, a = tel.sd_pos_ned_m, tel.sd_vel_ned_mps, tel.sd_acc_ned_mps2
            return mav.position_target_local_ned_encode(tb, M.MAV_FRAME_LOCAL_NED, 0, p[0], p[1],
                                                        p[2], v[0], v[1], v[2], a[0], a[1],
                                                        a[2], tel.sd_yaw_rad,
                                                        tel.sd_yaw_rate_radps)
        if name == "ATTITUDE_TARGET":
            return mav.attitude_target_encode(tb, 0b00000111, list(tel.att_sp_q), 0.0, 0.0, 0.0,
                                              tel.thrust_sp)
        if name == "MISSION_CURRENT":
            return mav.mission_current_encode(tel.mission_seq, tel.mission_total,
                                              tel.mission_state, 0)
        if name == "HIL_STATE_QUATERNION":
            v, r = tel.true_vel_ned_mps, tel.true_rates_radps
            return mav.hil_state_quaternion_encode(
                tu, list(tel.true_quaternion), r[0], r[1], r[2], _e7(tel.true_lat_deg),
                _e7(tel.true_lon_deg), _scaled(tel.true_alt_amsl_m, 1000), _scaled(v[0], 100),
                _scaled(v[1], 100), _scaled(v[2], 100), 0, 0, 0, 0, -1000)
        if name == "TIMESYNC":
            return mav.timesync_encode(0, int(tel.time_s * 1e9))
        if name == "GIMBAL_DEVICE_ATTITUDE_STATUS":
            # PX4 (autopilot-driven gimbal, device id 1): roll / pitch locked to the horizon,
            # yaw in the vehicle frame unless locked to north
            flags = (M.GIMBAL_DEVICE_FLAGS_ROLL_LOCK | M.GIMBAL_DEVICE_FLAGS_PITCH_LOCK
                     | M.GIMBAL_DEVICE_FLAGS_YAW_IN_VEHICLE_FRAME)
            if tel.gimbal_yaw_lock:
                flags |= M.GIMBAL_DEVICE_FLAGS_YAW_LOCK
            r = tel.gimbal_rates_radps
            return mav.gimbal_device_attitude_status_encode(
                0, 0, tb, flags, [float(v) for v in tel.gimbal_q], float(r[0]), float(r[1]),
                float(r[2]), 0, float(tel.euler_rad[2]), float("nan"), 1)
        if name == "GIMBAL_MANAGER_STATUS":
            flags = M.GIMBAL_MANAGER_FLAGS_ROLL_LOCK | M.GIMBAL_MANAGER_FLAGS_PITCH_LOCK
            if tel.gimbal_yaw_lock:
                flags |= M.GIMBAL_MANAGER_FLAGS_YAW_LOCK
            sysid, compid = tel.gimbal_primary_control
            return mav.gimbal_manager_status_encode(tb, flags, 1, sysid, compid, 0, 0)
        return None

    def close(self) -> None:
        for ln in self.links:
            ln.close()

