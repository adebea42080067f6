"""The Textual pilot's idle wait, made finer for these tests.

After each simulated key press, Textual's pilot waits until the process looks idle: it sleeps
in steps of ``textual._wait.SLEEP_GRANULARITY`` (20 ms) and stops when a step used almost no
CPU. Two such waits per key make about 45 ms of pure sleep per key, most of the TUI tests'
time. The same test of idleness in 2 ms steps waits the same way, only with less slack; the
tests still wait for every condition they check with ``helpers.wait_for``.
"""

from __future__ import annotations

import pytest
from textual import _wait

IDLE_STEP_S = 0.005


@pytest.fixture(autouse=True)
def fine_idle_wait(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_wait, "SLEEP_GRANULARITY", IDLE_STEP_S)
    monkeypatch.setattr(_wait, "SLEEP_IDLE", IDLE_STEP_S / 5.0)
