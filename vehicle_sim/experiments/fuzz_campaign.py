"""A fuzz campaign against a running vehicle process (the loopback fuzz test and
``benchmarks/bench_fuzz.py``): seeded hostile datagrams (``vehicle_sim.fuzz``) sent on one of the
vehicle's two links, while a thread on its other, quiet link watches the heartbeats and every
float it sends (the fuzzed link's streams may run at 250 Hz each: a reader there would fall
behind and drop datagrams itself); then a mission upload on the fuzzed link, which must still
be accepted.

The datagrams go out in bursts, each followed by a TIMESYNC probe the vehicle answers once it
has read everything before it: the campaign runs as fast as the vehicle digests its input, and
no datagram is lost in a full socket buffer, so ``frames_per_s`` is the vehicle's throughput.
"""

from __future__ import annotations

import math
import queue
import select
import socket
import threading
import time
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink

from flightplan.wire import encode_mission_xy
from vehicle_sim.fuzz import Fuzzer
from vehicle_sim.harness import Gcs, vehicle_process

#: floats the vehicle sends as NaN by design ("unknown", as PX4 sends them)
NAN_ALLOWED = frozenset({("ALTITUDE", "altitude_terrain"), ("ALTITUDE", "bottom_clearance"),
                         ("GIMBAL_DEVICE_ATTITUDE_STATUS", "delta_yaw_velocity")})
#: messages that echo what a ground station stored (an INT32 param's bits may read as NaN; an
#: item's params may be NaN, "not set")
ECHOES = frozenset({"PARAM_VALUE", "MISSION_ITEM_INT", "MISSION_ITEM"})
M = mavlink
BURST = 64                     # datagrams between two TIMESYNC probes
PROBE_TIMEOUT_S = 2.0
PROBE_BASE = 0x5A5A << 48      # ts1 of the probes (the fuzz's own TIMESYNCs are random)
RCVBUF_BYTES = 4 << 20


@dataclass
class CampaignResult:
    """What a campaign found. Gaps are wall seconds between two vehicle HEARTBEATs."""

    frames: int = 0
    datagrams: int = 0
    duration_s: float = 0.0
    frames_per_s: float = 0.0
    crashed: bool = False
    traceback: bool = False
    traceback_text: str = ""
    nan_fields: dict[str, int] = field(default_factory=dict)
    heartbeats: int = 0
    max_heartbeat_gap_s: float = math.inf
    probe_timeouts: int = 0
    max_gap_at_frame: int = 0     # frames sent when the longest gap ended
    rx_drops: int = 0             # datagrams the ground station's sockets dropped (full buffer)
    upload_after: str = ""
    vehicle_alive_after: bool = False

    @property
    def ok(self) -> bool:
        return (not self.crashed and not self.traceback and not self.nan_fields
                and self.max_heartbeat_gap_s <= 1.5 and self.upload_after == "ACCEPTED")


class _Replies(threading.Thread):
    """Reads the fuzzed link's socket raw and decodes only the probe answers (TIMESYNC) and
    the mission replies: everything else the vehicle sends there (streams the fuzz may have
    set to 250 Hz) is skipped unparsed, so that the reader keeps up."""

    WANTED = frozenset((M.MAVLINK_MSG_ID_TIMESYNC, M.MAVLINK_MSG_ID_MISSION_REQUEST_INT,
                        M.MAVLINK_MSG_ID_MISSION_ACK))

    def __init__(self, sock) -> None:
        super().__init__(name="fuzz-replies", daemon=True)
        self.sock = sock
        self.running = True
        self.probes: queue.Queue = queue.Queue()
        self.mission: queue.Queue = queue.Queue()
        self.mav = M.MAVLink(None)

    def run(self) -> None:
        while self.running:
            try:
                ready, _, _ = select.select([self.sock], [], [], 0.1)
                data = self.sock.recv(65535) if ready else b""
            except (BlockingIOError, InterruptedError):
                continue
            except (OSError, ValueError):
                return
            if len(data) < 12 or data[0] != M.PROTOCOL_MARKER_V2 or data[5] != 1:
                continue
            if (data[7] | data[8] << 8 | data[9] << 16) not in self.WANTED:
                continue
            try:
                m = self.mav.decode(bytearray(data))
            except Exception:  # noqa: BLE001 - only the vehicle's own answers matter
                continue
            t = m.get_type()
            if t == "TIMESYNC" and m.tc1 != 0 and m.ts1 >= PROBE_BASE:
                self.probes.put(m.ts1)
            elif t in ("MISSION_REQUEST_INT", "MISSION_ACK") and m.target_system == 255:
                self.mission.put(m)


