"""`vehicle-sim sweep` as a user runs it: two local workers, a Dask cluster of two workers,
Ctrl-C and a resume. All give the same table."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

SPEC = """
[sweep]
name = "small"
seed = 11
samples = 12

[scenario]
flight = "line"
length_m = 30.0
sensing = "full"

[grid]
ramp = ["jump", "cos"]

[random]
seed = { integers = [0, 100000] }
"wind.steady_e_mps" = { uniform = [-1.0, 1.0] }
"""


def _sweep(*args: str, timeout_s: float = 240.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "sweep", *args],
                          capture_output=True, text=True, timeout=timeout_s)


def _table(out: Path) -> str:
    return json.dumps(pq.read_table(out / "results.parquet").to_pylist())


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("spec") / "small.toml"
    p.write_text(SPEC)
    return p


@pytest.fixture(scope="module")
def two_workers(spec_file, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("local2")
    r = _sweep(str(spec_file), "--out", str(out), "--workers", "2", "--json")
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["ran"] == 24 and summary["workers"] == 2 and summary["errors"] == 0
    return out


def test_one_worker_gives_the_same_table_as_two(spec_file, two_workers, tmp_path):
    r = _sweep(str(spec_file), "--out", str(tmp_path), "--workers", "1", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert "24 runs (0 done before, 24 now on 1 local worker(s)" in r.stdout
    assert _table(tmp_path) == _table(two_workers)
    csv = (two_workers / "results.csv").read_text().splitlines()
    assert len(csv) == 25 and csv[0].startswith('"run","ramp","seed","wind.steady_e_mps"')


def test_a_dask_cluster_of_two_workers_gives_the_same_table(spec_file, two_workers, tmp_path):
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        r = _sweep(str(spec_file), "--out", str(tmp_path), "--dask", cluster.scheduler_address,
                   "--json", "--no-plots")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["backend"] == "dask"
    assert _table(tmp_path) == _table(two_workers)


def test_ctrl_c_keeps_the_finished_runs_and_a_rerun_resumes(tmp_path):
    from vehicle_sim.sweep.runner import run_chunk
    from vehicle_sim.sweep.spec import load_spec

    spec_file = tmp_path / "longer.toml"
    spec_file.write_text(SPEC.replace("samples = 12", "samples = 60"))     # 120 runs
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "vehicle_sim.cli", "sweep", str(spec_file),
                             "--out", str(out), "--workers", "2", "--no-plots"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    runs = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if runs.exists() and runs.read_bytes().count(b"\n") >= 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    kept = runs.read_bytes().count(b"\n")
    assert proc.returncode == 130, stderr
    assert "sweep interrupted" in stdout and "run the same command again" in stdout
    assert 3 <= kept < 120
    assert not (out / "results.parquet").exists()
    r = _sweep(str(spec_file), "--out", str(out), "--json", "--no-plots")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["done_before"] == kept and s["ran"] == 120 - kept
    table = pq.read_table(out / "results.parquet").to_pylist()
    assert [row["run"] for row in table] == list(range(120))
    spec = load_spec(spec_file)
    for i in (0, kept - 1, kept, 119):             # before and after the interruption
        assert json.dumps(table[i], sort_keys=True) == \
            json.dumps(run_chunk(spec, [i])[0], sort_keys=True)


def test_bad_input_is_one_line_and_exit_2(spec_file, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[grid]\nramp = ["zigzag"]\n')
    r = _sweep(str(bad))
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "grid.ramp: 'zigzag' is not one of" in r.stderr
    r = _sweep(str(spec_file), "--workers", "0")
    assert r.returncode == 2 and "--workers: must be >= 1" in r.stderr
    r = _sweep(str(spec_file), "--dask", "tcp://127.0.0.1:1", "--out", str(tmp_path / "d"))
    assert r.returncode == 2 and "--dask: cannot reach the scheduler" in r.stderr


def test_tune_from_the_command_line_writes_a_param_file_and_says_by_how_much(tmp_path):
    spec = tmp_path / "t.toml"
    spec.write_text('[tune]\nname = "small"\ncontroller = "paper"\nsensing = "ideal"\n'
                    'flights = ["line_jump"]\nmax_evals = 6\n'
                    '[tune.gains]\nk_p_xy = [0.05, 0.6]\n')
    r = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "tune", str(spec), "--out",
                        str(tmp_path), "--workers", "1"],
                       capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    assert "% better than the defaults" in r.stdout and "TRJ_KP_XY = " in r.stdout
    assert (tmp_path / "small.params").exists() and (tmp_path / "small.json").exists()
    spec.write_text('[tune]\nflights = ["line_cos"]\n')
    r = subprocess.run([sys.executable, "-m", "vehicle_sim.cli", "tune", str(spec)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "tune.gains: give the gains to tune" in r.stderr
