"""Property tests of the mission file parsers (issue 10, "bad input"): TOML missions, .plan
(simple and complex items), QGC WPL 110 and the loader the CLI uses (``gcs.formats.load``).

Any input gives a ``Mission`` or the formats' one clear error: ``ValueError`` from the
``loads_*`` functions, ``MissionFileError`` (a ValueError) from ``load``, which ``gcs``
turns into exit 2 with one line (``gcs.cli.common.load_plan`` -> ``InputError``).  Never
another exception, never a message without the field, never a multi-line message.

Inputs: random text and bytes, and *structured* near-valid documents (valid TOML / JSON with
wrong types, missing keys, NaN / Inf, huge numbers, negative counts, wrong nesting, unicode,
empty lists, duplicate seqs / doJumpIds, absurd lat / lon / alt) so that the deep paths (the
segment checks, the geometry, the items' import into segments, complex items) are reached.
The strategies are shared with ``benchmarks/bench_parsers.py`` (the 20000-example run).
"""

from __future__ import annotations

import copy
import datetime as dt
import json
import math
import os
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

import numpy as np
import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common as mavlink

from gcs.formats import MissionFileError, load
from gcs.formats.qgc_plan import loads_plan
from gcs.formats.toml_plan import loads_toml
from gcs.formats.wpl import loads_wpl
from gcs.plan.feasibility import check
from gcs.plan.mission import Mission

#: examples per property in the fast suite (the benchmark runs 20000 per parser)
_N = int(os.environ.get("GCS_FUZZ_EXAMPLES", "0"))    # more examples, to explore
_HEALTH = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much]
#: the structured documents (each parsed, checked and tabled: ~20 ms an example)
FAST = settings(max_examples=_N or 25, derandomize=True, deadline=None, database=None,
                suppress_health_check=_HEALTH)
#: random text (mostly refused at once)
FAST_TEXT = settings(max_examples=_N or 80, derandomize=True, deadline=None, database=None,
                     suppress_health_check=_HEALTH)
HOME = (53.1467, 8.1811, 10.0)


# --------------------------------------------------------------------------- the outcome
def outcome(parse: Callable[[], Mission]) -> Mission | None:
    """Run ``parse``: a Mission, or None after the one clear error (a plain ValueError with
    a one-line message naming what was wrong); anything else fails the test."""
    try:
        m = parse()
    except ValueError as e:
        assert_clear(e)
        event(f"error: {str(e).split(':')[0][:30]}")
        return None
    assert isinstance(m, Mission)
    event(f"mission of {len(m.segments)} segments")
    cli_view(m)
    return m


def cli_view(m: Mission) -> None:
    """What ``gcs plan`` does with a mission it read: the feasibility report (never an
    exception: a mission the vehicle would refuse is an error finding) and the segment
    table (ValueError only when there is no trajectory, which the report then names)."""
    rep = check(m)
    try:
        m.segment_table()
    except ValueError as e:
        assert_clear(e)
        assert not rep.ok, f"segment table failed but the plan is feasible: {e}"


def assert_clear(e: ValueError, prefix: str = "") -> None:
    """``e`` is the formats' clear error: a ValueError (or MissionFileError), not some
    other ValueError subclass leaking out (UnicodeError, JSONDecodeError, ...), one line,
    starting with ``prefix`` and naming something (not a bare message)."""
    assert type(e) in (ValueError, MissionFileError), f"{type(e).__name__}: {e}"
    msg = str(e)
    assert msg.startswith(prefix), msg
    body = msg[len(prefix):]
    assert "\n" not in msg and "\r" not in msg, repr(msg)
    assert len(body.strip()) > 10, repr(msg)
    assert "unexpected content" not in msg, msg     # the loader's last-resort message


# --------------------------------------------------------------------------- values
FINITE = st.floats(allow_nan=False, allow_infinity=False)
NUMBERS = st.one_of(
    st.integers(min_value=-3, max_value=400),
    st.floats(min_value=-1000.0, max_value=1000.0),
    st.sampled_from([0, 0.0, -0.0, 1, -1, 2, 0.5, 1e-300, 5e-324, 1e308, -1e308,
                     1.7976931348623157e308, 2**31, 2**63 - 1, -(2**63), 10**30, 65535,
                     65536, 360, 90.0001, -180.5,
                     math.nan, math.inf, -math.inf]),
    FINITE,
)
TEXT = st.text(st.characters(exclude_categories=("Cs",)), max_size=12)
LAT = st.one_of(st.floats(min_value=53.13, max_value=53.16), st.sampled_from(
    [90.0, -90.0, 90.5, -1000.0, 0.0, math.nan, math.inf]), NUMBERS)
