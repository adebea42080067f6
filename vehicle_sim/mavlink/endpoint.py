"""MAVLink 2 endpoint of the vehicle process: presents the simulated quadrocopter like PX4 SITL.

UDP links (``vehicle_sim.mavlink.link``, one socket each) send to a default peer and answer
whoever talks to them. Every datagram is decoded on its own (``flightplan.frames``: a malformed
frame swallows neither the valid frames after it nor the next datagram), and every float that
is acted on is checked. The endpoint only
translates, one concern per module: commands to ``Commander`` calls and MAV_RESULT codes
(``command_handler``), the param table to the param protocol (``param_protocol``), mission items
to the mission protocol (``mission_protocol``), offboard setpoints in (``offboard_input``),
joystick sticks in (``manual_control``), the
param table's component metadata to MAVLink FTP (``ftp_server``, ``metadata_files``) and
the ``Telemetry`` snapshot to messages at per-link rates (``streams``), and MAVLink 2 signing
(``signing``: every received message passes its check before anything else sees it, every
message sent is signed while a key is set). It does no control math.
"""

from __future__ import annotations

import socket
import struct
import time
from collections.abc import Callable

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from flightplan.frames import MSG_ID_UNKNOWN, decode_datagram  # noqa: E402
from vehicle_sim.commander.commander import Commander  # noqa: E402
from vehicle_sim.mavlink.command_handler import CommandHandling  # noqa: E402
from vehicle_sim.mavlink.commands import Retransmissions  # noqa: E402
from vehicle_sim.mavlink.fields import e7, scaled  # noqa: E402
from vehicle_sim.mavlink.ftp_server import FtpServer  # noqa: E402
from vehicle_sim.mavlink.gimbal_input import GimbalInput  # noqa: E402
from vehicle_sim.mavlink.link import Link, Peer  # noqa: E402
from vehicle_sim.mavlink.manual_control import ManualControlHandling  # noqa: E402
from vehicle_sim.mavlink.mission_protocol import MissionProtocol, Transfer  # noqa: E402
from vehicle_sim.mavlink.offboard_input import OffboardInput  # noqa: E402
from vehicle_sim.mavlink.param_protocol import ParamProtocol  # noqa: E402
from vehicle_sim.mavlink.signing import SigningHandling, VehicleSigning  # noqa: E402
from vehicle_sim.mavlink.streams import Streams  # noqa: E402
from vehicle_sim.mavlink.telemetry import Telemetry  # noqa: E402
from vehicle_sim.params.store import ParamStore  # noqa: E402

__all__ = ["Link", "MavlinkEndpoint"]

M = mavlink


