"""Parameter table: names and order, defaults against params.py, validation, persistence, and
PX4's wire encoding of INT32 in the float field."""

import json
import math
import os
import struct

import pytest

from flightplan.trajectory import RAMP_TYPES
from flightplan.wire import MAV_PARAM_TYPE, decode_bytes, decode_value, encode_bytes, encode_value
from vehicle_sim import persist
from vehicle_sim.params.store import ParamError, ParamStore
from vehicle_sim.params.table import INT32, NAV_KEYS, PARAM_DEFS, REAL32
from vehicle_sim.plant.params import (
    DEFAULT_ESTIMATOR,
    DEFAULT_GAINS,
    DEFAULT_SENSORS,
    ControllerGains,
)

INF = math.inf
# PX4 v1.16's metadata of every PX4 param the vehicle has: (type, default, min, max, unit);
# an infinite bound where PX4 gives none. Sources (PX4/PX4-Autopilot): navigator
# mission_params.c, rtl_params.c, navigator_params.c, geofence_params.c; mc_pos_control
# params; mc_att_control_params; mc_rate_control_params; ekf2 params; commander_params.c;
# src/lib/battery/module.yaml; systemlib system_params.c; mavlink_params.c. The multicopter
# defaults of ROMFS rc.mc_defaults (NAV_ACC_RAD 2, RTL_RETURN_ALT 30) and PX4 SITL's
# (BAT1_N_CELLS 4, COM_LOW_BAT_ACT 3) replace the metadata default where they set one;
# MPC_XY_CRUISE's minimum is 0.1 here, not 3 (the paper's Fig. 13 flies 2.4 m/s).
PX4 = {
    "MIS_TAKEOFF_ALT": (REAL32, 2.5, 0.0, INF, "m"),
    "RTL_RETURN_ALT": (REAL32, 30.0, 0.0, 150.0, "m"),
    "NAV_ACC_RAD": (REAL32, 2.0, 0.05, 200.0, "m"),
    "MIS_DIST_1WP": (REAL32, 10000.0, -1.0, 100000.0, "m"),
    "MPC_XY_CRUISE": (REAL32, 5.0, 0.1, 20.0, "m/s"),
    "MPC_Z_V_AUTO_UP": (REAL32, 3.0, 0.5, 8.0, "m/s"),
    "MPC_Z_V_AUTO_DN": (REAL32, 1.5, 0.5, 4.0, "m/s"),
    "MPC_LAND_SPEED": (REAL32, 0.7, 0.6, INF, "m/s"),
    "MPC_TILTMAX_AIR": (REAL32, 45.0, 20.0, 89.0, "deg"),
    "MC_ROLL_P": (REAL32, 6.5, 0.0, 12.0, "1/s"),
    "MC_PITCH_P": (REAL32, 6.5, 0.0, 12.0, "1/s"),
    "MC_YAW_P": (REAL32, 2.8, 0.0, 5.0, "1/s"),
    "MC_ROLLRATE_P": (REAL32, 0.15, 0.01, 0.5, ""),
    "MC_ROLLRATE_I": (REAL32, 0.2, 0.0, INF, ""),
    "MC_ROLLRATE_D": (REAL32, 0.003, 0.0, 0.01, ""),
    "MC_ROLLRATE_K": (REAL32, 1.0, 0.01, 5.0, ""),
    "MC_PITCHRATE_P": (REAL32, 0.15, 0.01, 0.6, ""),
    "MC_PITCHRATE_I": (REAL32, 0.2, 0.0, INF, ""),
    "MC_PITCHRATE_D": (REAL32, 0.003, 0.0, INF, ""),
    "MC_PITCHRATE_K": (REAL32, 1.0, 0.01, 5.0, ""),
    "MC_YAWRATE_P": (REAL32, 0.2, 0.0, 0.6, ""),
    "MC_YAWRATE_I": (REAL32, 0.1, 0.0, INF, ""),
    "MC_YAWRATE_K": (REAL32, 1.0, 0.01, 5.0, ""),
    "MC_ROLLRATE_MAX": (REAL32, 220.0, 0.0, 1800.0, "deg/s"),
    "MC_PITCHRATE_MAX": (REAL32, 220.0, 0.0, 1800.0, "deg/s"),
    "MC_YAWRATE_MAX": (REAL32, 200.0, 0.0, 1800.0, "deg/s"),
    "EKF2_GPS_P_NOISE": (REAL32, 0.5, 0.01, 10.0, "m"),
    "EKF2_GPS_P_GATE": (REAL32, 5.0, 1.0, INF, "SD"),
    "EKF2_GPS_V_GATE": (REAL32, 5.0, 1.0, INF, "SD"),
    "EKF2_NOAID_TOUT": (INT32, 5_000_000, 500_000, 10_000_000, "us"),
    "COM_OF_LOSS_T": (REAL32, 1.0, 0.0, 60.0, "s"),
    "COM_OBL_RC_ACT": (INT32, 0, 0, 7, ""),
    "COM_POS_FS_EPH": (REAL32, 5.0, -1.0, 400.0, "m"),
    "SYS_FAILURE_EN": (INT32, 0, 0, 1, ""),
    "COM_DISARM_LAND": (REAL32, 2.0, -INF, INF, "s"),
    "COM_DISARM_PRFLT": (REAL32, 10.0, -INF, INF, "s"),
    "COM_LOW_BAT_ACT": (INT32, 3, 0, 3, ""),
    "BAT_LOW_THR": (REAL32, 0.15, 0.12, 0.5, ""),
    "BAT_CRIT_THR": (REAL32, 0.07, 0.05, 0.5, ""),
    "BAT_EMERGEN_THR": (REAL32, 0.05, 0.03, 0.5, ""),
    "GF_ACTION": (INT32, 2, 0, 5, ""),
    "GF_MAX_HOR_DIST": (REAL32, 0.0, 0.0, 10000.0, "m"),
    "GF_MAX_VER_DIST": (REAL32, 0.0, 0.0, 10000.0, "m"),
    "COM_DL_LOSS_T": (INT32, 10, 5, 300, "s"),
    "NAV_DLL_ACT": (INT32, 0, 0, 6, ""),
    "BAT1_N_CELLS": (INT32, 4, 1, 16, ""),
    "MAV_SYS_ID": (INT32, 1, 1, 250, ""),
    # orbit (flight_task_orbit_params.c, mc_pos_control) and manual control (mc_pos_control,
    # manual_control, commander_params.c; COM_RC_IN_MODE 1 as PX4 SITL's rcS)
    "MC_ORBIT_RAD_MAX": (REAL32, 1000.0, 1.0, 10000.0, "m"),
    "MC_ORBIT_YAW_MOD": (INT32, 0, 0, 4, ""),
    "MPC_XY_VEL_MAX": (REAL32, 12.0, 0.0, 20.0, "m/s"),
    "MPC_VEL_MANUAL": (REAL32, 10.0, 3.0, 20.0, "m/s"),
    "MPC_ACC_HOR": (REAL32, 3.0, 2.0, 15.0, "m/s^2"),
    "MPC_JERK_MAX": (REAL32, 8.0, 0.5, 500.0, "m/s^3"),
    "MPC_Z_VEL_MAX_UP": (REAL32, 3.0, 0.5, 8.0, "m/s"),
    "MPC_Z_VEL_MAX_DN": (REAL32, 1.5, 0.5, 4.0, "m/s"),
    "MPC_ACC_UP_MAX": (REAL32, 4.0, 2.0, 15.0, "m/s^2"),
    "MPC_ACC_DOWN_MAX": (REAL32, 3.0, 2.0, 15.0, "m/s^2"),
    "MPC_MAN_Y_MAX": (REAL32, 150.0, 0.0, 400.0, "deg/s"),
    "MPC_MAN_TILT_MAX": (REAL32, 35.0, 1.0, 70.0, "deg"),
    "MAN_DEADZONE": (REAL32, 0.1, 0.0, 1.0, ""),
    "COM_RC_LOSS_T": (REAL32, 0.5, 0.0, 35.0, "s"),
    "COM_RC_IN_MODE": (INT32, 1, 0, 4, ""),
    "NAV_RCL_ACT": (INT32, 2, 1, 6, ""),
    "COM_RCL_EXCEPT": (INT32, 0, 0, 31, ""),
}
#: params of the project's own that once had PX4-looking names
RENAMED = {"EKF2_DELAY_COMP": "QT_DELAY_COMP", "SIM_GPS_JUMP": "QT_GPS_JUMP",
           "COM_OBL_LAND_T": "QT_OBL_LAND_T", "SYS_FAIL_BAT_LVL": "QT_FAIL_BAT_LVL",
           "EKF2_GPS_DELAY": "QT_GPS_DELAY", "EKF2_ACC_NOISE": "QT_KF_ACC_PSD",
           "EKF2_GPS_V_NOISE": "QT_GPS_V_NOISE", "EKF2_BARO_NOISE": "QT_BARO_NOISE",
           "BAT1_CAPACITY": "QT_BAT_CAPACITY", "BAT1_R_INTERNAL": "QT_BAT_R_PACK"}