LON = st.one_of(st.floats(min_value=8.17, max_value=8.19), st.sampled_from(
    [180.0, -180.0, 181.0, 0.0, 1e300, math.nan]), NUMBERS)
JUNK_SCALARS = st.one_of(NUMBERS, TEXT, st.booleans(),
                         st.sampled_from(["", "nan", "5", "home", "previous", "cos", "é",
                                          "\u202e", "\x00"]))


def junk(leaves: st.SearchStrategy[Any] = JUNK_SCALARS) -> st.SearchStrategy[Any]:
    """Any nesting of lists and string-keyed tables of ``leaves``."""
    return st.recursive(leaves, lambda c: st.one_of(
        st.lists(c, max_size=4), st.dictionaries(TEXT, c, max_size=4)), max_leaves=8)


JUNK = junk()


def plausible(lo: float, hi: float) -> st.SearchStrategy[Any]:
    """A number in [lo, hi] mostly, else any number."""
    return sometimes(st.floats(lo, hi), NUMBERS, 6)


def sometimes(good: st.SearchStrategy[Any], bad: st.SearchStrategy[Any] | None = None,
              one_in: int = 16) -> st.SearchStrategy[Any]:
    """Mostly ``good``, now and then (about 1 in ``one_in``) ``bad`` (default: junk), so
    that a document with a dozen fields still often gets through to its deep checks."""
    return _sometimes(good, JUNK if bad is None else bad, one_in)


def one_in(draw: st.DrawFn, n: int) -> bool:
    """True about once in ``n`` draws (hypothesis favours small integers, so the rare
    case is the largest one)."""
    return draw(st.integers(1, n)) == n


@st.composite
def _sometimes(draw: st.DrawFn, good: st.SearchStrategy[Any], bad: st.SearchStrategy[Any],
               one_in: int) -> Any:
    return draw(bad) if draw(st.integers(1, one_in)) == one_in else draw(good)


@st.composite
def table(draw: st.DrawFn, fields: dict[str, st.SearchStrategy[Any]],
          extra: tuple[str, ...] = (), required: tuple[str, ...] = ()) -> dict[str, Any]:
    """A table with some of ``fields`` (each value from its strategy; the ``required`` ones
    nearly always), in any order, and now and then an unknown or misspelt key."""
    keys = draw(st.lists(st.sampled_from(sorted(fields)), unique=True, max_size=len(fields)))
    keys += [k for k in required if k not in keys and not one_in(draw, 20)]
    if one_in(draw, 10):
        keys = sorted(fields)                 # all of them
    if draw(st.booleans()):
        keys = draw(st.permutations(keys))
    out = {k: draw(fields[k]) for k in keys}
    if one_in(draw, 20):
        out[draw(st.one_of(st.sampled_from(list(extra) or ["x"]), TEXT))] = draw(JUNK)
    return out