class MavlinkEndpoint(CommandHandling, ParamProtocol, MissionProtocol, OffboardInput, Streams,
                      FtpServer, SigningHandling, GimbalInput,
                      ManualControlHandling):
    """The vehicle's MAVLink side. ``poll`` reads sockets, ``send_streams`` sends due messages."""

    def __init__(self, links: list[Link], sysid: int, commander: Commander, params: ParamStore,
                 telemetry: Callable[[], Telemetry], mission_store: Callable[[int, list], None],
                 stored_missions: dict[int, list], log: Callable[[str], None] = print,
                 signing: VehicleSigning | None = None) -> None:
        self.links = links
        self.sysid = sysid
        self.mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=1)
        self.rx_mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=1)   # decodes only
        self.commander = commander
        self.params = params
        self.telemetry = telemetry
        self.mission_store = mission_store
        self.missions = stored_missions            # mission_type -> list[MissionItem]
        self.log = log
        self.signing = signing if signing is not None else VehicleSigning(log=log)
        self.transfers: dict[int, Transfer] = {}
        self.retransmissions = Retransmissions()
        self.command_repeats = 0    # resends and duplicates answered without running again
        self.uid = 0x5155414431000000 + sysid     # non-zero, stable per sysid
        self.rx_count = 0
        self.rx_bad = 0             # malformed stretches of datagrams, messages that failed
        self.rx_unknown = 0         # frames of unknown message ids
        self.tx_unpackable = 0      # messages not sent: a field out of its wire type's range
        self.last_mission_current: tuple | None = None
        self.offboard_count = 0
        self.manual_control_count = 0   # MANUAL_CONTROL messages taken (``manual_control``)
        # (command, params 1..7) -> handled? : the simulated camera and gimbal (process)
        self.payload_command: Callable[[int, tuple], bool] | None = None
        self.gimbal = None          # the simulated gimbal (process), for gimbal_input
        self.gcs_heartbeat_t_s: float | None = None      # last GCS HEARTBEAT, simulated s
        self.gcs_heartbeat_wall_s: float | None = None   # and wall (monotonic) s
        # (severity, text) of every STATUSTEXT sent: the onboard log (process)
        self.on_statustext: Callable[[int, str], None] | None = None
        self._ftp_init()

    # ------------------------------------------------------------------ I/O
    def fileno_list(self) -> list[socket.socket]:
        return [ln.sock for ln in self.links]

    def _pack(self, msg, link: Link) -> bytes | None:
        """The frame of ``msg`` on ``link``, with the link's next sequence number (each link
        counts its own, as PX4's channels do, so a receiver's loss count is right); None
        (counted, logged) when a field does not fit its wire type (a value out of range must
        cost one message, never the vehicle)."""
        self.mav.seq = link.tx_seq
        self.signing.before_send(self.mav)
        try:
            data = msg.pack(self.mav)
        except (struct.error, TypeError, ValueError, OverflowError) as exc:
            self.tx_unpackable += 1
            self.log(f"not sent {msg.get_type()}: {exc}")
            return None
        link.tx_seq = (link.tx_seq + 1) % 256
        return data

    def _send(self, link: Link, msg) -> None:
        data = self._pack(msg, link)
        if data is not None:
            link.send(data)

    def broadcast(self, msg) -> None:
        for ln in self.links:
            self._send(ln, msg)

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
        for msg in self._decode(data):
            src = msg.get_srcSystem()
            if src == self.sysid and msg.get_srcComponent() == 1:
                continue            # our own echo
            if not self.signing.accept(msg):
                continue            # signing on: unsigned, forged, replayed, ... (counted)
            if self.signing.trusted(msg):
                link.remote = addr  # answer whoever talks to us
            link.last_rx_wall = time.monotonic()
            self.rx_count += 1
            try:
                self._dispatch(link, msg, Peer(src, msg.get_srcComponent()), addr)
            except Exception as exc:  # noqa: BLE001 - a bad message must not kill the vehicle
                self.rx_bad += 1
                self.log(f"ignored malformed {msg.get_type()}: {exc}")
            self.retransmissions.note_frame((src, msg.get_srcComponent()), msg.get_seq())

    def _decode(self, data: bytes) -> list:
        """The valid frames of one datagram, decoded on its own (``flightplan.frames``: nothing
        carries over, a malformed stretch never hides the frames after it). Frames of unknown
        message ids (no CRC to check them by) are counted and dropped."""
        got = decode_datagram(self.rx_mav, data)
        self.rx_bad += got.bad
        msgs = [m for m in got.messages if m.get_msgId() != MSG_ID_UNKNOWN]
        self.rx_unknown += len(got.messages) - len(msgs)
        return msgs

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

    def camera_shot(self, t_s: float, lat_deg: float, lon_deg: float, alt_amsl_m: float,
                    rel_alt_m: float, q: tuple, index: int) -> None:
        """One image of the simulated camera: CAMERA_TRIGGER and CAMERA_IMAGE_CAPTURED, both
        from the autopilot component with camera_id 1, as PX4 sends them (camera_trigger,
        mavlink streams/CAMERA_IMAGE_CAPTURED.hpp: relative_alt = height above the ground)."""
        self.broadcast(self.mav.camera_trigger_encode(int(t_s * 1e6), index))
        self.broadcast(self.mav.camera_image_captured_encode(
            int(t_s * 1000) & 0xFFFFFFFF, 0, 1, e7(lat_deg), e7(lon_deg), scaled(alt_amsl_m, 1000),
            scaled(rel_alt_m, 1000), [float(v) for v in q], index, 1, b""))

    def statustext(self, text: str, severity: int = M.MAV_SEVERITY_INFO) -> None:
        data = text.encode("ascii", "replace")[:50]
        self.broadcast(self.mav.statustext_encode(severity, data))
        if self.on_statustext is not None:
            self.on_statustext(severity, text)

    def close(self) -> None:
        for ln in self.links:
            ln.close()
