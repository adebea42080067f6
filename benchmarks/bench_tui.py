"""Benchmark: the terminal ground station's responsiveness with telemetry at full rate.

vehicle-sim runs at --speed 1 (its full telemetry rates) flying the 25 m geocentric circle,
which the TUI uploaded and started itself (``f``); the app runs headless (Textual's pilot,
80x24, the fly view redrawing at 10 Hz from the link's snapshots). Measured:

* key-press latency: a map zoom key (``+``/``-``) from the moment it is sent until its
  handler has run and the map is redrawn, median and 95th percentile (target < 100 ms);
* CPU: the app's process CPU time (UI, link reader, subscriptions) over the wall time of the
  measurement, in % of one core (target <= 30 %).

Prints a table, writes the "tui" section of benchmarks/RESULTS.md, exits 1 if a target is
missed.

    .venv/bin/python benchmarks/bench_tui.py
"""

from __future__ import annotations

import asyncio
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
from results_md import fmt, markdown_table, write_section  # noqa: E402

from gcs.tui.app import GcsApp  # noqa: E402
from gcs.tui.screens.dialogs import ConfirmScreen  # noqa: E402
from gcs.tui.screens.fly import FlyScreen  # noqa: E402
from gcs.tui.session import LiveSession  # noqa: E402
from vehicle_sim.harness import vehicle_process  # noqa: E402

MISSION = ROOT / "missions" / "geocentric_circle_25m.toml"
KEYS = 120
CPU_WINDOW_S = 20.0
LATENCY_MS = 100.0
CPU_PCT = 30.0


async def _until(pilot, cond, timeout_s: float) -> bool:
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        if cond():
            return True
        await pilot.pause(0.1)
    return cond()


async def measure(url: str, tlog: str) -> dict:
    session = LiveSession(url, None, tlog)
    app = GcsApp(session, str(MISSION))
    handled: list[float] = []
    original = FlyScreen.action_zoom

    def timed_zoom(self, factor: float) -> None:
        original(self, factor)
        handled.append(time.perf_counter())

    FlyScreen.action_zoom = timed_zoom
    try:
        async with app.run_test(size=(80, 24)) as pilot:
            assert await _until(pilot, lambda: session.link_status()[0] == "ok", 30), \
                "no vehicle"
            assert await _until(pilot, lambda: session.state.prearm_ok, 60), "not armable"
            await pilot.press("f1", "f")
            assert await _until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5)
            await pilot.press("y")
            assert await _until(pilot, lambda: session.state.armed
                                and session.state.mode == "MISSION", 60), app.messages
            await pilot.pause(3.0)
            rate0 = session.state.seq
            c0, w0 = time.process_time(), time.monotonic()
            await pilot.pause(CPU_WINDOW_S)
            c1, w1 = time.process_time(), time.monotonic()
            rate = (session.state.seq - rate0) / (w1 - w0)
            lat = []
            rnd = random.Random(1)
            for k in range(KEYS):
                n = len(handled)
                t0 = time.perf_counter()
                await pilot.press("plus" if k % 2 == 0 else "minus")
                while len(handled) == n:
                    await asyncio.sleep(0.001)
                lat.append((handled[-1] - t0) * 1000.0)
                await asyncio.sleep(rnd.uniform(0.05, 0.15))
            state = session.state
    finally:
        FlyScreen.action_zoom = original
    lat.sort()
    return {"keys": len(lat), "latency_median_ms": statistics.median(lat),
            "latency_p95_ms": lat[int(0.95 * (len(lat) - 1))], "latency_max_ms": lat[-1],
            "cpu_pct": 100.0 * (c1 - c0) / (w1 - w0), "window_s": w1 - w0,
            "snapshots_per_s": rate, "mode": state.mode, "alt_m": state.rel_alt_m}


def main() -> int:
    with vehicle_process(speed=1.0, seed=1) as (_, ports), \
            tempfile.TemporaryDirectory() as tmp:
        r = asyncio.run(measure(f"udpin:127.0.0.1:{ports[0]}", str(Path(tmp) / "b.tlog")))
    checks = [("key latency median", r["latency_median_ms"], f"< {LATENCY_MS:g} ms",
               r["latency_median_ms"] < LATENCY_MS),
              ("key latency p95", r["latency_p95_ms"], f"< {LATENCY_MS:g} ms",
               r["latency_p95_ms"] < LATENCY_MS),
              ("CPU of one core", r["cpu_pct"], f"<= {CPU_PCT:g} %", r["cpu_pct"] <= CPU_PCT)]
    rows = [(name, fmt(v), target, "ok" if ok else "MISSED") for name, v, target, ok in checks]
    body = ("Terminal ground station (`benchmarks/bench_tui.py`): vehicle-sim at --speed 1 "
            "flying the 25 m geocentric circle started from the TUI, the fly view at 80x24 "
            f"redrawn at 10 Hz; {r['snapshots_per_s']:.0f} state snapshots/s of telemetry, "
            f"{r['keys']} zoom key presses, CPU over {r['window_s']:.0f} s.\n\n"
            + markdown_table(("figure", "measured", "target", ""), rows)
            + f"\nKey latency max {fmt(r['latency_max_ms'])} ms.\n")
    print(body)
    print(f"wrote {write_section('tui', body)}")
    return 0 if all(ok for *_, ok in checks) else 1


if __name__ == "__main__":
    sys.exit(main())
