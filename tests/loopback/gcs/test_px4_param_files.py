"""PX4 parameter files on vehicle-sim: a real QGroundControl dump of PX4 SITL's gz_x500 and
PX4's x500 SITL defaults assembled from PX4's sources (tests/data/px4_params/README.md) load
with `vehicle-sim --param-file` and `gcs param load`, the params vehicle-sim lacks listed in
one warning line and skipped, and the vehicle then flies the paper's 100 m line within
0.3 m (RMS of the true position against S_d)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from flightplan.param_file import read_param_file
from vehicle_sim.harness import vehicle_process
from vehicle_sim.params.table import PARAM_INDEX

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data" / "px4_params"
REAL_DUMP = DATA / "qgc_px4mocklink_gz_x500_v1.17.params"
ASSEMBLED = DATA / "px4_v1.16_gz_x500_defaults.params"
TRACKING_RMS_M = 0.3


def run(*args: str, timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def unknown_names(path: Path) -> list[str]:
    return [e.name for e in read_param_file(path) if e.name not in PARAM_INDEX]


def fly_line(url: str, tmp_path: Path, tag: str) -> dict:
    summary = tmp_path / f"{tag}.json"
    out = run("gcs.cli", "fly", "missions/line_100m.toml", "--connect", url,
              "--summary-json", str(summary))
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    s = json.loads(summary.read_text())
    assert s["completed"] is True
    print(f"[{tag}] tracking RMS {s['tracking_error_m']['rms']:.3f} m, estimation RMS "
          f"{s['estimation_error_m']['rms']:.3f} m")
    return s


def test_vehicle_sim_starts_with_a_px4_dump_naming_the_params_it_skips():
    out = run("vehicle_sim.cli", "--param-file", str(REAL_DUMP), "--duration", "1", "--quiet")
    assert out.returncode == 0, out.stderr
    warnings = [ln for ln in out.stderr.splitlines() if "skipped" in ln]
    assert len(warnings) == 1, out.stderr                      # one line for all of them
    skipped = unknown_names(REAL_DUMP)
    assert len(skipped) > 900                                  # of 1016: 46 are vehicle-sim's
    assert f"{len(skipped)} params this vehicle does not have" in warnings[0]
    assert warnings[0].endswith(" ".join(skipped))
    assert "Traceback" not in out.stderr


def test_px4_param_files_load_and_the_vehicle_flies_the_100_m_line(tmp_path):
    with vehicle_process("--param-file", str(REAL_DUMP), speed=20.0, seed=2) as (_, ports):
        url = f"udpin:127.0.0.1:{ports[0]}"
        got = run("gcs.cli", "param", "get", "MC_ROLL_P", "--connect", url)
        assert got.stdout.strip() == "MC_ROLL_P = 4", got.stdout + got.stderr  # the dump's
        s = fly_line(url, tmp_path, "dump")
        assert s["tracking_error_m"]["rms"] < TRACKING_RMS_M, s["tracking_error_m"]
        # the assembled v1.16 defaults through the ground station, as QGroundControl loads
        load = run("gcs.cli", "param", "load", str(ASSEMBLED), "--connect", url)
        assert load.returncode == 0, load.stdout + load.stderr
        skipped = unknown_names(ASSEMBLED)
        (warning,) = [ln for ln in load.stderr.splitlines() if "skipped" in ln]
        assert warning.endswith(" ".join(skipped)) and "CA_ROTOR0_PX" in skipped
        assert "MC_ROLL_P = 6.5" in load.stdout and "SYS_FAILURE_EN = 0" in load.stdout
        n = len(read_param_file(ASSEMBLED)) - len(skipped)
        assert f"{n} of {n} params the vehicle has set" in load.stdout, load.stdout
        s = fly_line(url, tmp_path, "assembled")
        assert s["tracking_error_m"]["rms"] < TRACKING_RMS_M, s["tracking_error_m"]
