""".plan <-> QGC WPL 110 conversions keep every item, in order, with its params; QGroundControl
complex items are read through the items they store; only the TOML path normalises."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest

from flightplan.mission import MissionItem
from gcs import formats
from gcs.cli import main as gcs_main
from gcs.formats import MissionFileError

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data" / "gcs"
QGC_PLANS = ["qgc_mixed.plan", "qgc_survey.plan", "qgc_square_orbit.plan"]


def key(cmd, frame, params, ac=True) -> tuple:
    return (int(cmd), int(frame), bool(ac),
            tuple("nan" if (p is None or math.isnan(float(p))) else float(p) for p in params))


def plan_items_from_json(path: Path) -> list[tuple]:
    """The items a QGroundControl .plan holds, read straight from its JSON (complex items
    through TransectStyleComplexItem.Items), DO_JUMP param1 as the file has it (doJumpId)."""
    doc = json.loads(path.read_text())
    out = []
    for raw in doc["mission"]["items"]:
        inner = raw["TransectStyleComplexItem"]["Items"] if raw["type"] == "ComplexItem" \
            else [raw]
        for it in inner:
            out.append(key(it["command"], it["frame"], it["params"], it["autoContinue"]))
    return out


def jump_ids(path: Path) -> dict[int, int]:
    """doJumpId -> row (home = 0) of the file's top-level simple items."""
    doc = json.loads(path.read_text())
    rows, row = {}, 1
    for raw in doc["mission"]["items"]:
        if raw["type"] == "ComplexItem":
            row += len(raw["TransectStyleComplexItem"]["Items"])
            continue
        rows[raw["doJumpId"]] = row
        row += 1
    return rows


def wpl_rows(path: Path) -> list[tuple]:
    lines = path.read_text().splitlines()
    assert lines[0] == "QGC WPL 110"
    out = []
    for line in lines[2:]:
        c = line.split("\t")
        out.append(key(c[3], c[2], [float(x) for x in c[4:11]], c[11] == "1"))
    return out


def keys(items: list[MissionItem]) -> list[tuple]:
    return [key(it.command, it.frame, (it.param1, it.param2, it.param3, it.param4,
                                       it.lat_deg, it.lon_deg, it.alt_m), it.autocontinue)
            for it in items]


def with_jump_rows(rows: list[tuple], path: Path) -> list[tuple]:
    """The .plan's items with DO_JUMP param1 turned from doJumpId into the target row."""
    ids = jump_ids(path)
    out = []
    for r in rows:
        if r[0] == 177:
            r = (r[0], r[1], r[2], (float(ids[int(r[3][0])]),) + r[3][1:])
        out.append(r)
    return out


@pytest.mark.parametrize("name", QGC_PLANS)
def test_plan_to_wpl_and_back_keeps_every_item(tmp_path, name):
    src = DATA / name
    want = plan_items_from_json(src)
    m = formats.load(src)
    wpl = tmp_path / "x.waypoints"
    formats.save(m, wpl)
    assert wpl_rows(wpl) == with_jump_rows(want, src)
    back = formats.load(wpl)
    assert keys(back.to_items()) == keys(m.to_items())
    formats.save(back, tmp_path / "back.plan")
    again = formats.load(tmp_path / "back.plan")
    assert keys(again.to_items()) == keys(m.to_items())
    formats.save(again, tmp_path / "again.waypoints")
    assert (tmp_path / "again.waypoints").read_text() == wpl.read_text()


def test_default_speed_change_survives_plan_to_wpl(tmp_path):
    """The defect of issue 7: a DO_CHANGE_SPEED whose speed equals the default was dropped."""
    m = formats.load(DATA / "qgc_mixed.plan")
    formats.save(m, tmp_path / "m.waypoints")
    rows = wpl_rows(tmp_path / "m.waypoints")
    assert rows[1] == key(178, 2, [1, 5, -1, 0, 0, 0, 0])     # 5 m/s = hoverSpeed = default
    assert sum(r[0] == 178 for r in rows) == 2


def test_cli_plan_to_wpl_keeps_the_default_speed_change(tmp_path, capsys):
    plan = json.loads((DATA / "qgc_square_orbit.plan").read_text())
    # QGroundControl's speed section at the default speed: the model would drop it
    plan["mission"]["items"][1]["params"][1] = 5
    src = tmp_path / "sq.plan"
    src.write_text(json.dumps(plan, indent=4))
    code = gcs_main(["plan", str(src), "-o", str(tmp_path / "sq.waypoints")])
    assert code == 0, capsys.readouterr().err
    assert wpl_rows(tmp_path / "sq.waypoints") == with_jump_rows(plan_items_from_json(src), src)


