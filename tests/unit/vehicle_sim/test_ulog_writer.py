"""vehicle-sim's onboard ULog (vehicle_sim.ulog): the topic layouts against what PX4 itself
logged (a real PX4 SITL ULog, tests/data/logs/README.md), and whole files read back with pyulog
and with `gcs report`'s reader, fed from synthetic telemetry."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as M
from pyulog import ULog

from flightplan.px4 import PX4_MODES, px4_mode_name
from gcs.analysis.flightlog import FlightLog
from vehicle_sim.mavlink.telemetry import Telemetry
from vehicle_sim.params.store import ParamStore
from vehicle_sim.ulog import FlightLogger
from vehicle_sim.ulog.topics import TOPICS, topic

DATA = Path(__file__).resolve().parents[2] / "data" / "logs"
PX4_SITL_LOG = DATA / "px4_sample_px4_events.ulg"      # PX4 v1.15 SITL's own logger
ORIGIN = (47.397742, 8.545594, 488.0)
MODES = {"takeoff": PX4_MODES["TAKEOFF"], "mission": PX4_MODES["MISSION"],
         "hold": PX4_MODES["HOLD"]}
DT_S = 0.02                                            # one simulation block at --speed 1


@pytest.mark.parametrize("name", ["vehicle_attitude", "trajectory_setpoint", "vehicle_status",
                                  "vehicle_land_detected"])
def test_layout_is_what_px4_logs(name):
    """Where our msg definition has PX4 v1.15's fields, the format is byte for byte the one
    PX4's logger wrote: PX4's field order (by type size) and trailing padding."""
    u = ULog(str(PX4_SITL_LOG), parse_header_only=True)
    theirs = "".join(f"{t}[{n}] {f};" if n else f"{t} {f};"
                     for t, n, f in u.message_formats[name].fields)
    assert topic(name).format_text() == f"{name}:{theirs}"


def test_every_topic_is_8_byte_aligned_and_starts_with_its_timestamp():
    for tp in TOPICS:
        assert tp.fields[0] == ("uint64", "timestamp", 0)
        assert (tp.packer.size + tp.padding) % 8 == 0


def _telemetry(t_s: float, armed: bool, mode: str, alt_m: float) -> Telemetry:
    tel = Telemetry(time_s=t_s, armed=armed, mode=mode)
    tel.landed_state = M.MAV_LANDED_STATE_IN_AIR if alt_m > 0.1 else \
        M.MAV_LANDED_STATE_ON_GROUND
    tel.pos_ned_m = np.array([0.5 * t_s, 0.0, -alt_m])
    tel.vel_ned_mps = np.array([0.5, 0.0, 0.0])
    yaw = 0.1 * t_s
    tel.quaternion = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    tel.true_quaternion = tel.quaternion
    tel.euler_rad = np.array([0.0, 0.0, yaw])
    tel.lat_deg, tel.lon_deg, tel.alt_amsl_m = ORIGIN[0], ORIGIN[1], ORIGIN[2] + alt_m
    tel.true_lat_deg, tel.true_lon_deg, tel.true_alt_amsl_m = tel.lat_deg, tel.lon_deg, \
        tel.alt_amsl_m
    tel.true_vel_ned_mps = tel.vel_ned_mps
    tel.sd_pos_ned_m = tel.pos_ned_m + np.array([0.0, 0.0, -0.3])
    tel.sd_vel_ned_mps = tel.vel_ned_mps
    tel.thrust_sp = 0.5 if armed else 0.0
    tel.home_valid = True
    tel.home_lat_deg, tel.home_lon_deg, tel.home_alt_m = ORIGIN
    tel.estimator_ok = True
    tel.mission_total, tel.mission_seq = 3, 1 if t_s > 2.0 else 0
    return tel


def _fly(logger: FlightLogger, t0: float, t1: float, texts: dict[float, str],
         actions: dict | None = None) -> float:
    """Disarmed 0.5 s, armed from t0 to t1 (takeoff, then mission at 5 m), disarmed 0.5 s;
    ``texts`` STATUSTEXTs and ``actions`` calls at their times."""
    actions = dict(actions or {})
    t = t0 - 0.5
    while t < t1 + 0.5:
        armed = t0 <= t < t1
        alt = min(5.0, 2.0 * (t - t0)) if armed and t < t1 - 0.5 else 0.0
        mode = "takeoff" if t < t0 + 1.0 else "mission"
        logger.update(_telemetry(t, armed, mode, alt), np.array([0.5 * t, 0.0, -alt]))
        for at, text in list(texts.items()):
            if at <= t:
                logger.text(M.MAV_SEVERITY_WARNING, text)
                del texts[at]
        for at, fn in list(actions.items()):
            if at <= t:
                fn()
                del actions[at]
        t = round(t + DT_S, 6)
    return t


@pytest.fixture()
def two_flights(tmp_path):
    params = ParamStore(None)
    warnings: list[str] = []
    logger = FlightLogger(tmp_path / "log", ORIGIN, 7, MODES.__getitem__, params,
                          {"ver_sw": "test"}, warn=warnings.append)
    _fly(logger, 1.0, 5.0, {3.0: "Mission started at item 0"},
         {4.0: lambda: params.set("MPC_XY_CRUISE", 6.0)})      # in flight
    params.set("MPC_XY_CRUISE", 7.5)           # between flights: the next file's initial value
    _fly(logger, 10.0, 12.0, {})
    assert not logger.active and not warnings
    return logger, params


def test_one_file_per_flight_in_px4s_folder_layout(two_flights, tmp_path):
    logger, _ = two_flights
    assert len(logger.files) == 2
    for p in logger.files:
        rel = p.relative_to(tmp_path / "log").as_posix()
        assert re.fullmatch(r"\d{4}-\d\d-\d\d/\d\d_\d\d_\d\d(_\d+)?\.ulg", rel), rel
    assert logger.files[0] != logger.files[1]


def test_pyulog_reads_every_topic_and_field(two_flights):
    logger, params = two_flights
    u = ULog(str(logger.files[0]))
    assert not u.file_corruption
    by_name = {d.name: d for d in u.data_list}
    assert set(by_name) == {tp.name for tp in TOPICS}
    for tp in TOPICS:
        fields = set(by_name[tp.name].data)
        for _typ, name, n in tp.fields:
            names = [f"{name}[{i}]" for i in range(n)] if n else [name]
            assert set(names) <= fields, (tp.name, name)
    info = u.msg_info_dict
    assert info["sys_name"] == "vehicle-sim" and info["ver_sw"] == "test"
    assert info["time_ref_utc"] == 0
    assert len(u.initial_parameters) == params.count
    assert u.start_timestamp == pytest.approx(1.0e6, abs=DT_S * 1e6)
    (t_us, name, value), = u.changed_parameters                     # the change in flight
    assert name == "MPC_XY_CRUISE" and value == pytest.approx(6.0)
    assert t_us == pytest.approx(4.0e6, abs=0.06e6)
    # the second flight's file has the param set between the flights, and its PX4 default
    u2 = ULog(str(logger.files[1]))
    assert u2.initial_parameters["MPC_XY_CRUISE"] == pytest.approx(7.5)
    assert u2.has_default_parameters
    assert u2.get_default_parameters(0)["MPC_XY_CRUISE"] == pytest.approx(
        params.definition("MPC_XY_CRUISE").default)


def test_data_are_the_flight(two_flights):
    logger, _ = two_flights
    u = ULog(str(logger.files[0]))
    lp = u.get_dataset("vehicle_local_position").data
    t = lp["timestamp"] * 1e-6
    assert np.all(np.diff(t) == pytest.approx(0.1, abs=DT_S + 1e-6))      # 10 Hz
    assert np.allclose(lp["x"], 0.5 * t, atol=1e-5)
    assert lp["ref_lat"][0] == ORIGIN[0] and lp["xy_global"].all()
    att = u.get_dataset("vehicle_attitude").data
    assert np.allclose(att["q[3]"], np.sin(0.05 * att["timestamp"] * 1e-6), atol=1e-6)
    st = u.get_dataset("vehicle_status").data
    assert st["arming_state"][0] == 2 and st["arming_state"][-1] == 1     # closes on disarm
    assert st["system_id"][0] == 7
    names = {px4_mode_name(m) for m in (0x02040000, 0x04040000)}          # TAKEOFF, MISSION
    assert names == {"AUTO.TAKEOFF", "AUTO.MISSION"}
    assert set(st["nav_state"]) == {17, 3}                                # PX4's nav_states
    texts = [(m.log_level, m.message) for m in u.logged_messages]
    assert texts == [(ord("4"), "Mission started at item 0")]


def test_gcs_reads_the_file_back(two_flights):
    logger, _ = two_flights
    log = FlightLog.read(logger.files[0])
    (a, b), = log.armed_intervals()
    assert a == pytest.approx(1.0, abs=DT_S) and b == pytest.approx(5.0, abs=0.06)
    assert log.has_ground_truth
    assert np.allclose(log.true_pos_ned[:, 0], 0.5 * log.true_t_s, atol=1e-4)
    assert np.allclose(log.sd_pos_ned - log.est_pos_ned[np.searchsorted(
        log.est_t_s, log.sd_t_s)], [0, 0, -0.3], atol=0.06)
    assert [px4_mode_name(int(m)) for m in log.mode[:1]] == ["AUTO.TAKEOFF"]
    assert log.mission_total.max() == 3 and not log.truncated


def test_a_flight_cut_short_is_still_readable(tmp_path):
    """The process killed in flight: the file ends where the writer was (perhaps inside a
    message); pyulog and the report read what is there."""
    logger = FlightLogger(tmp_path, ORIGIN, 1, MODES.__getitem__)
    t = 0.0
    while t < 3.0:
        logger.update(_telemetry(t, True, "mission", min(5.0, t)), np.zeros(3))
        t = round(t + DT_S, 6)
    logger._out.flush()                      # what a killed process leaves (no close)
    data = logger.files[0].read_bytes()
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(data[:-7])
    log = FlightLog.read(cut)
    assert log.truncated and log.ended_armed and log.est_t_s[-1] > 2.5
    assert ULog(str(cut)).get_dataset("vehicle_local_position").data["x"].size > 20


def test_unwritable_log_dir_is_reported_not_fatal(tmp_path):
    blocker = tmp_path / "not_a_dir"
    blocker.write_text("x")
    warnings: list[str] = []
    logger = FlightLogger(blocker, ORIGIN, 1, MODES.__getitem__, warn=warnings.append)
    _fly(logger, 1.0, 2.0, {})
    assert logger.files == [] and len(warnings) == 1 and "not_a_dir" in warnings[0]


def test_a_value_no_field_holds_stops_that_flights_log_only(tmp_path):
    """mission_result.seq_total is uint16: a 70000-item mission cannot be logged; the vehicle
    must not fall over, and the next flight is logged again."""
    warnings: list[str] = []
    logger = FlightLogger(tmp_path, ORIGIN, 1, MODES.__getitem__, warn=warnings.append)
    tel = _telemetry(1.0, True, "mission", 2.0)
    tel.mission_total = 70000
    logger.update(tel, np.zeros(3))
    assert not logger.active and len(warnings) == 1
    for t in (1.02, 1.04):                               # the rest of that flight: quiet
        logger.update(_telemetry(t, True, "mission", 2.0), np.zeros(3))
    logger.update(_telemetry(1.06, False, "mission", 0.0), np.zeros(3))
    _fly(logger, 2.0, 3.0, {})
    assert len(logger.files) == 2 and len(warnings) == 1
    assert ULog(str(logger.files[1])).get_dataset("vehicle_status").data["arming_state"][0] == 2