REQUIRED = [*PX4, *RENAMED.values(), *"""TRJ_THR_MIN TRJ_THR_MAX TRJ_RAMP TRJ_T_ALTER
TRJ_CTRL_MODE TRJ_KP_XY TRJ_KP_Z TRJ_KIH TRJ_KIL TRJ_KIH_Z TRJ_KIL_Z TRJ_I_XY_LIM
TRJ_I_Z_LIM TRJ_KV TRJ_KA TRJ_KV_Z TRJ_KA_Z TRJ_EZ_ERR TRJ_FF_KP_XY TRJ_FF_KV_XY
TRJ_FF_KI_XY TRJ_FF_KP_Z TRJ_FF_KV_Z TRJ_FF_KI_Z TRJ_FF_I_LIM""".split()]

EXPECTED_DEFAULTS = {
    **{n: m[1] for n, m in PX4.items()},
    "TRJ_RAMP": RAMP_TYPES.index("cos"), "TRJ_T_ALTER": 3.0, "TRJ_CTRL_MODE": 1,
    "QT_GPS_DELAY": 500.0, "QT_DELAY_COMP": 1, "QT_OBL_LAND_T": 0.0,
    "QT_BAT_CAPACITY": 5000.0,
}


def f32(x: float) -> float:
    return struct.unpack("<f", struct.pack("<f", x))[0]


