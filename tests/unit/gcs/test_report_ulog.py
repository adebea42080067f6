"""`gcs report` on PX4's own log format (gcs.analysis.ulog_reader): real public ULog files
(tests/data/logs/README.md) read into the same series a .tlog gives, checked against pyulog's
own reading of the same topics."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pyulog import ULog

from flightplan.px4 import px4_mode_name
from gcs.analysis.flightlog import FlightLog
from gcs.analysis.metrics import summarize
from gcs.analysis.report import REPORT_PNGS
from gcs.cli import main as gcs_main
from vehicle_sim.ulog.topics import Topic
from vehicle_sim.ulog.writer import UlogWriter

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data" / "logs"
SITL_FLIGHT = DATA / "px4_sample_px4_events.ulg"            # PX4 v1.15 SITL: takeoff, RTL
HW_FLIGHT = DATA / "px4_sample_log_small.ulg"                # PX4 v1.11 CubeOrange: a hop
SITL_TRUTH = DATA / "px4_sample_logging_tagged_and_default_params.ulg"   # ground truth
ARMED = 2                                                    # vehicle_status.arming_state


def _topic(u: ULog, name: str) -> dict:
    return u.get_dataset(name).data


def _armed_intervals(u: ULog) -> list[tuple[float, float | None]]:
    st = _topic(u, "vehicle_status")
    t, armed = st["timestamp"] * 1e-6, st["arming_state"] == ARMED
    out, start = [], None
    for ti, a in zip(t, armed, strict=True):
        if a and start is None:
            start = float(ti)
        elif not a and start is not None:
            out.append((start, float(ti)))
            start = None
    return out + ([(start, None)] if start is not None else [])


@pytest.fixture(scope="module")
def sitl():
    return FlightLog.read(SITL_FLIGHT), ULog(str(SITL_FLIGHT))


def test_px4_sitl_flight_reads_as_a_tlog_would(sitl):
    log, u = sitl
    assert log.armed_intervals() == _armed_intervals(u)
    (a, b), = log.armed_intervals()
    assert b - a == pytest.approx(15.204, abs=1e-3)
    # positions: the estimate referred to home, as a tlog's LOCAL_POSITION_NED is
    lp, hp = _topic(u, "vehicle_local_position"), _topic(u, "home_position")
    k = np.flatnonzero(hp["timestamp"] * 1e-6 <= a)[-1]         # the home in force at arming
    assert log.home == pytest.approx((hp["lat"][k], hp["lon"][k], hp["alt"][k]))
    assert np.allclose(log.est_t_s, lp["timestamp"] * 1e-6)
    assert np.allclose(log.est_pos_ned[:, 2], lp["z"] - hp["z"][k], atol=1e-6)
    assert -log.est_pos_ned[:, 2].min() > 2.0            # it took off
    # S_d from trajectory_setpoint's position[3] (PX4 >= 1.14 layout)
    sp = _topic(u, "trajectory_setpoint")
    assert np.allclose(log.sd_pos_ned[:, 0], sp["position[0]"] - hp["x"][k], equal_nan=True)
    # modes as the HEARTBEAT names them: AUTO.TAKEOFF, then AUTO.LOITER and AUTO.RTL
    flown = {px4_mode_name(int(m)) for m, on in zip(log.mode, log.armed, strict=True) if on}
    assert {"AUTO.TAKEOFF", "AUTO.LOITER", "AUTO.RTL"} <= flown
    # landed -> ON_GROUND at the end; attitude from vehicle_attitude's quaternion
    assert log.landed_state[0] == log.landed_state[-1] == 1
    assert log.euler.shape == (_topic(u, "vehicle_attitude")["timestamp"].size, 3)
    assert np.all(np.abs(log.euler[:, :2]) < math.radians(30))
    # logged strings, their severity from '0'..'7'
    assert any("Takeoff detected" in s.text for s in log.texts)
    assert all(0 <= s.severity <= 7 for s in log.texts)
    assert not log.truncated and not log.ended_armed


def test_px4_sitl_flight_summary(sitl):
    log, _ = sitl
    s = summarize(log)
    assert s["duration_s"] == pytest.approx(15.204, abs=1e-3)
    assert s["truth"] == "estimate" and s["samples"] > 50
    assert 0.0 < s["tracking_error_m"]["rms"] < 0.5
    # mission_result says "finished" after the RTL, but there was no mission
    assert not s["completed"] and not s["ended_armed"]


def test_px4_hardware_log_with_the_older_layouts():
    """PX4 v1.11 on a CubeOrange: no trajectory_setpoint or home, an older vehicle_status."""
    log = FlightLog.read(HW_FLIGHT)
    u = ULog(str(HW_FLIGHT))
    assert log.armed_intervals() == _armed_intervals(u)
    assert log.sd_t_s.size == 0 and log.home is None
    assert [s.text for s in log.texts] == ["[commander] Takeoff detected",
                                           "[commander] Landing detected",
                                           "[commander] Disarmed by landing"]
    assert -log.est_pos_ned[:, 2].min() == pytest.approx(1.1831, abs=1e-4)


def test_px4_sitl_ground_truth_through_its_own_origin():
    """PX4 SITL's *_groundtruth topics: the truth's local frame has its own origin, referred
    to home through WGS84 (no GPS home yet: the estimator's origin stands in); the vehicle
    sits on the ground, so truth and estimate agree."""
    log = FlightLog.read(SITL_TRUTH)
    assert log.has_ground_truth and not log.armed.any()
    assert log.home == pytest.approx((47.3977419, 8.5455937, 488.0014), abs=1e-4)
    est = np.array([np.interp(log.true_t_s, log.est_t_s, log.est_pos_ned[:, k])
                    for k in range(3)]).T
    assert np.max(np.linalg.norm(log.true_pos_ned - est, axis=1)) < 0.5
    assert np.all(np.isfinite(log.true_yaw))


def test_gcs_report_on_a_ulog(tmp_path, capsys):
    assert gcs_main(["report", str(SITL_FLIGHT), "-o", str(tmp_path / "rep")]) == 0
    assert "duration 15.2 s" in capsys.readouterr().out
    for name in REPORT_PNGS:
        assert (tmp_path / "rep" / name).stat().st_size > 10_000
    assert "px4_sample_px4_events.ulg" in (tmp_path / "rep" / "summary.md").read_text()


def test_cut_and_broken_ulogs(tmp_path, capsys):
    """A ULog cut mid-message (the logger never closed it) is read to its last whole message;
    one whose definitions are garbage is a one-line error, never a traceback."""
    data = SITL_FLIGHT.read_bytes()
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(data[: len(data) * 2 // 3 + 5])
    log = FlightLog.read(cut)
    assert log.truncated and log.ended_armed and log.est_t_s.size > 100
    bad = tmp_path / "bad.ulg"
    bad.write_bytes(data[:16] + b"\x28\x00B" + b"\xff" * 40 + b"\x00" * 64)
    assert gcs_main(["report", str(bad), "-o", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.ulg: not a readable ULog file" in err[0], err
    # a well-formed ULog of other topics only: no flight in it
    other = tmp_path / "other.ulg"
    with open(other, "wb") as fh:
        w = UlogWriter(fh)
        w.header(0)
        w.format(Topic("cpuload", (("uint64", "timestamp", 0), ("float32", "load", 0))))
        w.subscribe("cpuload")
        w.data("cpuload", {"timestamp": 1000, "load": 0.5})
    assert gcs_main(["report", str(other), "-o", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "a PX4 ULog without a flight" in err[0], err