# --------------------------------------------------------------------------- TOML documents
def toml_value(v: Any) -> str:
    """``v`` as an inline TOML value (tables inline, arrays of them for [[...]])."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if v != v else ("inf" if v == math.inf else "-inf" if v == -math.inf
                                     else repr(v))
    if isinstance(v, str):
        return toml_str(v)
    if isinstance(v, (dt.date, dt.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{toml_str(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def toml_str(s: str) -> str:
    """A TOML basic string of ``s`` (any unicode but surrogates)."""
    out = []
    for c in s:
        o = ord(c)
        if 0x20 <= o < 0x7F and c not in '"\\':
            out.append(c)
        else:
            out.append(f"\\u{o:04x}" if o < 0x10000 else f"\\U{o:08x}")
    return '"' + "".join(out) + '"'



def toml_doc(doc: dict[str, Any]) -> str:
    """A TOML document whose tomllib parse is ``doc``."""
    return "".join(f"{toml_str(k)} = {toml_value(v)}\n" for k, v in doc.items())


TOML_SCALARS = st.one_of(JUNK_SCALARS, st.dates(), st.times())
OFFSET = table({"north_m": plausible(-300, 300), "east_m": plausible(-300, 300),
                "up_m": plausible(-20, 120),
                "from": sometimes(st.sampled_from(["home", "previous"]))}, ("north", "lat"),
               ("north_m", "east_m"))
GEO = table({"lat": sometimes(LAT), "lon": sometimes(LON), "alt_m": plausible(-20, 120)},
            ("alt", "north_m"), ("lat", "lon", "alt_m"))
POINT = sometimes(st.one_of(OFFSET, GEO))
RAMPS = st.sampled_from(["jump", "x", "x2", "-x2", "x3", "cos", "jerk", "COS", ""])
OVERRIDES = {"v_cr_mps": plausible(0.1, 20.0), "climb_rate_mps": plausible(0.1, 8.0),
             "sink_rate_mps": plausible(0.1, 4.0), "ramp": sometimes(RAMPS),
             "t_alter_s": plausible(0.0, 10.0), "corner_radius_m": plausible(0.0, 50.0)}
SEG_FIELDS: dict[str, dict[str, st.SearchStrategy[Any]]] = {
    "takeoff": {"alt_m": plausible(0.5, 120)},
    "line": {"to": POINT},
    "arc": {"angle_deg": plausible(1, 359), "exit": POINT, "centre": POINT,
            "dir": sometimes(st.sampled_from([1, -1, 0, 2, 1.0]))},
    "circle": {"centre": POINT, "radius_m": plausible(1, 100), "turns": plausible(0.1, 3),
               "dir": sometimes(st.sampled_from([1, -1, 0]))},
    "geocentric_circle": {"centre": POINT, "radius_m": plausible(1, 100),
                          "turns": plausible(0.1, 3), "dir": sometimes(st.sampled_from([1, -1])),
                          "target": POINT},
    "loiter": {"time_s": plausible(0, 30)},
    "land": {"at": POINT},
    "rtl": {},
}


@st.composite
def toml_segment(draw: st.DrawFn) -> Any:
    typ = draw(sometimes(st.sampled_from(sorted(SEG_FIELDS)),
                         st.one_of(st.sampled_from(["Line", "circel", "items", ""]), JUNK)))
    fields = dict(SEG_FIELDS.get(typ, {}) if isinstance(typ, str) else {}, **OVERRIDES)
    if typ != "line" and not one_in(draw, 10):
        del fields["corner_radius_m"]           # lines only (else an error, now and then)
    seg = draw(table(fields, ("speed", "radius", "center"),
                     tuple(SEG_FIELDS.get(typ, {})) if isinstance(typ, str) else ()))
    if typ == "arc" and "exit" in seg and "centre" in seg and not one_in(draw, 6):
        del seg[draw(st.sampled_from(["exit", "centre"]))]
    if not one_in(draw, 20):
        seg = {"type": typ, **seg}
    return draw(JUNK) if one_in(draw, 30) else seg


SETTINGS = table({**{k: v for k, v in OVERRIDES.items()}, "takeoff_alt_m": plausible(0.5, 100.0),
                  "land_speed_mps": plausible(0.1, 3.0)}, ("speed", "rtl_alt_m"))
TOML_TOP = {
    "name": sometimes(st.sampled_from(["m", "fuzz mission", "ü"]), st.one_of(TEXT, JUNK)),
    "home": sometimes(table({"lat": sometimes(LAT), "lon": sometimes(LON),
                             "alt": plausible(-50, 3000)}, ("alt_m",), ("lat", "lon", "alt"))),
    "settings": sometimes(SETTINGS),
    "segment": sometimes(st.lists(toml_segment(), min_size=1, max_size=6), st.just([])),
    "fence": sometimes(table({
        "circle": sometimes(st.lists(sometimes(table({
            "centre": POINT, "radius_m": plausible(1, 1000),
            "inclusion": sometimes(st.booleans())}, required=("centre", "radius_m"))), max_size=2)),
        "polygon": sometimes(st.lists(sometimes(table({
            "vertices": sometimes(st.lists(POINT, max_size=5)),
            "inclusion": sometimes(st.booleans())}, required=("vertices",))), max_size=2))},
        ("circles",))),
    "rally": sometimes(st.lists(POINT, max_size=3)),
}


@st.composite
def toml_docs(draw: st.DrawFn) -> str:
    """A near-valid TOML mission document (text)."""
    doc = draw(table(TOML_TOP, ("segments", "Name"), ("name", "home", "segment")))
    if not one_in(draw, 5):
        doc.setdefault("name", "m")
        doc.setdefault("home", {"lat": HOME[0], "lon": HOME[1], "alt": HOME[2]})
    return toml_doc(doc)


def random_toml_text() -> st.SearchStrategy[str]:
    """TOML-ish text: lines of keys, tables and values, or any text."""
    line = st.one_of(
        st.sampled_from(["[home]", "[[segment]]", "[settings]", "[[fence.circle]]",
                         "[[fence.polygon]]", "[[rally]]", "[fence]", 'name = "x"',
                         "lat = 53.1", "lon = 8.1", "alt = 1", 'type = "line"',
                         'to = { north_m = 5 }', "segment = 3", "home = []", "[[home]]",
                         "[segment]", "alt_m = nan", "radius_m = -1", "x = 1979-05-27",
                         "v = 1e999", "= 1", "[", "a = [1, 'x']", "k = 99999999999999999999"]),
        TEXT.map(lambda s: f"k = {json.dumps(s)}"))
    return st.one_of(st.lists(line, max_size=12).map("\n".join), st.text(max_size=200))


# --------------------------------------------------------------------------- .plan documents
COMMANDS = sometimes(st.sampled_from([
    mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_CMD_NAV_TAKEOFF, mavlink.MAV_CMD_NAV_LAND,
    mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, mavlink.MAV_CMD_NAV_LOITER_TURNS,
    mavlink.MAV_CMD_NAV_LOITER_TIME, mavlink.MAV_CMD_NAV_LOITER_UNLIM,
    mavlink.MAV_CMD_DO_JUMP, mavlink.MAV_CMD_DO_CHANGE_SPEED,
    mavlink.MAV_CMD_DO_SET_ROI_LOCATION, mavlink.MAV_CMD_DO_SET_ROI_NONE,
    mavlink.MAV_CMD_DO_SET_ROI_WPNEXT_OFFSET, mavlink.MAV_CMD_DO_SET_CAM_TRIGG_DIST,
    mavlink.MAV_CMD_NAV_DELAY, mavlink.MAV_CMD_CONDITION_YAW, mavlink.MAV_CMD_DO_VTOL_TRANSITION,
    mavlink.MAV_CMD_NAV_VTOL_TAKEOFF, 31, 36, 0, 65535, 1000000, -5]), NUMBERS, 8)
FRAMES = sometimes(st.sampled_from([
    mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_MISSION, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_GLOBAL_INT,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT, 255, -1]),
    NUMBERS, 8)
PARAM = st.one_of(NUMBERS, st.none())
ITEM_PARAMS = st.tuples(PARAM, PARAM, PARAM, PARAM, sometimes(LAT, PARAM), sometimes(LON, PARAM),
                        sometimes(st.floats(-20, 200), PARAM)).map(list)
JUMP_IDS = st.one_of(st.integers(-2, 12), st.none(), NUMBERS)


def simple_item() -> st.SearchStrategy[Any]:
    return table({"type": sometimes(st.just("SimpleItem")), "command": sometimes(COMMANDS),
                  "frame": sometimes(FRAMES), "params": sometimes(ITEM_PARAMS),
                  "autoContinue": sometimes(st.booleans()), "doJumpId": sometimes(JUMP_IDS),
                  "Altitude": st.one_of(NUMBERS, st.none()), "AltitudeMode": NUMBERS},
                 required=("command", "frame", "params"))


@st.composite
def complete_simple_item(draw: st.DrawFn) -> dict[str, Any]:
    """A SimpleItem with every key (reaches the import into segments more often)."""
    return {"type": "SimpleItem", "command": draw(COMMANDS), "frame": draw(FRAMES),
            "params": draw(ITEM_PARAMS), "autoContinue": draw(st.booleans()),
            "doJumpId": draw(JUMP_IDS)}


POLYGON = st.lists(sometimes(st.tuples(LAT, LON).map(list), st.one_of(
    st.lists(NUMBERS, max_size=3), JUNK)), max_size=6)
CAMERA = table({"AdjustedFootprintFrontal": plausible(0.5, 30),
                "AdjustedFootprintSide": plausible(0.5, 30),
                "DistanceToSurface": plausible(-5, 50)},
               required=("AdjustedFootprintFrontal", "AdjustedFootprintSide",
                         "DistanceToSurface"))
COMPLEX = st.one_of(
    table({"type": st.just("ComplexItem"),
           "complexItemType": sometimes(st.sampled_from(["survey", "CorridorScan"])),
           "TransectStyleComplexItem": sometimes(table({"Items": sometimes(
               st.lists(st.one_of(complete_simple_item(), simple_item()), max_size=4))},
               required=("Items",)))}, required=("complexItemType", "TransectStyleComplexItem")),
    table({"type": st.just("ComplexItem"),
           "complexItemType": sometimes(st.sampled_from(["StructureScan"]),
                                        st.sampled_from(["fwLandingPattern", 3, None])),
           "version": sometimes(st.just(3), NUMBERS), "CameraCalc": sometimes(CAMERA),
           "EntranceAltitude": plausible(0, 100), "ScanBottomAlt": plausible(0, 50),
           "StructureHeight": plausible(0, 100),
           "Layers": sometimes(st.sampled_from([1, 2, 3]), NUMBERS),
           "GimbalPitch": sometimes(NUMBERS), "StartFromTop": sometimes(st.booleans()),
           "polygon": sometimes(POLYGON)}, required=(
               "complexItemType", "version", "CameraCalc", "EntranceAltitude", "ScanBottomAlt",
               "StructureHeight", "Layers", "polygon")),
)
PLAN_ITEM = st.one_of(complete_simple_item(), complete_simple_item(), simple_item(), COMPLEX)
HOME_JSON = sometimes(st.tuples(LAT, LON, sometimes(st.floats(-500, 9000))).map(list),
                      st.lists(NUMBERS, max_size=4))
PLAN_TOP = {
    "fileType": sometimes(st.just("Plan")), "version": sometimes(st.just(1), NUMBERS),
    "mission": sometimes(table({
        "version": sometimes(st.just(2), NUMBERS), "plannedHomePosition": HOME_JSON,
        "hoverSpeed": plausible(0.1, 20.0), "cruiseSpeed": plausible(0.1, 20.0),
        "items": sometimes(st.lists(sometimes(PLAN_ITEM), min_size=1, max_size=8),
                           st.just([]))},
        required=("version", "plannedHomePosition", "items"))),
    "geoFence": sometimes(table({
        "circles": sometimes(st.lists(sometimes(table({
            "circle": sometimes(table({"center": sometimes(st.tuples(LAT, LON).map(list)),
                                       "radius": plausible(1, 1000)},
                                      required=("center", "radius"))),
            "inclusion": sometimes(st.booleans())}, required=("circle",))), max_size=2)),
        "polygons": sometimes(st.lists(sometimes(table({
            "polygon": sometimes(POLYGON), "inclusion": sometimes(st.booleans())},
            required=("polygon",))),
            max_size=2))})),
    "rallyPoints": sometimes(table({"points": sometimes(st.lists(
        sometimes(st.tuples(LAT, LON, NUMBERS).map(list)), max_size=3))}, required=("points",))),
}


@st.composite
def plan_docs(draw: st.DrawFn) -> str:
    """A near-valid .plan document (JSON text, NaN / Infinity literals included)."""
    doc = draw(table(PLAN_TOP, ("groundStation",), ("fileType", "version", "mission")))
    if not one_in(draw, 5):
        doc.setdefault("fileType", "Plan")
        doc.setdefault("version", 1)
        mis = doc.setdefault("mission", {})
        if isinstance(mis, dict) and not one_in(draw, 5):
            if not one_in(draw, 4):
                mis["hoverSpeed"] = draw(plausible(0.1, 20.0))
            mis.setdefault("version", 2)
            mis.setdefault("plannedHomePosition", list(HOME))
    return json.dumps(doc)


def random_json_text() -> st.SearchStrategy[str]:
    return st.one_of(junk(st.one_of(JUNK_SCALARS, st.none())).map(json.dumps),
                     st.text(st.sampled_from('{}[],:"0123456789.eE-+ntrufalsNaI \\'),
                             max_size=60),
                     st.text(max_size=100))


# --------------------------------------------------------------------------- WPL texts
def _num_text(x: Any) -> str:
    if isinstance(x, float):
        return repr(x)
    return str(x)


WPL_FIELD = st.one_of(NUMBERS.map(_num_text), st.sampled_from(
    ["nan", "inf", "-inf", "1e400", "-0", "0x10", "1_000", "", " ", "NaN", "١", "½", "1e-400",
     "99999999999999999999", "1.5", "abc"]))


def rarely(good: st.SearchStrategy[Any], bad: st.SearchStrategy[Any]
           ) -> st.SearchStrategy[Any]:
    """``sometimes`` for the 12 fields of a row: rarer mistakes."""
    return _sometimes(good, bad, 60)


@st.composite
def wpl_texts(draw: st.DrawFn) -> str:
    """A near-valid QGC WPL 110 text: a header, then rows of 12 fields, index mostly in
    order, with commands, frames and numbers from the strategies above."""
    rows = [draw(rarely(st.just("QGC WPL 110"),
                           st.sampled_from(["QGC WPL 120", "", "qgc wpl 110", "QGC WPL 110 x"])))]
    n = 0 if one_in(draw, 20) else draw(st.integers(1, 8))
    for k in range(n):
        cols = [draw(WPL_FIELD) if one_in(draw, 30) else str(k),
                draw(rarely(st.sampled_from(["0", "1"]), WPL_FIELD)),
                draw(rarely(FRAMES.map(_num_text), WPL_FIELD)) if k else
                draw(rarely(st.just("0"), WPL_FIELD)),
                draw(rarely(COMMANDS.map(_num_text), WPL_FIELD))]
        cols += [draw(rarely(PARAM.map(lambda x: "nan" if x is None else _num_text(x)),
                                WPL_FIELD)) for _ in range(4)]
        cols += [draw(rarely(LAT.map(_num_text), WPL_FIELD)),
                 draw(rarely(LON.map(_num_text), WPL_FIELD)),
                 draw(rarely(st.floats(-20, 200).map(_num_text), WPL_FIELD)),
                 draw(rarely(st.sampled_from(["0", "1"]), WPL_FIELD))]
        if one_in(draw, 15):
            cols = cols[:draw(st.integers(0, 13))]
        sep = draw(st.sampled_from(["\t", "\t", "\t", " ", "  "]))
        rows.append(sep.join(cols))
    if one_in(draw, 10):
        rows.insert(draw(st.integers(1, len(rows))), "")
    return draw(st.sampled_from(["\n", "\r\n"])).join(rows) + "\n"


# --------------------------------------------------------------------------- mutated files
ROOT = Path(__file__).resolve().parents[3]
TOML_FILES = [tomllib.loads(p.read_text()) for p in sorted((ROOT / "missions").glob("*.toml"))]
PLAN_FILES = [json.loads(p.read_text()) for p in sorted((ROOT / "tests/data/gcs").glob("*.plan"))]
WPL_FILES = [p.read_text() for p in sorted((ROOT / "tests/data/gcs").glob("*.waypoints"))]


def _nodes(doc: Any, path: tuple = ()) -> list[tuple]:
    """Paths (keys / indices) to every node below ``doc``."""
    out = []
    items = doc.items() if isinstance(doc, dict) else enumerate(doc) \
        if isinstance(doc, list) else ()
    for k, v in items:
        out.append(path + (k,))
        out += _nodes(v, path + (k,))
    return out


@st.composite
def mutated(draw: st.DrawFn, bases: list[Any], leaves: st.SearchStrategy[Any]) -> Any:
    """One of the real files ``bases`` (parsed) with one to three mistakes: a value
    replaced by a number or junk, a key or element deleted, an element duplicated (the same
    seq / doJumpId twice), a node wrapped in a list, emptied or given an unknown key."""
    doc = copy.deepcopy(draw(st.sampled_from(bases)))
    for _ in range(draw(st.integers(1, 3))):
        paths = _nodes(doc)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        k = path[-1]
        how = draw(st.sampled_from(["number", "number", "number", "junk", "delete", "dup",
                                    "wrap", "empty", "key"]))
        if how == "number":
            parent[k] = draw(NUMBERS)
        elif how == "junk":
            parent[k] = draw(leaves)
        elif how == "delete":
            del parent[k]
        elif how == "dup" and isinstance(parent, list):
            parent.insert(draw(st.integers(0, len(parent))), copy.deepcopy(parent[k]))
        elif how == "wrap":
            parent[k] = [parent[k]]
        elif how == "empty":
            parent[k] = draw(st.sampled_from([[], {}, ""]))
        elif isinstance(parent[k], dict):
            parent[k][draw(TEXT)] = draw(leaves)
    return doc


@st.composite
def mutated_wpl(draw: st.DrawFn) -> str:
    """A real WPL file with one to three mistakes: a field replaced, a row deleted,
    duplicated or moved, a field added or dropped."""
    rows = [r.split("\t") for r in draw(st.sampled_from(WPL_FILES)).splitlines()]
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(rows) - 1))
        how = draw(st.sampled_from(["field", "field", "field", "delete", "dup", "move",
                                    "add", "drop"]))
        if how == "field" and rows[i]:
            rows[i][draw(st.integers(0, len(rows[i]) - 1))] = draw(WPL_FIELD)
        elif how == "delete" and len(rows) > 1:
            del rows[i]
        elif how == "dup":
            rows.insert(i, list(rows[i]))
        elif how == "move":
            rows.insert(draw(st.integers(0, len(rows))), rows.pop(i))
        elif how == "add":
            rows[i].append(draw(WPL_FIELD))
        elif rows[i]:
            rows[i].pop()
    return "\n".join("\t".join(r) for r in rows) + "\n"


TOML_INPUTS = st.one_of(toml_docs(), mutated(TOML_FILES, TOML_SCALARS).map(toml_doc))
PLAN_INPUTS = st.one_of(plan_docs(), mutated(PLAN_FILES, st.one_of(JUNK, st.none())).map(
    json.dumps))
WPL_INPUTS = st.one_of(wpl_texts(), mutated_wpl())


# --------------------------------------------------------------------------- properties
@FAST
@given(TOML_INPUTS)
def test_toml_documents_give_a_mission_or_a_clear_error(text: str) -> None:
    outcome(lambda: loads_toml(text))


@FAST_TEXT
@given(random_toml_text())
def test_toml_text_gives_a_mission_or_a_clear_error(text: str) -> None:
    outcome(lambda: loads_toml(text))


@FAST
@given(PLAN_INPUTS)
def test_plan_documents_give_a_mission_or_a_clear_error(text: str) -> None:
    outcome(lambda: loads_plan(text, "fuzz"))


@FAST_TEXT
@given(random_json_text())
def test_plan_text_gives_a_mission_or_a_clear_error(text: str) -> None:
    outcome(lambda: loads_plan(text, "fuzz"))


@FAST
@given(WPL_INPUTS, st.sampled_from([None, HOME]))
def test_wpl_texts_give_a_mission_or_a_clear_error(text: str, home: Any) -> None:
    outcome(lambda: loads_wpl(text, "fuzz", home))


@FAST_TEXT
@given(st.text(max_size=200), st.sampled_from([None, HOME]))
def test_wpl_random_text_gives_a_mission_or_a_clear_error(text: str, home: Any) -> None:
    outcome(lambda: loads_wpl(text, "fuzz", home))


_TMP = Path(tempfile.mkdtemp(prefix="fuzz-formats-"))


@FAST
@given(st.one_of(st.binary(max_size=200), TOML_INPUTS.map(str.encode),
                 PLAN_INPUTS.map(str.encode), WPL_INPUTS.map(str.encode)),
       st.sampled_from([".toml", ".plan", ".waypoints", ".txt", ".TOML", ".json", ""]))
def test_load_gives_a_mission_or_one_mission_file_error(data: bytes, ext: str) -> None:
    """Through ``load`` (what the CLI reads files with): bytes of any kind, any extension."""
    path = _TMP / f"fuzz{ext}"
    path.write_bytes(data)
    try:
        m = load(path)
    except MissionFileError as e:
        assert_clear(e, f"{path}: ")
        return
    assert isinstance(m, Mission)


def test_an_infinite_latitude_in_a_wpl_row_is_no_nan_geometry() -> None:
    """Found by the properties: an item at lat inf was converted to NED (NaN, pymap3d's
    RuntimeWarning); it is refused by the vehicle, and the feasibility check says so."""
    text = ("QGC WPL 110\n0\t0\t0\t16\t0\t0\t0\t0\t53.15625\t8.1875\t0.0\t0\n"
            "1\t0\t0\t16\t0\t0\t0\t0\tinf\t8.1875\t0.0\t0\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = loads_wpl(text, "inf", None)
        geo = m.resolved_geometry()
        rep = check(m)
    assert all(np.all(np.isfinite(g.end)) for g in geo)
    assert not rep.ok and "param5 is infinite" in rep.errors[0]


@example('"name" = "m"\n"home" = { "lat" = 53.1, "lon" = 8.1, "alt" = 1 }\n'
         '"segment" = [{ "type" = [] }]\n')          # found: TypeError unhashable type 'list'
@example('"name" = "m"\n"home" = { "lat" = 53.1, "lon" = 8.1, "alt" = 1 }\n'
         '"segment" = [{ "type" = { "a" = 1 } }]\n')
@FAST
@given(st.just('name = "m"\n[home]\nlat = 53.1\nlon = 8.1\nalt = 1\n[[segment]]\ntype = 3\n'))
def test_a_segment_type_that_is_not_a_string_is_a_clear_error(text: str) -> None:
    try:
        loads_toml(text)
    except ValueError as e:
        assert_clear(e)
        assert str(e).startswith("segment 0: type: unknown"), e
    else:
        raise AssertionError("accepted")


def test_gcs_plan_of_a_plan_without_segments_prints_no_traceback(tmp_path, capsys) -> None:
    """Found by the properties: ``gcs plan`` printed the segment table of a file with no
    segments through a ValueError traceback; it now shows the feasibility error."""
    from gcs.cli import main

    p = tmp_path / "empty.toml"
    p.write_text('name = "m"\n[home]\nlat = 53.1\nlon = 8.1\nalt = 1\n')
    assert main(["plan", str(p), "--check"]) == 1
    out = capsys.readouterr()
    assert "infeasible: mission: the vehicle would refuse it: segments: the mission has no " \
        "segments" in out.out and "Traceback" not in out.err


@pytest.mark.parametrize("seg, msg", [
    ('type = "line"\nto = { up_m = 1e308 }',
     "segment 0 (line): to: up_m: must be within ±100000 m (got 1e+308)"),
    ('type = "line"\nto = { lat = 53.1, lon = 8.1, alt_m = -1e300 }',
     "segment 0 (line): to: alt_m: must be within ±100000 m (got -1e+300)"),
    ('type = "line"\nto = { north_m = 1e12, from = "previous" }',
     "segment 0 (line): to: north_m: must be within ±1e+06 m (got 1e+12)"),
    ('type = "takeoff"\nalt_m = 1e200', "segment 0 (takeoff): alt_m: must be <= 100000 m"),
])
def test_absurd_distances_and_altitudes_are_refused_at_load(seg: str, msg: str) -> None:
    """Found by the properties: points 1e300 m away overflowed the geometry (NaN, numpy's
    RuntimeWarnings) and were refused only by the preview, as "length_m: must be finite";
    now the file's field is named."""
    with pytest.raises(ValueError) as e:
        loads_toml(f'name = "m"\n[home]\nlat = 53.1\nlon = 8.1\nalt = 1\n[[segment]]\n{seg}\n')
    assert str(e.value).startswith(msg), e.value
    assert_clear(e.value)


