"""A seeded user-space UDP proxy between two endpoints (a ground station and a vehicle, say):
each direction drops, duplicates, reorders, delays, truncates and corrupts datagrams at set
rates. It never decodes MAVLink, so it works against any UDP peer (vehicle-sim, PX4 SITL).

The *client* is whoever sends to the listen port: the proxy answers the latest sender there
(as a vehicle answers whoever talks to it); what arrives from the *target* before any client
spoke has nowhere to go and is counted as ``unroutable``. "up" is client -> target, "down" is
target -> client. Every decision comes from a per-direction ``random.Random`` seeded from
``seed``, drawn in the same order for every datagram, so one seed and one sequence of
datagrams give the same fates (the wall-clock delays only decide when they go out)."""

from __future__ import annotations

import heapq
import math
import random
import selectors
import socket
import threading
import time
from dataclasses import dataclass, fields

#: longest a datagram chosen for reordering waits for a later one to overtake it (wall s)
REORDER_HOLD_S = 0.05
#: most bytes one corrupted datagram has flipped
CORRUPT_MAX_BYTES = 3
RCVBUF_BYTES = 4 << 20
MAX_DATAGRAM = 65535
POLL_S = 0.05


@dataclass(frozen=True)
class Impairment:
    """What one direction does to datagrams: probabilities (0..1) per datagram and delays (s).

    ``loss``: dropped; ``duplicate``: sent twice; ``reorder``: held back until the next
    datagram has gone (at most ``REORDER_HOLD_S``); ``delay_s`` plus a uniform
    ``±jitter_s`` (never below 0; jitter reorders too, as netem's does); ``truncate``: cut to a
    random shorter length (0 included); ``corrupt``: 1 to 3 bytes changed.
    """

    loss: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0
    delay_s: float = 0.0
    jitter_s: float = 0.0
    truncate: float = 0.0
    corrupt: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
                raise ValueError(f"{f.name} must be a finite number (got {v!r})")
            if f.name.endswith("_s"):
                if v < 0:
                    raise ValueError(f"{f.name} must be >= 0 s (got {v!r})")
            elif not 0.0 <= v <= 1.0:
                raise ValueError(f"{f.name} must be a probability in 0..1 (got {v!r})")


@dataclass(frozen=True)
class DirectionStats:
    """Counts of one direction. ``forwarded`` counts datagrams sent on (a duplicate twice);
    ``unroutable``: arrived from the target before any client spoke; ``send_errors``: of the
    forwarded, those the kernel refused (the peer's port closed)."""

    received: int = 0
    forwarded: int = 0
    dropped: int = 0
    duplicated: int = 0
    reordered: int = 0
    truncated: int = 0
    corrupted: int = 0
    unroutable: int = 0
    send_errors: int = 0


@dataclass(frozen=True)
class ProxyStats:
    """A snapshot of both directions: ``up`` client -> target, ``down`` target -> client."""

    up: DirectionStats
    down: DirectionStats


class Impairer:
    """One direction's fate of each datagram and its send schedule (no sockets: the proxy's
    thread pushes what it receives and pops what is due; time is passed in, wall s)."""

    def __init__(self, impairment: Impairment, seed: int,
                 reorder_hold_s: float = REORDER_HOLD_S) -> None:
        self.imp = impairment
        self._fate = random.Random(seed)                 # 6 draws per datagram, always
        self._detail = random.Random(seed ^ 0x5EED)      # truncation lengths, corrupt bytes
        self._hold_s = reorder_hold_s
        self._heap: list[tuple[float, int, bytes]] = []
        self._n = 0
        self._held: tuple[float, bytes] | None = None    # (release deadline, datagram)
        self.counts = {f.name: 0 for f in fields(DirectionStats)}

    def _schedule(self, due_s: float, data: bytes) -> None:
        self._n += 1
        heapq.heappush(self._heap, (due_s, self._n, data))

    def push(self, data: bytes, now_s: float) -> None:
        """Decide the fate of ``data`` received at ``now_s`` and schedule what survives."""
        imp, c = self.imp, self.counts
        u_loss, u_trunc, u_corrupt, u_dup, u_reorder, u_jitter = (
            self._fate.random() for _ in range(6))
        c["received"] += 1
        if u_loss < imp.loss:
            c["dropped"] += 1
            return
        if u_trunc < imp.truncate and data:
            data = data[:self._detail.randrange(len(data))]
            c["truncated"] += 1
        if u_corrupt < imp.corrupt and data:
            buf = bytearray(data)
            for _ in range(self._detail.randint(1, CORRUPT_MAX_BYTES)):
                buf[self._detail.randrange(len(buf))] ^= self._detail.randint(1, 255)
            data = bytes(buf)
            c["corrupted"] += 1
        due = now_s + max(0.0, imp.delay_s + imp.jitter_s * (2.0 * u_jitter - 1.0))
        copies = 2 if u_dup < imp.duplicate else 1
        if copies == 2:
            c["duplicated"] += 1
        if u_reorder < imp.reorder and self._held is None:
            c["reordered"] += 1
            self._held = (due + self._hold_s, data)
            if copies == 2:
                self._schedule(due, data)          # the copy goes on; the original is late
            return
        for _ in range(copies):
            self._schedule(due, data)
        if self._held is not None:                 # this one overtook the held datagram
            self._schedule(due, self._held[1])
            self._held = None

    def pop_due(self, now_s: float) -> list[bytes]:
        """The datagrams due by ``now_s``, in send order."""
        if self._held is not None and self._held[0] <= now_s:
            self._schedule(self._held[0], self._held[1])
            self._held = None
        out = []
        while self._heap and self._heap[0][0] <= now_s:
            out.append(heapq.heappop(self._heap)[2])
        self.counts["forwarded"] += len(out)
        return out

    def next_due_s(self) -> float | None:
        """When the next datagram is due (wall s), None when nothing waits."""
        times = [t for t in (self._heap[0][0] if self._heap else None,
                             self._held[0] if self._held else None) if t is not None]
        return min(times) if times else None

    def stats(self) -> DirectionStats:
        return DirectionStats(**self.counts)


