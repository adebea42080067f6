"""Benchmark: ten vehicles flying missions at once at --speed 1, each keeping real time.

``vehicle-sim --count 10 --speed 1`` (ten processes, PX4 instance ports, 5 m apart) and one
``gcs fly missions/line_100m.toml --vehicles 1,...,10`` on one link. Real time is judged per
vehicle from the ground station's .tlog: the vehicle's clock (ATTITUDE.time_boot_ms) against
the log's receive times over the flight. Target: every vehicle >= 0.98 x real time, and
every flight completed.

Prints a table, writes the "fleet" section of benchmarks/RESULTS.md, exits 1 if a target is
missed.

    .venv/bin/python benchmarks/bench_fleet.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
from results_md import fmt, markdown_table, write_section  # noqa: E402

from vehicle_sim.harness import free_udp_port  # noqa: E402

COUNT = 10
REAL_TIME = 0.98


def clock_ratios(tlog: Path) -> dict[int, tuple[float, float]]:
    """Per sysid: (vehicle seconds / wall seconds, wall seconds) from first to last ATTITUDE."""
    from pymavlink import mavutil

    first: dict[int, tuple[float, float]] = {}
    last: dict[int, tuple[float, float]] = {}
    log = mavutil.mavlink_connection(str(tlog), dialect="common")
    while True:
        m = log.recv_match(type="ATTITUDE")
        if m is None:
            break
        sid = m.get_srcSystem()
        pt = (m.time_boot_ms / 1000.0, m._timestamp)
        first.setdefault(sid, pt)
        last[sid] = pt
    return {s: ((last[s][0] - first[s][0]) / max(1e-9, last[s][1] - first[s][1]),
                last[s][1] - first[s][1]) for s in last}


def main() -> int:
    port = free_udp_port()
    sysids = list(range(1, COUNT + 1))
    with tempfile.TemporaryDirectory() as tmp:
        tlog, summary = Path(tmp) / "fleet.tlog", Path(tmp) / "fleet.json"
        fleet = subprocess.Popen([sys.executable, "-m", "vehicle_sim.cli", "--count",
                                  str(COUNT), "--speed", "1", "--quiet", "--udp-out",
                                  f"127.0.0.1:{port}"])
        try:
            fly = subprocess.run([sys.executable, "-m", "gcs.cli", "fly",
                                  "missions/line_100m.toml", "--vehicles",
                                  ",".join(map(str, sysids)), "--connect",
                                  f"udpin:127.0.0.1:{port}", "--tlog", str(tlog),
                                  "--summary-json", str(summary), "--timeout", "60"],
                                 cwd=ROOT, capture_output=True, text=True, timeout=900)
        finally:
            fleet.terminate()
            fleet.wait(timeout=30)
        if not summary.exists():
            print(fly.stdout[-3000:], fly.stderr[-3000:])
            return 1
        doc = json.loads(summary.read_text())
        ratios = clock_ratios(tlog)
    rows, ok = [], doc["completed"]
    for v in doc["vehicles"]:
        ratio, wall = ratios.get(v["sysid"], (float("nan"), 0.0))
        good = v["completed"] and ratio >= REAL_TIME
        ok = ok and good
        rows.append((v["sysid"], "yes" if v["completed"] else f"no: {v['reason']}",
                     fmt(v["duration_s"]),
                     fmt(v["tracking_error_m"]["mean"]), fmt(ratio), fmt(wall),
                     "ok" if good else "MISSED"))
    worst = min(r for r, _ in ratios.values()) if ratios else float("nan")
    body = (f"Ten vehicles at once (`benchmarks/bench_fleet.py`): `vehicle-sim --count {COUNT} "
            "--speed 1` and one `gcs fly missions/line_100m.toml --vehicles 1,...,10` on one "
            f"link, on this {os.cpu_count()}-core machine. Real time per vehicle: its clock "
            "(ATTITUDE.time_boot_ms) over the ground station's receive times; slowest "
            f"{fmt(worst)} x (target >= {REAL_TIME:g} x, all flights completed: "
            f"{'ok' if ok else 'MISSED'}).\n\n"
            + markdown_table(("sysid", "completed", "flight (s)", "tracking error mean (m)",
                              "clock / wall", "over (wall s)", ""), rows))
    print(body)
    print(f"wrote {write_section('fleet', body)}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