# --- the table ---------------------------------------------------------------------------
def test_names_fit_mavlink_and_are_sorted_and_unique():
    names = [d.name for d in PARAM_DEFS]
    assert all(0 < len(n) <= 16 for n in names)
    assert names == sorted(names)
    assert len(set(names)) == len(names)
    store = ParamStore(None)
    assert store.names() == names and store.count == len(names)
    for i, n in enumerate(names):
        assert store.index_of(n) == i and store.def_at(i).name == n


def test_required_parameters_present_with_types():
    names = set(ParamStore(None).names())
    assert set(REQUIRED) <= names
    assert "SIM_SPEED" not in names
    ints = {"TRJ_RAMP", "TRJ_CTRL_MODE", "QT_DELAY_COMP", "COM_LOW_BAT_ACT", "GF_ACTION",
            "NAV_DLL_ACT", "COM_DL_LOSS_T", "COM_OBL_RC_ACT", "BAT1_N_CELLS", "MAV_SYS_ID",
            "EKF2_NOAID_TOUT", "SYS_FAILURE_EN", "QT_FAIL_BAT_LVL", "MC_ORBIT_YAW_MOD",
            "QT_CMDINT_STRICT",
            "NAV_RCL_ACT", "COM_RC_IN_MODE", "COM_RCL_EXCEPT"}
    for d in PARAM_DEFS:
        if d.name in REQUIRED:
            assert d.type == (INT32 if d.name in ints else REAL32), d.name
        assert d.min <= d.default <= d.max
        assert d.description and d.mav_type in (6, 9)


@pytest.mark.parametrize("name", sorted(PX4))
def test_a_px4_param_has_px4s_type_default_range_and_unit(name):
    """A PX4 name carries PX4's meaning: a PX4 parameter file means here what it means on
    PX4 (MC_ROLLRATE_P was 30 here, PX4's is 0.15)."""
    d = ParamStore(None).definition(name)
    assert (d.type, d.default, d.min, d.max, d.unit) == PX4[name]
    assert not d.project and "not in PX4" not in d.description


def test_project_params_say_so_and_none_keeps_a_px4_looking_name():
    """TRJ_/QT_ params are the project's and say "not in PX4" (in the metadata the vehicle
    serves too); every other name is PX4's, and the old PX4-looking names are gone."""
    names = set(ParamStore(None).names())
    for d in PARAM_DEFS:
        assert d.project == d.name.startswith(("TRJ_", "QT_")), d.name
        assert ("not in PX4" in d.description) == d.project, d.name
    assert not names & set(RENAMED)
    assert len(max(names, key=len)) <= 16