def _socket(host: str, port: int) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RCVBUF_BYTES)
    except OSError:
        pass
    try:
        s.bind((host, port))
    except OSError:
        s.close()
        raise
    s.setblocking(False)
    return s


class LossyProxy:
    """A UDP proxy: ``listen_host:listen_port`` faces the client (it answers the latest sender
    there), a second socket on an ephemeral port talks to ``target``. Sockets are bound at
    construction (``port`` is the listen port, useful with ``listen_port=0``); ``start``
    runs the forwarding thread, ``close`` stops it."""

    def __init__(self, listen_port: int, target: tuple[str, int], *, up: Impairment,
                 down: Impairment, seed: int = 0, listen_host: str = "127.0.0.1") -> None:
        self.target = (socket.gethostbyname(target[0]), int(target[1]))
        self._up = Impairer(up, seed * 2)
        self._down = Impairer(down, seed * 2 + 1)
        self._client_sock = _socket(listen_host, listen_port)
        try:
            self._target_sock = _socket("127.0.0.1" if self.target[0].startswith("127.")
                                        else "0.0.0.0", 0)
        except OSError:
            self._client_sock.close()
            raise
        self.client: tuple[str, int] | None = None
        self._lock = threading.Lock()
        self._running = False
        self._thread: threading.Thread | None = None

    @property
    def port(self) -> int:
        """The listen port (the one the client sends to)."""
        return self._client_sock.getsockname()[1]

    @property
    def target_side_port(self) -> int:
        """The port the target sees the proxy's datagrams come from."""
        return self._target_sock.getsockname()[1]

    def start(self) -> LossyProxy:
        """Start forwarding (idempotent); returns self."""
        if self._thread is None:
            self._running = True
            self._thread = threading.Thread(target=self._run, name="netem-proxy", daemon=True)
            self._thread.start()
        return self

    def close(self) -> None:
        """Stop forwarding (what is still delayed is dropped) and close the sockets."""
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2)
            self._thread = None
        for s in (self._client_sock, self._target_sock):
            try:
                s.close()
            except OSError:
                pass

    def __enter__(self) -> LossyProxy:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()

    def stats(self) -> ProxyStats:
        """A snapshot of the counts of both directions."""
        with self._lock:
            return ProxyStats(self._up.stats(), self._down.stats())

    # ------------------------------------------------------------------ the thread
    def _receive(self, sock: socket.socket, now_s: float) -> None:
        for _ in range(256):
            try:
                data, addr = sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:               # ICMP port unreachable of an earlier send
                continue
            with self._lock:
                if sock is self._client_sock:
                    self.client = addr
                    self._up.push(data, now_s)
                elif self.client is None:
                    self._down.counts["received"] += 1
                    self._down.counts["unroutable"] += 1
                else:
                    self._down.push(data, now_s)

    def _flush(self, now_s: float) -> None:
        for imp, sock, dest in ((self._up, self._target_sock, self.target),
                                (self._down, self._client_sock, self.client)):
            with self._lock:
                due = imp.pop_due(now_s)
            failed = 0
            for data in due:
                try:
                    sock.sendto(data, dest)
                except OSError:
                    failed += 1
            if failed:
                with self._lock:
                    imp.counts["send_errors"] += failed

    def _run(self) -> None:
        sel = selectors.DefaultSelector()
        sel.register(self._client_sock, selectors.EVENT_READ)
        sel.register(self._target_sock, selectors.EVENT_READ)
        try:
            while self._running:
                now = time.monotonic()
                dues = [t for t in (self._up.next_due_s(), self._down.next_due_s())
                        if t is not None]
                wait = min([POLL_S, *(max(0.0, t - now) for t in dues)])
                for key, _ in sel.select(wait):
                    self._receive(key.fileobj, time.monotonic())
                self._flush(time.monotonic())
        except (OSError, ValueError):     # sockets closed under us
            pass
        finally:
            sel.close()
