"""The ground station decodes each UDP datagram on its own: a malformed datagram (a frame cut
short, a length one too long, length 255) never swallows the valid frames of the datagrams
after it, on udpin: and udpout: links, and the .tlog still records every valid frame."""

import socket
import time

import pytest
from pymavlink import mavutil  # noqa: E402

from gcs.client import VehicleLink  # noqa: E402
from vehicle_sim.harness import free_udp_port

M = mavutil.mavlink
FAKE_SYSID = 7


def _heartbeat(mav, n: int) -> bytes:
    return mav.heartbeat_encode(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, 0, n,
                                M.MAV_STATE_STANDBY).pack(mav)


def _malformed(mav, kind: str) -> bytes:
    f = bytearray(mav.sys_status_encode(0, 0, 0, 500, 12000, -1, 90, 0, 0, 0, 0, 0, 0)
                  .pack(mav))
    if kind == "truncated":
        return bytes(f[:14])
    if kind == "long by one":
        f[1] += 1
    elif kind == "length 255":
        f[1] = 255
    return bytes(f)


def _collect(link: VehicleLink) -> list:
    got: list = []
    link.add_listener(lambda m: got.append(m.custom_mode) if m.get_type() == "HEARTBEAT"
                      and m.get_srcSystem() == FAKE_SYSID else None)
    return got


def _send_pairs(sock: socket.socket, addr, mav, n: int) -> list[int]:
    sent = []
    kinds = ("truncated", "long by one", "length 255")
    for i in range(n):
        sock.sendto(_malformed(mav, kinds[i % 3]), addr)
        sock.sendto(_heartbeat(mav, 100 + i), addr)
        sent.append(100 + i)
        time.sleep(0.01)
    return sent


def _wait_for(got: list, want: list, timeout_s: float = 5.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and len(got) < len(want):
        time.sleep(0.02)


def _tlog_modes(path) -> list[int]:
    log = mavutil.mavlink_connection(str(path))
    modes = []
    while True:
        m = log.recv_match(type="HEARTBEAT")
        if m is None:
            return modes
        if m.get_srcSystem() == FAKE_SYSID:
            modes.append(m.custom_mode)


def test_udpin_malformed_datagrams_swallow_nothing_and_the_tlog_keeps_all(tmp_path):
    port = free_udp_port()
    tlog = tmp_path / "in.tlog"
    link = VehicleLink(f"udpin:127.0.0.1:{port}", tlog=str(tlog))
    got = _collect(link)
    mav = M.MAVLink(None, srcSystem=FAKE_SYSID, srcComponent=1)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        sent = _send_pairs(s, ("127.0.0.1", port), mav, 30)
        _wait_for(got, sent)
        assert got == sent
        assert FAKE_SYSID in link.vehicles()          # the state model heard it too
        assert link.conn.clients == {s.getsockname()}  # the peer the link answers
        # the link still sends to the peer it learned (the ground station's heartbeats)
        s.settimeout(3.0)
        data, _ = s.recvfrom(2048)
        assert data[0] == M.PROTOCOL_MARKER_V2
    link.close()
    assert _tlog_modes(tlog) == sent


def test_udpout_malformed_datagrams_swallow_nothing(tmp_path):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        s.settimeout(5.0)
        link = VehicleLink(f"udpout:127.0.0.1:{s.getsockname()[1]}")
        try:
            got = _collect(link)
            _, gcs_addr = s.recvfrom(2048)               # its heartbeat says where it is
            mav = M.MAVLink(None, srcSystem=FAKE_SYSID, srcComponent=1)
            sent = _send_pairs(s, gcs_addr, mav, 30)
            _wait_for(got, sent)
            assert got == sent
        finally:
            link.close()


@pytest.mark.parametrize("kind", ["truncated", "long by one", "length 255"])
def test_one_malformed_datagram_then_one_heartbeat(kind):
    """The smallest case: pymavlink's parser would keep the bad frame's bytes and take the
    next datagram as their continuation."""
    port = free_udp_port()
    link = VehicleLink(f"udpin:127.0.0.1:{port}")
    try:
        got = _collect(link)
        mav = M.MAVLink(None, srcSystem=FAKE_SYSID, srcComponent=1)
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.sendto(_malformed(mav, kind), ("127.0.0.1", port))
            s.sendto(_heartbeat(mav, 5), ("127.0.0.1", port))
            _wait_for(got, [5], 3.0)
        assert got == [5]
    finally:
        link.close()


def test_a_repeated_ack_frame_answers_one_call_only():
    """The very same COMMAND_ACK frame twice (a duplicated datagram, or a vehicle answering a
    resend with the frame it sent first) reaches the link once; after 256 more frames of the
    vehicle the same bytes are a new ACK (its sequence number came round again), and so they
    are after other frames of a sender that does not number its frames."""
    port = free_udp_port()
    link = VehicleLink(f"udpin:127.0.0.1:{port}")
    acks: list = []
    link.add_listener(lambda m: acks.append(m) if m.get_type() == "COMMAND_ACK" else None)
    mav = M.MAVLink(None, srcSystem=FAKE_SYSID, srcComponent=1)
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            addr = ("127.0.0.1", port)
            ack = mav.command_ack_encode(M.MAV_CMD_DO_DIGICAM_CONTROL, M.MAV_RESULT_ACCEPTED, 0,
                                         0, 255, 190).pack(mav)
            mav.seq = 1
            s.sendto(ack, addr)
            s.sendto(ack, addr)
            for n in range(255):                     # the vehicle's seq comes round to 0
                s.sendto(_heartbeat(mav, n), addr)
                mav.seq = (mav.seq + 1) % 256
                if n % 50 == 0:
                    time.sleep(0.02)
            assert mav.seq == 0
            s.sendto(ack, addr)
            # a sender that never numbers its frames: the same bytes after others are new
            frozen = M.MAVLink(None, srcSystem=FAKE_SYSID + 1, srcComponent=1)
            ack2 = frozen.command_ack_encode(M.MAV_CMD_DO_DIGICAM_CONTROL,
                                             M.MAV_RESULT_ACCEPTED, 0, 0, 255, 190).pack(frozen)
            s.sendto(ack2, addr)
            for n in range(3):
                s.sendto(_heartbeat(frozen, n), addr)
            s.sendto(ack2, addr)
            deadline = time.monotonic() + 3
            while len(acks) < 4 and time.monotonic() < deadline:
                time.sleep(0.02)
            time.sleep(0.2)
        assert [m.get_srcSystem() for m in acks] == [FAKE_SYSID] * 2 + [FAKE_SYSID + 1] * 2
    finally:
        link.close()


def test_a_udp_link_asks_for_a_large_receive_buffer():
    """A vehicle at a high --speed sends thousands of messages a second: the link's socket
    buffers as much as the kernel allows of ``UDP_RCVBUF_BYTES``, not its 208 KiB default."""
    from gcs.link.core import UDP_RCVBUF_BYTES

    with open("/proc/sys/net/core/rmem_max") as f:
        rmem_max = int(f.read())
    link = VehicleLink(f"udpin:127.0.0.1:{free_udp_port()}")
    try:
        got = link._core.conn.port.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF)
    finally:
        link.close()
    assert got >= min(UDP_RCVBUF_BYTES, rmem_max)       # Linux reports twice what it keeps
