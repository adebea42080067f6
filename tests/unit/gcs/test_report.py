"""Flight-log reading, flight figures and the report (gcs.analysis: flightlog, metrics, report).

The logs are synthetic tlogs written here with pymavlink: a mission flown with known errors.
The true position sits 0.5 m from S_d everywhere (0.5 m above it on the horizontal segments,
0.5 m to one side on the vertical ones, so it is also 0.5 m from the planned geometry), the
estimate 0.2 m below the truth, and on the geocentric circle the nose points 5 deg off the
centre.  The vehicle clock runs 2x the log's wall clock (``--speed 2``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as M  # noqa: E402

from flightplan.angles import wrap_angle
from flightplan.geodesy import ned_to_geodetic  # noqa: E402
from flightplan.px4 import px4_mode_name  # noqa: E402
from flightplan.trajectory import TrajectoryBuilder  # noqa: E402
from gcs.analysis.flightlog import FlightLog, interp, interp_angle  # noqa: E402
from gcs.analysis.metrics import PlannedPath, evaluate, summarize  # noqa: E402
from gcs.analysis.report import REPORT_PNGS, write_report  # noqa: E402

HOME = (53.1467, 8.1811, 10.0)
BOOT_S = 10.0            # vehicle time (s) at the start of the trajectory
SPEED = 2.0              # vehicle seconds per log second
LOG_T0 = 1.7e9           # Unix time (s) of vehicle time 0
RATE_HZ = 10.0
YAW_OFFSET_DEG = 5.0
CIRCLE_CENTRE = (40.0, 0.0)
MISSION_MODE = (4 << 16) | (4 << 24)
OFFBOARD_MODE = 6 << 16


def _trajectory():
    """Takeoff 10 m, 30 m north, geocentric circle (nose on the centre), 15 m west, land."""
    return (TrajectoryBuilder((0, 0, 0), v_cr_mps=5, ramp="cos", t_alter_s=2)
            .line_to((0, 0, -10))
            .line_to((30, 0, -10))
            .circle(CIRCLE_CENTRE, turns=1, dir=1, geocentric=True)
            .line_to((30, -15, -10))
            .line_to((30, -15, 0))
            .build())


# offset of the true position from S_d per segment (NED m): perpendicular to each segment
OFFSETS = {0: (0, 0.5, 0), 1: (0, 0, -0.5), 2: (0, 0, -0.5), 3: (0, 0, -0.5), 4: (0.5, 0, 0)}
EST_OFFSET = np.array([0.0, 0.0, 0.2])


def _euler_to_quat(roll: float, pitch: float, yaw: float) -> list[float]:
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return [cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy]


class TlogWriter:
    """Writes tlog records: 8-byte big-endian Unix microseconds + one MAVLink 2 frame."""

    def __init__(self, path: Path) -> None:
        self.f = open(path, "wb")  # closed by close()
        self.vehicle = M.MAVLink(None, srcSystem=1, srcComponent=1)
        self.gcs = M.MAVLink(None, srcSystem=255, srcComponent=190)

    def write(self, vt: float, msg, gcs: bool = False) -> None:
        """Record ``msg`` at vehicle time ``vt`` (s), sent by the vehicle or the GCS."""
        mav = self.gcs if gcs else self.vehicle
        buf = msg.pack(mav)
        mav.seq = (mav.seq + 1) % 256
        t_us = int(round((LOG_T0 + vt / SPEED) * 1e6))
        self.f.write(t_us.to_bytes(8, "big") + buf)

    def junk(self, data: bytes) -> None:
        self.f.write(data)

    def close(self) -> None:
        self.f.close()


def write_flight(path: Path, mode: str = "mission", ground_truth: bool = True,
                 junk: bool = False) -> dict:
    """Write a synthetic flight of ``_trajectory()``; returns what the test needs to know."""
    traj = _trajectory()
    T = traj.duration_s
    w = TlogWriter(path)
    v, g = w.vehicle, w.gcs
    items = [  # what the GCS uploads (the log keeps it; its content is not flown here)
        (M.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, 0), (0.0, 0.0, 10.0)),
        (M.MAV_CMD_NAV_WAYPOINT, (0, 0, 0, 0), (30.0, 0.0, 10.0)),
        (M.MAV_CMD_NAV_LOITER_TURNS, (1, 0, 10, 0), (40.0, 0.0, 10.0)),
        (M.MAV_CMD_NAV_WAYPOINT, (0, 0, 0, 0), (30.0, -15.0, 10.0)),
        (M.MAV_CMD_NAV_LAND, (0, 0, 0, 0), (30.0, -15.0, 0.0)),
    ]
    t_start = BOOT_S - 5.0
    n = int(round((T + 8.0) * RATE_HZ))
    hb_times, hb_armed = [], []
    last_seg = -1
    offboard = mode == "offboard"
    custom = OFFBOARD_MODE if offboard else MISSION_MODE
    for k in range(n + 1):
        vt = round(t_start + k / RATE_HZ, 3)
        t = vt - BOOT_S
        sd = traj.sample(np.array([min(max(t, 0.0), T)]))
        seg = int(sd.segment[0])
        p_d, v_d, a_d = sd.pos_ned[0], sd.vel_ned[0], sd.acc_ned[0]
        yaw_d = float(sd.yaw_rad[0])
        true = p_d + np.array(OFFSETS[seg])
        yaw = yaw_d + (math.radians(YAW_OFFSET_DEG) if seg == 2 else 0.0)
        yaw = float(wrap_angle(yaw))
        est = true + EST_OFFSET
        armed = -1.0 <= t < T + 1.0
        in_air = 0.0 <= t <= T
        tb = int(round(vt * 1000))
        roll, pitch = 0.1 * math.sin(0.5 * vt), 0.05 * math.cos(0.3 * vt)
        # vehicle streams
        w.write(vt, v.attitude_encode(tb, roll, pitch, yaw, 0, 0, 0))
        w.write(vt, v.local_position_ned_encode(tb, *est, *v_d))
        w.write(vt, v.position_target_local_ned_encode(tb, M.MAV_FRAME_LOCAL_NED, 0, *p_d,
                                                       *v_d, *a_d, yaw_d, 0.0))
        w.write(vt, v.attitude_target_encode(tb, 7, _euler_to_quat(roll + 0.01, pitch - 0.02,
                                                                   yaw), 0, 0, 0, 0.55))
        lat, lon, alt = ned_to_geodetic(*est, *HOME)
        w.write(vt, v.global_position_int_encode(tb, int(lat * 1e7), int(lon * 1e7),
                                                 int(alt * 1000), int(-est[2] * 1000),
                                                 0, 0, 0, 0))
        if ground_truth:
            lat, lon, alt = ned_to_geodetic(*true, *HOME)
            w.write(vt, v.hil_state_quaternion_encode(
                int(round(vt * 1e6)), _euler_to_quat(roll, pitch, yaw), 0, 0, 0,
                int(round(lat * 1e7)), int(round(lon * 1e7)), int(round(alt * 1000)),
                int(v_d[0] * 100), int(v_d[1] * 100), int(v_d[2] * 100), 0, 0, 0, 0, 0))
        state = M.MAV_LANDED_STATE_IN_AIR if in_air else M.MAV_LANDED_STATE_ON_GROUND
        w.write(vt, v.extended_sys_state_encode(0, state))
        if k % 10 == 0:
            base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (128 if armed else 0)
            w.write(vt, v.heartbeat_encode(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, base,
                                           custom, 4 if armed else 3))
            w.write(vt, g.heartbeat_encode(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0),
                    gcs=True)
            hb_times.append(vt)
            hb_armed.append(armed)
        if k % 20 == 0:
            w.write(vt, v.home_position_encode(int(HOME[0] * 1e7), int(HOME[1] * 1e7),
                                               int(HOME[2] * 1000), 0, 0, 0, [1, 0, 0, 0],
                                               0, 0, 0, int(vt * 1e6)))
        # ground station: the mission upload, a rejected second upload, commands
        if k == 5 and not offboard:
            w.write(vt, g.mission_count_encode(1, 1, len(items), 0), gcs=True)
            for seq, (cmd, prm, (x, y, z)) in enumerate(items):
                lat, lon, _ = ned_to_geodetic(x, y, 0.0, *HOME)
                w.write(vt, g.mission_item_int_encode(
                    1, 1, seq, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, cmd, 0, 1, *prm,
                    int(round(lat * 1e7)), int(round(lon * 1e7)), z, 0), gcs=True)
            w.write(vt, v.mission_ack_encode(255, 190, M.MAV_MISSION_ACCEPTED, 0))
        if k == 8 and not offboard:  # an upload that never completes keeps the first
            w.write(vt, g.mission_count_encode(1, 1, 3, 0), gcs=True)
            w.write(vt, g.mission_item_int_encode(1, 1, 0, 6, M.MAV_CMD_NAV_WAYPOINT, 0, 1,
                                                  0, 0, 0, 0, 0, 0, 5.0, 0), gcs=True)
        if k == 9 and junk:
            w.junk(b"\x00\x13garbage\xfe")
        if abs(t + 1.0) < 1e-9:
            w.write(vt, g.command_long_encode(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0,
                                              1, 0, 0, 0, 0, 0, 0), gcs=True)
            w.write(vt, v.statustext_encode(M.MAV_SEVERITY_INFO, b"Armed by external command"))
        if offboard and 0.0 <= t <= T:
            w.write(vt, g.set_position_target_local_ned_encode(
                tb, 1, 1, M.MAV_FRAME_LOCAL_NED, 0, *p_d, *v_d, *a_d, yaw_d, 0.0), gcs=True)
        if not offboard:
            active = 0.0 <= t <= T
            if seg != last_seg and active:
                if last_seg >= 0:
                    w.write(vt, v.mission_item_reached_encode(last_seg))
                last_seg = seg
                w.write(vt, v.mission_current_encode(seg, len(items), 3, 0))
            elif k % 10 == 0:
                st = 5 if t > T else (3 if active else 2)
                w.write(vt, v.mission_current_encode(max(last_seg, 0), len(items), st, 0))
            if abs(t - T) < 0.5 / RATE_HZ:
                w.write(vt, v.mission_item_reached_encode(len(items) - 1))
                w.write(vt, v.statustext_encode(M.MAV_SEVERITY_INFO, b"Mission finished"))
    w.close()
    armed_t = [t for t, a in zip(hb_times, hb_armed, strict=True) if a]
    disarm_t = [t for t, a in zip(hb_times, hb_armed, strict=True) if not a and t > armed_t[0]]
    return {"traj": traj, "duration_s": disarm_t[0] - armed_t[0], "items": items, "T": T}


def _plan(traj) -> PlannedPath:
    return PlannedPath.from_trajectory(traj, rate_hz=50.0,
                                       item_to_segment={i: i for i in range(5)})


@pytest.fixture(scope="module")
def mission_log(tmp_path_factory):
    path = tmp_path_factory.mktemp("gcs_report") / "mission.tlog"
    info = write_flight(path)
    return path, info


# ----------------------------------------------------------------------------------------
# flightlog
# ----------------------------------------------------------------------------------------
def test_read_streams_in_vehicle_clock(mission_log):
    path, info = mission_log
    log = FlightLog.read(path)
    assert not log.truncated and log.n_bad == 0
    assert log.home == pytest.approx(HOME, abs=1e-6)
    n = int(round((info["T"] + 8.0) * RATE_HZ)) + 1
    for arr in (log.est_t_s, log.true_t_s, log.sd_t_s, log.att_t_s, log.att_target_t_s):
        assert arr.size == n
    assert log.est_t_s[0] == pytest.approx(BOOT_S - 5.0)
    assert np.all(np.diff(log.true_t_s) > 0)
    # ground truth converted to NED relative to home, 0.2 m above the estimate
    np.testing.assert_allclose(log.est_pos_ned - log.true_pos_ned,
                               np.tile(EST_OFFSET, (n, 1)), atol=0.02)
    np.testing.assert_allclose(log.true_yaw, log.euler[:, 2], atol=1e-6)
    # ATTITUDE_TARGET quaternion back to phi_d, theta_d, psi_d
    np.testing.assert_allclose(log.att_target_euler[:, 0], log.euler[:, 0] + 0.01, atol=1e-5)
    np.testing.assert_allclose(log.att_target_euler[:, 1], log.euler[:, 1] - 0.02, atol=1e-5)
    assert np.allclose(log.thrust, 0.55)
    # events get the vehicle time although they carry none (clock 2x the log's)
    assert log.hb_t_s[0] == pytest.approx(BOOT_S - 5.0, abs=1e-6)
    assert np.allclose(np.diff(log.hb_t_s), 1.0)
    assert log.armed.any() and not log.armed[-1]
    assert {px4_mode_name(m) for m in log.mode} == {"AUTO.MISSION"}
    assert log.reached_seq.tolist() == [0, 1, 2, 3, 4]
    starts = info["traj"].start_times_s[1:] + BOOT_S
    np.testing.assert_allclose(log.reached_t_s[:4], starts, atol=0.051)
    assert set(log.mission_seq.tolist()) == {0, 1, 2, 3, 4}
    assert [x.text for x in log.texts] == ["Armed by external command", "Mission finished"]
    assert log.texts[0].t_s == pytest.approx(BOOT_S - 1.0)


def test_gcs_side_upload_and_commands(mission_log):
    path, info = mission_log
    log = FlightLog.read(path)
    items = log.uploaded_items
    assert [it.seq for it in items] == [0, 1, 2, 3, 4]   # the incomplete 2nd upload ignored
    assert [it.command for it in items] == [c for c, _, _ in info["items"]]
    assert items[2].param3 == 10.0 and items[4].alt_m == 0.0
    lat, lon, _ = ned_to_geodetic(40.0, 0.0, 0.0, *HOME)
    assert items[2].lat_deg == pytest.approx(lat, abs=2e-7)
    assert items[2].lon_deg == pytest.approx(lon, abs=2e-7)
    assert log.uploaded_t_s == pytest.approx(BOOT_S - 5.0 + 0.5)
    assert [c.command for c in log.gcs_commands] == [M.MAV_CMD_COMPONENT_ARM_DISARM]
    assert log.gcs_commands[0].t_s == pytest.approx(BOOT_S - 1.0)
    assert log.offboard_setpoints == []


def test_truncated_and_corrupt_logs_read_as_far_as_they_go(mission_log, tmp_path):
    path, _ = mission_log
    full = FlightLog.read(path)
    data = path.read_bytes()
    cut = tmp_path / "crash.tlog"
    cut.write_bytes(data[:-7])
    log = FlightLog.read(cut)
    assert log.truncated and not full.truncated
    assert log.n_records == full.n_records - 1
    assert log.est_t_s.size >= full.est_t_s.size - 1
    cut.write_bytes(data[:len(data) // 2 + 3])
    log = FlightLog.read(cut)
    assert log.truncated and 0 < log.n_records < full.n_records
    summary = summarize(log)               # a crash log still gives its figures
    assert summary["truncated"] and not summary["completed"]
    assert summary["tracking_error_m"]["mean"] == pytest.approx(0.5, abs=0.02)
    cut.write_bytes(data[:5])               # not even one timestamp
    log = FlightLog.read(cut)
    assert log.truncated and log.n_records == 0 and log.home is None
    s = summarize(log)
    assert s["tracking_error_m"] is None and s["duration_s"] is None
    junk = tmp_path / "junk.tlog"
    write_flight(junk, junk=True)
    log = FlightLog.read(junk)
    assert log.n_bad >= 1 and not log.truncated
    assert log.n_records == full.n_records


def test_interpolation_helpers():
    t = np.array([0.0, 1.0, 2.0, 5.0])
    y = np.array([0.0, 1.0, 2.0, 5.0])
    out = interp(t, y, np.array([-1.0, 0.5, 1.5, 3.0, 5.0, 6.0]), max_gap_s=1.0)
    assert np.isnan(out[[0, 3, 5]]).all()
    np.testing.assert_allclose(out[[1, 2, 4]], [0.5, 1.5, 5.0])
    a = interp_angle(np.array([0.0, 1.0]), np.radians([170.0, -170.0]), np.array([0.5]))
    assert abs(abs(math.degrees(a[0])) - 180.0) < 1e-9
    log = FlightLog()
    r = log.resample(10.0)
    assert r.t_s.size == 0


# ----------------------------------------------------------------------------------------
# metrics
# ----------------------------------------------------------------------------------------
def test_summary_figures_of_a_mission(mission_log):
    path, info = mission_log
    log = FlightLog.read(path)
    plan = _plan(info["traj"])
    assert plan.segment_types == ["line", "line", "geocentric_circle", "line", "line"]
    s = summarize(log, plan, mode="mission")
    json.dumps(s)                               # plain JSON
    assert s["completed"] is True and s["mode"] == "mission" and s["tlog"] == str(path)
    assert s["truth"] == "ground_truth"
    assert s["duration_s"] == pytest.approx(info["duration_s"])
    for key in ("mean", "rms", "max"):
        assert s["tracking_error_m"][key] == pytest.approx(0.5, abs=0.015)
        assert s["path_deviation_m"][key] == pytest.approx(0.5, abs=0.015)
    assert s["heading_error_deg"]["mean"] == pytest.approx(YAW_OFFSET_DEG, abs=0.1)
    assert s["heading_error_deg"]["max"] == pytest.approx(YAW_OFFSET_DEG, abs=0.1)
    assert s["estimation_error_m"]["rms"] == pytest.approx(0.2, abs=0.015)
    # the samples flown: armed and in the air, the trajectory's whole duration
    assert s["samples"] == pytest.approx(info["T"] * RATE_HZ, abs=2)
    segs = s["segments"]
    assert [g["index"] for g in segs] == [0, 1, 2, 3, 4]
    durations = np.diff(np.append(info["traj"].start_times_s, info["T"]))
    for g, dur in zip(segs, durations, strict=True):
        assert g["tracking_error_m"]["mean"] == pytest.approx(0.5, abs=0.015)
        assert g["path_deviation_m"]["max"] == pytest.approx(0.5, abs=0.015)
        assert g["estimation_error_m"]["rms"] == pytest.approx(0.2, abs=0.015)
        assert g["duration_s"] == pytest.approx(dur, abs=0.25)
        if g["type"] == "geocentric_circle":
            assert g["heading_error_deg"]["mean"] == pytest.approx(YAW_OFFSET_DEG, abs=0.1)
        else:
            assert g["heading_error_deg"] is None
    # the caller may override "completed"
    assert summarize(log, plan, completed=False)["completed"] is False


def test_summary_without_plan_or_ground_truth(tmp_path):
    path = tmp_path / "no_truth.tlog"
    write_flight(path, ground_truth=False)
    log = FlightLog.read(path)
    assert not log.has_ground_truth and log.true_pos_ned.shape == (0, 3)
    s = summarize(log)
    json.dumps(s)
    assert s["truth"] == "estimate"
    assert s["estimation_error_m"] is None
    assert s["path_deviation_m"] is None and s["heading_error_deg"] is None
    assert s["segments"] is None
    # the estimate is the truth now: it sits 0.5 m off S_d plus its 0.2 m down offset
    assert s["tracking_error_m"]["max"] > 0.5
    assert s["completed"] is True            # mission state COMPLETE, landed and disarmed


def test_offboard_segments_by_time(tmp_path):
    path = tmp_path / "offboard.tlog"
    info = write_flight(path, mode="offboard", ground_truth=False)
    log = FlightLog.read(path)
    assert len(log.offboard_setpoints) == int(math.floor(info["T"] * RATE_HZ + 1e-9)) + 1
    sp = log.offboard_setpoints[0]
    assert sp.t_s == pytest.approx(BOOT_S) and sp.t_log_s == pytest.approx(LOG_T0 + BOOT_S / 2)
    assert log.uploaded_items == [] and log.mission_seq.size == 0
    plan = _plan(info["traj"])
    ev = evaluate(log, plan, mode="offboard")
    assert ev.t0_s == pytest.approx(BOOT_S)
    s = summarize(log, plan, mode="offboard", evaluation=ev)
    assert s["mode"] == "offboard" and s["completed"] is True
    assert s["estimation_error_m"] is None
    assert s["heading_error_deg"]["mean"] == pytest.approx(YAW_OFFSET_DEG, abs=0.1)
    circle = s["segments"][2]
    assert circle["type"] == "geocentric_circle"
    dur = info["traj"].end_times_s[2] - info["traj"].start_times_s[2]
    assert circle["duration_s"] == pytest.approx(dur, abs=0.25)
    with pytest.raises(ValueError, match="mode"):
        summarize(log, plan, mode="manual")


def test_planned_path_validation():
    with pytest.raises(ValueError, match="segment"):
        PlannedPath(np.zeros(3), np.zeros((3, 3)), np.zeros(2), ["line"], np.zeros((3, 2)))
    with pytest.raises(ValueError, match="segment"):
        PlannedPath(np.zeros(1), np.zeros((1, 3)), [1], ["line"], np.zeros((1, 2)))


# ----------------------------------------------------------------------------------------
# report
# ----------------------------------------------------------------------------------------
def test_report_writes_every_png_and_summary_md(mission_log, tmp_path):
    path, info = mission_log
    log = FlightLog.read(path)
    plan = _plan(info["traj"])
    summary = summarize(log, plan)
    out = write_report(log, summary, tmp_path / "report", plan=plan)
    names = sorted(p.name for p in out)
    assert names == sorted([*REPORT_PNGS, "summary.md"])
    for p in out:
        assert p.exists() and p.stat().st_size > 1000
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (tmp_path / "report" / "summary.md").read_text()
    assert "| tracking error (m) |" in md and "geocentric_circle" in md
    assert "0.500" in md


def test_report_copes_with_missing_streams(tmp_path):
    path = tmp_path / "no_truth.tlog"
    write_flight(path, ground_truth=False)
    log = FlightLog.read(path)
    log.att_target_t_s = np.zeros(0)
    log.att_target_euler = np.zeros((0, 3))
    log.thrust = np.zeros(0)
    out = write_report(log, summarize(log), tmp_path / "r")
    assert len(out) == len(REPORT_PNGS) + 1
    empty = write_report(FlightLog(), summarize(FlightLog()), tmp_path / "empty")
    assert len(empty) == len(REPORT_PNGS) + 1
    assert "n/a" in (tmp_path / "empty" / "summary.md").read_text()


def _home_shift_log(path: Path, home_xyz: tuple[float, float, float]) -> None:
    """A vehicle at rest 2 m north of home, home at ``home_xyz`` in the vehicle's local
    frame: local positions are home + (2, 0, -5); the truth is 2 m north of home's lat/lon."""
    w = TlogWriter(path)
    v = w.vehicle
    home_lla = ned_to_geodetic(1.0, 1.0, 0.0, *HOME)   # home moved off the local origin
    rel = np.array([2.0, 0.0, -5.0])
    local = rel + np.array(home_xyz)
    lat, lon, alt = ned_to_geodetic(*rel, *home_lla)
    for k in range(20):
        vt = BOOT_S + k / RATE_HZ
        tb = int(round(vt * 1000))
        w.write(vt, v.home_position_encode(int(round(home_lla[0] * 1e7)),
                                           int(round(home_lla[1] * 1e7)),
                                           int(round(home_lla[2] * 1000)), *home_xyz,
                                           [1, 0, 0, 0], 0, 0, 0, int(vt * 1e6)))
        w.write(vt, v.local_position_ned_encode(tb, *local, 0, 0, 0))
        w.write(vt, v.position_target_local_ned_encode(tb, M.MAV_FRAME_LOCAL_NED, 0, *local,
                                                       0, 0, 0, 0, 0, 0, 0.0, 0.0))
        w.write(vt, v.hil_state_quaternion_encode(
            int(round(vt * 1e6)), [1, 0, 0, 0], 0, 0, 0, int(round(lat * 1e7)),
            int(round(lon * 1e7)), int(round(alt * 1000)), 0, 0, 0, 0, 0, 0, 0, 0))
    w.close()


