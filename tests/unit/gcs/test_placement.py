"""Plans at the vehicle's home (``gcs.fly.placement``): a TOML plan is placed at the vehicle's
home (--keep-home keeps the file's positions), absolute plans whose first waypoint is beyond
MIS_DIST_1WP are refused with both positions, and the feasibility check flags items below the
ground. The flights against vehicle-sim at PX4 SITL's home are in
``tests/loopback/gcs/test_home.py``."""

from __future__ import annotations

from pathlib import Path

import pytest

from flightplan.geodesy import geodetic_to_ned, ned_to_geodetic
from gcs import formats
from gcs.fly.placement import PX4_MIS_DIST_1WP_M, place_plan
from gcs.plan import FenceCircle, GeoPoint, Line, Mission, Offset, Takeoff
from gcs.plan.feasibility import check

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data" / "gcs"
PX4_HOME = (47.397742, 8.545594, 488.0)


def ne(lat: float, lon: float, home) -> tuple[float, float]:
    n, e, _ = geodetic_to_ned(lat, lon, 0.0, home[0], home[1], 0.0)
    return float(n), float(e)


def positions(m: Mission, home) -> list[tuple[float, float, float]]:
    return [(*ne(it.lat_deg, it.lon_deg, home), it.alt_m) for it in m.to_items()
            if it.command in (16, 18, 21, 22)]


# ------------------------------------------------------------------------- unit
def test_a_toml_plan_is_placed_at_the_vehicles_home():
    m = formats.load(ROOT / "missions" / "geocentric_circle_25m.toml")
    m.fence = [FenceCircle(GeoPoint(53.1467, 8.1811), 200.0)]
    m.rally = [GeoPoint(53.1469, 8.1811, 12.0)]
    m.validate()
    p = place_plan(m, PX4_HOME)
    assert p.error is None and p.moved_m > 600e3
    assert p.mission.home == PX4_HOME
    assert any("placing the plan at the vehicle's home (47.3977420, 8.5455940, 488 m AMSL) "
               "instead of the file's home (53.1467000, 8.1811000, 10 m AMSL)" in n
               for n in p.notes)
    want = positions(m, m.home)
    got = positions(p.mission, PX4_HOME)
    assert len(got) == len(want)
    for a, b in zip(got, want, strict=True):
        assert a == pytest.approx(b, abs=0.01)
    c = p.mission.point_position(p.mission.fence[0].centre)
    assert ne(c[0], c[1], PX4_HOME) == pytest.approx((0.0, 0.0), abs=0.01)
    r = p.mission.point_position(p.mission.rally[0])
    assert r[2] == pytest.approx(12.0, abs=1e-3)
    assert p.summary()["placed_at_vehicle_home"] is True


def test_a_plan_at_the_same_site_is_referred_to_the_vehicles_own_home():
    """The vehicle sets home from its estimate, decimetres off the file's home: the plan is
    still flown from the vehicle's home exactly (as the vehicle flies its items from there),
    silently, and an identical home leaves the plan as it is."""
    m = formats.load(ROOT / "missions" / "line_100m.toml")
    near = ned_to_geodetic(0.3, -0.2, 0.1, *m.home)
    p = place_plan(m, near)
    assert p.error is None and not p.notes and p.summary()["placed_at_vehicle_home"] is False
    assert p.mission.home == pytest.approx(near)
    for a, b in zip(positions(p.mission, near), positions(m, m.home), strict=True):
        assert a == pytest.approx(b, abs=0.01)
    assert place_plan(m, m.home).mission is m
    # at its own home nothing moves
    same = place_plan(m, m.home)
    assert same.mission is m and same.moved_m == 0.0 and not same.notes


def test_keep_home_keeps_the_files_positions_and_is_refused_far_away():
    m = formats.load(ROOT / "missions" / "line_100m.toml")
    p = place_plan(m, PX4_HOME, keep_home=True, max_first_wp_m=PX4_MIS_DIST_1WP_M)
    assert p.moved_m == 0.0 and p.mission.home == m.home
    assert p.error is not None
    assert "(53.1467000, 8.1811000)" in p.error          # the plan's first waypoint
    assert "(47.3977420, 8.5455940, 488 m AMSL)" in p.error   # the vehicle's home
    assert "MIS_DIST_1WP 900 m" in p.error
    # 300 m away: flown where the file says, planned from the vehicle's home
    near = (53.1467 + 300 / 111194.9, 8.1811, 10.0)
    q = place_plan(m, near, keep_home=True)
    assert q.error is None and q.mission.flight_home == near
    line_end = q.mission.trajectory().segments[1].end_position_ned
    assert line_end[0] == pytest.approx(-200.0, abs=0.5)     # 100 m north of the file's home


def test_an_absolute_plan_beyond_mis_dist_1wp_is_refused_with_both_positions():
    m = formats.load(DATA / "qgc_square_orbit.plan")
    p = place_plan(m, PX4_HOME, max_first_wp_m=900.0)
    assert p.error and "item 0, NAV_TAKEOFF) at (53.1467000, 8.1811000)" in p.error
    assert "vehicle's home (47.3977420, 8.5455940, 488 m AMSL)" in p.error
    assert place_plan(m, PX4_HOME, max_first_wp_m=0.0).error is None   # 0 disables it
    ok = place_plan(m, m.home, max_first_wp_m=900.0)
    assert ok.error is None


def test_feasibility_flags_items_below_the_ground(tmp_path):
    m = formats.load(DATA / "mavproxy_orbit.waypoints")
    assert check(m).ok
    rows = (DATA / "mavproxy_orbit.waypoints").read_text().splitlines()
    cols = rows[3].split("\t")
    assert cols[3] == "16"
    cols[10] = "-3"                                      # a waypoint 3 m below home
    rows[3] = "\t".join(cols)
    p = tmp_path / "low.waypoints"
    p.write_text("\n".join(rows) + "\n")
    rep = check(formats.load(p))
    assert not rep.ok
    assert any(f.kind == "ground" and "item 1 (NAV_WAYPOINT): 3.0 m below the ground" in
               f.message for f in rep.findings), rep.errors
    # frame GLOBAL (AMSL): 4 m AMSL with home at 12.5 m AMSL
    cols[2], cols[10] = "0", "4"
    rows[3] = "\t".join(cols)
    p.write_text("\n".join(rows) + "\n")
    rep = check(formats.load(p))
    assert any("8.5 m below the ground" in e for e in rep.errors), rep.errors


def test_a_segment_plan_stays_above_ground():
    m = Mission("x", (53.1467, 8.1811, 10.0), segments=[Takeoff(5.0), Line(Offset(20, 0, 5))])
    assert not any(f.kind == "ground" for f in check(m).findings)
