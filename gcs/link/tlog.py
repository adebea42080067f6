"""Telemetry log writer in the standard .tlog layout: each record is an 8-byte big-endian
microsecond Unix timestamp followed by one raw MAVLink frame, as MAVProxy and QGroundControl
write them and pymavlink's ``mavlogdump.py`` reads them.

Both directions are recorded (what the vehicle sent and what the ground station sent). The
file is handed to the operating system at least once a second, also when nothing more is
written (a flusher thread), and fsynced by that thread outside the lock (the reader and the
senders never wait for the disk), so a kill -9 of the ground station loses at most the last
second and leaves at worst one record cut short at the end, which the readers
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
        self._dirty = False             # written since the last flush
        self._unsynced = False          # flushed since the last fsync
        self._stop = threading.Event()
        self._flusher = threading.Thread(target=self._flush_loop, name="tlog-flush",
                                         daemon=True)
        self._flusher.start()

    def _flush_loop(self) -> None:
        """Flush what waits longer than half the interval; fsync outside the lock, so that no
        reader or sender ever waits for the disk."""
        while not self._stop.wait(self._flush_interval_s / 2):
            with self._lock:
                if self._fh.closed:
                    return
                if self._dirty and (time.monotonic() - self._last_flush
                                    >= self._flush_interval_s / 2):
                    self._flush_locked()
                fd, self._unsynced = (self._fh.fileno() if self._unsynced else None), False
            if fd is not None:
                try:
                    os.fsync(fd)
                except (OSError, ValueError):      # closed meanwhile: close() synced it
                    pass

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
        """Hand the buffer to the operating system (what a kill -9 cannot take back); the
        flusher thread fsyncs it."""
        self._fh.flush()
        self._last_flush = time.monotonic()
        self._dirty = False
        self._unsynced = True

    def flush(self) -> None:
        """Flush and fsync now."""
        with self._lock:
            if not self._fh.closed:
                self._flush_locked()
                os.fsync(self._fh.fileno())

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