def test_defaults():
    store = ParamStore(None)
    for name, value in EXPECTED_DEFAULTS.items():
        assert store.get(name) == value, name
        assert type(store.get(name)) is (int if store.definition(name).type == INT32 else float)


def test_fresh_store_reproduces_params_py_defaults():
    store = ParamStore(None)
    assert store.controller_gains() == DEFAULT_GAINS
    assert store.estimator_params() == DEFAULT_ESTIMATOR
    assert store.sensor_params() == DEFAULT_SENSORS
    assert store.controller_mode() == "feedforward"
    assert store.ramp() == "cos"
    assert store.nav_settings() == {
        "v_cr_mps": 5.0, "climb_rate_mps": 3.0, "sink_rate_mps": 1.5, "land_speed_mps": 0.7,
        "ramp": "cos", "t_alter_s": 3.0, "takeoff_alt_m": 2.5, "rtl_return_alt_m": 30.0,
        "acceptance_radius_m": 2.0,
    }
    assert set(store.nav_settings()) == set(NAV_KEYS)


def test_every_controller_gain_has_exactly_one_parameter():
    targets = [d.target.split(".", 1)[1] for d in PARAM_DEFS
               if d.target.startswith("ControllerGains.")]
    assert sorted(targets) == sorted(ControllerGains._fields)


def test_unit_conversions_into_the_simulator():
    store = ParamStore(None)
    store.set("MPC_TILTMAX_AIR", 45)
    store.set("MC_ROLLRATE_MAX", 180.0)
    store.set("MC_PITCHRATE_MAX", 120.0)
    store.set("MC_YAWRATE_MAX", 90.0)
    store.set("TRJ_KP_XY", 0.2)
    store.set("QT_GPS_DELAY", 200)
    store.set("EKF2_GPS_P_NOISE", 1.0)
    store.set("QT_DELAY_COMP", 0)
    store.set("TRJ_CTRL_MODE", 0)
    store.set("TRJ_RAMP", RAMP_TYPES.index("jerk"))
    store.set("MPC_XY_CRUISE", 3.0)
    g = store.controller_gains()
    assert g.alpha_max_rad == pytest.approx(math.radians(45))
    assert g.rate_max_radps == pytest.approx(math.pi)
    assert g.pitch_rate_max_radps == pytest.approx(math.pi * 2 / 3)
    assert g.yaw_rate_max_radps == pytest.approx(math.pi / 2)
    assert g.k_p_xy == 0.2
    assert store.sensor_params().gps_latency_s == pytest.approx(0.2)
    est = store.estimator_params()
    assert est.gps_pos_sigma_m == 1.0 and est.delay_compensation == 0.0
    assert store.controller_mode() == "paper"
    assert store.ramp() == "jerk" and store.nav_settings()["ramp"] == "jerk"
    assert store.nav_settings()["v_cr_mps"] == 3.0
    assert all(isinstance(v, float) for v in g)


def test_base_supplies_unmapped_fields():
    store = ParamStore(None)
    base = DEFAULT_SENSORS._replace(gyro_noise_radps=0.01, gps_latency_s=2.0)
    out = store.sensor_params(base)
    assert out.gyro_noise_radps == 0.01 and out.gps_latency_s == 0.5
    est = store.estimator_params(DEFAULT_ESTIMATOR._replace(att_k_acc=0.7))
    assert est.att_k_acc == 0.7


# --- validation --------------------------------------------------------------------------
@pytest.mark.parametrize("name,value,words", [
    ("NO_SUCH_PARAM", 1.0, "unknown"),
    ("MPC_XY_CRUISE", math.nan, "finite"),
    ("MPC_XY_CRUISE", math.inf, "finite"),
    ("MPC_XY_CRUISE", 0.0, "outside"),
    ("MPC_XY_CRUISE", 1e6, "outside"),
    ("MPC_TILTMAX_AIR", 90.0, "outside"),
    ("TRJ_RAMP", len(RAMP_TYPES), "outside"),
    ("TRJ_RAMP", -1, "outside"),
    ("MAV_SYS_ID", 2.5, "integer"),
    ("MAV_SYS_ID", math.nan, "finite"),
    ("MAV_SYS_ID", "3", "number"),
    ("MAV_SYS_ID", None, "number"),
    ("QT_DELAY_COMP", True, "number"),
])
def test_set_rejects_bad_values_naming_the_parameter(name, value, words):
    store = ParamStore(None)
    before = store.snapshot()
    with pytest.raises(ParamError, match=name) as info:
        store.set(name, value)
    assert words in str(info.value)
    assert isinstance(info.value, ValueError)
    assert store.snapshot() == before


