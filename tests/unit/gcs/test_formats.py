"""gcs.formats: TOML, QGroundControl .plan and QGC WPL 110 files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from gcs import formats
from gcs.formats import MissionFileError
from gcs.plan import (
    FenceCircle,
    FencePolygon,
    GeocentricCircle,
    GeoPoint,
    Land,
    Line,
    Mission,
    Offset,
    ReturnToLaunch,
    Takeoff,
)

from .test_plan import HOME, items_equal, schedule

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data" / "gcs"
MISSIONS = sorted((ROOT / "missions").glob("*.toml"))


def fenced() -> Mission:
    m = schedule(ramp="x2", t_alter_s=6.0, climb_rate_mps=1.8)
    m.fence = [FencePolygon([Offset(-50, -50), Offset(150, -50), GeoPoint(53.148, 8.183)],
                            inclusion=False),
               FenceCircle(Offset(0, 0), 300.0)]
    m.rally = [Offset(-20, -20, 10), GeoPoint(53.1465, 8.1812, 15.0)]
    m.segments[5].target = Offset(-25, 5, 0)
    m.validate()
    return m


# ------------------------------------------------------------------------- TOML
@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.name)
def test_mission_files_round_trip_through_toml(path, tmp_path):
    m = formats.load(path)
    assert m.home == (53.1467, 8.1811, 10.0)
    assert formats.save(m, tmp_path / "x.toml") == []
    assert formats.load(tmp_path / "x.toml") == m


def test_toml_round_trip_is_lossless(tmp_path):
    m = fenced()
    assert isinstance(m.fence[0], FenceCircle)  # circles first, as every file stores them
    text = formats.dumps_toml(m)
    back = formats.loads_toml(text)
    assert back == m
    assert formats.dumps_toml(back) == text
    formats.save(m, tmp_path / "f.toml")
    assert formats.load(tmp_path / "f.toml") == m


@pytest.mark.parametrize(
    "body, message",
    [
        ('[[segment]]\ntype = "line"\nto = { north_m = 5 }\nspeed = 3\n',
         "segment 0 (line): unknown field 'speed' (did you mean v_cr_mps?)"),
        ('[[segment]]\ntype = "circle"\ncentre = { north_m = 5 }\nradius = 3\n',
         "segment 0 (circle): unknown field 'radius' (did you mean radius_m?)"),
        ('[[segment]]\ntype = "takeoff"\n[[segment]]\ntype = "lin"\n',
         "segment 1: type: unknown 'lin' (did you mean line?)"),
        ('[[segment]]\ntype = "line"\nto = { north_m = 5, lat = 53.0 }\n',
         "segment 0 (line): to: mixes lat with north_m"),
        ('[[segment]]\ntype = "line"\nto = { lat = 53.0, lon = 8.0 }\n',
         "segment 0 (line): to: alt_m: missing"),
        ('[[segment]]\ntype = "line"\nto = 5\n', "segment 0 (line): to: must be an inline table"),
        ('[[segment]]\ntype = "line"\n', "segment 0 (line): to: missing"),
        ('[[segment]]\ntype = "circle"\ncentre = { north_m = 5 }\nradius_m = 0\n',
         "segment 0 (circle): radius_m: must be > 0 (got 0)"),
        ('[[segment]]\ntype = "line"\nto = { north_m = 5, frm = "home" }\n',
         "segment 0 (line): to: unknown field 'frm' (did you mean from?)"),
        ('[settings]\nspeed = 4\n', "settings: unknown field 'speed' (did you mean v_cr_mps?)"),
        ('[settings]\nramp = "sine"\n', "settings: ramp: unknown ramp 'sine'"),
        ('[[fence.circle]]\ncentre = { north_m = 0, from = "previous" }\nradius_m = 5\n',
         "fence 0 (circle): centre: from: only 'home'"),
        ('colour = "red"\n', "top level: unknown field 'colour'"),
        ('[[segment]\n', "not valid TOML"),
    ],
)
def test_toml_errors_name_file_segment_and_field(tmp_path, body, message):
    head = 'name = "x"\n[home]\nlat = 53.1467\nlon = 8.1811\nalt = 10.0\n'
    if body.startswith("colour"):
        head, body = body + head, ""
    p = tmp_path / "x.toml"
    p.write_text(head + body)
    with pytest.raises(MissionFileError) as e:
        formats.load(p)
    assert str(e.value).startswith(f"{p}: ")
    assert message in str(e.value)


def test_unknown_extension_and_missing_file(tmp_path):
    with pytest.raises(MissionFileError, match=r"x\.kml: unknown mission file extension '\.kml'"):
        formats.load(tmp_path / "x.kml")
    with pytest.raises(MissionFileError, match=r"y\.gpx: unknown mission file extension"):
        formats.save(schedule(), tmp_path / "y.gpx")
    with pytest.raises(MissionFileError, match=r"nope\.toml: cannot read"):
        formats.load(tmp_path / "nope.toml")


# ------------------------------------------------------------------------- .plan
def test_plan_round_trip(tmp_path):
    m = fenced()
    p = tmp_path / "m.plan"
    dropped = formats.save(m, p)
    assert any("settings.ramp = 'x2'" in d and "TRJ_RAMP" in d for d in dropped)
    assert any("settings.t_alter_s = 6.0" in d for d in dropped)
    assert any("settings.climb_rate_mps" in d for d in dropped)
    assert any("segment 2 (line): ramp 'x2'" not in d for d in dropped)
    assert set(m.dropped_for_items()) <= set(dropped)
    doc = json.loads(p.read_text())
    assert doc["fileType"] == "Plan" and doc["version"] == 1
    mis = doc["mission"]
    assert (mis["version"], mis["firmwareType"], mis["vehicleType"]) == (2, 12, 2)
    assert mis["plannedHomePosition"] == list(HOME) and mis["hoverSpeed"] == 5.0
    first = mis["items"][0]
    assert first["type"] == "SimpleItem" and first["params"][3] is None
    assert first["AltitudeMode"] == 1 and "Altitude" in first
    assert "Altitude" not in mis["items"][2]  # DO_CHANGE_SPEED has no position
    assert [it["doJumpId"] for it in mis["items"]] == list(range(1, len(mis["items"]) + 1))
    back = formats.load(p)
    assert back.home == m.home and back.settings.v_cr_mps == m.settings.v_cr_mps
    # equal up to what was dropped: the same items (settings as the mission had them)
    back2 = Mission.from_items(back.to_items(), back.home, settings=m.settings)
    assert items_equal(back2.to_items(), m.to_items())
    assert [s.TYPE for s in back.segments] == [s.TYPE for s in m.segments]
    assert isinstance(back.segments[5], GeocentricCircle) and back.segments[5].target
    assert len(back.fence) == 2 and back.fence[1].inclusion is False
    for a, b in zip(back.fence, m.fence, strict=True):
        assert type(a) is type(b)
    for a, b in zip(m.rally, back.rally, strict=True):
        assert m.point_position(a) == pytest.approx(back.point_position(b), abs=1e-9)


def test_plan_in_qgroundcontrol_conventions_loads():
    m = formats.load(DATA / "qgc_square_orbit.plan")
    assert m.name == "qgc_square_orbit"
    assert m.home == (53.1467, 8.1811, 10.0) and m.settings.v_cr_mps == 5.0  # hoverSpeed
    assert [type(s) for s in m.segments] == [Takeoff, Line, Line, GeocentricCircle,
                                             ReturnToLaunch]
    assert m.segments[0].alt_m == 15.0
    assert m.segments[1].v_cr_mps == 4.0  # DO_CHANGE_SPEED 4 m/s from item 1 on
    circ = m.segments[3]
    assert circ.radius_m == 20.0 and circ.dir == 1 and circ.target is None
    assert isinstance(m.fence[0], FenceCircle) and m.fence[0].radius_m == 400.0
    assert isinstance(m.fence[1], FencePolygon) and len(m.fence[1].vertices) == 3
    assert m.rally == [GeoPoint(53.1464304, 8.1813989, 20.0)]
    assert m.trajectory().duration_s > 0


def test_plan_errors(tmp_path):
    p = tmp_path / "broken.plan"
    p.write_text('{"fileType": "Plan",\n "version": 1,\n "mission": {]}')
    with pytest.raises(MissionFileError, match=r"broken\.plan: not valid JSON: line 3 column"):
        formats.load(p)
    doc = json.loads((DATA / "qgc_square_orbit.plan").read_text())
    doc["mission"]["items"].insert(2, {"type": "ComplexItem", "complexItemType": "survey",
                                       "version": 5})
    p.write_text(json.dumps(doc))
    # a survey is read through the items QGroundControl stores in it: here there are none
    with pytest.raises(MissionFileError,
                       match=r"broken\.plan: mission\.items\[2\] \(survey\): "
                             r"TransectStyleComplexItem: missing"):
        formats.load(p)
    doc["mission"]["items"][2] = {"type": "SimpleItem", "command": 16, "frame": 3,
                                  "params": [0, 0, 0]}
    p.write_text(json.dumps(doc))
    with pytest.raises(MissionFileError,
                       match=r"mission\.items\[2\] \(command 16\): params: must be a list of 7"):
        formats.load(p)
    # a command the segment model cannot say is kept as it is (raw items), not refused
    doc["mission"]["items"][2] = {"type": "SimpleItem", "command": 115, "frame": 2,
                                  "params": [90, 10, 1, 0, 0, 0, 0]}
    p.write_text(json.dumps(doc))
    kept = formats.load(p).to_items()
    assert (kept[2].command, kept[2].param1, kept[2].param2) == (115, 90.0, 10.0)
    with pytest.raises(MissionFileError, match=r"segment \d+ \(items\): raw mission items"):
        formats.save(formats.load(p), tmp_path / "yaw.toml")
    doc["fileType"] = "Fence"
    p.write_text(json.dumps(doc))
    with pytest.raises(MissionFileError, match="fileType: expected 'Plan'"):
        formats.load(p)


# ------------------------------------------------------------------------- WPL
def test_wpl_round_trip(tmp_path):
    m = fenced()
    p = tmp_path / "m.waypoints"
    dropped = formats.save(m, p)
    assert any(d.startswith("fence: 2 geofence") for d in dropped)
    assert any(d.startswith("rally: 2 rally") for d in dropped)
    lines = p.read_text().splitlines()
    assert lines[0] == "QGC WPL 110"
    row0 = lines[1].split("\t")
    assert row0[:4] == ["0", "1", "0", "16"] and [float(x) for x in row0[8:11]] == list(HOME)
    assert all(len(line.split("\t")) == 12 for line in lines[1:])
    back = formats.load(p)
    assert back.home == m.home and back.fence == [] and back.rally == []
    back2 = Mission.from_items(back.to_items(), back.home, settings=m.settings)
    assert items_equal(back2.to_items(), m.to_items())
    # .txt is the same format
    formats.save(m, tmp_path / "m.txt")
    assert items_equal(formats.load(tmp_path / "m.txt").to_items(), back.to_items())


def test_wpl_home_row_becomes_the_mission_home():
    m = formats.load(DATA / "mavproxy_orbit.waypoints")
    assert m.home == (53.1467, 8.1811, 12.5)
    assert [s.TYPE for s in m.segments] == ["takeoff", "line", "line", "circle", "land"]
    assert m.segments[2].v_cr_mps == 3.0 and m.segments[3].dir == -1
    assert m.segments[3].turns == 2.0 and isinstance(m.segments[4], Land)
    assert m.segments[4].at is None
    assert m.trajectory().duration_s > 0


def test_wpl_errors(tmp_path):
    p = tmp_path / "bad.waypoints"
    p.write_text("QGC WPL 100\n")
    with pytest.raises(MissionFileError, match=r"bad\.waypoints: line 1: expected the header"):
        formats.load(p)
    good = (DATA / "mavproxy_orbit.waypoints").read_text().splitlines()
    p.write_text("\n".join(good[:3] + [good[3].replace("\t16\t", "\tabc\t", 1)]) + "\n")
    with pytest.raises(MissionFileError, match=r"line 4 \(row 2\): command: not a number"):
        formats.load(p)
    p.write_text("\n".join(good[:2] + [good[3]]) + "\n")
    with pytest.raises(MissionFileError, match=r"line 3 \(row 1\): index: expected 1"):
        formats.load(p)
    p.write_text("\n".join([good[0], good[1].replace("53.146700\t8.181100", "0\t0")]
                           + good[2:]) + "\n")
    # a row 0 at 0, 0 gives no home (issue 16: QGroundControl and MAVProxy open such a file):
    # --home stands in, else the first item's position
    assert formats.load(p, home=(53.1467, 8.1811, 10.0)).home == (53.1467, 8.1811, 10.0)
    assert formats.load(p).home[:2] == (53.1467, 8.1811)
    p.write_text(good[0] + "\n" + good[1].replace("53.146700\t8.181100", "0\t0") + "\n")
    assert formats.load(p).home == (0.0, 0.0, 12.5)     # nothing to stand in: as QGC reads it


def test_the_documented_toml_example_loads():
    import textwrap

    from gcs.formats import toml_plan

    doc = toml_plan.__doc__ or ""
    block = doc.split("Human readable")[1].split("A point is an inline table")[0]
    m = formats.loads_toml(textwrap.dedent(block.split("::", 1)[1]))
    assert [s.TYPE for s in m.segments] == ["takeoff", "line", "arc", "circle",
                                            "geocentric_circle", "loiter", "land"]
    assert len(m.fence) == 2 and len(m.rally) == 1
    assert m.trajectory().duration_s > 0
    # the [settings] the documentation calls the defaults are the files' defaults
    assert m.settings == formats.FILE_DEFAULTS


def test_a_toml_without_settings_takes_off_to_10_m():
    m = formats.loads_toml('name = "t"\n[home]\nlat = 53.1467\nlon = 8.1811\nalt = 10.0\n'
                           '[[segment]]\ntype = "takeoff"\n[[segment]]\ntype = "land"\n')
    assert m.settings.takeoff_alt_m == 10.0 and m.vehicle_params()["MIS_TAKEOFF_ALT"] == 10.0
    assert m.to_items()[0].alt_m == 10.0


def test_home_errors_use_the_toml_keys(tmp_path):
    p = tmp_path / "h.toml"
    p.write_text('name = "h"\n[home]\nlat = 95.0\nlon = 8.0\nalt = 10.0\n')
    with pytest.raises(MissionFileError, match=r"h\.toml: home: lat: must be in \[-90, 90\]"):
        formats.load(p)
    p.write_text('name = "h"\n[home]\nlat = 53.0\nlon = 8.0\n')
    with pytest.raises(MissionFileError, match=r"h\.toml: home: alt: missing"):
        formats.load(p)
