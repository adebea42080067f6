"""Link quality: frames received and lost per system id, retries, the signing state.

Lost frames are counted from gaps in the MAVLink sequence number, which every sender
(system id, component id) increments by one per frame, modulo 256 (as QGroundControl's
``MAVLinkProtocol`` counts them):

* the next frame (seq = last + 1): received;
* a gap of k (seq = last + 1 + k, k < 128): received, k lost;
* a seq among the sender's last ``2 * LATE_WINDOW`` received: a duplicate (counted apart,
  neither received nor lost);
* a new frame up to ``LATE_WINDOW`` behind (a reordered one, counted lost when the gap
  skipped it): received and one lost frame taken back;
* further behind (the sender restarted, or a gap of 128 and more): the count starts again
  from that frame, nothing lost.

Loss % = lost / (received + lost), in total and over the last ``window_s`` seconds
(``RECENT_WINDOW_S``).  Retries are counted by kind ("mission", "command", "param": the
transfer code calls ``note_retry``); the signing state is a string set by whoever owns
signing (``set_signing``; "off" until then).

``LinkQualityMonitor`` is written by the link's reader thread (``note_frame``) and, for
retries and signing, by any thread; ``snapshot(sysid)`` gives an immutable ``LinkQuality``
that readers (the TUI) take without locks.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["LATE_WINDOW", "MAX_TRIES", "MISS_PROBABILITY", "RECENT_WINDOW_S", "LinkQuality",
           "LinkQualityMonitor", "tries_for"]

RECENT_WINDOW_S = 10.0       # the recent loss % is over this many seconds
BUCKET_S = 1.0               # ... counted in buckets of this length
LATE_WINDOW = 16             # a frame this many seqs behind is late (reordered), not a restart
_SEQ_MOD = 256               # MAVLink's 8-bit sequence number
_HALF = _SEQ_MOD // 2


#: a request is sent until the chance that every try (or every answer) was lost is below this:
#: a flight sends a few dozen requests, and must fail on the link less than once in 1000
MISS_PROBABILITY = 1e-5
#: the most tries ``tries_for`` ever gives (a link losing more than half is unusable anyway)
MAX_TRIES = 20


def tries_for(loss_pct: float, least: int, miss: float = MISS_PROBABILITY,
              most: int = MAX_TRIES) -> int:
    """How many sends a request and its answer need on a link losing ``loss_pct`` % of the
    frames (as measured from the vehicle, taken as the same toward it: a round trip comes
    through with (1 - p)^2) so that all of them fail with a chance below ``miss``; never fewer
    than ``least`` (a clean link, an unknown loss: NaN), never more than ``most``. At 30 %
    loss each way: 18 (0.51^18 < 1e-5), where a fixed 4 (MAVSDK's 3 retries) fails 6.8 %."""
    if not math.isfinite(loss_pct) or loss_pct <= 0.0:
        return least
    p = min(loss_pct / 100.0, 0.95)
    fail = 1.0 - (1.0 - p) ** 2
    n = math.ceil(math.log(miss) / math.log(fail))
    return max(least, min(most, n))


def _pct(lost: int, received: int) -> float:
    n = lost + received
    return 100.0 * lost / n if n > 0 else math.nan


@dataclass(frozen=True)
class LinkQuality:
    """One system id's link figures at one moment (immutable).

    ``received`` / ``lost`` / ``duplicates``: frames since the link opened; ``loss_pct``
    their loss % (NaN before any frame); ``recent_*``: the same over the last ``window_s``
    seconds; ``retries``: (kind, count) pairs of the link's retries, by kind; ``signing``:
    the signing state ("off", or what the signing code set)."""

    sysid: int = 0
    received: int = 0
    lost: int = 0
    duplicates: int = 0
    recent_received: int = 0
    recent_lost: int = 0
    window_s: float = RECENT_WINDOW_S
    retries: tuple[tuple[str, int], ...] = ()
    signing: str = "off"

    @property
    def loss_pct(self) -> float:
        """Lost frames in % of all frames sent (received + lost), since the start."""
        return _pct(self.lost, self.received)

    @property
    def recent_loss_pct(self) -> float:
        """Lost frames in % over the last ``window_s`` seconds (NaN: no frame in it)."""
        return _pct(self.recent_lost, self.recent_received)

    @property
    def retries_total(self) -> int:
        """Retries of every kind."""
        return sum(n for _, n in self.retries)

    def retries_of(self, kind: str) -> int:
        """Retries of one kind ("mission", "command", "param", ...)."""
        return dict(self.retries).get(kind, 0)


@dataclass
class _Counts:
    """The mutable counters of one system id (reader thread only)."""

    received: int = 0
    lost: int = 0
    duplicates: int = 0
    #: (bucket index, received, lost), oldest first
    buckets: deque = field(default_factory=deque)


class LinkQualityMonitor:
    """Counts frames, gaps and retries; publishes a ``LinkQuality`` per sysid on every
    change (copy-on-write: ``snapshot`` takes no lock)."""

    def __init__(self, window_s: float = RECENT_WINDOW_S,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.window_s = float(window_s)
        self._clock = clock
        #: per sender (sysid, compid): its latest seqs, the newest last
        self._recent: dict[tuple[int, int], deque] = {}
        self._counts: dict[int, _Counts] = {}
        self._retries: dict[str, int] = {}
        self._signing = "off"
        self._lock = threading.Lock()        # writers only (reader thread, retry callers)
        self._snaps: dict[int, LinkQuality] = {}
        #: (retries by kind, signing state) as published, replaced whole
        self._shared: tuple[tuple[tuple[str, int], ...], str] = ((), "off")

    # ------------------------------------------------------------------ writers
    def note_message(self, msg) -> None:
        """``note_frame`` for a received pymavlink message."""
        self.note_frame(msg.get_srcSystem(), msg.get_srcComponent(), msg.get_seq())

    def note_frame(self, sysid: int, compid: int, seq: int, now_s: float | None = None
                   ) -> None:
        """One frame received from (``sysid``, ``compid``) with sequence number ``seq``;
        ``now_s`` (monotonic s) defaults to the clock."""
        now = self._clock() if now_s is None else now_s
        key = (sysid, compid)
        seq &= 0xFF
        with self._lock:
            c = self._counts.get(sysid)
            if c is None:
                c = self._counts[sysid] = _Counts()
            recent = self._recent.get(key)
            rx, lost = 1, 0
            if recent is None:
                recent = self._recent[key] = deque([seq], maxlen=2 * LATE_WINDOW)
            elif seq in recent:
                c.duplicates += 1                      # the same frame again
                rx = 0
            else:
                d = (seq - recent[-1]) % _SEQ_MOD
                if d < _HALF:
                    lost = d - 1                       # the frames in the gap
                    recent.append(seq)
                elif d >= _SEQ_MOD - LATE_WINDOW:
                    lost = -1 if c.lost > 0 else 0     # late: the gap counted it lost
                    if len(recent) == recent.maxlen:
                        recent.popleft()
                    recent.appendleft(seq)             # remembered; the newest stays last
                else:
                    recent.clear()                     # the sender restarted: start again
                    recent.append(seq)
            c.received += rx
            c.lost += lost
            b = int(now // BUCKET_S)
            if c.buckets and c.buckets[-1][0] == b:
                _, r0, l0 = c.buckets[-1]
                c.buckets[-1] = (b, r0 + rx, l0 + lost)
            else:
                c.buckets.append((b, rx, lost))
            self._publish(sysid, c, now)

    def note_retry(self, kind: str, n: int = 1) -> None:
        """The link had to send something again (``n`` times): ``kind`` "mission", "command",
        "param"..."""
        if n <= 0:
            return
        with self._lock:
            self._retries[kind] = self._retries.get(kind, 0) + n
            self._republish()

    def set_signing(self, state: str) -> None:
        """The signing state shown with the link ("off", "on", "on, 3 rejected", ...)."""
        with self._lock:
            self._signing = str(state)
            self._republish()

    def _republish(self) -> None:
        self._shared = (tuple(sorted(self._retries.items())), self._signing)
        now = self._clock()
        for sid, c in self._counts.items():
            self._publish(sid, c, now)

    def _publish(self, sysid: int, c: _Counts, now: float) -> None:
        snap = self._make(sysid, c, now)
        if sysid in self._snaps:
            self._snaps[sysid] = snap               # one store: readers see old or new
        else:
            self._snaps = {**self._snaps, sysid: snap}

    def _make(self, sysid: int, c: _Counts, now: float) -> LinkQuality:
        first = int(now // BUCKET_S) - int(math.ceil(self.window_s / BUCKET_S)) + 1
        while c.buckets and c.buckets[0][0] < first:
            c.buckets.popleft()
        r = sum(x[1] for x in c.buckets)
        lo = max(0, sum(x[2] for x in c.buckets))
        return LinkQuality(sysid, c.received, c.lost, c.duplicates, r, lo, self.window_s,
                           *self._shared)

    # ------------------------------------------------------------------ readers
    def snapshot(self, sysid: int) -> LinkQuality:
        """The latest figures of ``sysid`` (lock-free; an empty one if never heard, with the
        link's retries and signing state)."""
        snap = self._snaps.get(sysid)
        if snap is not None:
            return snap
        retries, signing = self._shared
        return LinkQuality(sysid, window_s=self.window_s, retries=retries, signing=signing)

    def refreshed(self, sysid: int) -> LinkQuality:
        """``snapshot`` with the recent window moved on to now (a link gone quiet has its
        old frames age out); takes the writers' lock briefly."""
        with self._lock:
            c = self._counts.get(sysid)
            if c is not None:
                self._publish(sysid, c, self._clock())
        return self.snapshot(sysid)
