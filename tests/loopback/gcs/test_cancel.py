"""Ctrl-C during `gcs fly` (issue 8): the vehicle is left in a safe, stated mode (HOLD by
default, or --on-cancel), armed where it is, and the summary is still written with
completed false and the reason.  The vehicle is watched by a second ground station on its
own --udp-out port."""

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from gcs.client import PX4_MODES
from vehicle_sim.harness import Gcs, vehicle_process

ROOT = Path(__file__).resolve().parents[3]
GCS = [sys.executable, "-m", "gcs.cli"]
SPEED = 10.0
ARMED = 128                                     # MAV_MODE_FLAG_SAFETY_ARMED


def _mode(hb) -> tuple[int, int]:
    return (hb.custom_mode >> 16) & 0xFF, (hb.custom_mode >> 24) & 0xFF


class Watcher:
    """The test's own view of the vehicle: its last heartbeat and altitude."""

    def __init__(self, port: int) -> None:
        self.gcs = Gcs(port)
        self.hb = None
        self.alt_m = float("nan")
        self.t_s = 0.0                          # the vehicle's clock (s)

    def poll(self, wall_s: float = 0.2) -> None:
        """Read everything that has arrived (the vehicle at --speed 10 sends fast: reading
        one message at a time would fall behind), waiting up to ``wall_s`` for the first."""
        self.gcs.heartbeat()
        m = self.gcs.conn.recv_match(blocking=True, timeout=wall_s)
        while m is not None:
            if m.get_srcSystem() == 1:
                if m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1:
                    self.hb = m
                elif m.get_type() == "GLOBAL_POSITION_INT":
                    self.alt_m = m.relative_alt / 1000.0
                    self.t_s = m.time_boot_ms / 1000.0
            m = self.gcs.conn.recv_match(blocking=False)

    def until(self, cond, wall_s: float, what: str) -> None:
        import time

        deadline = time.monotonic() + wall_s
        while time.monotonic() < deadline:
            self.poll()
            if self.hb is not None and cond(self):
                return
        raise AssertionError(f"timed out waiting for {what} (heartbeat {self.hb}, "
                             f"alt {self.alt_m} m)")


@pytest.fixture
def vehicle():
    with vehicle_process(speed=SPEED, ports=2, seed=9) as (proc, ports):
        yield proc, ports


def _fly_and_interrupt(ports, tmp_path, *extra):
    summary = tmp_path / "summary.json"
    proc = subprocess.Popen([*GCS, "fly", "missions/line_100m.toml", "--connect",
                             f"udpin:127.0.0.1:{ports[0]}", "--tlog", str(tmp_path / "f.tlog"),
                             "--summary-json", str(summary), *extra],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    watch = Watcher(ports[1])
    try:
        # flying: armed and well above the ground, on the plan's way
        watch.until(lambda w: w.hb.base_mode & ARMED and w.alt_m > 6.0, 120.0,
                    "the vehicle to take off")
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, out, err, summary, watch


def _stays(watch: Watcher, mode: tuple[int, int], vehicle_s: float, min_alt_m: float) -> None:
    """The vehicle is in ``mode``, armed and above ``min_alt_m``, for ``vehicle_s`` s of its
    own clock."""
    watch.until(lambda w: _mode(w.hb) == mode, 10.0, f"mode {mode}")
    t0 = watch.t_s
    while watch.t_s - t0 < vehicle_s:
        watch.poll()
        assert _mode(watch.hb) == mode, (_mode(watch.hb), watch.t_s - t0)
        assert watch.hb.base_mode & ARMED, "disarmed"
        assert watch.alt_m > min_alt_m, watch.alt_m


def test_ctrl_c_in_offboard_holds_where_it_is_and_writes_the_summary(vehicle, tmp_path):
    _, ports = vehicle
    code, out, err, summary, watch = _fly_and_interrupt(ports, tmp_path, "--offboard")
    try:
        assert code == 1, out[-2000:] + err[-2000:]
        assert "Traceback" not in err
        assert "HOLD" in err, err
        # HOLD is PX4's AUTO.LOITER (custom main mode 4, sub mode 3), armed in the air; no
        # offboard-loss failsafe lands it where it is
        _stays(watch, PX4_MODES["HOLD"], 10.0, 3.0)
        s = json.loads(summary.read_text())
        assert s["completed"] is False and s["mode"] == "offboard"
        assert "interrupted" in s["reason"] and "HOLD" in s["reason"], s["reason"]
        assert s["cancelled"] is True and s["on_cancel"] == "hold"
    finally:
        watch.gcs.close()


def test_ctrl_c_with_on_cancel_rtl_returns(vehicle, tmp_path):
    _, ports = vehicle
    code, out, err, summary, watch = _fly_and_interrupt(ports, tmp_path, "--on-cancel", "rtl")
    try:
        assert code == 1, out[-2000:] + err[-2000:]
        assert "Traceback" not in err
        watch.until(lambda w: _mode(w.hb) == PX4_MODES["RTL"], 10.0, "RTL")
        assert watch.hb.base_mode & ARMED
        s = json.loads(summary.read_text())
        assert s["completed"] is False and s["mode"] == "mission"
        assert "interrupted" in s["reason"] and "RTL" in s["reason"], s["reason"]
        assert s["on_cancel"] == "rtl"
    finally:
        watch.gcs.close()