@pytest.mark.parametrize("name", QGC_PLANS)
def test_wpl_side_loads_in_mavwp_with_the_same_items(tmp_path, name):
    from pymavlink import mavwp

    m = formats.load(DATA / name)
    formats.save(m, tmp_path / "x.waypoints")
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(tmp_path / "x.waypoints"))
    assert n == len(m.to_items()) + 1                   # home row + the items
    got = []
    for i in range(1, loader.count()):
        w = loader.wp(i)
        got.append(key(w.command, w.frame, (w.param1, w.param2, w.param3, w.param4, w.x, w.y,
                                            w.z), w.autocontinue))
    assert got == with_jump_rows(plan_items_from_json(DATA / name), DATA / name)
    home = loader.wp(0)
    assert (home.x, home.y, home.z) == pytest.approx(m.home)


def test_mixed_plan_items_in_mavlink_numbering():
    m = formats.load(DATA / "qgc_mixed.plan")
    items = m.to_items()
    jump = [it for it in items if it.command == 177][0]
    assert items[int(jump.param1)].command == 16 and items[int(jump.param1)].param1 == 2.0
    assert [it.command for it in items] == [22, 178, 16, 178, 195, 18, 197, 16, 16, 177, 183,
                                            20]
    assert all(s.TYPE == "items" for s in m.segments)
    # the note names the first item the model cannot say (DO_JUMP here) and what is done
    assert "command 177 cannot be expressed" in m.notes[0] and "raw items" in m.notes[0]
    assert m.trajectory().duration_s > 100      # the jump flies the last leg twice


def test_survey_is_read_through_its_items_and_written_as_it_came(tmp_path):
    src = DATA / "qgc_survey.plan"
    m = formats.load(src)
    items = m.to_items()
    assert items[0].command == 22 and items[-1].command == 20
    assert sum(it.command == 206 for it in items) == 6 and items[-2].command == 2000
    assert m.trajectory().duration_s > 60
    dropped = formats.save(m, tmp_path / "s.plan")
    assert not any("complex item" in d for d in dropped)
    a = json.loads(src.read_text())["mission"]["items"]
    b = json.loads((tmp_path / "s.plan").read_text())["mission"]["items"]
    assert b[1] == a[1] and b[1]["complexItemType"] == "survey"
    assert len(b) == 3


def test_a_corridor_scan_is_read_through_its_items_too(tmp_path):
    doc = json.loads((DATA / "qgc_survey.plan").read_text())
    cx = doc["mission"]["items"][1]
    for k in ("angle", "entryLocation", "flyAlternateTransects", "polygon",
              "splitConcavePolygons"):
        del cx[k]
    cx.update({"complexItemType": "CorridorScan", "CorridorWidth": 30, "EntryPoint": 0,
               "polyline": cx["TransectStyleComplexItem"]["VisualTransectPoints"][:2],
               "version": 3})
    src = tmp_path / "corridor.plan"
    src.write_text(json.dumps(doc, indent=4))
    m = formats.load(src)
    assert keys(m.to_items()) == keys(formats.load(DATA / "qgc_survey.plan").to_items())
    formats.save(m, tmp_path / "back.plan")
    assert json.loads((tmp_path / "back.plan").read_text())["mission"]["items"][1] == cx


def test_an_edited_survey_is_written_as_simple_items_and_says_so(tmp_path):
    m = formats.load(DATA / "qgc_survey.plan")
    seg = m.segments[3]
    assert seg.TYPE == "items"
    seg.items[-1].alt_m += 5.0                          # edit: a transect 5 m higher
    assert m.edited
    dropped = formats.save(m, tmp_path / "e.plan")
    assert any("complex item 1 (survey): written as simple items (the mission was edited)" in d
               for d in dropped)
    doc = json.loads((tmp_path / "e.plan").read_text())
    assert all(it["type"] == "SimpleItem" for it in doc["mission"]["items"])
    assert len(doc["mission"]["items"]) == len(m.to_items())
    back = formats.load(tmp_path / "e.plan")
    assert keys(back.to_items()) == keys(m.to_items())


def test_only_the_toml_path_normalises_and_names_what_it_changed(tmp_path, capsys):
    plan = json.loads((DATA / "qgc_square_orbit.plan").read_text())
    plan["mission"]["items"][1]["params"][1] = 5
    src = tmp_path / "sq.plan"
    src.write_text(json.dumps(plan))
    m = formats.load(src)
    assert not any("normalised" in d for d in formats.save(m, tmp_path / "sq.waypoints"))
    changes = formats.save(m, tmp_path / "sq.toml")
    assert any(c.startswith("normalised: item 1 (DO_CHANGE_SPEED [1, 5, -1") and
               c.endswith("dropped") for c in changes), changes
    code = gcs_main(["plan", str(src), "-o", str(tmp_path / "cli.toml")])   # in-process
    out = capsys.readouterr()
    assert code == 0 and "normalised: item 1 (DO_CHANGE_SPEED" in out.out, out.out + out.err


