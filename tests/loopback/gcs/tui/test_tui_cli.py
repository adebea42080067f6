"""``gcs tui FILE --connect URL --tlog PATH`` in a terminal: opens, quits on ctrl+q with exit 0,
and the run leaves its .tlog."""

from __future__ import annotations

import os
import pty
import select
import subprocess
import sys
import time

from tests.unit.gcs.tui.helpers import CIRCLE, ROOT
from vehicle_sim.harness import vehicle_process


def _read(fd: int, until: bytes, timeout_s: float) -> bytes:
    out = b""
    deadline = time.monotonic() + timeout_s
    while until not in out and time.monotonic() < deadline:
        r, _, _ = select.select([fd], [], [], 0.2)
        if r:
            try:
                out += os.read(fd, 65536)
            except OSError:
                break
    return out


def test_gcs_tui_in_a_terminal_records_a_tlog_and_quits_on_ctrl_q(tmp_path):
    tlog = tmp_path / "run.tlog"
    with vehicle_process(speed=4.0, seed=5) as (_, ports):
        master, slave = pty.openpty()
        env = {**os.environ, "TERM": "xterm-256color", "COLUMNS": "80", "LINES": "24"}
        proc = subprocess.Popen([sys.executable, "-m", "gcs.cli", "tui", str(CIRCLE),
                                 "--connect", f"udpin:127.0.0.1:{ports[0]}", "--tlog",
                                 str(tlog)], cwd=ROOT, stdin=slave, stdout=slave,
                                stderr=slave, env=env, close_fds=True)
        os.close(slave)
        try:
            seen = _read(master, b"connected", 30)
            assert b"connected" in seen, seen[-1500:]
            os.write(master, b"\x11")                         # ctrl+q
            rest = _read(master, b"telemetry log:", 15)
            assert proc.wait(timeout=15) == 0
            assert b"telemetry log:" in rest
        finally:
            if proc.poll() is None:
                proc.kill()
            os.close(master)
    assert tlog.stat().st_size > 1000
