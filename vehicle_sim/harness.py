"""Start `vehicle-sim` as a real process on loopback, and a small pymavlink ground station, for
the loopback tests and the benchmarks.

Each vehicle gets its own free UDP ports; tests wait for conditions with timeouts measured in
simulated time where that matters (the vehicle's clock is in its messages), never fixed sleeps.
Part of the installed package so that benchmarks need not put ``tests/`` on ``sys.path``;
``gcs`` never imports it (``tests/test_import_isolation.py``).
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from contextlib import contextmanager

from pymavlink import mavutil  # noqa: E402

from flightplan.wire import encode_mission_xy  # noqa: E402

# Ports handed out: below Linux's ephemeral range (32768-60999), where the kernel never puts
# a socket that sends without binding (a vehicle's or a client's udpout), and one block per
# pytest-xdist worker, so that a port a test gave up for a moment (between two `gcs fly` runs
# that listen on it) is never handed to a test of another worker. ``HARNESS_PORT_SLOT`` (0-7)
# moves a whole test run to blocks of its own, so that two checkouts' suites can run at once.
PORT_BASE = 20000
PORT_BLOCK = 750
PORT_WORKERS = 16
_next_port: list[int] = []


def _worker_index() -> int:
    """This pytest-xdist worker's block: its number (gw3: 3, 0 outside xdist), two blocks on
    per ``HARNESS_PORT_SLOT``."""
    name = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    digits = name.lstrip("gw")
    worker = int(digits) if digits.isdigit() else 0
    slot = os.environ.get("HARNESS_PORT_SLOT", "0")
    return (worker + 2 * (int(slot) if slot.isdigit() else 0)) % PORT_WORKERS


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1, free now, of this worker's block and not handed out before by
    this process (the block's ports in turn, from a point set by the process id)."""
    lo = PORT_BASE + _worker_index() * PORT_BLOCK
    if not _next_port:
        _next_port.append(os.getpid() % PORT_BLOCK)
    for _ in range(PORT_BLOCK):
        port = lo + _next_port[0] % PORT_BLOCK
        _next_port[0] += 1
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
        return port
    raise RuntimeError(f"no free UDP port in {lo}-{lo + PORT_BLOCK - 1}")


#: how long a stopped vehicle process may take to exit before it is killed (wall s; a
#: ``--count`` fleet stops its instances first)
STOP_WAIT_S = 15.0


@contextmanager
def vehicle_process(*extra: str, speed: float = 10.0, ports: int = 1, state_dir: str | None = None,
                    seed: int = 1):
    """Run a vehicle sending to ``ports`` fresh loopback ports; yields (process, [ports])."""
    out_ports = [free_udp_port() for _ in range(ports)]
    cmd = [sys.executable, "-m", "vehicle_sim.cli", "--speed", str(speed), "--seed", str(seed)]
    for p in out_ports:
        cmd += ["--udp-out", f"127.0.0.1:{p}"]
    if state_dir:
        cmd += ["--state-dir", state_dir]
    cmd += list(extra)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        yield proc, out_ports
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=STOP_WAIT_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


#: ``Gcs.drain`` reads for at most this long (wall s), should the vehicle send faster than
#: it reads
DRAIN_MAX_S = 2.0


class Gcs:
    """A minimal pymavlink ground station on one port (sysid 255, compid 190)."""

    def __init__(self, port: int) -> None:
        self.conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255,
                                               source_component=190, dialect="common")
        # as the gcs link: room for the bursts of a vehicle simulated at a high --speed
        self.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
        self.mav = self.conn.mav
        self.last: dict[str, object] = {}
        self.backlog: list = []          # what arrived while waiting for the last COMMAND_ACK

    def wait(self, msg_type: str | list[str], timeout_s: float = 10.0, cond=None,
             backlog: bool = False, keep: list | None = None):
        """The next message of a type (and condition) within a wall-clock timeout, or None.

        ``backlog``: first look at what arrived while the last ``command`` waited for its ACK.
        ``keep``: a list that collects every other message seen meanwhile.
        """
        types = [msg_type] if isinstance(msg_type, str) else msg_type
        if backlog:
            for i, m in enumerate(self.backlog):
                if m.get_type() in types and (cond is None or cond(m)):
                    del self.backlog[: i + 1]
                    return m
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            m = self.conn.recv_match(blocking=True, timeout=0.2)
            if m is None:
                continue
            self.last[m.get_type()] = m
            if m.get_type() in types and (cond is None or cond(m)):
                return m
            if keep is not None:
                keep.append(m)
        return None

    def drain(self) -> int:
        """Read and drop what is queued on the socket (a backlog built while nobody read it,
        which at a high --speed fills the buffer so that new frames, an ACK too, are lost);
        returns how many messages were dropped. ``last`` still sees them."""
        n, deadline = 0, time.monotonic() + DRAIN_MAX_S
        while time.monotonic() < deadline and \
                (m := self.conn.recv_match(blocking=False)) is not None:
            self.last[m.get_type()] = m
            n += 1
        return n

    def heartbeat(self) -> None:
        self.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID,
                                0, 0, 0)

    def command(self, command: int, *params: float, timeout_s: float = 5.0):
        p = list(params) + [0.0] * (7 - len(params))
        self.mav.command_long_send(1, 1, command, 0, *p)
        self.backlog = []
        return self.wait("COMMAND_ACK", timeout_s, cond=lambda m: m.command == command,
                         keep=self.backlog)

    def upload(self, items, mission_type: int = 0) -> int:
        """Upload ``items`` as MISSION_ITEM_INTs, answering the vehicle's requests; each item is
        (frame, command, p1..p4, x, y, z) with x/y in degrees (plain numbers in
        MAV_FRAME_MISSION, metres in LOCAL_NED). Returns the MISSION_ACK type."""
        self.mav.mission_count_send(1, 1, len(items), mission_type)
        while True:
            m = self.wait(["MISSION_REQUEST_INT", "MISSION_ACK"], 5)
            assert m is not None, "upload stalled"
            if m.get_type() == "MISSION_ACK":
                return m.type
            fr, cmd, p1, p2, p3, p4, x, y, z = items[m.seq]
            xi, yi = encode_mission_xy(fr, x, y)
            self.mav.mission_item_int_send(1, 1, m.seq, fr, cmd, 0, 1, p1, p2, p3, p4, xi, yi,
                                           z, mission_type)

    def close(self) -> None:
        self.conn.close()
