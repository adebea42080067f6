"""Several vehicles: `vehicle-sim --count 2` (PX4's instance ports and sysids, placed apart)
and `gcs fly --vehicles` flying one plan on each at once over one link."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

from vehicle_sim.harness import free_udp_port, vehicle_process

ROOT = Path(__file__).resolve().parents[3]


@contextmanager
def fleet(count: int, speed: float = 10.0):
    """`vehicle-sim --count N` (default seed) with one ground-station port; (process, port)."""
    with vehicle_process("--count", str(count), speed=speed, seed=0) as (proc, ports):
        yield proc, ports[0]


def gcs(*args: str, timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "gcs.cli", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT)


def test_two_vehicles_fly_the_plan_at_once_each_from_its_own_home(tmp_path):
    with fleet(2) as (proc, port):
        out = gcs("fly", "missions/line_100m.toml", "--vehicles", "1,2", "--connect",
                  f"udpin:127.0.0.1:{port}", "--tlog", str(tmp_path / "two.tlog"),
                  "--summary-json", str(tmp_path / "two.json"), "--timeout", "30")
        assert out.returncode == 0, out.stdout + out.stderr
        doc = json.loads((tmp_path / "two.json").read_text())
        assert doc["completed"] and [v["sysid"] for v in doc["vehicles"]] == [1, 2]
        for v in doc["vehicles"]:
            assert v["completed"] and v["duration_s"] > 10.0
            assert v["tracking_error_m"]["mean"] < 1.0
        homes = [v["vehicle_home"] for v in doc["vehicles"]]
        dx = (homes[1][1] - homes[0][1]) * 111_320 * math.cos(math.radians(homes[0][0]))
        # 5 m apart to the east (homes as the vehicles measured them, to GPS noise)
        assert abs(dx - 5.0) < 0.5 and abs(homes[1][0] - homes[0][0]) < 1e-5
        assert "=== vehicle 1" in out.stdout and "=== vehicle 2" in out.stdout
        # flown at once: progress lines of both vehicles before either summary
        head = out.stdout.split("=== vehicle 1")[0]
        assert "vehicle 1 [mission]" in head and "vehicle 2 [mission]" in head
        # one vehicle alone by --sysid: its own log is summarised (was vehicle 1's)
        one = gcs("fly", "missions/line_100m.toml", "--sysid", "2", "--connect",
                  f"udpin:127.0.0.1:{port}", "--tlog", str(tmp_path / "one.tlog"),
                  "--summary-json", str(tmp_path / "one.json"))
        assert one.returncode == 0, one.stdout + one.stderr
        s = json.loads((tmp_path / "one.json").read_text())
        assert s["sysid"] == 2 and s["completed"] and s["duration_s"] > 10.0


def test_fleet_input_errors_are_one_line(tmp_path):
    for args, words in ((["missions/line_100m.toml", "missions/line_100m.toml"],
                         "several plans need --vehicles"),
                        (["missions/line_100m.toml", "--vehicles", "1,x"], "--vehicles: a "),
                        (["missions/line_100m.toml", "--vehicles", "1,1"], "distinct"),
                        (["missions/line_100m.toml"] * 2 + ["--vehicles", "1,2,3"],
                         "2 plans for 3 vehicles")):
        out = gcs("fly", *args, "--connect", f"udpin:127.0.0.1:{free_udp_port()}",
                  "--timeout", "1")
        assert out.returncode == 2 and words in out.stderr, out.stderr
        assert out.stderr.count("\n") == 1
    r = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "--count", "0"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "--count: must be in 1..100" in r.stderr