def test_int32_values_stored_as_int():
    store = ParamStore(None)
    assert store.set("MAV_SYS_ID", 42.0) == 42
    assert type(store.get("MAV_SYS_ID")) is int
    assert type(store.set("QT_BAT_CAPACITY", 4000)) is float


def test_ordering_constraints():
    store = ParamStore(None)
    with pytest.raises(ParamError, match="TRJ_THR_MIN"):
        store.set("TRJ_THR_MIN", 30.0)
    with pytest.raises(ParamError, match="BAT_CRIT_THR"):
        store.set("BAT_CRIT_THR", 0.2)
    store.set("TRJ_THR_MAX", 40.0)
    assert store.set("TRJ_THR_MIN", 30.0) == 30.0


def test_float32_round_trips_keep_exact_values():
    """A ground station writes back float32 copies of what it read; nothing may drift."""
    store = ParamStore(None)
    changes = []
    store.on_change(lambda n, v: changes.append(n))
    for d in PARAM_DEFS:
        wire = encode_value(d.type, store.get(d.name))
        assert store.set(d.name, decode_value(d.type, wire)) == d.default
    assert changes == []
    # float32 copies of a bound are the bound (0.01 rounds below 0.01 in float32)
    assert f32(0.01) < 0.01
    assert store.set("QT_GPS_V_NOISE", f32(0.01)) == 0.01
    assert store.set("QT_GPS_V_NOISE", f32(0.3)) == f32(0.3)
    assert store.set("QT_GPS_V_NOISE", 0.3) == f32(0.3)  # same float32: unchanged


def test_index_and_name_errors():
    store = ParamStore(None)
    for bad in (-1, store.count, True, 1.0):
        with pytest.raises(ParamError):
            store.def_at(bad)
    with pytest.raises(ParamError, match="NOPE"):
        store.index_of("NOPE")
    with pytest.raises(ParamError, match="NOPE"):
        store.get("NOPE")


def test_listeners_and_reset():
    store = ParamStore(None)
    seen = []
    unsubscribe = store.on_change(lambda n, v: seen.append((n, v)))
    store.set("NAV_ACC_RAD", 3.0)
    store.set("NAV_ACC_RAD", 3.0)  # unchanged: no event
    store.set("GF_ACTION", 3)
    assert seen == [("NAV_ACC_RAD", 3.0), ("GF_ACTION", 3)]
    store.reset("GF_ACTION")
    assert seen[-1] == ("GF_ACTION", 2)
    store.reset()
    assert seen[-1] == ("NAV_ACC_RAD", 2.0)
    unsubscribe()
    store.set("NAV_ACC_RAD", 4.0)
    assert len(seen) == 4
    assert ParamStore(None).snapshot() == {**store.snapshot(), "NAV_ACC_RAD": 2.0}


def test_battery_settings_fit_battery():
    from vehicle_sim.plant.battery import Battery

    b = Battery(**ParamStore(None).battery_settings())
    assert b.capacity_mah == 5000.0 and b.n_cells == 4


# --- persistence -------------------------------------------------------------------------
def test_set_persists_and_reloads(tmp_path):
    state = tmp_path / "state"
    store = ParamStore(state)
    assert store.warnings == [] and not (state / "params.json").exists()
    store.set("MPC_XY_CRUISE", 7.5)
    store.set("MAV_SYS_ID", 3)
    data = json.loads((state / "params.json").read_text())
    assert data["params"] == {"MPC_XY_CRUISE": 7.5, "MAV_SYS_ID": 3}  # only non-defaults
    again = ParamStore(state)
    assert again.get("MPC_XY_CRUISE") == 7.5 and again.get("MAV_SYS_ID") == 3
    assert type(again.get("MAV_SYS_ID")) is int and again.warnings == []
    again.reset()
    assert ParamStore(state).snapshot() == ParamStore(None).snapshot()
    # no temp files left; the version before the last save is kept as the previous good copy
    assert sorted(p.name for p in state.iterdir()) == ["params.json", "params.json.prev"]


