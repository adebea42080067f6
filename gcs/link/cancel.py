"""Cancellation of long link operations (transfers, param lists, waits, flights)."""

from __future__ import annotations

import threading
import time

from .errors import Cancelled


class CancelToken:
    """A thread-safe cancel flag: ``cancel()`` from any thread (a Ctrl-C handler, a UI, an
    asyncio task being cancelled); operations given the token stop at their next check and raise
    ``Cancelled``. Tokens can be chained: a token is cancelled when any of its parents is."""

    def __init__(self, *parents: CancelToken | None) -> None:
        self._event = threading.Event()
        self._parents = tuple(p for p in parents if p is not None)
        self._reason = ""

    def cancel(self, reason: str = "cancelled") -> None:
        """Cancel every operation watching this token."""
        self._reason = reason
        self._event.set()

    @property
    def reason(self) -> str:
        """Why the token (or the first cancelled parent) was cancelled; "" while it is not."""
        if self._event.is_set():
            return self._reason
        return next((p.reason for p in self._parents if p.cancelled), "")

    @property
    def cancelled(self) -> bool:
        return self._event.is_set() or any(p.cancelled for p in self._parents)

    def check(self, what: str = "operation") -> None:
        """Raise ``Cancelled`` if the token (or a parent) was cancelled."""
        if self.cancelled:
            raise Cancelled(f"{what} cancelled")

    def wait(self, timeout_s: float) -> bool:
        """Sleep up to ``timeout_s`` (wall s), waking early when cancelled; True if cancelled.
        For loops that pace themselves (e.g. a setpoint stream)."""
        deadline = time.monotonic() + max(0.0, timeout_s)
        while not self.cancelled:
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self._event.wait(min(left, 0.05) if self._parents else left)
        return True
