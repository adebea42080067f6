"""One connection and its single reader: every message is dispatched to the state model of its
system id, to the requests waiting for a reply (``expect``), to state subscribers and to raw
listeners. Nothing else ever reads the connection, so concurrent callers never take or drop
each other's replies; each request says which replies are its own (``replies`` module)."""

from __future__ import annotations

import contextlib
import logging
import queue
import socket
import threading
import time
from collections.abc import Callable, Iterator

from pymavlink import mavutil

from flightplan.frames import decode_datagram

from .constants import GCS_COMPID, GCS_SYSID, M
from .errors import LinkError
from .quality import LinkQualityMonitor
from .signing import LinkSigning
from .state import StateModel, VehicleState, is_autopilot_heartbeat
from .subscription import Subscription
from .tlog import TlogWriter
from .urls import open_error

log = logging.getLogger(__name__)
EMPTY_STATE = VehicleState()
LISTENER_QUEUE = 10000
#: pymavlink connections whose every read is one datagram (udpin:, udpout:, udp:, udpbcast:,
#: mcast:): decoded one datagram at a time; the rest (serial, TCP) are byte streams
DATAGRAM_CONNECTIONS = (mavutil.mavudp, mavutil.mavmcast)
#: receive buffer asked for on UDP links (the kernel caps it at net.core.rmem_max): a vehicle
#: simulated at a high --speed sends thousands of messages a second, and a ground station
#: held up for a moment would otherwise drop them
UDP_RCVBUF_BYTES = 4 << 20
#: a COMMAND_ACK frame seen again within this many frames of its sender is a repeat (its
#: sequence number comes round again only after 256)
ACK_REPEAT_FRAMES = 200
#: this many frames in a row older than a sender's latest: it restarted (a reordered or
#: duplicated datagram is one frame out of place, not a run of them)
RESYNC_FRAMES = 8


class Waiter:
    """Replies matching ``match`` that arrived since the waiter was registered."""

    def __init__(self, match: Callable[[object], bool]) -> None:
        self.match = match
        self._q: queue.Queue = queue.Queue()

    def offer(self, msg) -> None:
        try:
            ok = self.match(msg)
        except AttributeError:             # a message without the matched fields
            ok = False
        if ok:
            self._q.put(msg)

    def get(self, timeout_s: float, cancel=None, what: str = "request"):
        """The next matching reply, or None after ``timeout_s`` (wall s); checks ``cancel``
        (a CancelToken) every 50 ms."""
        deadline = time.monotonic() + max(0.0, timeout_s)
        while True:
            if cancel is not None:
                cancel.check(what)
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            try:
                return self._q.get(timeout=min(left, 0.05) if cancel is not None else left)
            except queue.Empty:
                continue


