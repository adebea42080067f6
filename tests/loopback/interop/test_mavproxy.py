"""Third-party client test: MAVProxy 1.8.75 loads a QGC WPL 110 mission into `vehicle-sim` and
flies it, driven through its stdin like an operator would (no terminal: the interactive shell
reads a pipe; ``--daemon``/``--non-interactive`` would stop it reading stdin, and ``--cmd``
runs everything at start-up, before the upload has been acknowledged).

The vehicle runs at ``--speed 10`` with two links: MAVProxy is the master on the first, a
passive pymavlink listener (the harness ``Gcs``) watches the second and judges the flight:
MISSION_ITEM_REACHED for every item, then landed and disarmed at the last waypoint. Timeouts
count simulated seconds (GLOBAL_POSITION_INT.time_boot_ms); a wall-clock limit backs them up.

How MAVProxy names PX4 modes: pymavlink's ``px4_map`` (MANUAL, STABILIZED, ACRO, RATTITUDE,
ALTCTL, POSCTL, LOITER, MISSION, RTL, LAND, RTGS, FOLLOWME, OFFBOARD, TAKEOFF); the prompt shows
the mode (``LOITER>``, ``MISSION>``). But MAVProxy 1.8.75's ``mode MISSION`` cannot switch a PX4
vehicle: its mode module passes the px4_map *tuple* to ``mavutil.set_mode`` -> ``set_mode_px4``,
which only unpacks names, and ``command_long_send`` fails with "ERROR in command ['MISSION']:
required argument is not a float" without sending anything. So the test sends the same
COMMAND_LONG 176 MAVSDK sends, through MAVProxy's cmdlong module: ``long DO_SET_MODE 1 4 4``
(custom mode enabled, main AUTO, sub MISSION).
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pymap3d
import pytest

from vehicle_sim.harness import Gcs, mavutil, vehicle_process  # sets MAVLINK20 first

M = mavutil.mavlink
SPEED = 10.0
WPL = Path(__file__).resolve().parents[2] / "data" / "mavproxy_square.waypoints"
MAVPROXY = Path(sys.executable).parent / "mavproxy.py"
HOME = (53.1467, 8.1811, 10.0)          # the file's home (row 0); the vehicle starts there

pytestmark = pytest.mark.timeout(90)


def wall_limit(sim_s: float) -> float:
    return sim_s / SPEED * 3.0 + 5.0


class Output:
    """Collects a child's stdout lines (so its pipe never fills) and waits for patterns."""

    def __init__(self, stream) -> None:
        self.lines: list[str] = []
        self._cv = threading.Condition()
        self._t = threading.Thread(target=self._run, args=(stream,), daemon=True)
        self._t.start()

    def _run(self, stream) -> None:
        for line in stream:
            with self._cv:
                self.lines.append(line.rstrip())
                self._cv.notify_all()

    def expect(self, text: str, timeout_s: float, start: int = 0) -> int:
        """Index of the first line from ``start`` that contains ``text``."""
        deadline = time.monotonic() + timeout_s
        with self._cv:
            while True:
                for i in range(start, len(self.lines)):
                    if text in self.lines[i]:
                        return i
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"no {text!r} within {timeout_s:g} s; output:\n"
                                         + self.tail())
                self._cv.wait(left)

    def tail(self, n: int = 30) -> str:
        return "\n".join(self.lines[-n:])


class MavProxy:
    def __init__(self, port: int, cwd: Path) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, str(MAVPROXY), f"--master=udpin:127.0.0.1:{port}", "--no-state",
             "--default-modules=wp,arm,mode,cmdlong"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            bufsize=1, cwd=str(cwd), env={**os.environ, "MAVLINK20": "1"})
        self.out = Output(self.proc.stdout)

    def send(self, line: str) -> int:
        """Type one command; returns the output index from which to expect its answer."""
        mark = len(self.out.lines)
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        return mark

    def close(self) -> None:
        try:
            self.proc.stdin.close()          # EOF ends MAVProxy's input loop
        except OSError:
            pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def read_wpl(path: Path) -> list[list[str]]:
    rows = path.read_text().splitlines()
    assert rows[0] == "QGC WPL 110"
    return [r.split("\t") for r in rows[1:] if r.strip()]


