"""Param files between the tools: `vehicle-sim --param-file` at start, `gcs param load` and
`gcs param save` against a running vehicle, and bad files refused in one line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from flightplan.param_file import ParamEntry, read_param_file, write_param_file
from tests.unit.gcs.test_cli import one_line_error
from vehicle_sim.harness import vehicle_process

ROOT = Path(__file__).resolve().parents[3]


def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def test_a_param_file_at_start_then_loaded_and_saved_by_the_ground_station(tmp_path):
    start = write_param_file(tmp_path / "start.params",
                             [ParamEntry("TRJ_KP_XY", 0.25), ParamEntry("NAV_DLL_ACT", 3)])
    with vehicle_process("--param-file", str(start), speed=5.0, seed=2) as (_, ports):
        url = f"udpin:127.0.0.1:{ports[0]}"
        got = run("gcs.cli", "param", "get", "TRJ_KP_XY", "--connect", url)
        assert got.returncode == 0 and got.stdout.strip() == "TRJ_KP_XY = 0.25", got.stderr
        # gcs param show: the value with the vehicle's metadata; project params say so
        show = run("gcs.cli", "param", "show", "TRJ_KP_XY", "--connect", url)
        assert show.returncode == 0, show.stderr
        assert show.stdout.splitlines()[0] == "TRJ_KP_XY = 0.25"
        assert "REAL32, default 0.198, range [0, 10] rad/m" in show.stdout
        assert "not in PX4" in show.stdout
        show = run("gcs.cli", "param", "show", "MC_ROLLRATE_P", "--connect", url)
        assert "REAL32, default 0.15, range [0.01, 0.5]" in show.stdout, show.stdout
        assert "not in PX4" not in show.stdout
        mavproxy = tmp_path / "tuned.parm"
        mavproxy.write_text("TRJ_KV 0.2\nNAV_DLL_ACT 1\nNOT_A_PARAM 1\nTRJ_KP_XY 0.25\n"
                            "GF_ACTION 9\n")
        load = run("gcs.cli", "param", "load", str(mavproxy), "--connect", url)
        assert load.returncode == 1, load.stderr                  # one was refused
        assert "TRJ_KV = 0.2" in load.stdout and "NAV_DLL_ACT = 1" in load.stdout
        assert "GF_ACTION: not set" in load.stdout                # out of range: refused
        # a param the vehicle lacks is skipped with a warning (as QGroundControl), not refused
        assert "NOT_A_PARAM: not set" not in load.stdout
        assert "1 params the vehicle does not have, skipped: NOT_A_PARAM" in load.stderr
        assert "TRJ_KP_XY =" not in load.stdout                   # unchanged: not sent
        assert "3 of 4 params the vehicle has set" in load.stdout     # refused: GF_ACTION
        assert "(1 already had the value; 1 skipped)" in load.stdout
        saved = tmp_path / "saved.params"
        save = run("gcs.cli", "param", "save", str(saved), "--connect", url)
        assert save.returncode == 0, save.stderr
    values = {e.name: e.value for e in read_param_file(saved)}
    assert values["TRJ_KP_XY"] == 0.25 and values["NAV_DLL_ACT"] == 1
    assert abs(values["TRJ_KV"] - 0.2) < 1e-6 and len(values) > 50


def test_bad_param_files_are_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "bad.params"
    bad.write_text("1 1 TRJ_KP_XY fast 9\n")
    one_line_error(run("gcs.cli", "param", "load", str(bad), "--connect",
                       "udpin:127.0.0.1:1", "--timeout", "1"), 2,
                   "bad.params:1: value: must be a number (got 'fast')")
    out = run("vehicle_sim.cli", "--param-file", str(bad), "--duration", "1")
    one_line_error(out, 2, "bad.params:1: value: must be a number (got 'fast')")
    far = tmp_path / "far.params"
    far.write_text("TRJ_KP_XY 99\n")
    out = run("vehicle_sim.cli", "--param-file", str(far), "--duration", "1")
    one_line_error(out, 2, "--param-file")
    assert "TRJ_KP_XY" in out.stderr
