"""vehicle-sim writes a PX4 ULog per flight (`--log-dir`): one mission flown with `gcs fly`
(which also records the .tlog), then the ULog read by pyulog and its `ulog_info`, its data
against the same flight's telemetry, and `gcs report` on it against the report from the tlog."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil  # noqa: E402
from pyulog import ULog  # noqa: E402

from flightplan.angles import quat_to_euler, wrap_angle  # noqa: E402
from flightplan.geodesy import geodetic_array_to_ned  # noqa: E402
from gcs.analysis.flightlog import FlightLog  # noqa: E402
from gcs.analysis.metrics import summarize  # noqa: E402
from gcs.cli import main as gcs_main  # noqa: E402
from gcs.cli.common import load_plan  # noqa: E402
from gcs.cli.report import planned_path  # noqa: E402
from vehicle_sim.harness import vehicle_process  # noqa: E402
from vehicle_sim.ulog.topics import TOPICS  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
MISSION = ROOT / "missions" / "line_100m.toml"
SPEED = 20.0


def _run(*args: str, timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    """(ULog path, tlog path, work dir) of one line_100m mission."""
    work = tmp_path_factory.mktemp("ulog_flight")
    with vehicle_process("--log-dir", str(work / "log"), speed=SPEED, seed=4) as (_, ports):
        out = _run("-m", "gcs.cli", "fly", str(MISSION), "--connect",
                   f"udpin:127.0.0.1:{ports[0]}", "--tlog", str(work / "f.tlog"))
        assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    files = sorted((work / "log").rglob("*.ulg"))
    assert len(files) == 1, files
    return files[0], work / "f.tlog", work


def _tlog_messages(path: Path, kind: str) -> list:
    m = mavutil.mavlink_connection(str(path))
    out = []
    while (msg := m.recv_match(type=kind)) is not None:
        if msg.get_srcSystem() == 1:
            out.append(msg)
    return out


def test_ulog_per_flight_read_by_pyulog_and_ulog_info(flight):
    ulg, _, work = flight
    assert ulg.parent.parent == work / "log"            # log/YYYY-MM-DD/HH_MM_SS.ulg
    u = ULog(str(ulg))
    assert not u.file_corruption
    assert {d.name for d in u.data_list} == {tp.name for tp in TOPICS}
    for tp in TOPICS:
        data = u.get_dataset(tp.name).data
        assert data["timestamp"].size > 0 and np.all(np.diff(data["timestamp"].astype(float)) > 0)
    st = u.get_dataset("vehicle_status").data
    assert st["arming_state"][0] == 2 and st["arming_state"][-1] == 1
    assert 3 in set(st["nav_state"])                  # NAVIGATION_STATE_AUTO_MISSION
    assert any("Mission" in m.message for m in u.logged_messages)
    assert len(u.initial_parameters) > 50
    info = subprocess.run([str(Path(sys.executable).parent / "ulog_info"), str(ulg)],
                          capture_output=True, text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    assert "vehicle_local_position" in info.stdout and "sys_name: vehicle-sim" in info.stdout


def _same_times(t_a_s: np.ndarray, t_b_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices into a and b of the samples both took at the same vehicle time (ms)."""
    _, ia, ib = np.intersect1d(np.round(t_a_s * 1e3).astype(np.int64),
                               np.round(t_b_s * 1e3).astype(np.int64), return_indices=True)
    return ia, ib


def test_ulog_data_match_the_telemetry(flight):
    """The ULog's topics against the same flight's MAVLink streams: the same values where both
    sampled the same simulation step (float32 apart), close in between; the vehicle flew the
    100 m line."""
    ulg, tlog, _ = flight
    u = ULog(str(ulg))
    att = u.get_dataset("vehicle_attitude").data
    e_u = quat_to_euler(np.column_stack([att[f"q[{k}]"] for k in range(4)]))
    am = _tlog_messages(tlog, "ATTITUDE")
    ia, ib = _same_times(att["timestamp"] * 1e-6, np.array([m.time_boot_ms * 1e-3 for m in am]))
    assert ia.size > 200                                  # both at 20 Hz on the same steps
    e_t = np.array([[am[i].roll, am[i].pitch, am[i].yaw] for i in ib])
    assert np.max(np.abs(wrap_angle(e_u[ia] - e_t))) < 1e-5
    lp = u.get_dataset("vehicle_local_position").data
    lpn = _tlog_messages(tlog, "LOCAL_POSITION_NED")
    t_u, t_t = lp["timestamp"] * 1e-6, np.array([m.time_boot_ms * 1e-3 for m in lpn])
    x_u = np.column_stack([lp[f] for f in "xyz"])
    x_t = np.array([[m.x, m.y, m.z] for m in lpn])
    ia, ib = _same_times(t_u, t_t)
    assert np.all(np.abs(x_u[ia] - x_t[ib]) < 1e-4)
    inside = (t_u > t_t[0]) & (t_u < t_t[-1])
    for k in range(3):                       # 10 Hz each, maybe half a period apart
        assert np.max(np.abs(np.interp(t_u[inside], t_t, x_t[:, k]) - x_u[inside, k])) < 0.1
    assert x_u[:, 0].max() > 95.0
    gt = u.get_dataset("vehicle_local_position_groundtruth").data
    hil = _tlog_messages(tlog, "HIL_STATE_QUATERNION")
    origin = (lp["ref_lat"][0], lp["ref_lon"][0], lp["ref_alt"][0])
    t_h, t_g = np.array([m.time_usec * 1e-6 for m in hil]), gt["timestamp"] * 1e-6
    ned_h = geodetic_array_to_ned(np.array([[m.lat * 1e-7, m.lon * 1e-7, m.alt * 1e-3]
                                            for m in hil]), *origin)
    x_g = np.column_stack([gt[f] for f in "xyz"])
    ia, ib = _same_times(t_g, t_h)
    assert np.all(np.abs(x_g[ia] - ned_h[ib]) < 0.02)     # HIL_STATE: 1e-7 deg, 1 mm
    inside = (t_g > t_h[0]) & (t_g < t_h[-1])
    for k in range(3):
        assert np.max(np.abs(np.interp(t_g[inside], t_h, ned_h[:, k]) - x_g[inside, k])) < 0.1


def test_gcs_report_on_the_ulog_matches_the_tlogs(flight, capsys):
    ulg, tlog, work = flight
    assert gcs_main(["report", str(ulg), "-o", str(work / "rep"), "--plan", str(MISSION)]) == 0
    assert "duration" in capsys.readouterr().out and (work / "rep" / "summary.md").exists()
    plan = planned_path(load_plan(str(MISSION)))
    s = {k: summarize(FlightLog.read(p), plan) for k, p in (("ulog", ulg), ("tlog", tlog))}
    assert s["ulog"]["truth"] == s["tlog"]["truth"] == "ground_truth"
    assert s["ulog"]["completed"] and s["tlog"]["completed"]
    assert abs(s["ulog"]["duration_s"] - s["tlog"]["duration_s"]) < 0.2
    for fig in ("tracking_error_m", "path_deviation_m"):
        for stat in ("mean", "rms", "max"):
            assert abs(s["ulog"][fig][stat] - s["tlog"][fig][stat]) < 0.03, (fig, stat, s)
    assert abs(s["ulog"]["estimation_error_m"]["rms"]
               - s["tlog"]["estimation_error_m"]["rms"]) < 0.03
    assert [g["type"] for g in s["ulog"]["segments"]] == \
        [g["type"] for g in s["tlog"]["segments"]]