class Watch:
    """The passive listener's view of the flight."""

    def __init__(self, gcs: Gcs) -> None:
        self.gcs = gcs
        self.t_s: float | None = None           # vehicle time (GLOBAL_POSITION_INT)
        self.reached: list[int] = []
        self.reached_at: list[tuple] = []      # (seq, t_s, relative altitude m)
        self.armed = False
        self.landed_state = 0
        self.mode = (0, 0)
        self.pos = None
        self.mission_total = None
        self.armable = False
        self.min_alt_after_climb: float | None = None
        self.max_alt = 0.0
        self.texts: list[str] = []

    def pump(self, until, sim_timeout_s: float, what: str) -> None:
        t0 = self.t_s
        wall_end = time.monotonic() + wall_limit(sim_timeout_s)
        while True:
            if until():
                took = (self.t_s - t0) if t0 is not None else 0.0
                assert took <= sim_timeout_s, f"{what}: took {took:.1f} s simulated"
                return
            if time.monotonic() > wall_end or (
                    t0 is not None and self.t_s is not None and self.t_s - t0 > sim_timeout_s):
                raise AssertionError(f"{what}: not within {sim_timeout_s:g} s simulated; "
                                     f"{self.summary()}")
            m = self.gcs.conn.recv_match(blocking=True, timeout=0.1)
            if m is None or m.get_srcSystem() != 1 or m.get_srcComponent() != 1:
                continue
            self._take(m)

    def _take(self, m) -> None:
        t = m.get_type()
        if t == "GLOBAL_POSITION_INT":
            self.t_s = m.time_boot_ms / 1000.0
            self.pos = m
            alt = m.relative_alt / 1000.0
            self.max_alt = max(self.max_alt, alt)
            if self.max_alt > 1.5 and self.armed:
                self.min_alt_after_climb = alt if self.min_alt_after_climb is None else min(
                    self.min_alt_after_climb, alt)
        elif t == "HEARTBEAT":
            self.armed = bool(m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
            self.mode = ((m.custom_mode >> 16) & 0xFF, (m.custom_mode >> 24) & 0xFF)
        elif t == "SYS_STATUS":
            self.armable = bool(m.onboard_control_sensors_health & M.MAV_SYS_STATUS_PREARM_CHECK)
        elif t == "EXTENDED_SYS_STATE":
            self.landed_state = m.landed_state
        elif t == "MISSION_ITEM_REACHED":
            if not self.reached or self.reached[-1] != m.seq:
                self.reached.append(m.seq)
                self.reached_at.append((m.seq, self.t_s, None if self.pos is None
                                        else self.pos.relative_alt / 1000.0))
        elif t == "MISSION_CURRENT":
            self.mission_total = getattr(m, "total", None)
        elif t == "STATUSTEXT":
            self.texts.append(m.text)

    def summary(self) -> str:
        p = self.pos
        where = "no position" if p is None else (
            f"at {p.lat / 1e7:.7f},{p.lon / 1e7:.7f} {p.relative_alt / 1000:.2f} m")
        return (f"t={self.t_s} s, reached (seq, t, alt) {self.reached_at}, armed {self.armed}, "
                f"mode {self.mode}, landed_state {self.landed_state}, {where}; "
                f"status texts: {self.texts[-10:]}")


def test_mavproxy_loads_qgc_wpl_and_flies_it(tmp_path):
    rows = read_wpl(WPL)
    n_items = len(rows)
    last = rows[-1]
    assert int(last[3]) == M.MAV_CMD_NAV_LAND
    assert (float(rows[0][8]), float(rows[0][9]), float(rows[0][10])) == HOME

    with vehicle_process("--home", ",".join(map(str, HOME)), speed=SPEED,
                         ports=2) as (proc, (port_mp, port_watch)):
        vlog = Output(proc.stdout)
        gcs = Gcs(port_watch)
        mp = MavProxy(port_mp, tmp_path)
        watch = Watch(gcs)
        try:
            mp.out.expect("Detected vehicle 1:1", 20.0)
            watch.pump(lambda: watch.t_s is not None, 10.0, "listener hears the vehicle")

            mark = mp.send(f"wp load {WPL}")
            mp.out.expect(f"Loaded {n_items} waypoints from", 5.0, mark)
            mp.out.expect("Got MISSION_ACK: TYPE_MISSION: ACCEPTED", 10.0, mark)
            watch.pump(lambda: watch.mission_total == n_items, 5.0,
                       f"MISSION_CURRENT.total == {n_items}")

            mark = mp.send("long DO_SET_MODE 1 4 4")
            mp.out.expect("Got COMMAND_ACK: DO_SET_MODE: ACCEPTED", 5.0, mark)
            watch.pump(lambda: watch.mode == (4, 4), 5.0, "HEARTBEAT shows AUTO.MISSION")

            watch.pump(lambda: watch.armable, 30.0, "SYS_STATUS pre-arm check healthy")
            mark = mp.send("arm throttle")
            mp.out.expect("Got COMMAND_ACK: COMPONENT_ARM_DISARM: ACCEPTED", 5.0, mark)
            watch.pump(lambda: watch.armed, 5.0, "armed")

            # four short legs and a landing from 12 m: about 60 s simulated
            watch.pump(lambda: n_items - 1 in watch.reached, 150.0,
                       f"MISSION_ITEM_REACHED {n_items - 1} (the land item)")
            watch.pump(lambda: not watch.armed
                       and watch.landed_state == M.MAV_LANDED_STATE_ON_GROUND,
                       30.0, "landed and disarmed")

            assert watch.reached == list(range(n_items)), (
                f"MISSION_ITEM_REACHED sequence {watch.reached}\n{watch.summary()}")
            assert any("Mission finished" in t for t in watch.texts), watch.summary()
            p = watch.pos
            n, e, _ = pymap3d.geodetic2ned(p.lat / 1e7, p.lon / 1e7, p.alt / 1000.0,
                                           float(last[8]), float(last[9]), HOME[2])
            assert (n * n + e * e) ** 0.5 <= 2.0, f"landed {n:.1f} N {e:.1f} E of the land item"
            assert abs(p.relative_alt / 1000.0) < 0.5, watch.summary()
            assert watch.max_alt >= 11.0, f"never reached the 12 m legs (max {watch.max_alt})"
            assert mp.proc.poll() is None, "MAVProxy exited\n" + mp.out.tail()
            mp.out.expect("DISARMED", 5.0)          # MAVProxy saw the disarm too
        except AssertionError as exc:
            raise AssertionError(f"{exc}\n--- MAVProxy:\n{mp.out.tail()}\n--- vehicle:\n"
                                 f"{vlog.tail()}") from None
        finally:
            mp.close()
            gcs.close()
        assert proc.poll() is None, "vehicle process died\n" + vlog.tail()