@example('{"version": 1, "fileType": "Plan", "mission": {"items": [{"type": "SimpleItem", '
         '"command": 177, "frame": 2, "params": [-Infinity, 0, 0, 0, 0, 0, 0], '
         '"autoContinue": true, "doJumpId": 1}], "plannedHomePosition": [53.1, 8.1, 0], '
         '"version": 2}}')        # found by the benchmark: OverflowError, a traceback in gcs
@FAST
@given(st.sampled_from(["Infinity", "1e400", "NaN", "1.5", "7"]).map(
    lambda p1: '{"version": 1, "fileType": "Plan", "mission": {"items": [{"type": '
               '"SimpleItem", "command": 177, "frame": 2, "params": [' + p1 + ', 0, 0, 0, 0, '
               '0, 0], "doJumpId": 1}], "plannedHomePosition": [53.1, 8.1, 0], "version": 2}}'))
def test_a_do_jump_to_an_infinite_doJumpId_is_a_clear_error(text: str) -> None:
    m = outcome(lambda: loads_plan(text, "jump"))
    assert m is None or "NaN" in text or "1.5" in text


@pytest.mark.parametrize("ext, text", [
    (".plan", "[" * 100000 + "]" * 100000),
    (".toml", "a = " + "[" * 100000 + "]" * 100000),
    (".toml", "a = " + "{ b = " * 5000 + "1" + " }" * 5000),
], ids=["plan-arrays", "toml-arrays", "toml-tables"])
def test_documents_nested_too_deeply_are_a_clear_error(tmp_path, ext: str, text: str) -> None:
    """The decoders' RecursionError was a traceback in gcs."""
    p = tmp_path / f"deep{ext}"
    p.write_text(text)
    with pytest.raises(MissionFileError) as e:
        load(p)
    assert_clear(e.value, f"{p}: ")
    assert "nested too deeply" in str(e.value)
