"""Mission files from other tools (issue 16), one defect per test: terrain altitude modes,
fence and rally files, homes the files do not give, QGroundControl's older item form, null
altitudes, ``#`` comments, items after a mid-mission RTL, planning speeds outside the
vehicle range and the .plan's own fields.  The files are the corpus's real ones
(tests/data/corpus, README.md there), changed only where a test says so."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest

from flightplan.mission import MissionItem, MissionResult, validate_mission
from gcs import formats
from gcs.cli import main as gcs_main
from gcs.fly.ranges import OutOfRange, check_vehicle_ranges
from gcs.formats import MissionFileError
from gcs.plan.feasibility import check

ROOT = Path(__file__).resolve().parents[3]
CORPUS = ROOT / "tests" / "data" / "corpus"
NAN = math.nan


def plan_doc(name: str = "px4/multicopter_mission_geofence_avoid.plan") -> dict:
    return json.loads((CORPUS / name).read_text())


def write(tmp_path: Path, doc: dict, name: str = "x.plan") -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(doc, indent=4))
    return p


def terrain_doc() -> dict:
    """PX4's geofence-avoid plan with its waypoints in QGroundControl's two terrain modes, as
    QGroundControl writes them: item 1 "calc above terrain" with the AMSL altitude computed
    (518.5 m = terrain 488.5 m + 30 m), item 2 the same before QGroundControl had terrain
    data (null), item 3 in the terrain frame (frame 10, 25 m above terrain)."""
    doc = plan_doc()
    items = doc["mission"]["items"]
    items[1].update({"AltitudeMode": 3, "Altitude": 30, "AMSLAltAboveTerrain": 518.5,
                     "frame": 0})
    items[1]["params"][6] = 518.5
    items[2].update({"AltitudeMode": 3, "Altitude": 30, "AMSLAltAboveTerrain": None,
                     "frame": 0})
    items[2]["params"][6] = None
    items[3].update({"AltitudeMode": 4, "Altitude": 25, "frame": 10})
    items[3]["params"][6] = 25
    return doc


# ----------------------------------------------------------------------- terrain altitudes
def test_the_terrain_frames_are_refused_as_px4_refuses_them():
    for frame in (10, 11):
        it = MissionItem(0, 16, frame, 0, 0, 0, NAN, 47.39, 8.54, 25.0)
        (issue,) = validate_mission([it])
        assert issue.reason == MissionResult.UNSUPPORTED_FRAME
        assert "GLOBAL_TERRAIN_ALT" in issue.message and "terrain" in issue.message


def test_terrain_modes_survive_plan_to_plan(tmp_path):
    src = write(tmp_path, terrain_doc())
    formats.save(formats.load(src), tmp_path / "back.plan")
    back = json.loads((tmp_path / "back.plan").read_text())["mission"]["items"]
    for k, (mode, alt, amsl, frame) in {1: (3, 30, 518.5, 0), 2: (3, 30, None, 0),
                                        3: (4, 25, None, 10)}.items():
        assert (back[k]["AltitudeMode"], back[k]["Altitude"], back[k]["AMSLAltAboveTerrain"],
                back[k]["frame"]) == (mode, alt, amsl, frame)
    assert back[2]["params"][6] is None and back[1]["params"][6] == 518.5


def test_terrain_modes_to_wpl_keep_what_it_holds_and_name_the_rest(tmp_path):
    m = formats.load(write(tmp_path, terrain_doc()))
    dropped = formats.save(m, tmp_path / "t.waypoints")
    assert any(d.startswith("item 1 (NAV_WAYPOINT): QGroundControl altitude mode 'calc above "
                            "terrain' (30 m above terrain)") and "518.5 m" in d for d in dropped)
    assert any(d.startswith("item 2 (NAV_WAYPOINT)") and "never computed" in d
               for d in dropped)
    rows = (tmp_path / "t.waypoints").read_text().splitlines()
    row3 = rows[5].split("\t")                           # header, home, items 0, 1, 2, 3
    assert row3[2:4] == ["10", "16"] and row3[10] == "25"
    # and back: the terrain frame item is QGroundControl's terrain-frame mode again
    formats.save(formats.load(tmp_path / "t.waypoints"), tmp_path / "t.plan")
    item3 = json.loads((tmp_path / "t.plan").read_text())["mission"]["items"][3]
    assert (item3["AltitudeMode"], item3["Altitude"], item3["frame"]) == (4, 25, 10)


def test_terrain_items_are_refused_before_the_vehicle_naming_each(tmp_path):
    rep = check(formats.load(write(tmp_path, terrain_doc())))
    assert not rep.ok
    errs = "\n".join(rep.errors)
    assert "item 2 (NAV_WAYPOINT): the vehicle would refuse it: MAV_MISSION_INVALID_PARAM7" \
        in errs and "no terrain data" in errs
    assert "item 3 (NAV_WAYPOINT): the vehicle would refuse it: MAV_MISSION_UNSUPPORTED_FRAME" \
        in errs and "GLOBAL_TERRAIN_ALT" in errs
    ardu = check(formats.load(CORPUS / "ardupilot" / "terrain_wp.txt"))
    assert len(ardu.errors) == 3 and all("UNSUPPORTED_FRAME" in e for e in ardu.errors)


def test_gcs_upload_refuses_a_terrain_plan_before_the_vehicle(tmp_path, capsys):
    src = write(tmp_path, terrain_doc())
    assert gcs_main(["upload", str(src), "--connect", "udpin:127.0.0.1:1",
                     "--timeout", "0.1"]) == 1
    err = capsys.readouterr().err
    assert "item 3 (NAV_WAYPOINT): the vehicle would refuse it: " \
        "MAV_MISSION_UNSUPPORTED_FRAME: frame 10 (GLOBAL_TERRAIN_ALT" in err


def test_no_nan_totals(tmp_path, capsys):
    assert gcs_main(["plan", str(write(tmp_path, terrain_doc()))]) == 0
    (total,) = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("total:")]
    assert "nan" not in total and total.startswith("total: - (no trajectory")


# ------------------------------------------------------------------- fence and rally files
@pytest.mark.parametrize("name, fence, rally", [
    ("pymavlink/fence-110.txt", [("circle", False, 20.0), ("circle", False, 20.0),
                                 ("polygon", True, 8)], 0),       # circles first, as stored
    ("pymavlink/fence.txt", [("polygon", True, 4)], 0),
    ("ardupilot/copter-avoidance-fence.txt", [("polygon", True, 3)], 0),
    ("users/fence_test_mission.waypoints", [("polygon", True, 4)], 0),
    ("pymavlink/rally-110.txt", [], 2),
    ("pymavlink/rally.txt", [], 2),
])
def test_fence_and_rally_files_are_read_as_fence_and_rally(name, fence, rally, capsys):
    m = formats.load(CORPUS / name)
    assert m.segments == [] and m.to_items() == []
    got = [("circle", f.inclusion, f.radius_m) if hasattr(f, "radius_m") else
           ("polygon", f.inclusion, len(f.vertices)) for f in m.fence]
    assert got == fence and len(m.rally) == rally
    assert gcs_main(["plan", str(CORPUS / name)]) == 0
    out = capsys.readouterr().out
    assert "not a mission" in out
    # never flown: gcs fly refuses it before looking for a vehicle
    assert gcs_main(["fly", str(CORPUS / name), "--connect", "udpin:127.0.0.1:1",
                     "--timeout", "0.1"]) == 1


def test_what_is_written_for_a_fence_or_rally_file_loads_in_mavproxys_own_loader(tmp_path):
    """MAVProxy's fence and rally modules load files with pymavlink's MissionItemProtocol_Fence
    / _Rally (mavwp.py); run in a child so that the dialect it needs stays out of this one."""
    formats.save(formats.load(CORPUS / "pymavlink" / "fence.txt"), tmp_path / "f.txt")
    formats.save(formats.load(CORPUS / "pymavlink" / "rally.txt"), tmp_path / "r.txt")
    code = (
        "import sys\n"
        "from pymavlink import mavutil, mavwp\n"
        "mavutil.set_dialect('ardupilotmega')\n"
        "f = mavwp.MissionItemProtocol_Fence(); f.load(sys.argv[1])\n"
        "r = mavwp.MissionItemProtocol_Rally(); r.load(sys.argv[2])\n"
        "for w in f.wpoints + r.wpoints:\n"
        "    print(w.command, int(w.param1), round(w.x, 7), round(w.y, 7), w.z)\n")
    import os
    import subprocess
    import sys
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "f.txt"),
                          str(tmp_path / "r.txt")], capture_output=True, text=True, timeout=60,
                         env={**os.environ, "MAVLINK20": "1"}, check=True).stdout.split("\n")
    lines = (CORPUS / "pymavlink" / "fence.txt").read_text().split()
    verts = [(float(lines[i]), float(lines[i + 1])) for i in range(2, len(lines) - 2, 2)]
    assert out[:4] == [f"5001 4 {la} {lo} 0.0" for la, lo in verts]
    assert out[4:6] == ["5100 0 40.071553 -105.229401 0.0", "5100 0 40.072265 -105.231136 0.0"]


def test_a_fence_file_reads_its_vertices_as_mavproxy_does():
    m = formats.load(CORPUS / "pymavlink" / "fence.txt")
    lines = (CORPUS / "pymavlink" / "fence.txt").read_text().split()
    pts = [(float(lines[i]), float(lines[i + 1])) for i in range(0, len(lines), 2)]
    # the return point first, then the vertices, then the closing point (= vertex 1)
    assert [(v.lat_deg, v.lon_deg) for v in m.fence[0].vertices] == pts[1:-1]
    assert m.home[:2] == pts[0]


# ----------------------------------------------------------------- homes files do not give
def test_a_plan_with_home_at_0_0_converts_to_a_wpl_that_reads_back(tmp_path, capsys):
    src = CORPUS / "mavsdk" / "qgroundcontrol_sample_with_digicam_control.plan"
    wpl = tmp_path / "d.waypoints"
    assert gcs_main(["plan", str(src), "-o", str(wpl)]) == 0
    assert gcs_main(["plan", str(wpl), "-o", str(tmp_path / "d.plan")]) == 0, \
        capsys.readouterr().err
    back = json.loads((tmp_path / "d.plan").read_text())
    assert back["mission"]["plannedHomePosition"] == [0, 0, 0]


def test_an_all_zero_home_row_takes_home_or_the_first_position(tmp_path, capsys):
    src = CORPUS / "users" / "uavf_TestArcMission.waypoints"
    m = formats.load(src)
    assert m.home == (33.642727, -117.825239, 0.0)            # item 1's position
    assert any("item 1's position stands in" in w for w in m.source.warnings)
    assert gcs_main(["plan", str(src), "--home", "33.6425,-117.8250,15",
                     "-o", str(tmp_path / "h.waypoints")]) == 0
    assert formats.load(src, home=(33.6425, -117.825, 15.0)).home == (33.6425, -117.825, 15.0)
    # the file's own all-zero row is written back while the stand-in home is not changed
    formats.save(m, tmp_path / "z.waypoints")
    assert (tmp_path / "z.waypoints").read_text().splitlines()[1].split("\t")[8:11] == \
        ["0", "0", "0"]
    assert gcs_main(["plan", str(src), "--home", "91,0,0"]) == 2
    assert "--home: lat must be in [-90, 90]" in capsys.readouterr().err


def test_a_first_row_in_another_frame_is_read_with_a_warning(capsys):
    src = CORPUS / "users" / "uav-cyber-sim_mission_change_speed.waypoints"
    m = formats.load(src)
    assert m.home[2] == 0.0 and m.to_items()
    assert gcs_main(["plan", str(src)]) == 0
    assert "frame 3 (GLOBAL_RELATIVE_ALT): its altitude 0 m is read as the home's AMSL " \
        "altitude" in capsys.readouterr().out


def test_null_home_altitude_reads_and_is_written_back_null(tmp_path):
    doc = plan_doc()
    doc["mission"]["plannedHomePosition"][2] = None
    m = formats.load(write(tmp_path, doc))
    assert m.home == (47.3977444, 8.5455918, 0.0)
    assert any("home altitude null" in w for w in m.source.warnings)
    formats.save(m, tmp_path / "b.plan")
    assert json.loads((tmp_path / "b.plan").read_text())["mission"]["plannedHomePosition"] \
        == [47.3977444, 8.5455918, None]
    formats.save(m, tmp_path / "b.waypoints")
    assert (tmp_path / "b.waypoints").read_text().splitlines()[1].split("\t")[10] == "nan"
    assert formats.load(tmp_path / "b.waypoints").home == m.home


# --------------------------------------------------------- QGroundControl's older item form
@pytest.mark.parametrize("name", ["qgroundcontrol/SectionTest.plan",
                                  "qgroundcontrol/OldFileFormat.mission"])
def test_qgroundcontrols_coordinate_item_form_is_read(name, tmp_path):
    doc = json.loads((CORPUS / name).read_text())
    items = doc["mission"]["items"] if "mission" in doc else doc["items"]
    m = formats.load(CORPUS / name)
    got = m.to_items()
    assert len(got) == len(items)
    for it, raw in zip(got, items, strict=True):
        want = [NAN if x is None else x for x in raw["params"] + raw["coordinate"]]
        have = [it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
        assert [("nan" if math.isnan(x) else x) for x in have] == \
            [("nan" if math.isnan(x) else x) for x in want]
    formats.save(m, tmp_path / "x.plan")                 # written in the 7-params form
    assert all(len(i["params"]) == 7 and "coordinate" not in i for i in json.loads(
        (tmp_path / "x.plan").read_text())["mission"]["items"])
    with pytest.raises(MissionFileError, match=r"\.mission format is read, not written"):
        formats.save(m, tmp_path / "x.mission")


# ------------------------------------------------------------------------ WPL: # comments
def test_wpl_comments_are_skipped_kept_and_written_back(tmp_path):
    src = CORPUS / "ardupilot" / "rtl.txt"
    m = formats.load(src)
    assert len(m.to_items()) == 8
    formats.save(m, tmp_path / "r.txt")
    lines = (tmp_path / "r.txt").read_text().splitlines()
    orig = src.read_text().splitlines()
    assert [ln for ln in lines if ln.startswith("#")] == \
        ["# " + " ".join(c[1:].strip() for c in orig[1:3])] + \
        [ln for ln in orig[3:] if ln.startswith("#")]
    dropped = formats.save(m, tmp_path / "r.plan")
    assert any(d.startswith("comments: 9 comment block(s)") for d in dropped)


def test_a_bad_wpl_row_is_named_by_its_line_and_row(tmp_path):
    text = (CORPUS / "ardupilot" / "rtl.txt").read_text().splitlines()
    text[7] = text[7].replace("\t16\t", "\tx\t")            # row 2, after four comment lines
    p = tmp_path / "bad.txt"
    p.write_text("\n".join(text) + "\n")
    with pytest.raises(MissionFileError, match=r"line 8 \(row 2\): command: not a number"):
        formats.load(p)


# ---------------------------------------------------------- items after a mid-mission end
@pytest.mark.parametrize("name, after", [("ardupilot/rtl.txt", "item 3 (NAV_RETURN_TO_LAUNCH)"),
                                         ("px4/triangle_gripper_package_delivery.plan",
                                          "item 1 (NAV_LAND)")])
def test_items_after_a_mid_mission_rtl_or_land_warn_and_convert(name, after, tmp_path):
    m = formats.load(CORPUS / name)
    warn = [w for w in check(m).warnings if "never flies them" in w]
    assert len(warn) == 1 and f"follow {after}" in warn[0]
    formats.save(m, tmp_path / "x.plan")
    formats.save(m, tmp_path / "x.waypoints")
    n = len(m.to_items())
    assert len(formats.load(tmp_path / "x.plan").to_items()) == n
    assert len(formats.load(tmp_path / "x.waypoints").to_items()) == n


# --------------------------------------------------------- planning speeds out of range
class _Link:
    def __init__(self, meta):
        self._meta = meta

    def param_metadata(self):
        return self._meta


def test_a_planning_speed_above_the_range_warns_and_is_refused_only_at_upload(tmp_path):
    doc = plan_doc("users/idt-assignments_mission.plan")
    doc["mission"]["hoverSpeed"] = 25
    m = formats.load(write(tmp_path, doc))
    assert m.settings.v_cr_mps == 20.0
    assert any("mission.hoverSpeed: 25 m/s is outside the vehicle range of MPC_XY_CRUISE "
               "[0.1, 20] m/s" in w for w in m.source.warnings)
    formats.save(m, tmp_path / "b.plan")                  # the file's own speed, written back
    assert json.loads((tmp_path / "b.plan").read_text())["mission"]["hoverSpeed"] == 25
    with pytest.raises(OutOfRange, match=r"planning speed 25 m/s .*outside the vehicle range"):
        check_vehicle_ranges(_Link({}), m)
    from flightplan.component_metadata import ParamMeta
    meta = {"MPC_XY_CRUISE": ParamMeta("MPC_XY_CRUISE", "REAL32", 5.0, 0.5, 30.0, "m/s", "")}
    check_vehicle_ranges(_Link(meta), m)        # a vehicle whose range holds it: not refused
    narrow = {"MPC_XY_CRUISE": ParamMeta("MPC_XY_CRUISE", "REAL32", 5.0, 0.5, 15.0, "m/s", "")}
    with pytest.raises(OutOfRange, match="outside the vehicle's own range"):
        check_vehicle_ranges(_Link(narrow), m)


# ------------------------------------------------------------- the .plan's own fields
@pytest.mark.parametrize("name", ["users/idt-assignments_mission.plan",
                                  "px4/vtol_mission_straight_south.plan",
                                  "px4/multicopter_mission_geofence_avoid.plan"])
def test_plan_to_plan_keeps_the_files_own_fields(name, tmp_path):
    orig = plan_doc(name)
    formats.save(formats.load(CORPUS / name), tmp_path / "b.plan")
    back = json.loads((tmp_path / "b.plan").read_text())
    for key in ("firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed"):
        assert back["mission"][key] == orig["mission"][key], key
    own = ("mission", "groundStation", "geoFence", "rallyPoints")   # (written as version 2)
    assert {k: v for k, v in orig.items() if k not in own} == \
        {k: v for k, v in back.items() if k not in own}
    for a, b in zip(orig["mission"]["items"], back["mission"]["items"], strict=True):
        extra = set(a) - {"doJumpId"}
        assert {k: a[k] for k in extra if k != "params"} == \
            {k: b[k] for k in extra if k != "params"}


def test_an_edited_arduplane_plan_stays_an_arduplane_plan(tmp_path):
    doc = copy.deepcopy(plan_doc("users/idt-assignments_mission.plan"))
    doc["mission"]["vehicleType"] = 1                       # an ArduPlane plan
    m = formats.load(write(tmp_path, doc))
    m.settings = m.settings._replace(v_cr_mps=7.0)          # edited
    formats.save(m, tmp_path / "e.plan")
    mis = json.loads((tmp_path / "e.plan").read_text())["mission"]
    assert (mis["firmwareType"], mis["vehicleType"], mis["hoverSpeed"], mis["cruiseSpeed"]) \
        == (3, 1, 7, 15)
