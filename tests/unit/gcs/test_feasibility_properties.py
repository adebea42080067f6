"""Property tests of the feasibility check (issue 10, "bad input"): any mission the plan model
accepts, with any limits, gives a ``Report`` (a mission the vehicle would refuse is an
error finding, never an exception), whose findings and totals are well formed.

Missions are built from the segment types with values from the plausible to the absurd
(tiny and huge radii, speeds at their bounds, angles near 0 and 360, points kilometres
away, far above and below home, every ramp), and from raw items (``Mission.from_items``:
unknown commands, NaN positions, DO_JUMP loops), which the file parsers also make.
"""

from __future__ import annotations

import math
import os
from typing import Any

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from flightplan import trajectory
from flightplan.mission import MissionItem
from gcs.plan import (
    Arc,
    Circle,
    GeocentricCircle,
    GeoPoint,
    Land,
    Line,
    Loiter,
    Mission,
    NavigatorSettings,
    Offset,
    ReturnToLaunch,
    Takeoff,
)
from gcs.plan.feasibility import Limits, Report, check

FAST = settings(max_examples=int(os.environ.get("GCS_FUZZ_EXAMPLES", "0")) or 15,
                derandomize=True, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
HOME = (53.1467, 8.1811, 10.0)
KINDS = {"tilt", "corner", "turn", "ramp", "climb", "sink", "speed", "slowdown", "preview",
         "ground", "sampling", "refused", "unreachable"}


def span(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats in [lo, hi], the ends included often."""
    return st.one_of(st.floats(lo, hi), st.sampled_from([lo, hi]))


DIST = st.one_of(span(-200.0, 200.0), span(-20000.0, 20000.0), st.just(0.0))
UP = st.one_of(span(0.0, 150.0), span(0.0, 150.0), span(-30.0, 150.0), span(-500.0, 3000.0))
OFFSET = st.builds(Offset, DIST, DIST, UP, st.sampled_from(["home", "previous"]))
GEO = st.builds(GeoPoint, span(53.10, 53.20), span(8.10, 8.30), UP)
POINT = st.one_of(OFFSET, OFFSET, GEO)
OVR: dict[str, st.SearchStrategy[Any]] = {
    "v_cr_mps": st.none() | span(0.1, 20.0), "climb_rate_mps": st.none() | span(0.1, 8.0),
    "sink_rate_mps": st.none() | span(0.1, 4.0),
    "ramp": st.none() | st.sampled_from(trajectory.RAMP_TYPES), "t_alter_s": st.none() | span(0.0,
                                                                                              30.0)}
DIR = st.sampled_from([1, -1])
SEGMENT = st.one_of(
    st.builds(Takeoff, alt_m=st.none() | span(0.1, 500.0), **OVR),
    st.builds(Line, to=POINT, corner_radius_m=st.none() | span(0.0, 200.0), **OVR),
    st.builds(Line, to=POINT, **OVR),
    st.builds(Arc, angle_deg=span(0.01, 359.99), exit=POINT, dir=DIR, **OVR),
    st.builds(Arc, angle_deg=span(0.01, 359.99), centre=POINT, dir=DIR, **OVR),
    st.builds(Circle, centre=POINT, radius_m=span(0.05, 2000.0), turns=span(0.01, 5.0),
              dir=DIR, **OVR),
    st.builds(GeocentricCircle, centre=POINT, radius_m=span(0.05, 2000.0),
              turns=span(0.01, 5.0), dir=DIR, target=st.none() | POINT, **OVR),
    st.builds(Loiter, time_s=span(0.0, 120.0), **OVR),
)
END = st.one_of(st.none(), st.builds(Land, at=st.none() | POINT), st.builds(ReturnToLaunch))
SETTINGS = st.fixed_dictionaries({
    "v_cr_mps": span(0.1, 20.0), "climb_rate_mps": span(0.1, 8.0),
    "sink_rate_mps": span(0.1, 4.0), "land_speed_mps": span(0.1, 3.0),
    "ramp": st.sampled_from(trajectory.RAMP_TYPES), "t_alter_s": span(0.0, 30.0),
    "takeoff_alt_m": span(0.5, 100.0), "corner_radius_m": span(0.0, 100.0),
    "rtl_return_alt_m": span(0.0, 150.0), "acceptance_radius_m": span(0.05, 200.0),
    "corner_lat_acc_mps2": span(0.1, 10.0)}).map(lambda kw: NavigatorSettings(**kw))
LIMITS = st.builds(Limits, span(1.0, 89.0), span(0.1, 20.0), span(0.1, 20.0), span(0.5, 50.0))


@st.composite
def missions(draw: st.DrawFn) -> Mission | None:
    """A mission of the segment model, or None when the model refuses the geometry (an
    arc whose exit is its start, and the like: ValueError, as a file would report it)."""
    segs = draw(st.lists(SEGMENT, min_size=1, max_size=6))
    end = draw(END)
    if end is not None:
        segs.append(end)
    home = (draw(span(-89.0, 89.0)) if draw(st.integers(0, 9)) == 9 else HOME[0],
            HOME[1], draw(st.sampled_from([HOME[2], -400.0, 4000.0])))
    try:
        return Mission("p", home, draw(SETTINGS), segs)
    except ValueError:
        return None


NUM = st.one_of(span(-1000.0, 1000.0), st.sampled_from([math.nan, 0.0, 1e9, -1e9]))
ITEM = st.builds(
    lambda cmd, frame, p, lat, lon, alt: MissionItem(0, cmd, frame, *p, lat, lon, alt),
    st.sampled_from([mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_CMD_NAV_TAKEOFF,
                     mavlink.MAV_CMD_NAV_LAND, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH,
                     mavlink.MAV_CMD_NAV_LOITER_TURNS, mavlink.MAV_CMD_NAV_LOITER_TIME,
                     mavlink.MAV_CMD_DO_JUMP, mavlink.MAV_CMD_DO_CHANGE_SPEED,
                     mavlink.MAV_CMD_DO_SET_ROI_LOCATION, mavlink.MAV_CMD_NAV_DELAY, 31, 5000]),
    st.sampled_from([mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                     mavlink.MAV_FRAME_MISSION, mavlink.MAV_FRAME_LOCAL_NED]),
    st.tuples(NUM, NUM, NUM, NUM), st.one_of(span(53.13, 53.16), NUM),
    st.one_of(span(8.17, 8.19), NUM), st.one_of(span(-20.0, 200.0), NUM))


@st.composite
def item_missions(draw: st.DrawFn) -> Mission | None:
    """A mission of raw items, as .plan / WPL files give them (None: refused)."""
    items = draw(st.lists(ITEM, min_size=1, max_size=8))
    for k, it in enumerate(items):
        it.seq = k
        if it.command == mavlink.MAV_CMD_DO_JUMP:
            it.param1 = float(draw(st.integers(0, len(items) - 1)))
    try:
        return Mission.from_items(items, HOME, name="items", keep_items=True)
    except ValueError:
        return None


def assert_report(rep: Report, m: Mission) -> None:
    """The report is well formed: findings of known kinds and severities with one-line
    messages, figures per segment and totals when the vehicle would fly it."""
    assert isinstance(rep, Report)
    for f in rep.findings:
        assert f.severity in ("error", "warning") and f.kind in KINDS, f
        assert f.message and "\n" not in f.message, f.message
        assert isinstance(f.value, float) and isinstance(f.limit, float)
    if any(f.kind in ("preview", "refused") for f in rep.findings):
        assert not rep.ok and not rep.segments
        event("refused by the preview")
        return
    assert rep.totals["segments"] == len(m.segments)
    for key in ("length_m", "duration_s", "max_tilt_deg", "max_speed_mps"):
        v = rep.totals[key]
        assert v >= 0.0 and not math.isnan(v), (key, v)
    event("feasible" if rep.ok else "infeasible")


@FAST
@given(missions(), LIMITS)
def test_feasibility_of_any_segment_mission_is_a_report(m: Mission | None, lim: Limits) -> None:
    if m is None:
        event("refused by the model")
        return
    assert_report(check(m, lim), m)


@FAST
@given(item_missions())
def test_feasibility_of_any_item_mission_is_a_report(m: Mission | None) -> None:
    if m is None:
        event("refused by the model")
        return
    assert_report(check(m), m)


@pytest.mark.parametrize("time_s", [1e7, 1e300])
def test_a_very_long_mission_is_sampled_coarsely_not_into_memory(time_s: float) -> None:
    """Found by the properties: a 10^7 s loiter asked for 2e8 samples (MemoryError)."""
    m = Mission("long", HOME, NavigatorSettings(), [Takeoff(10.0), Loiter(time_s)])
    rep = check(m)
    assert rep.ok
    assert any(f.kind == "sampling" for f in rep.findings)
    assert rep.totals["duration_s"] >= time_s
    assert len(m.planned_path(rate_hz=10.0).t_s) <= 100_000


def test_an_empty_mission_is_refused_by_the_preview_not_raised() -> None:
    rep = check(Mission("empty", HOME))
    assert not rep.ok and rep.findings[0].kind == "preview"
    assert Mission("empty", HOME).segment_table() == []


def test_a_do_jump_repeated_a_billion_times_is_not_unrolled() -> None:
    """Found by the benchmark's properties: a DO_JUMP repeat count of 1e9 (any file may hold
    one) made the preview unroll the loop without end, gigabytes deep."""
    nan = math.nan
    items = [MissionItem(0, mavlink.MAV_CMD_NAV_TAKEOFF, 3, 0, 0, 0, nan, 53.1467, 8.1811, 10),
             MissionItem(1, mavlink.MAV_CMD_NAV_WAYPOINT, 3, 0, 0, 0, nan, 53.1470, 8.1811, 10),
             MissionItem(2, mavlink.MAV_CMD_NAV_WAYPOINT, 3, 0, 0, 0, nan, 53.1467, 8.1815, 10),
             MissionItem(3, mavlink.MAV_CMD_DO_JUMP, 2, 1, 1e9, 0, 0, 0, 0, 0)]
    m = Mission.from_items(items, HOME, name="jump", keep_items=True)
    rep = check(m)
    assert not rep.ok and rep.errors[0].startswith(
        "mission: cannot be checked: items: more than 10000 legs to preview"), rep.errors
