"""Param files in QGroundControl's and MAVProxy's formats."""

from __future__ import annotations

from pathlib import Path

import pytest

from flightplan.param_file import (
    MAV_PARAM_TYPE_INT32,
    MAV_PARAM_TYPE_REAL32,
    ParamEntry,
    ParamFileError,
    read_param_file,
    same_value,
    split_known,
    write_param_file,
)


def test_write_then_read_gives_the_same_params(tmp_path):
    entries = [ParamEntry("TRJ_KP_XY", 0.25, MAV_PARAM_TYPE_REAL32),
               ParamEntry("NAV_DLL_ACT", 2, MAV_PARAM_TYPE_INT32), ParamEntry("TRJ_KV", 0.1)]
    p = write_param_file(tmp_path / "a.params", entries, sysid=3, comment="two\nlines")
    text = p.read_text()
    assert text.startswith("# two\n# lines\n")
    assert "3\t1\tNAV_DLL_ACT\t2\t6\n" in text and "3\t1\tTRJ_KP_XY\t0.25\t9\n" in text
    back = read_param_file(p)
    assert [(e.name, e.value) for e in back] == [("TRJ_KP_XY", 0.25), ("NAV_DLL_ACT", 2),
                                                 ("TRJ_KV", 0.1)]
    assert isinstance(back[1].value, int) and back[2].type == MAV_PARAM_TYPE_REAL32
    assert not (tmp_path / "a.params.tmp").exists()


def test_mavproxy_lines_are_read_too(tmp_path):
    p = tmp_path / "m.parm"
    p.write_text("# saved by MAVProxy\nTRJ_KP_XY        0.300000\nNAV_DLL_ACT 3\n\n")
    assert [(e.name, e.value, e.type) for e in read_param_file(p)] == \
        [("TRJ_KP_XY", 0.3, None), ("NAV_DLL_ACT", 3.0, None)]


@pytest.mark.parametrize("text, words", [
    ("1 1 TRJ_KP_XY abc 9\n", ":1: value: must be a number (got 'abc')"),
    ("1 1 TRJ_KP_XY nan 9\n", ": value: must be finite"),
    ("1 1 NAV_DLL_ACT 2.5 6\n", "of an INT32 param is not an integer"),
    ("1 1 TRJ_KP_XY 1 4\n", "type 4 is not INT32 (6) or REAL32 (9)"),
    ("# c\nTRJ_KP_XY 1 extra\n", ":2: expected 'sysid compid NAME VALUE TYPE'"),
    ("TRJ-KP 1\n", "is not a param name"),
    ("TRJ_KP_XY 1\nTRJ_KP_XY 2\n", ":2: TRJ_KP_XY is given twice"),
    ("# nothing\n", "holds no params"),
])
def test_a_bad_file_names_the_line_and_the_fault(tmp_path, text, words):
    p = tmp_path / "bad.params"
    p.write_text(text)
    with pytest.raises(ParamFileError) as err:
        read_param_file(p)
    assert words in str(err.value) and "bad.params" in str(err.value)


def test_a_missing_or_binary_file(tmp_path):
    with pytest.raises(ParamFileError, match="no such file"):
        read_param_file(tmp_path / "none.params")
    p = tmp_path / "bin.params"
    p.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(ParamFileError, match="cannot read"):
        read_param_file(p)


def test_px4_dumps_read_and_split_into_the_params_a_vehicle_has():
    """The PX4 SITL files of tests/data/px4_params: all params read, typed as the file says,
    and split into those a vehicle has (in file order) and the names of the others."""
    data = Path(__file__).resolve().parents[2] / "data" / "px4_params"
    dump = read_param_file(data / "qgc_px4mocklink_gz_x500_v1.17.params")
    assert len(dump) == 1016 and [e.name for e in dump] == sorted(e.name for e in dump)
    by_name = {e.name: e for e in dump}
    assert by_name["MC_ROLLRATE_P"] == ParamEntry("MC_ROLLRATE_P", 0.150000005960464478, 9)
    assert by_name["SYS_AUTOSTART"] == ParamEntry("SYS_AUTOSTART", 4001, 6)
    known, unknown = split_known(dump, {"SYS_AUTOSTART", "MC_ROLLRATE_P", "NOT_IN_FILE"})
    assert [e.name for e in known] == ["MC_ROLLRATE_P", "SYS_AUTOSTART"]
    assert len(unknown) == 1014 and unknown[0] == "ASPD_SCALE_1" and "MC_ROLL_P" in unknown
    assembled = read_param_file(data / "px4_v1.16_gz_x500_defaults.params")
    assert {e.name: e.value for e in assembled}["NAV_ACC_RAD"] == 2.0   # rc.mc_defaults


def test_same_value_compares_as_the_wire_carries_it():
    assert same_value(0.15, 0.150000005960464478)          # float32 of 0.15 either way
    assert not same_value(0.15, 0.1500001)
    assert same_value(4, 4.0) and not same_value(4, 5)
