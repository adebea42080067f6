"""Telemetry log writer in the standard .tlog layout: each record is an 8-byte big-endian
microsecond Unix timestamp followed by one raw MAVLink frame, as MAVProxy and QGroundControl
write them and pymavlink's ``mavlogdump.py`` reads them.

Both directions are recorded (what the vehicle sent and what the ground station sent). The
file is flushed to the operating system at least once a second, by a writer that has nothing
more to write too (a flusher thread), and fsynced, so a kill -9 of the ground station loses at
most the last second and leaves at worst one record cut short at the end, which the readers
(``gcs.analysis.tlog_records``) skip.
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
        self._dirty = False
        self._stop = threading.Event()
        self._flusher = threading.Thread(target=self._flush_loop, name="tlog-flush",
                                         daemon=True)
        self._flusher.start()

    def _flush_loop(self) -> None:
        while not self._stop.wait(self._flush_interval_s / 2):
            with self._lock:
                if (self._dirty and not self._fh.closed
                        and time.monotonic() - self._last_flush >= self._flush_interval_s / 2):
                    self._flush_locked()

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
            self._dirty = True
            if time.monotonic() - self._last_flush >= self._flush_interval_s:
                self._flush_locked()

    def _flush_locked(self) -> None:
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self._last_flush = time.monotonic()
        self._dirty = False

    def flush(self) -> None:
        with self._lock:
            if not self._fh.closed:
                self._flush_locked()

    def close(self) -> None:
        self._stop.set()
        with self._lock:

            if not self._fh.closed:
                self._fh.flush()
                os.fsync(self._fh.fileno())
                self._fh.close()

    def __enter__(self) -> TlogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
