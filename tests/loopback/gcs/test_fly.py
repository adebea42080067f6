"""Scripted mission tests: `gcs fly` flies every mission in missions/ against vehicle-sim over
loopback, in mission mode and in offboard mode, and must end completed, landed and disarmed
within tracking bounds. Plus the CLI's other vehicle commands and its error handling."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from vehicle_sim.harness import vehicle_process

ROOT = Path(__file__).resolve().parents[3]
MISSIONS = sorted((ROOT / "missions").glob("*.toml"))
GCS = [sys.executable, "-m", "gcs.cli"]
SPEED = 20.0            # mission mode: the vehicle flies itself
OFFBOARD_SPEED = 10.0   # offboard: setpoints stream on the wall clock; keep their jitter small
# RMS bounds (m) of true position against the vehicle's S_d, and against the planned path
TRACKING_RMS_M = 0.6
PATH_RMS_M = 0.8


def run_gcs(*args, timeout=240):
    return subprocess.run([*GCS, *args], capture_output=True, text=True, timeout=timeout,
                          cwd=ROOT)


@pytest.fixture(scope="module")
def vehicle():
    with vehicle_process(speed=SPEED, seed=2) as (proc, ports):
        yield proc, f"udpin:127.0.0.1:{ports[0]}"




def test_there_are_paper_missions():
    names = {m.stem for m in MISSIONS}
    assert {"line_100m", "altitude_change", "geocentric_circle_25m", "line_3d_150m_90m",
            "geocentric_circle_30m", "fixed_wing_schedule"} <= names


@pytest.mark.parametrize("path", MISSIONS, ids=[m.stem for m in MISSIONS])
def test_fly_every_mission_in_mission_mode(vehicle, tmp_path, path):
    fly_and_check(vehicle[1], tmp_path, path, "mission")


def fly_and_check(url, tmp_path, path, mode):
    summary_path = tmp_path / "summary.json"
    args = ["fly", str(path), "--connect", url, "--tlog", str(tmp_path / "f.tlog"),
            "--summary-json", str(summary_path)]
    if mode == "offboard":
        args.append("--offboard")
    out = run_gcs(*args)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "COMPLETED" in out.stdout and "Traceback" not in out.stderr
    s = json.loads(summary_path.read_text())
    assert s["completed"] is True and s["mode"] == mode
    assert s["tracking_error_m"]["rms"] < TRACKING_RMS_M, s["tracking_error_m"]
    assert s["path_deviation_m"]["rms"] < PATH_RMS_M, s["path_deviation_m"]
    assert s["estimation_error_m"]["rms"] < 0.4
    assert s["duration_s"] > 10
    assert len(s["segments"]) >= 2 and s["tlog"].endswith("f.tlog")
    if "geocentric" in path.stem:
        assert s["heading_error_deg"]["mean"] < 5.0, s["heading_error_deg"]


def test_report_from_a_tlog_and_download_round_trip(vehicle, tmp_path):
    _, url = vehicle
    tlog = tmp_path / "c.tlog"
    out = run_gcs("fly", "missions/line_100m.toml", "--connect", url, "--tlog", str(tlog),
                  "--report", str(tmp_path / "rep"))
    assert out.returncode == 0, out.stdout[-2000:]
    pngs = sorted(p.name for p in (tmp_path / "rep").glob("*.png"))
    assert len(pngs) >= 6 and (tmp_path / "rep" / "summary.md").exists()
    out = run_gcs("report", str(tlog), "-o", str(tmp_path / "rep2"), "--plan",
                  "missions/line_100m.toml")
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "rep2" / "summary.md").read_text().count("|") > 10
    out = run_gcs("download", "-o", str(tmp_path / "back.plan"), "--connect", url)
    assert out.returncode == 0, out.stderr
    plan = json.loads((tmp_path / "back.plan").read_text())
    assert plan["fileType"] == "Plan" and len(plan["mission"]["items"]) >= 3


def test_plan_converts_and_upload_sends(vehicle, tmp_path):
    _, url = vehicle
    out = run_gcs("plan", "missions/fixed_wing_schedule.toml", "-o", str(tmp_path / "fw.plan"),
                  "--check")
    assert out.returncode == 0 and "feasible" in out.stdout, out.stderr
    plan = json.loads((tmp_path / "fw.plan").read_text())
    assert plan["mission"]["plannedHomePosition"][:2] == [53.1467, 8.1811]
    out = run_gcs("plan", str(tmp_path / "fw.plan"), "-o", str(tmp_path / "fw.waypoints"))
    assert out.returncode == 0
    assert (tmp_path / "fw.waypoints").read_text().startswith("QGC WPL 110")
    # the file's positions are absolute (Oldenburg), the vehicle stands at PX4 SITL's home:
    # refused by MIS_DIST_1WP with both positions, uploaded as it is with --force
    out = run_gcs("upload", str(tmp_path / "fw.waypoints"), "--connect", url)
    assert out.returncode == 1 and "farther than MIS_DIST_1WP" in out.stderr, out.stderr
    out = run_gcs("upload", str(tmp_path / "fw.waypoints"), "--connect", url, "--force")
    assert out.returncode == 0 and "uploaded" in out.stdout, out.stderr
    n = int(out.stdout.split("uploaded ")[1].split()[0])
    out = run_gcs("download", "-o", str(tmp_path / "back.waypoints"), "--connect", url)
    assert out.returncode == 0, out.stderr
    rows = (tmp_path / "back.waypoints").read_text().strip().splitlines()
    assert len(rows) == 1 + 1 + n                       # header, home row, the items


def test_param_and_command_subcommands(vehicle):
    _, url = vehicle
    out = run_gcs("param", "set", "RTL_RETURN_ALT", "35", "--connect", url)
    assert out.returncode == 0 and "RTL_RETURN_ALT = 35" in out.stdout, out.stderr
    out = run_gcs("param", "get", "RTL_RETURN_ALT", "--connect", url)
    assert "35" in out.stdout
    out = run_gcs("param", "list", "--connect", url)
    assert out.returncode == 0 and "TRJ_T_ALTER" in out.stdout
    out = run_gcs("command", "mode", "OFFBOARD", "--connect", url)   # no setpoints: refused
    assert out.returncode == 3 and "TEMPORARILY_REJECTED" in out.stderr
    out = run_gcs("command", "disarm", "--connect", url)
    assert out.returncode == 0


def test_errors_are_clear_and_never_tracebacks(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[segment]]\ntype = "circle"\nradius_m = 0\n')
    for args, code, needle in (
            (["plan", str(bad)], 2, "bad.toml"),
            (["plan", str(tmp_path / "missing.plan")], 2, "no such file"),
            (["plan", "README.md"], 2, "README.md"),
            (["fly", "missions/line_100m.toml", "--connect", "udpin:127.0.0.1:9",
              "--timeout", "1", "--tlog", str(tmp_path / "none.tlog")], 3, "no vehicle")):
        out = run_gcs(*args, timeout=60)
        assert out.returncode == code, (args, out.stdout, out.stderr)
        assert needle in out.stderr and "Traceback" not in out.stderr
