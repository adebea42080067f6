"""Plans at the vehicle's home, flown by `gcs` against vehicle-sim started at PX4 SITL's home: a
TOML plan is placed at the vehicle's home, --keep-home is refused by MIS_DIST_1WP, a
QGroundControl plan is uploaded unchanged, and `make run`'s mission flies there."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from flightplan.geodesy import geodetic_to_ned
from gcs import formats
from vehicle_sim.harness import vehicle_process

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data" / "gcs"
PX4_HOME = (47.397742, 8.545594, 488.0)
GCS = [sys.executable, "-m", "gcs.cli"]
SPEED = 20.0


def ne(lat: float, lon: float, home) -> tuple[float, float]:
    n, e, _ = geodetic_to_ned(lat, lon, 0.0, home[0], home[1], 0.0)
    return float(n), float(e)


# ------------------------------------------------------------------------- loopback
def run_gcs(*args, timeout=300):
    return subprocess.run([*GCS, *args], capture_output=True, text=True, timeout=timeout,
                          cwd=ROOT)


@pytest.fixture(scope="module")
def px4_home_vehicle():
    home = ",".join(repr(x) for x in PX4_HOME)
    with vehicle_process("--home", home, speed=SPEED, seed=3) as (proc, ports):
        yield f"udpin:127.0.0.1:{ports[0]}"


def wpl_positions(path: Path) -> list[tuple[int, float, float]]:
    out = []
    for line in path.read_text().splitlines()[2:]:
        c = line.split("\t")
        if c[3] in ("16", "21", "22"):
            out.append((int(c[3]), float(c[8]), float(c[9])))
    return out


def test_fly_a_toml_plan_at_px4_sitl_home(px4_home_vehicle, tmp_path):
    url = px4_home_vehicle
    out = run_gcs("fly", "missions/line_100m.toml", "--connect", url, "--timeout", "60",
                  "--tlog", str(tmp_path / "f.tlog"), "--summary-json", str(tmp_path / "s.json"))
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    # Home is where the vehicle's estimate put it (PX4 sets home from the estimated position),
    # within the estimator's error of the --home it was started at.
    assert "placing the plan at the vehicle's home (47.39774" in out.stdout
    assert "MIS_DIST_1WP" not in out.stdout       # the vehicle has the param: no fallback note
    s = json.loads((tmp_path / "s.json").read_text())
    assert s["completed"] is True and s["placed_at_vehicle_home"] is True
    vh = tuple(s["vehicle_home"])
    assert math.hypot(*ne(vh[0], vh[1], PX4_HOME)) < 1.0 and abs(vh[2] - PX4_HOME[2]) < 1.0
    assert s["plan_home"] == [53.1467, 8.1811, 10.0]
    assert s["path_deviation_m"]["rms"] < 0.8
    out = run_gcs("download", "-o", str(tmp_path / "back.waypoints"), "--connect", url,
                  "--timeout", "60")
    assert out.returncode == 0, out.stderr
    pos = wpl_positions(tmp_path / "back.waypoints")
    assert [c for c, _, _ in pos] == [22, 16, 21]
    for _, lat, lon in pos:
        assert math.hypot(*ne(lat, lon, vh)) < 101.0     # near the vehicle's home
    assert ne(pos[1][1], pos[1][2], vh) == pytest.approx((100.0, 0.0), abs=0.05)


def test_keep_home_is_refused_by_mis_dist_1wp(px4_home_vehicle, tmp_path):
    out = run_gcs("fly", "missions/line_100m.toml", "--keep-home", "--connect",
                  px4_home_vehicle, "--timeout", "60", "--tlog", str(tmp_path / "k.tlog"))
    assert out.returncode == 1, out.stdout + out.stderr
    assert "refused: the first waypoint" in out.stderr and "Traceback" not in out.stderr
    assert "(53.1467000, 8.1811000)" in out.stderr
    # The vehicle's home, wherever it re-set itself after the last landing (as PX4 does).
    m = re.search(r"the vehicle's home \(([-\d.]+), ([-\d.]+), ([-\d.]+) m AMSL\)", out.stderr)
    assert m, out.stderr
    assert math.hypot(*ne(float(m[1]), float(m[2]), PX4_HOME)) < 150.0
    out = run_gcs("upload", str(DATA / "qgc_square_orbit.plan"), "--connect",
                  px4_home_vehicle, "--timeout", "60")
    assert out.returncode == 1 and "farther than MIS_DIST_1WP 10000 m" in out.stderr, \
        out.stdout + out.stderr


def test_upload_sends_a_plans_items_unchanged(px4_home_vehicle, tmp_path):
    """A QGroundControl plan (speed change at the default speed, ROI, loiter turns, ROI none,
    DO_JUMP) placed near the vehicle, uploaded unedited: the vehicle holds every item."""
    doc = json.loads((DATA / "qgc_mixed.plan").read_text())
    dlat, dlon = PX4_HOME[0] - 53.1467, PX4_HOME[1] - 8.1811
    doc["mission"]["plannedHomePosition"] = list(PX4_HOME)
    for it in doc["mission"]["items"]:
        if it["frame"] == 3 and it["params"][4]:
            it["params"][4] += dlat
            it["params"][5] += dlon
    doc["mission"]["items"] = [it for it in doc["mission"]["items"] if it["command"] != 183]
    src = tmp_path / "mixed.plan"
    src.write_text(json.dumps(doc, indent=4))
    m = formats.load(src)
    want = m.to_items()
    assert want[1].command == 178 and want[1].param2 == 5.0
    out = run_gcs("upload", str(src), "--connect", px4_home_vehicle, "--timeout", "60")
    assert out.returncode == 0 and f"uploaded {len(want)} mission items" in out.stdout, \
        out.stdout + out.stderr
    out = run_gcs("download", "-o", str(tmp_path / "back.waypoints"), "--connect",
                  px4_home_vehicle, "--timeout", "60")
    assert out.returncode == 0, out.stderr
    got = formats.load(tmp_path / "back.waypoints").to_items()
    assert len(got) == len(want)
    for a, b in zip(got, want, strict=True):
        assert (a.command, a.frame, a.autocontinue) == (b.command, b.frame, b.autocontinue)
        for u, v in zip((a.param1, a.param2, a.param3, a.param4, a.lat_deg, a.lon_deg, a.alt_m),
                        (b.param1, b.param2, b.param3, b.param4, b.lat_deg, b.lon_deg, b.alt_m),
                        strict=True):
            assert (math.isnan(u) and math.isnan(v)) or u == pytest.approx(v, abs=2e-7)


def test_make_run_mission_flies_at_px4_sitl_home(px4_home_vehicle, tmp_path):
    out = run_gcs("fly", "missions/geocentric_circle_25m.toml", "--connect", px4_home_vehicle,
                  "--timeout", "60", "--tlog", str(tmp_path / "g.tlog"), "--summary-json",
                  str(tmp_path / "g.json"), "--report", str(tmp_path / "rep"))
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    s = json.loads((tmp_path / "g.json").read_text())
    assert s["completed"] is True and s["heading_error_deg"]["mean"] < 5.0
    assert (tmp_path / "rep" / "summary.md").exists()