class LinkCore:
    """The connection, its reader and heartbeat threads, and the per-sysid state models."""

    def __init__(self, url: str, gcs_sysid: int = GCS_SYSID, gcs_compid: int = GCS_COMPID,
                 tlog: str | None = None, signing_key: bytes | None = None) -> None:
        self.url = url
        self.signing = LinkSigning(signing_key)
        self.gcs_sysid, self.gcs_compid = gcs_sysid, gcs_compid
        try:
            self.conn = mavutil.mavlink_connection(url, source_system=gcs_sysid,
                                                   source_component=gcs_compid,
                                                   dialect="common", autoreconnect=True)
        except Exception as exc:  # noqa: BLE001 - pymavlink raises many kinds
            raise LinkError(open_error(url, exc)) from exc
        self.mav = self.conn.mav
        if isinstance(self.conn, DATAGRAM_CONNECTIONS):
            with contextlib.suppress(OSError):
                self.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, UDP_RCVBUF_BYTES)
        self.tlog = TlogWriter(tlog) if tlog else None
        self._send_lock = threading.Lock()
        self.cond = threading.Condition()          # notified after every message
        # copy-on-write containers: readers iterate them without locks
        self._models: dict[int, StateModel] = {}
        self.autopilots: tuple[int, ...] = ()     # sysids of autopilots, in order first heard
        self._waiters: tuple[Waiter, ...] = ()
        self._subs: tuple[Subscription, ...] = ()
        self._listeners: tuple[Callable, ...] = ()
        self._reg_lock = threading.Lock()
        self._key_locks: dict[tuple, threading.Lock] = {}
        self._listener_q: queue.Queue = queue.Queue(maxsize=LISTENER_QUEUE)
        self._listener_thread: threading.Thread | None = None
        self.listener_drops = 0
        self.quality = LinkQualityMonitor()       # frames, losses, retries, signing state
        self._signing_shown = ""
        self._show_signing()
        self.rx_bad = 0                   # malformed stretches in received UDP datagrams
        self._recent_acks: dict[tuple, tuple[int, int]] = {}   # (sender, ACK) -> its clock
        #: (sysid, compid) -> (last seq, frames sent by seq count, frames received, older
        #: frames in a row)
        self._seq_clock: dict[tuple[int, int], tuple[int, int, int, int]] = {}
        #: sysid -> the vehicle's param metadata (``metadata.MetadataMixin``; None: it has none)
        self.param_metadata_cache: dict[int, object] = {}
        self.running = True
        if self.tlog is not None:
            self.mav.set_send_callback(self._record_sent)
        self._rx = threading.Thread(target=self._receive, name="gcs-rx", daemon=True)
        self._hb = threading.Thread(target=self._heartbeats, name="gcs-hb", daemon=True)
        self._rx.start()
        self._hb.start()

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        self.running = False
        for sub in self._subs:
            sub.close()
        self._rx.join(timeout=2)
        self._hb.join(timeout=2)
        if self._listener_thread is not None:
            self._listener_q.put(None)
            self._listener_thread.join(timeout=2)
        try:
            self.conn.close()
        except OSError:
            pass
        if self.tlog is not None:
            self.tlog.close()

    def _record_sent(self, msg, *args) -> None:
        if self.tlog is not None:
            self.tlog.write(msg.get_msgbuf())

    def send(self, msg, copies: int = 1) -> None:
        """Send an encoded message (thread-safe); ``copies`` (default 1) > 1 writes the very
        same frame (same sequence number) that many times, recorded once in the tlog:
        redundancy for a lossy link to a receiver that drops duplicates (vehicle-sim does;
        PX4 does not, and runs a duplicated command twice)."""
        with self._send_lock:
            self.signing.before_send(self.mav)
            self.mav.send(msg)
            for _ in range(copies - 1):
                self.conn.write(msg.get_msgbuf())

    def signing_state(self) -> str:
        """``off``, ``on`` or ``on, N rejected`` (``gcs.link.signing``), for the TUI."""
        return self.signing.state()

    def key_lock(self, *key: object) -> threading.Lock:
        """One lock per key, e.g. (sysid, 'mission', type): serialises what the protocol cannot
        tell apart (two transfers of one mission type, the same command twice at once)."""
        with self._reg_lock:
            return self._key_locks.setdefault(key, threading.Lock())

    # ------------------------------------------------------------------ state
    def state(self, sysid: int) -> VehicleState:
        """The latest snapshot of ``sysid`` (an empty one if never heard). Lock-free."""
        model = self._models.get(sysid)
        return model.snapshot if model is not None else EMPTY_STATE

    def states(self) -> dict[int, VehicleState]:
        """The latest snapshot of every autopilot heard, by sysid."""
        models = self._models
        return {sid: models[sid].snapshot for sid in self.autopilots}

    def model(self, sysid: int) -> StateModel | None:
        return self._models.get(sysid)

    # ------------------------------------------------------------------ registration
    @contextlib.contextmanager
    def expect(self, match: Callable[[object], bool]) -> Iterator[Waiter]:
        """Register a waiter for replies matching ``match`` (register *before* sending)."""
        w = Waiter(match)
        with self._reg_lock:
            self._waiters = (*self._waiters, w)
        try:
            yield w
        finally:
            with self._reg_lock:
                self._waiters = tuple(x for x in self._waiters if x is not w)

    def add_subscription(self, sub: Subscription) -> None:
        with self._reg_lock:
            self._subs = (*self._subs, sub)

    def remove_subscription(self, sub: Subscription) -> None:
        with self._reg_lock:
            self._subs = tuple(x for x in self._subs if x is not sub)

    def add_listener(self, fn: Callable) -> None:
        with self._reg_lock:
            self._listeners = (*self._listeners, fn)
            if self._listener_thread is None:
                self._listener_thread = threading.Thread(target=self._run_listeners,
                                                         name="gcs-listeners", daemon=True)
                self._listener_thread.start()

    def _run_listeners(self) -> None:
        while True:
            msg = self._listener_q.get()
            if msg is None or not self.running:
                return
            for fn in self._listeners:
                try:
                    fn(msg)
                except Exception:  # noqa: BLE001 - a listener must not stop the others
                    log.exception("link listener %r failed", fn)

    # ------------------------------------------------------------------ threads
    def _heartbeats(self) -> None:
        while self.running:
            try:
                self.send(self.mav.heartbeat_encode(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID,
                                                    0, 0, M.MAV_STATE_ACTIVE))
            except OSError:
                pass
            for _ in range(10):
                if not self.running:
                    return
                time.sleep(0.1)

    def _receive(self) -> None:
        datagrams = isinstance(self.conn, DATAGRAM_CONNECTIONS)
        while self.running:
            try:
                msgs = self._read_datagram() if datagrams else self._read_stream()
            except (OSError, ValueError):
                time.sleep(0.05)
                continue
            for msg in msgs:
                t = msg.get_type()
                accepted = t != "BAD_DATA" and self.signing.accept(msg)
                self._show_signing()
                if not accepted:
                    continue
                if self.tlog is not None:
                    self.tlog.write(msg.get_msgbuf())
                try:
                    self.dispatch(msg, t)
                except Exception:  # noqa: BLE001 - the reader must survive any odd message
                    log.exception("link: could not dispatch %s", t)

    def _read_stream(self) -> list:
        """The next message of a serial or TCP stream (pymavlink's parser, which carries a
        partial frame over to the next read, as a byte stream needs)."""
        msg = self.conn.recv_match(blocking=True, timeout=0.1)
        return [] if msg is None else [msg]

    def _read_datagram(self) -> list:
        """The messages of the next UDP datagram, decoded on their own (``flightplan.frames``:
        nothing carries over, so a malformed datagram never swallows the frames that follow);
        pymavlink's bookkeeping (its peer list, per-sysid state) as its own reader keeps it."""
        conn = self.conn
        if not conn.select(0.1):
            return []
        data = conn.recv()            # one datagram; udpin: remembers the sender as a client
        if not data:
            return []
        if conn.first_byte:
            conn.auto_mavlink_version(data)
        got = decode_datagram(conn.mav, data)
        self.rx_bad += got.bad
        conn.mav.total_receive_errors += got.bad
        conn.mav.total_packets_received += len(got.messages)
        for msg in got.messages:
            conn.post_message(msg)
        return got.messages

    def _frame_clock(self, msg) -> tuple[int, int]:
        """(frames the sender of ``msg`` has sent on this link so far, counted by their
        sequence numbers, lost ones included; frames received from it). A frame older than the
        latest (a duplicate, a reordered or a repeated one) does not move the first count.
        ``RESYNC_FRAMES`` older ones in a row are a sender that restarted and numbers from 0
        again: the count follows it, a window of ``ACK_REPEAT_FRAMES`` on, so that nothing it
        sent before counts as recent."""
        key = (msg.get_srcSystem(), msg.get_srcComponent())
        seq = msg.get_seq()
        last_seq, clock, received, behind = self._seq_clock.get(key, (seq, 0, 0, 0))
        step = (seq - last_seq) % 256
        if msg.get_msgId() < 0:                             # UNKNOWN_<id>: no header to trust
            pass
        elif 0 < step < 128:
            clock, last_seq, behind = clock + step, seq, 0
        elif step >= 128:
            behind += 1
            if behind >= RESYNC_FRAMES:
                clock, last_seq, behind = clock + ACK_REPEAT_FRAMES, seq, 0
        self._seq_clock[key] = (last_seq, clock, received + 1, behind)
        return clock, received + 1

    def _repeated_ack(self, msg, clock: tuple[int, int]) -> bool:
        """Whether this COMMAND_ACK frame (same bytes, sequence number included) came already,
        fewer than ``ACK_REPEAT_FRAMES`` frames of its sender ago (not a new ACK whose sequence
        number came round to the same value): a duplicated datagram, or the vehicle's answer to
        a resend or a duplicate of a command it ran. It answers the call that took the first
        copy, never the next call of the same command. A sender that does not number its frames
        (its count stands while others arrive) gets no such check."""
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        frame = (src, bytes(msg.get_msgbuf()))
        count, received = clock
        seen = self._recent_acks
        if len(seen) > 64:                        # forget this sender's old ones
            self._recent_acks = seen = {f: c for f, c in seen.items()
                                        if f[0] != src or count - c[0] < ACK_REPEAT_FRAMES}
        first = seen.get(frame)
        seen[frame] = clock if first is None else first
        if first is None:
            return False
        numbered = count > first[0] or received - first[1] <= 1
        if numbered and count - first[0] < ACK_REPEAT_FRAMES:
            return True
        seen[frame] = clock
        return False

    def _show_signing(self) -> None:
        """Hand the signing state to the link figures when it changes (the TUI shows it)."""
        state = self.signing.state()
        if state != self._signing_shown:
            self._signing_shown = state
            self.quality.set_signing(state)

    def dispatch(self, msg, t: str) -> None:
        """Route one received message (called by the reader thread only); a repeated
        COMMAND_ACK frame is dropped."""
        clock = self._frame_clock(msg)
        if t == "COMMAND_ACK" and self._repeated_ack(msg, clock):
            return
        sid = msg.get_srcSystem()
        self.quality.note_message(msg)
        model = self._models.get(sid)
        if model is None:
            model = StateModel(sid)
            self._models = {**self._models, sid: model}
        changed = model.apply(msg, t)
        if t == "HEARTBEAT" and sid not in self.autopilots and is_autopilot_heartbeat(msg):
            self.autopilots = (*self.autopilots, sid)
        for w in self._waiters:
            w.offer(msg)
        if changed:
            for sub in self._subs:
                sub.notify(sid)
        if self._listeners:
            try:
                self._listener_q.put_nowait(msg)
            except queue.Full:
                self.listener_drops += 1
        with self.cond:
            self.cond.notify_all()
