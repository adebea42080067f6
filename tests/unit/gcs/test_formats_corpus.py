"""Every file of the corpus of real mission files (tests/data/corpus: QGroundControl's, PX4's,
MAVSDK's, MAVProxy's, ArduPilot's and users' files; README.md there names each source) run
through ``gcs plan``, a conversion to every other format and a round trip in its own format
(issue 16): whatever ``gcs plan -o`` writes, ``gcs plan`` reads; the items, the altitude
modes, the fence and the rally points come back, or the loss is named; the files their
source marks broken are refused in one line."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from gcs import formats
from gcs.cli import main as gcs_main
from gcs.formats import MissionFileError
from gcs.plan import Mission

ROOT = Path(__file__).resolve().parents[3]
CORPUS = ROOT / "tests" / "data" / "corpus"
FILES = sorted(p for p in CORPUS.rglob("*")
               if p.is_file() and p.suffix.lower() in formats.EXTENSIONS)
TARGETS = (".plan", ".waypoints", ".toml")

#: the files their own source marks broken, and the words of the one-line refusal
REFUSED = {
    "mavsdk/qgroundcontrol_sample_with_survey_missing_items.plan":
        r"TransectStyleComplexItem.Items: must be a non-empty list",
    "mavsdk/qgroundcontrol_sample_with_survey_wrong_version.plan":
        r"survey version 9 cannot be read",
    "mavsdk/qgroundcontrol_sample_without_mission.plan": r"mission: must be an object",
    "mavsdk/qgroundcontrol_sample_wrong_mission_version.plan": r"mission\.version: expected 2",
    "mavsdk/qgroundcontrol_sample_wrong_overall_version.plan": r"version: expected 1",
    "px4/fw_mission.plan": r"not valid JSON: line 82 .* \(a comment\? JSON has none",
}


def rel(p: Path) -> str:
    return p.relative_to(CORPUS).as_posix()


def item_keys(m: Mission | list) -> list[tuple]:
    out = []
    for it in (m.to_items() if isinstance(m, Mission) else m):
        vals = (it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m)
        out.append((int(it.command), int(it.frame), bool(it.autocontinue),
                    tuple("nan" if math.isnan(v) else round(float(v), 7) for v in vals)))
    return out


def places(m: Mission) -> tuple[list, list]:
    """The fence (kind, inclusion, lat/lon rounded to 1e-7 deg, radius) and rally points
    (lat, lon, alt above home) of ``m``."""
    fence = []
    for f in m.fence:
        if hasattr(f, "radius_m"):
            lat, lon, _ = m.point_position(f.centre)
            fence.append(("circle", f.inclusion, round(lat, 7), round(lon, 7),
                          round(f.radius_m, 3)))
        else:
            fence.append(("polygon", f.inclusion, tuple(
                (round(a, 7), round(b, 7)) for a, b, _ in map(m.point_position, f.vertices))))
    rally = [tuple(round(x, 6) for x in m.point_position(p)) for p in m.rally]
    return fence, rally


def test_the_corpus_is_broad():
    kinds = {p.suffix.lower() for p in FILES}
    assert len(FILES) >= 30 and {".plan", ".waypoints", ".txt", ".mission"} <= kinds
    sources = {p.relative_to(CORPUS).parts[0] for p in FILES}
    assert {"qgroundcontrol", "px4", "mavsdk", "mavsdk_python", "pymavlink", "mavproxy",
            "ardupilot", "users"} <= sources
    listed = (CORPUS / "README.md").read_text()
    for p in FILES:                     # every file's source is recorded
        assert p.name.split("-foamy-")[0] in listed, p


@pytest.mark.parametrize("path", FILES, ids=rel)
def test_gcs_plan_reads_it_or_refuses_it_in_one_line(path, capsys):
    code = gcs_main(["plan", str(path)])
    out, err = capsys.readouterr()
    if rel(path) in REFUSED:
        assert code == 2 and re.search(REFUSED[rel(path)], err), err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        return
    assert code == 0, err
    total = [ln for ln in out.splitlines() if ln.startswith("total:")]
    assert len(total) == 1 and "nan" not in total[0]


@pytest.mark.parametrize("path", [p for p in FILES if rel(p) not in REFUSED], ids=rel)
@pytest.mark.parametrize("target", TARGETS)
def test_every_conversion_reads_back_with_its_losses_named(path, target, tmp_path):
    m = formats.load(path)
    out = tmp_path / f"out{target}"
    try:
        text = "\n".join(formats.save(m, out))   # what gcs plan -o writes (and prints)
    except MissionFileError as e:
        # raw items (commands the segment model has no form for): refused, saying so
        assert target == ".toml" and "have no TOML form" in str(e) and not out.exists()
        return
    back = formats.load(out)                 # whatever gcs plan -o writes, gcs plan reads
    src = m.source
    if src is None or src.home_stand_in is None or src.file_home is not None:
        assert back.home == pytest.approx(m.home, abs=1e-9)    # stand-ins: written back too
    terrain_calc = sorted(k for k, a in (src.altitudes.items() if src else ())
                          if a.mode == 3)
    if target == ".toml":
        # the segment model, lossless; what it changed in the file's items is named
        assert item_keys(back) == item_keys(m.model_items())
        assert len(m.normalisation()) == text.count("normalised: ")
    else:
        assert item_keys(back) == item_keys(m)
    fence, rally = places(m)
    if target == ".waypoints" and m.to_items():
        if fence:
            assert "fence: " in text
        if rally:
            assert "rally: " in text
        for k in terrain_calc:             # the .plan's "calc above terrain" mode: named
            assert re.search(rf"item {k} \(.*calc above terrain", text), text
    else:
        assert places(back) == (fence, rally)
    if target == ".plan" and src is not None and src.fmt in (".plan", ".mission"):
        # the altitude mode of every item, as the file gave it
        got = back.source.altitudes
        assert {k: v for k, v in src.altitudes.items()} == {k: got[k] for k in src.altitudes}


@pytest.mark.parametrize("path", [p for p in FILES if rel(p) not in REFUSED], ids=rel)
def test_round_trip_in_its_own_format_is_stable(path, tmp_path):
    m = formats.load(path)
    ext = ".plan" if path.suffix == ".mission" else path.suffix
    first = tmp_path / f"a{ext}"
    formats.save(m, first)
    again = formats.load(first)
    assert item_keys(again) == item_keys(m) and places(again) == places(m)
    second = tmp_path / f"b{ext}"
    formats.save(again, second)
    assert second.read_text() == first.read_text()
    if ext == ".plan" and path.suffix == ".plan":
        orig = json.loads(path.read_text())
        wrote = json.loads(first.read_text())
        for key in ("firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed",
                    "globalPlanAltitudeMode"):
            if key in orig["mission"]:
                assert wrote["mission"][key] == orig["mission"][key], key
        for k in set(orig) - {"groundStation"}:          # unknown top-level keys too
            assert k in wrote, k
        # (doJumpId: renumbered seq + 1 on every save, as QGroundControl's own save does)
        drop = ("params", "coordinate", "doJumpId")
        kept = [{k: v for k, v in it.items() if k not in drop}
                for it in orig["mission"]["items"] if it.get("type") == "SimpleItem"]
        back = [{k: v for k, v in it.items() if k not in drop}
                for it in wrote["mission"]["items"] if it.get("type") == "SimpleItem"]
        if all("params" in it and len(it["params"]) == 7 for it in orig["mission"]["items"]
               if it.get("type") == "SimpleItem"):
            assert back == kept               # every item key the file had, unknown ones too


def test_fence_and_rally_files_are_never_read_as_missions():
    for name in ("pymavlink/fence-110.txt", "pymavlink/fence.txt", "pymavlink/rally-110.txt",
                 "pymavlink/rally.txt", "ardupilot/CMAC-fence.txt",
                 "users/fence_test_mission.waypoints", "mavproxy/cmac-foamy-rally.txt"):
        m = formats.load(CORPUS / name)
        assert m.segments == [] and m.to_items() == [] and (m.fence or m.rally), name
        assert any("not a mission" in w for w in m.source.warnings), name


def test_a_broken_file_is_one_clear_error():
    with pytest.raises(MissionFileError, match="px4/fw_mission.plan: not valid JSON"):
        formats.load(CORPUS / "px4" / "fw_mission.plan")