def test_local_frame_positions_are_referred_to_home(tmp_path):
    """Home away from the local origin (re-set at arming, DO_SET_HOME): S_d and the estimate
    (local frame) and the truth (lat/lon against home) all come out relative to home."""
    path = tmp_path / "shift.tlog"
    _home_shift_log(path, (1.0, 1.0, 0.0))
    log = FlightLog.read(path)
    assert log.home_local_ned == pytest.approx((1.0, 1.0, 0.0))
    for pos in (log.sd_pos_ned, log.est_pos_ned, log.true_pos_ned):
        assert pos[-1] == pytest.approx([2.0, 0.0, -5.0], abs=0.02)
    # a given home (the one a plan was placed at) wins over the log's
    other = (ned_to_geodetic(0.0, 3.0, 0.0, *HOME), (0.0, 3.0, 0.0))
    log = FlightLog.read(path, home=other)
    assert log.home == pytest.approx(other[0]) and log.home_local_ned == (0.0, 3.0, 0.0)
    assert log.sd_pos_ned[-1] == pytest.approx([3.0, -2.0, -5.0], abs=0.02)
    assert log.true_pos_ned[-1] == pytest.approx([3.0, -2.0, -5.0], abs=0.02)


def test_uploaded_mission_frame_item_keeps_its_x_y_unscaled(tmp_path):
    """A MISSION-frame item's x/y are plain numbers (its param5/param6), as PX4 and the
    vehicle read them; the log read them divided by 1e7 before flightplan.wire."""
    path = tmp_path / "upload.tlog"
    w = TlogWriter(path)
    v, g = w.vehicle, w.gcs
    for k in range(5):
        w.write(0.1 * k, v.heartbeat_encode(2, 12, 1, MISSION_MODE, 3))
    w.write(0.5, g.mission_count_encode(1, 1, 2, 0), gcs=True)
    w.write(0.6, g.mission_item_int_encode(
        1, 1, 0, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_NAV_WAYPOINT, 0, 1,
        0, 0, 0, 0, 531467000, 81811000, 10.0, 0), gcs=True)
    w.write(0.7, g.mission_item_int_encode(
        1, 1, 1, M.MAV_FRAME_MISSION, M.MAV_CMD_DO_SET_ROI_NONE, 0, 1,
        0, 0, 0, 0, 3, 7, 0.0, 0), gcs=True)
    w.write(0.8, v.mission_ack_encode(255, 190, M.MAV_MISSION_ACCEPTED, 0))
    for k in range(5):
        w.write(1.0 + 0.1 * k, v.heartbeat_encode(2, 12, 1, MISSION_MODE, 3))
    w.close()
    items = FlightLog.read(path).uploaded_items
    assert [it.seq for it in items] == [0, 1]
    assert items[0].lat_deg == pytest.approx(53.1467) and items[0].lon_deg == pytest.approx(8.1811)
    assert (items[1].lat_deg, items[1].lon_deg) == (3.0, 7.0)