def test_raw_items_have_no_toml_form(tmp_path):
    m = formats.load(DATA / "qgc_mixed.plan")
    with pytest.raises(MissionFileError, match=r"m\.toml: segment 0 \(items\): raw mission "
                                               r"items .* write \.plan or \.waypoints"):
        formats.save(m, tmp_path / "m.toml")


def test_plan_file_errors_for_complex_items_and_jumps(tmp_path):
    doc = json.loads((DATA / "qgc_survey.plan").read_text())
    p = tmp_path / "c.plan"
    d = copy.deepcopy(doc)
    d["mission"]["items"][1]["complexItemType"] = "fwLandingPattern"
    p.write_text(json.dumps(d))
    with pytest.raises(MissionFileError, match=r"mission\.items\[1\] \(fwLandingPattern\): "
                                               "complex item 'fwLandingPattern' is not "
                                               "supported"):
        formats.load(p)
    ss = json.loads((DATA / "qgc_structure_scan.plan").read_text())
    ss["mission"]["items"][1]["Layers"] = 0
    p.write_text(json.dumps(ss))
    with pytest.raises(MissionFileError, match=r"\(StructureScan\): Layers: must be an "
                                               "integer >= 1"):
        formats.load(p)
    ss["mission"]["items"][1]["Layers"] = 2
    ss["mission"]["items"][1]["StructureHeight"] = "20"
    p.write_text(json.dumps(ss))
    with pytest.raises(MissionFileError, match=r"\(StructureScan\): StructureHeight: must be a "
                                               r"number \(got '20'\)"):
        formats.load(p)
    d = copy.deepcopy(doc)
    d["mission"]["items"][1]["TransectStyleComplexItem"]["Items"][2]["params"] = [1, 2]
    p.write_text(json.dumps(d))
    with pytest.raises(MissionFileError, match=r"mission\.items\[1\] \(survey\): "
                                               r"TransectStyleComplexItem\.Items\[2\] "
                                               r"\(command 206\): params: must be a list of 7"):
        formats.load(p)
    mixed = json.loads((DATA / "qgc_mixed.plan").read_text())
    mixed["mission"]["items"][9]["params"][0] = 99
    p.write_text(json.dumps(mixed))
    with pytest.raises(MissionFileError, match=r"item 9 \(DO_JUMP\): param1: doJumpId 99 is "
                                               "no item"):
        formats.load(p)
    w = tmp_path / "j.waypoints"
    formats.save(formats.load(DATA / "qgc_mixed.plan"), w)
    rows = w.read_text().splitlines()
    rows[11] = rows[11].replace("177\t8\t", "177\t0\t")
    w.write_text("\n".join(rows) + "\n")
    with pytest.raises(MissionFileError, match=r"line 12 \(row 10\) \(DO_JUMP\): param1: row 0 "
                                               "is no mission item"):
        formats.load(w)


def test_structure_scan_is_read_through_the_items_qgroundcontrol_generates(tmp_path):
    from flightplan.geodesy import geodetic_to_ned

    src = DATA / "qgc_structure_scan.plan"
    m = formats.load(src)
    items = m.to_items()
    home = m.home
    # takeoff, entrance, ROI offset, 2 layers x (5 waypoints + 2 triggers), ROI none, exit, RTL
    assert [it.command for it in items[:3]] == [22, 16, 196] and len(items) == 20
    assert [it.command for it in items[-3:]] == [197, 16, 20]
    assert items[2].lat_deg == 0.0 and items[2].alt_m == 90.0       # yaw offset 90 deg
    layer = [it for it in items[3:17] if it.command == 16]
    assert [it.alt_m for it in layer] == [8.0] * 5 + [14.0] * 5      # bottom 5 + 3, + 6
    trig = [it.param1 for it in items if it.command == 206]
    assert trig == [5.0, 0.0, 5.0, 0.0]
    # the structure polygon (30..50 m north, -10..10 m east) moved 10 m out
    ne = {tuple(round(x, 0) for x in geodetic_to_ned(it.lat_deg, it.lon_deg, 0.0, home[0],
                                                       home[1], 0.0)[:2]) for it in layer}
    assert ne == {(20.0, -20.0), (60.0, -20.0), (60.0, 20.0), (20.0, 20.0)}
    assert m.trajectory().duration_s > 100
    formats.save(m, tmp_path / "s.plan")
    a = json.loads(src.read_text())["mission"]["items"]
    b = json.loads((tmp_path / "s.plan").read_text())["mission"]["items"]
    assert b == a                                     # written as it came
    formats.save(m, tmp_path / "s.waypoints")
    assert keys(formats.load(tmp_path / "s.waypoints").to_items()) == keys(items)