@pytest.mark.parametrize("text", ["{not json", "", "[1, 2]", '{"params": 3}', "\xff\xfe"])
def test_corrupt_file_starts_from_defaults(tmp_path, text):
    (tmp_path / "params.json").write_bytes(text.encode("latin-1"))
    store = ParamStore(tmp_path)
    assert store.snapshot() == ParamStore(None).snapshot()
    assert len(store.warnings) == 1 and "params.json" in store.warnings[0]
    store.set("NAV_ACC_RAD", 1.0)  # the bad file was moved aside, not overwritten
    assert ParamStore(tmp_path).get("NAV_ACC_RAD") == 1.0


def test_corrupt_file_falls_back_to_the_previous_good_one(tmp_path):
    store = ParamStore(tmp_path)
    store.set("NAV_ACC_RAD", 1.5)
    store.set("MPC_XY_CRUISE", 7.0)            # params.json.prev now holds NAV_ACC_RAD only
    text = (tmp_path / "params.json").read_bytes()
    (tmp_path / "params.json").write_bytes(text[: len(text) // 2])    # a half-written file
    again = ParamStore(tmp_path)
    assert again.get("NAV_ACC_RAD") == 1.5
    assert again.get("MPC_XY_CRUISE") == again.definition("MPC_XY_CRUISE").default
    assert any("corrupt" in w for w in again.warnings)
    assert any("previous good copy" in w for w in again.warnings)
    assert (tmp_path / "params.json.corrupt").exists()


def test_unknown_and_invalid_entries_are_ignored_with_warnings(tmp_path):
    (tmp_path / "params.json").write_text(json.dumps({"format": 1, "params": {
        "MPC_XY_CRUISE": 6.0, "SIM_SPEED": 2.0, "MAV_SYS_ID": 1.5, "NAV_ACC_RAD": "x",
        "GF_ACTION": 99, "TRJ_KV": float("nan")}}))
    store = ParamStore(tmp_path)
    assert store.get("MPC_XY_CRUISE") == 6.0
    for name in ("MAV_SYS_ID", "NAV_ACC_RAD", "GF_ACTION", "TRJ_KV"):
        assert store.get(name) == store.definition(name).default
    assert len(store.warnings) == 5
    assert any("SIM_SPEED" in w and "unknown" in w for w in store.warnings)


def test_flat_file_and_ordering_violation(tmp_path):
    (tmp_path / "params.json").write_text(json.dumps(
        {"TRJ_THR_MIN": 20.0, "TRJ_THR_MAX": 10.0, "MC_ROLL_P": 6.0}))
    store = ParamStore(tmp_path)
    assert store.get("MC_ROLL_P") == 6.0
    assert (store.get("TRJ_THR_MIN"), store.get("TRJ_THR_MAX")) == (2.0, 26.0)
    assert len(store.warnings) == 1 and "TRJ_THR_MIN" in store.warnings[0]


def test_unreadable_file_does_not_crash(tmp_path):
    (tmp_path / "params.json").mkdir()
    store = ParamStore(tmp_path)
    assert store.warnings and store.get("MAV_SYS_ID") == 1
    store.set("MAV_SYS_ID", 2)  # the automatic save fails: recorded, value kept
    assert store.get("MAV_SYS_ID") == 2 and len(store.warnings) == 2
    with pytest.raises(OSError):
        store.save()


def test_save_is_atomic(tmp_path, monkeypatch):
    store = ParamStore(tmp_path)
    store.set("NAV_ACC_RAD", 1.0)
    before = (tmp_path / "params.json").read_text()

    def broken_replace(src, dst):
        raise OSError("disk on fire")

    monkeypatch.setattr(persist.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk on fire"):
        store.save()
    store.set("NAV_ACC_RAD", 2.0)
    assert "disk on fire" in store.warnings[-1]
    monkeypatch.undo()
    assert (tmp_path / "params.json").read_text() == before
    assert os.listdir(tmp_path) == ["params.json"]
    assert ParamStore(tmp_path).get("NAV_ACC_RAD") == 1.0


def test_save_without_state_dir_is_a_no_op():
    assert ParamStore(None).save() is None


# --- wire encoding -----------------------------------------------------------------------
QNAN_BITS = 0x7FC00001  # exponent all ones, quiet bit set, payload 1


@pytest.mark.parametrize("value", [-1, 0, 1, 2**31 - 1, -(2**31), 255, QNAN_BITS, -4194304])
def test_int32_travels_bit_for_bit(value):
    wire = encode_value(INT32, value)
    assert isinstance(wire, float)
    assert struct.pack("<f", wire) == struct.pack("<i", value)
    back = decode_value(INT32, wire)
    assert back == value and type(back) is int
    assert decode_value(6, encode_value(6, value)) == value  # MAV_PARAM_TYPE_INT32


def test_int32_nan_patterns():
    assert math.isnan(encode_value(INT32, QNAN_BITS))
    assert math.isnan(encode_value(INT32, -1))  # 0xFFFFFFFF is a NaN too
    assert encode_value(INT32, 1) == struct.unpack("<f", b"\x01\x00\x00\x00")[0]  # denormal


@pytest.mark.parametrize("bits", [0x7F800001, 0x7FBFFFFF, 0xFF800001 - 2**32])
def test_signalling_nan_patterns_never_corrupt_silently(bits):
    raw = encode_bytes(INT32, bits)
    assert decode_bytes(INT32, raw) == bits
    try:
        wire = encode_value(INT32, bits)
    except ValueError as exc:  # this interpreter quiets signalling NaNs in floats
        assert "encode_bytes" in str(exc)
    else:
        assert decode_value(INT32, wire) == bits


def test_real32_encoding():
    assert encode_value(REAL32, 2.5) == 2.5
    assert decode_value(REAL32, 0.1) == f32(0.1)
    assert decode_value(9, encode_value(9, 0.7)) == f32(0.7)
    assert decode_bytes(REAL32, encode_bytes(REAL32, 30.0)) == 30.0


@pytest.mark.parametrize("call", [
    lambda: encode_value("INT64", 1),
    lambda: encode_value(INT32, 2**31),
    lambda: encode_value(INT32, 1.5),
    lambda: encode_value(REAL32, 1e300),
    lambda: decode_value("x", 0.0),
    lambda: decode_bytes(INT32, b"\x00\x00"),
])
def test_encoding_errors(call):
    with pytest.raises(ValueError):
        call()


def test_mav_param_type_values_match_pymavlink():
    mavlink = pytest.importorskip("pymavlink.dialects.v20.common")
    assert MAV_PARAM_TYPE == {INT32: mavlink.MAV_PARAM_TYPE_INT32,
                                 REAL32: mavlink.MAV_PARAM_TYPE_REAL32}


def test_navigation_params_come_from_the_flightplan_table():
    from flightplan.nav_params import NAV_PARAMS
    from vehicle_sim.params.table import PARAM_DEFS

    defs = {d.name: d for d in PARAM_DEFS}
    for p in NAV_PARAMS:
        d = defs[p.name]
        assert (d.type, d.default, d.min, d.max, d.unit, d.description) == (
            p.type, p.default, p.min, p.max, p.unit, p.description)
        assert d.target == ("nav." + p.nav_key if p.nav_key else "")
    assert set(ParamStore().nav_settings()) == {p.nav_key for p in NAV_PARAMS if p.nav_key}


def test_set_many_checks_orderings_on_the_final_values_and_is_all_or_nothing():
    """A param file may move BAT_CRIT_THR above the old BAT_LOW_THR along with BAT_LOW_THR
    (QGroundControl sorts the file by name: CRIT comes first); a refused value stores none."""
    store = ParamStore(None)
    seen = []
    store.on_change(lambda n, v: seen.append(n))
    assert store.set_many({"BAT_CRIT_THR": 0.2, "BAT_LOW_THR": 0.3, "TRJ_KV": 0.144}) == {
        "BAT_CRIT_THR": 0.2, "BAT_LOW_THR": 0.3, "TRJ_KV": 0.144}
    assert seen == ["BAT_CRIT_THR", "BAT_LOW_THR"]              # TRJ_KV was unchanged
    before = store.snapshot()
    with pytest.raises(ParamError, match="GF_ACTION"):
        store.set_many({"TRJ_KV": 0.3, "GF_ACTION": 9})
    with pytest.raises(ParamError, match="BAT_EMERGEN_THR"):
        store.set_many({"BAT_EMERGEN_THR": 0.25})                # above BAT_CRIT_THR 0.2
    assert store.snapshot() == before