class _Watcher(threading.Thread):
    """Reads the vehicle's second, quiet link (no fuzz arrives there, so its stream rates stay
    the defaults): heartbeat times, every non-finite float, the home position."""

    def __init__(self, gcs: Gcs, result: CampaignResult) -> None:
        super().__init__(name="fuzz-watch", daemon=True)
        self.gcs, self.result = gcs, result
        self.running = True
        self.last_hb: float | None = None
        self.home: tuple[float, float] | None = None
        self.max_gap_s = 0.0

    def run(self) -> None:
        conn = self.gcs.conn
        while self.running:
            try:
                m = conn.recv_match(blocking=True, timeout=0.1)
            except (OSError, ValueError):
                continue
            if m is None or m.get_srcSystem() != 1 or m.get_srcComponent() != 1:
                continue
            t = m.get_type()
            if t == "HEARTBEAT":
                now = time.monotonic()
                if self.last_hb is not None and now - self.last_hb > self.max_gap_s:
                    self.max_gap_s = now - self.last_hb
                    self.result.max_gap_at_frame = self.result.frames
                self.last_hb = now
                self.result.heartbeats += 1
            elif t == "HOME_POSITION":
                self.home = (m.latitude / 1e7, m.longitude / 1e7)
            if t not in ECHOES:
                self._check(m, t)

    def _check(self, m, t: str) -> None:
        for name in m.get_fieldnames():
            v = getattr(m, name)
            vals = v if isinstance(v, list) else (v,)
            if (t, name) not in NAN_ALLOWED and any(
                    isinstance(x, float) and not math.isfinite(x) for x in vals):
                key = f"{t}.{name}"
                self.result.nan_fields[key] = self.result.nan_fields.get(key, 0) + 1


def udp_drops(port: int) -> int:
    """Datagrams the kernel dropped for the local UDP socket on ``port`` (Linux
    /proc/net/udp; 0 where that is not available)."""
    try:
        with open("/proc/net/udp") as fh:
            rows = fh.read().splitlines()[1:]
    except OSError:
        return 0
    for row in rows:
        f = row.split()
        if len(f) > 12 and int(f[1].split(":")[1], 16) == port:
            return int(f[-1])
    return 0


def _probe(gcs: Gcs, watcher: _Replies, k: int) -> bool:
    """Send TIMESYNC probe ``k`` and wait for its answer (the vehicle has read all before)."""
    ts1 = PROBE_BASE + k
    gcs.mav.timesync_send(0, ts1)
    deadline = time.monotonic() + PROBE_TIMEOUT_S
    while time.monotonic() < deadline:
        try:
            if watcher.probes.get(timeout=deadline - time.monotonic()) == ts1:
                return True
        except queue.Empty:
            break
    return False


def _upload_after(gcs: Gcs, watcher: _Watcher, replies: _Replies) -> str:
    """A 5-item mission at the vehicle's home (GLOBAL_RELATIVE_ALT_INT); the MISSION_ACK
    result name, or why there was none."""
    watcher.home = None                 # the home after the campaign (it may have moved)
    gcs.mav.command_long_send(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0,
                              M.MAVLINK_MSG_ID_HOME_POSITION, 0, 0, 0, 0, 0, 0)
    deadline = time.monotonic() + 5.0
    while watcher.home is None and time.monotonic() < deadline:
        time.sleep(0.05)
    if watcher.home is None:
        return "no HOME_POSITION"
    lat, lon = watcher.home
    fr = M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    items = [(M.MAV_CMD_NAV_TAKEOFF, lat, lon, 10.0)] + [
        (M.MAV_CMD_NAV_WAYPOINT, lat + 2e-4 * k, lon + 1e-4 * k, 10.0 + k) for k in range(1, 5)]
    while not replies.mission.empty():
        replies.mission.get_nowait()
    gcs.mav.mission_count_send(1, 1, len(items), M.MAV_MISSION_TYPE_MISSION)
    deadline = time.monotonic() + 15.0
    while time.monotonic() < deadline:
        try:
            m = replies.mission.get(timeout=1.0)
        except queue.Empty:
            gcs.mav.mission_count_send(1, 1, len(items), M.MAV_MISSION_TYPE_MISSION)
            continue
        if m.get_type() == "MISSION_ACK":
            if m.type == M.MAV_MISSION_ERROR:
                # busy (PX4's answer): a fuzzed sysid's upload is still open, and the vehicle
                # drops it after MISSION_PROTOCOL_TIMEOUT_S without traffic; a ground
                # station tries again, as this one does until its deadline
                time.sleep(1.0)
                gcs.mav.mission_count_send(1, 1, len(items), M.MAV_MISSION_TYPE_MISSION)
                continue
            name = M.enums["MAV_MISSION_RESULT"].get(m.type)
            return name.name.removeprefix("MAV_MISSION_") if name else str(m.type)
        if m.seq >= len(items):
            continue
        cmd, la, lo, alt = items[m.seq]
        xi, yi = encode_mission_xy(fr, la, lo)
        gcs.mav.mission_item_int_send(1, 1, m.seq, fr, cmd, 0, 1, 0, 0, 0, math.nan, xi, yi,
                                      alt, M.MAV_MISSION_TYPE_MISSION)
    return "no MISSION_ACK"


