"""State subscriptions: a subscriber gets the latest snapshot of one vehicle at the rate it
asks for (never more often, never a backlog), on its own thread, not the link's reader."""

from __future__ import annotations

import logging
import math
import threading
from collections.abc import Callable

log = logging.getLogger(__name__)


class Subscription:
    """Calls ``fn(snapshot)`` at most ``rate_hz`` times per wall second, whenever the snapshot
    returned by ``get()`` is newer than the last one delivered. ``close()`` stops it."""

    def __init__(self, fn: Callable, get: Callable, sysid: Callable[[], int],
                 rate_hz: float = 10.0, on_close: Callable | None = None) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ValueError(f"rate_hz: must be a positive number (got {rate_hz})")
        self.fn, self._get, self._sysid = fn, get, sysid
        self.period_s = 1.0 / rate_hz
        self.delivered = 0
        self._dirty = threading.Event()
        self._stop = threading.Event()
        self._on_close = on_close
        self._dirty.set()                          # deliver the current snapshot first
        self._thread = threading.Thread(target=self._run, name="gcs-sub", daemon=True)
        self._thread.start()

    def notify(self, sysid: int) -> None:
        """The reader's hint that ``sysid`` has a new snapshot (cheap, never blocks)."""
        if sysid == self._sysid():
            self._dirty.set()

    def close(self) -> None:
        self._stop.set()
        self._dirty.set()
        if self._on_close is not None:
            self._on_close(self)
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout=2)

    def __enter__(self) -> Subscription:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _run(self) -> None:
        last = None
        while not self._stop.is_set():
            self._dirty.wait(0.5)
            if self._stop.is_set():
                return
            self._dirty.clear()
            snap = self._get()
            if snap is last or snap.seq == 0:
                continue
            last = snap
            try:
                self.fn(snap)
            except Exception:  # noqa: BLE001 - keep delivering
                log.exception("state subscriber %r failed", self.fn)
            self.delivered += 1
            self._stop.wait(self.period_s)
