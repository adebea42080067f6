"""Telemetry log writer in the standard .tlog layout: each record is an 8-byte big-endian
microsecond Unix timestamp followed by one raw MAVLink frame, as MAVProxy and QGroundControl
write them and pymavlink's ``mavlogdump.py`` reads them.

Both directions are recorded (what the vehicle sent and what the ground station sent). The
file is flushed at least once a second, so a crash loses at most the last second.
"""

from __future__ import annotations

import os
import struct
import threading
import time
from pathlib import Path


class TlogWriter:
    """Append MAVLink frames with their receive/send time to a .tlog file (thread-safe)."""

    def __init__(self, path: str | Path, flush_interval_s: float = 1.0) -> None:
        self.path = Path(path)
        if self.path.parent and not self.path.parent.exists():
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh = open(self.path, "wb")  # noqa: SIM115 - kept open for the session
        self._lock = threading.Lock()
        self._flush_interval_s = flush_interval_s
        self._last_flush = time.monotonic()
        self.records = 0

    def write(self, frame: bytes, t_unix_s: float | None = None) -> None:
        """Record one raw frame (``msg.get_msgbuf()``)."""
        if not frame:
            return
        t = time.time() if t_unix_s is None else t_unix_s
        rec = struct.pack(">Q", int(t * 1e6)) + bytes(frame)
        with self._lock:
            if self._fh.closed:
                return
            self._fh.write(rec)
            self.records += 1
            now = time.monotonic()
            if now - self._last_flush >= self._flush_interval_s:
                self._fh.flush()
                os.fsync(self._fh.fileno())
                self._last_flush = now

    def flush(self) -> None:
        with self._lock:
            if not self._fh.closed:
                self._fh.flush()
                os.fsync(self._fh.fileno())
                self._last_flush = time.monotonic()

    def close(self) -> None:
        with self._lock:
            if not self._fh.closed:
                self._fh.flush()
                os.fsync(self._fh.fileno())
                self._fh.close()

    def __enter__(self) -> TlogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