def run_campaign(frames: int, seed: int = 0, speed: float = 1.0,
                 progress=None) -> CampaignResult:
    """Start a vehicle at ``speed`` with two links, send ``frames`` fuzz frames on the first
    and watch the second, then upload a mission on the first."""
    res = CampaignResult()
    with vehicle_process(speed=speed, ports=2) as (proc, ports):
        lines: list[str] = []
        drain = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
        drain.start()            # a full stdout pipe would stall the vehicle
        gcs, observer = Gcs(ports[0]), Gcs(ports[1])
        for g in (gcs, observer):
            g.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RCVBUF_BYTES)
        try:
            if gcs.wait("HEARTBEAT", 30) is None or observer.wait("HEARTBEAT", 10) is None:
                res.crashed = proc.poll() is not None
                res.upload_after = "no heartbeat at start"
                return res
            gcs.heartbeat()
            # the ground truth too (HIL_STATE_QUATERNION), checked like every float sent
            observer.mav.command_long_send(1, 1, M.MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                           M.MAVLINK_MSG_ID_HIL_STATE_QUATERNION, 1e5, 0, 0, 0,
                                           0, 0)
            watcher = _Watcher(observer, res)
            watcher.start()
            vehicle_addr = next(iter(gcs.conn.clients))
            sock = gcs.conn.port
            replies = _Replies(sock)
            replies.start()
            fuzzer = Fuzzer(seed)
            t0 = time.monotonic()
            k = 0
            burst = 0
            for d in fuzzer.datagrams(frames):
                sock.sendto(d.data, vehicle_addr)
                res.frames += d.frames
                res.datagrams += 1
                burst += 1
                if burst >= BURST:
                    burst = 0
                    k += 1
                    if not _probe(gcs, replies, k):
                        res.probe_timeouts += 1
                        if proc.poll() is not None:
                            break
                    if k % 64 == 0:
                        gcs.heartbeat()
                        if progress is not None:
                            progress(res.frames)
            _probe(gcs, replies, k + 1)
            res.duration_s = time.monotonic() - t0
            res.frames_per_s = res.frames / max(res.duration_s, 1e-9)
            if proc.poll() is None:
                res.upload_after = _upload_after(gcs, watcher, replies)
            else:
                res.upload_after = "vehicle gone"
            time.sleep(1.2)                          # one more heartbeat after the upload
            for th in (watcher, replies):
                th.running = False
                th.join(timeout=2)
            res.max_heartbeat_gap_s = watcher.max_gap_s
            res.rx_drops = (udp_drops(sock.getsockname()[1])
                            + udp_drops(observer.conn.port.getsockname()[1]))
            res.vehicle_alive_after = proc.poll() is None
            res.crashed = not res.vehicle_alive_after
        finally:
            gcs.close()
            observer.close()
        proc.terminate()
        proc.wait(timeout=10)
        drain.join(timeout=5)
        at = next((i for i, ln in enumerate(lines) if "Traceback" in ln), None)
        res.traceback = at is not None
        if at is not None:
            res.traceback_text = "".join(lines[at:at + 40])
    return res
