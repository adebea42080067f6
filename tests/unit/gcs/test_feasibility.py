"""gcs.plan.feasibility: tilt, ramps, climb / sink and speed against the vehicle's limits; the
mission files in missions/ all pass and preview."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flightplan.mission import legs_preview, validate_mission
from flightplan.physics import GRAVITY_MPS2
from gcs import formats
from gcs.plan import Circle, Line, Mission, NavigatorSettings, Offset, Takeoff
from gcs.plan.feasibility import Limits, check, ramp_peak_slope

HOME = (53.1467, 8.1811, 10.0)
ROOT = Path(__file__).resolve().parents[3]
MISSIONS = sorted((ROOT / "missions").glob("*.toml"))
EXPECTED = {"line_100m", "altitude_change", "geocentric_circle_25m", "line_3d_150m_90m",
            "geocentric_circle_30m", "fixed_wing_schedule"}


def prev(n: float = 0.0, e: float = 0.0, up: float = 0.0) -> Offset:
    return Offset(n, e, up, "previous")


def circle_mission(radius: float, v: float, **settings) -> Mission:
    return Mission("c", HOME, NavigatorSettings(**settings), [
        Takeoff(10.0), Line(prev(20)), Circle(prev(30), radius, v_cr_mps=v)])


def test_too_tight_circle_is_refused_with_the_number():
    rep = check(circle_mission(3.0, 8.0))
    assert not rep.ok
    want = math.degrees(math.atan(8.0**2 / 3.0 / GRAVITY_MPS2))
    assert f"{want:.1f}" == "65.3"
    assert any(e.startswith("segment 2 (circle r=3 m at 8 m/s): needs 65.3° tilt, limit 30°")
               for e in rep.errors), rep.errors
    f = [f for f in rep.findings if f.severity == "error"][0]
    assert f.segment == 2 and f.kind == "tilt" and f.value == pytest.approx(want)
    assert f.limit == 30.0


def test_circle_the_vehicle_slows_down_is_a_warning():
    # 5 m/s on 5 m needs 27° (< 30°), but the vehicle limits the lateral acceleration to
    # 2.5 m/s^2: it flies sqrt(12.5) = 3.54 m/s
    rep = check(circle_mission(5.0, 5.0))
    assert rep.ok, rep.errors
    assert any("segment 2 (circle r=5 m at 5 m/s): the vehicle flies it at 3.54 m/s" in w
               for w in rep.warnings), rep.warnings


def test_ramp_acceleration_against_a_lower_tilt_limit():
    m = formats.load(ROOT / "missions" / "line_100m.toml")
    a = 5.0 * (math.pi / 2) / 6.0  # v_cr * max r'(s) / t_alter for the cos ramp
    assert ramp_peak_slope("cos") == pytest.approx(math.pi / 2, rel=1e-6)
    assert ramp_peak_slope("x2") == pytest.approx(2.0)
    rep = check(m, Limits(alpha_max_deg=5.0))
    assert not rep.ok
    need = math.degrees(math.atan(a / GRAVITY_MPS2))
    assert any(e.startswith("segment 1 (line): ramp 'cos' peak acceleration 1.31 m/s²")
               and f"needs {need:.1f}° tilt, limit 5°" in e for e in rep.errors), rep.errors
    assert check(m).totals["max_tilt_deg"] == pytest.approx(need, abs=0.05)


def test_jump_ramp_is_a_warning():
    m = Mission("j", HOME, NavigatorSettings(ramp="jump"), [Takeoff(10.0), Line(prev(50))])
    rep = check(m)
    assert rep.ok
    assert any("ramp 'jump' steps the speed by 5.0 m/s" in w for w in rep.warnings)
    assert ramp_peak_slope("jump") == math.inf


def test_climb_sink_and_speed_limits():
    m = Mission("v", HOME, NavigatorSettings(climb_rate_mps=6.0, sink_rate_mps=4.0), [
        Takeoff(10.0), Line(prev(0, 0, 30)), Line(prev(0, 0, -30))])
    rep = check(m)
    assert any(e.startswith("segment 1 (line): climbs at 6.00 m/s, limit 5 m/s")
               for e in rep.errors), rep.errors
    assert any(e.startswith("segment 2 (line): sinks at 4.00 m/s, limit 3 m/s")
               for e in rep.errors), rep.errors
    fast = Mission("f", HOME, NavigatorSettings(v_cr_mps=12.0), [Takeoff(), Line(prev(300))])
    rep = check(fast, Limits(v_max_mps=10.0))
    assert any("segment 1 (line): flies at 12.00 m/s, limit 10 m/s" in e for e in rep.errors)


def test_fly_through_corner_tilt_uses_the_flown_speed():
    m = Mission("k", HOME, NavigatorSettings(corner_radius_m=4.0), [
        Takeoff(10.0), Line(prev(40)), Line(prev(0, 40))])
    rep = check(m, Limits(alpha_max_deg=12.0))
    # corner speed min(5, sqrt(2.5 * 4)) = 3.16 m/s -> 2.5 m/s^2 -> 14.3°
    assert any(e.startswith("segment 1 (line): corner r=4.0 m at 3.2 m/s needs 14.3° tilt")
               for e in rep.errors), rep.errors


def test_totals():
    m = formats.load(ROOT / "missions" / "line_100m.toml")
    rep = check(m)
    t = rep.totals
    assert t["length_m"] == pytest.approx(10 + 100 + 12, abs=1e-4)  # land: 2 m below ground
    assert t["duration_s"] == pytest.approx(m.trajectory().duration_s)
    assert t["max_speed_mps"] == pytest.approx(5.0)
    assert t["segments"] == 3 and len(rep.segments) == 3


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.name)
def test_mission_files_load_check_and_preview(path):
    m = formats.load(path)
    assert m.name == path.stem
    rep = check(m)
    assert rep.ok, rep.errors
    items = m.to_items()
    assert validate_mission(items) == []
    traj = legs_preview(items, m.home, m.navigator_settings(), (0, 0, 0), on_ground=True)
    assert traj.duration_s == pytest.approx(m.trajectory().duration_s)
    st = traj.sample_at_rate(10.0)
    assert np.all(np.isfinite(st.pos_ned))
    np.testing.assert_allclose(st.pos_ned[-1, :2], m.geometry()[-1]["end"][:2], atol=1e-3)
    assert m.dropped_for_items() == []


def test_all_mission_files_are_there():
    assert {p.stem for p in MISSIONS} >= EXPECTED


def test_paper_missions_fly_the_papers_numbers():
    line = formats.load(ROOT / "missions" / "line_100m.toml")
    seg = line.trajectory_segments_by_model()[1][0]
    assert seg.length_m == pytest.approx(100.0) and seg.profile.v_peak_mps == 5.0
    assert seg.profile.t_up_s == 6.0 and seg.profile.ramp.name == "cos"
    d3 = formats.load(ROOT / "missions" / "line_3d_150m_90m.toml")
    up = d3.trajectory_segments_by_model()[1][0]
    assert up.length_m == pytest.approx(150.0) and up.path_speed_mps == pytest.approx(3.0)
    assert -(up.end_position_ned[2] - up.start_position_ned[2]) == pytest.approx(90.0)
    g25 = formats.load(ROOT / "missions" / "geocentric_circle_25m.toml")
    circ = [s for s in g25.trajectory_segments_by_model()[2] if hasattr(s, "radius_m")][0]
    assert circ.radius_m == pytest.approx(25.0) and circ.yaw_mode == "centre"
    assert circ.profile.v_peak_mps == 5.0 and circ.profile.t_up_s == 18.0
    g30 = formats.load(ROOT / "missions" / "geocentric_circle_30m.toml")
    circ = [s for s in g30.trajectory_segments_by_model()[2] if hasattr(s, "radius_m")][0]
    assert circ.radius_m == pytest.approx(30.0) and circ.profile.v_peak_mps == 3.0
    assert circ.profile.ramp.name == "x2"
    alt = formats.load(ROOT / "missions" / "altitude_change.toml")
    climb = alt.trajectory_segments_by_model()[1][0]
    assert climb.length_m == pytest.approx(30.0) and climb.path_speed_mps == 3.0


def test_refused_preview_is_an_error():
    m = circle_mission(10.0, 5.0)
    m.segments.append(Line(prev(10)))
    m.segments[2].radius_m = -1.0  # broken after construction: the preview refuses it
    rep = check(m)
    assert not rep.ok and "segment 2 (circle): radius_m: must be > 0" in rep.errors[0]
