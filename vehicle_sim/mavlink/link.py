"""One UDP link of the vehicle: its socket, the peer it answers and its stream schedule."""

from __future__ import annotations

import socket
from dataclasses import dataclass

from vehicle_sim.mavlink.streams import DEFAULT_RATES_HZ


@dataclass
class Peer:
    """The system and component a message came from."""

    sysid: int
    compid: int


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
        self.tx_seq = 0               # the MAVLink sequence number of the next frame sent
        self.tx_errors = 0

    def send(self, data: bytes) -> None:
        try:
            self.sock.sendto(data, self.remote)
        except OSError:
            self.tx_errors += 1       # peer not up yet (ICMP refused): keep going

    def close(self) -> None:
        self.sock.close()
