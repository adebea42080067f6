'''The TOML mission format
-----------------------
Human readable, comments (``#``) allowed, lossless (load -> save -> load gives an identical
model).  Units are in the key names; altitudes are metres above home::

    name = "fixed_wing_schedule"            # required

    [home]                                  # required: WGS84 deg, alt m AMSL
    lat = 53.1467
    lon = 8.1811
    alt = 10.0

    [settings]                              # optional; these are the defaults
    v_cr_mps = 5.0          # horizontal cruise speed (vehicle param MPC_XY_CRUISE)
    climb_rate_mps = 3.0    # MPC_Z_V_AUTO_UP
    sink_rate_mps = 1.5     # MPC_Z_V_AUTO_DN
    ramp = "cos"            # jump | x | x2 | -x2 | x3 | cos | jerk (TRJ_RAMP)
    t_alter_s = 3.0         # ramp time (TRJ_T_ALTER)
    corner_radius_m = 0.0   # fly line-line corners through on this radius (0: stop)
    takeoff_alt_m = 10.0    # above home (MIS_TAKEOFF_ALT)
    land_speed_mps = 0.7    # land descent (MPC_LAND_SPEED)

    [[segment]]                             # one table per segment, flown in order
    type = "takeoff"                        # climb to alt_m (default: takeoff_alt_m)
    alt_m = 10

    [[segment]]
    type = "line"                           # 3D line to a point
    to = { north_m = 100, east_m = 0, up_m = 0, from = "previous" }
    v_cr_mps = 4            # any segment: v_cr_mps, climb_rate_mps, sink_rate_mps, ramp,
                            # t_alter_s; lines also corner_radius_m (the corner at their end)

    [[segment]]
    type = "arc"                            # angle_deg in (0, 360), dir +1 cw / -1 ccw,
    angle_deg = 90                          # and exactly one of exit = <point> or
    centre = { north_m = 0, east_m = 20, from = "previous" }   # centre = <point>
    dir = 1

    [[segment]]
    type = "circle"                         # centre (its altitude is the circle's),
    centre = { lat = 53.1472, lon = 8.1811, alt_m = 20 }        # radius_m,
    radius_m = 25                           # turns (default 1), dir (default 1)

    [[segment]]
    type = "geocentric_circle"              # as circle, nose on the centre or on
    centre = { north_m = 0, east_m = 0, up_m = 20, from = "home" }
    radius_m = 25
    target = { lat = 53.1467, lon = 8.1811, alt_m = 0 }         # optional

    [[segment]]
    type = "loiter"                         # hold time_s seconds
    time_s = 5

    [[segment]]
    type = "land"                           # optional at = <point> (altitude ignored);
                                            # or type = "rtl"; nothing may follow either

    [[fence.circle]]                        # optional geofence (points: from = "home" only)
    centre = { north_m = 0, east_m = 0 }
    radius_m = 300
    inclusion = true                        # true: stay inside, false: stay outside

    [[fence.polygon]]
    vertices = [{ north_m = -50, east_m = -50 }, { north_m = 150, east_m = -50 },
                { north_m = 150, east_m = 150 }]
    inclusion = true

    [[rally]]                               # optional rally points (a point's keys)
    north_m = 20
    east_m = 0
    up_m = 10

A point is an inline table, either absolute ``{ lat = .., lon = .., alt_m = .. }`` (alt_m
above home; required for segment points, optional for fence vertices) or an offset in
metres ``{ north_m = .., east_m = .., up_m = .., from = "home" | "previous" }`` (missing
keys are 0 and ``from`` defaults to "home"; "previous" is the previous segment's end point).
Settings a file leaves out take their defaults above: the navigation params' defaults, but
``takeoff_alt_m`` 10 m (``gcs.formats.common.FILE_DEFAULTS``; the vehicle's own
MIS_TAKEOFF_ALT default is 2.5 m).
'''

from __future__ import annotations

import difflib
import json
import math
from typing import Any

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from ..plan.fence import FenceCircle, FencePolygon
from ..plan.items import describe_item
from ..plan.mission import Mission
from ..plan.points import GeoPoint, Offset, Point
from ..plan.segments import OVERRIDE_FIELDS, SEGMENT_TYPES, Items, Segment
from ..plan.settings import PLAN_KEYS
from .common import FILE_DEFAULTS

__all__ = ["dumps_toml", "loads_toml"]


_ALIASES = {
    "speed": "v_cr_mps", "v_cr": "v_cr_mps", "velocity": "v_cr_mps", "v": "v_cr_mps",
    "cruise_speed": "v_cr_mps", "climb": "climb_rate_mps", "climb_rate": "climb_rate_mps",
    "sink": "sink_rate_mps", "sink_rate": "sink_rate_mps", "descent": "sink_rate_mps",
    "t_alter": "t_alter_s", "talter": "t_alter_s", "radius": "radius_m", "r": "radius_m",
    "angle": "angle_deg", "center": "centre", "direction": "dir", "time": "time_s",
    "duration": "time_s", "duration_s": "time_s", "altitude": "alt_m", "alt": "alt_m",
    "corner_radius": "corner_radius_m", "north": "north_m", "east": "east_m", "up": "up_m",
    "ref": "from", "latitude": "lat", "longitude": "lon", "lat_deg": "lat", "lon_deg": "lon",
    "end": "exit", "takeoff_alt": "takeoff_alt_m", "land_speed": "land_speed_mps",
    "segments": "segment", "fences": "fence", "rally_points": "rally", "points": "vertices",
    "ramp_type": "ramp",
}
_SEG_KEYS: dict[str, tuple[str, ...]] = {
    "takeoff": ("alt_m",),
    "line": ("to",),
    "arc": ("angle_deg", "exit", "centre", "dir"),
    "circle": ("centre", "radius_m", "turns", "dir"),
    "geocentric_circle": ("centre", "radius_m", "turns", "dir", "target"),
    "loiter": ("time_s",),
    "land": ("at",),
    "rtl": (),
}
_OVERRIDES_BY_TYPE = {t: tuple(k for k in OVERRIDE_FIELDS if k != "corner_radius_m" or
                               t == "line") for t in _SEG_KEYS}


def _suggest(key: str, allowed: tuple[str, ...] | list[str]) -> str:
    alias = _ALIASES.get(key.lower())
    if alias is not None and alias in allowed:
        return f" (did you mean {alias}?)"
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.6)
    return f" (did you mean {close[0]}?)" if close else ""


def _check_keys(where: str, table: dict[str, Any], allowed: tuple[str, ...] | list[str]
                ) -> None:
    for k in table:
        if k not in allowed:
            raise ValueError(f"{where}: unknown field {k!r}{_suggest(k, allowed)}")


def _need_table(where: str, v: Any) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise ValueError(f"{where}: must be a table (got {v!r})")
    return v


_GEO_KEYS = ("lat", "lon", "alt_m")
_OFF_KEYS = ("north_m", "east_m", "up_m", "from")


def _point(where: str, v: Any, need_alt: bool = True) -> Point:
    """A point from an (inline) table; ``where`` names it in errors."""
    if not isinstance(v, dict):
        raise ValueError(
            f"{where}: must be an inline table like {{ north_m = 0, east_m = 25, up_m = 0, "
            f"from = \"home\" }} or {{ lat = 53.14, lon = 8.18, alt_m = 10 }} (got {v!r})")
    geo = [k for k in v if k in _GEO_KEYS]
    off = [k for k in v if k in _OFF_KEYS]
    if geo and off:
        raise ValueError(f"{where}: mixes {geo[0]} with {off[0]} (absolute lat/lon/alt_m or "
                         "an offset north_m/east_m/up_m/from, not both)")
    if geo or (not off and ("lat" in v or "lon" in v)):
        _check_keys(where, v, _GEO_KEYS)
        for k in ("lat", "lon") + (("alt_m",) if need_alt else ()):
            if k not in v:
                raise ValueError(f"{where}: {k}: missing")
        p: Point = GeoPoint(v["lat"], v["lon"], v.get("alt_m", 0.0))
    else:
        _check_keys(where, v, _OFF_KEYS + ("lat", "lon"))
        p = Offset(v.get("north_m", 0.0), v.get("east_m", 0.0), v.get("up_m", 0.0),
                   v.get("from", "home"))
    try:
        return p.check()
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None


def _segment(i: int, t: Any) -> Segment:
    if not isinstance(t, dict):
        raise ValueError(f"segment {i}: must be a table [[segment]] (got {t!r})")
    typ = t.get("type")
    if typ is None:
        raise ValueError(f"segment {i}: type: missing (one of {', '.join(_SEG_KEYS)})")
    if not isinstance(typ, str) or typ not in _SEG_KEYS:
        sug = difflib.get_close_matches(str(typ), list(_SEG_KEYS), n=1)
        hint = f" (did you mean {sug[0]}?)" if sug else f" (one of {', '.join(_SEG_KEYS)})"
        raise ValueError(f"segment {i}: type: unknown {typ!r}{hint}")
    where = f"segment {i} ({typ})"
    keys = ("type",) + _SEG_KEYS[typ] + _OVERRIDES_BY_TYPE[typ]
    _check_keys(where, t, keys)
    kw: dict[str, Any] = {}
    for k, v in t.items():
        if k == "type":
            continue
        if k in ("to", "exit", "centre", "target", "at"):
            kw[k] = _point(f"{where}: {k}", v)
        else:
            kw[k] = v
    cls = SEGMENT_TYPES[typ]
    required = {"line": ("to",), "arc": ("angle_deg",), "circle": ("centre", "radius_m"),
                "geocentric_circle": ("centre", "radius_m"), "loiter": ("time_s",)}
    for k in required.get(typ, ()):
        if k not in kw:
            raise ValueError(f"{where}: {k}: missing")
    seg = cls(**kw)
    try:
        seg.check()
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
    return seg


def loads_toml(text: str, name_hint: str = "mission") -> Mission:
    """Parse the TOML mission format (see the module docstring)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"not valid TOML: {e}") from None
    except RecursionError:
        raise ValueError("not valid TOML: arrays or tables nested too deeply") from None
    _check_keys("top level", doc, ("name", "home", "settings", "segment", "fence", "rally"))
    if "name" not in doc:
        raise ValueError("name: missing (top-level name = \"...\")")
    if "home" not in doc:
        raise ValueError("home: missing ([home] lat, lon, alt)")
    home = _need_table("home", doc["home"])
    _check_keys("home", home, ("lat", "lon", "alt"))
    for k in ("lat", "lon", "alt"):
        if k not in home:
            raise ValueError(f"home: {k}: missing")
    st = _need_table("settings", doc.get("settings", {}))
    _check_keys("settings", st, PLAN_KEYS)
    try:
        settings = FILE_DEFAULTS._replace(**st).checked()
    except ValueError as e:
        raise ValueError(f"settings: {e}") from None
    segs_raw = doc.get("segment", [])
    if not isinstance(segs_raw, list):
        raise ValueError("segment: must be an array of tables [[segment]]")
    segments = [_segment(i, t) for i, t in enumerate(segs_raw)]
    fence: list[FenceCircle | FencePolygon] = []
    fdoc = _need_table("fence", doc.get("fence", {}))
    _check_keys("fence", fdoc, ("circle", "polygon"))
    for kind in ("circle", "polygon"):
        arr = fdoc.get(kind, [])
        if not isinstance(arr, list):
            raise ValueError(f"fence.{kind}: must be an array of tables [[fence.{kind}]]")
        for k, t in enumerate(arr):
            where = f"fence.{kind} {k}"
            t = _need_table(where, t)
            if kind == "circle":
                _check_keys(where, t, ("centre", "radius_m", "inclusion"))
                for key in ("centre", "radius_m"):
                    if key not in t:
                        raise ValueError(f"{where}: {key}: missing")
                fence.append(FenceCircle(_point(f"{where}: centre", t["centre"], False),
                                         t["radius_m"], t.get("inclusion", True)))
            else:
                _check_keys(where, t, ("vertices", "inclusion"))
                vs = t.get("vertices")
                if not isinstance(vs, list):
                    raise ValueError(f"{where}: vertices: missing or not an array of points")
                fence.append(FencePolygon(
                    [_point(f"{where}: vertices[{j}]", v, False) for j, v in enumerate(vs)],
                    t.get("inclusion", True)))
    rally_raw = doc.get("rally", [])
    if not isinstance(rally_raw, list):
        raise ValueError("rally: must be an array of tables [[rally]]")
    rally = [_point(f"rally {k}", t) for k, t in enumerate(rally_raw)]
    h = (home["lat"], home["lon"], home["alt"])
    return Mission(name=doc["name"], home=h, settings=settings, segments=segments,
                   fence=fence, rally=rally)


# --------------------------------------------------------------------------------------
# TOML: writing
# --------------------------------------------------------------------------------------
def _tv(v: Any) -> str:
    """One TOML value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=True).replace("\x7f", "\\u007f")
    if isinstance(v, (GeoPoint, Offset)):
        return _tpoint(v)
    if isinstance(v, list):
        return "[" + ", ".join(_tv(x) for x in v) + "]"
    raise ValueError(f"cannot write {v!r} as TOML")  # pragma: no cover


def _tpoint(p: Point, with_alt: bool = True) -> str:
    if isinstance(p, GeoPoint):
        parts = [f"lat = {_tv(p.lat_deg)}", f"lon = {_tv(p.lon_deg)}"]
        if with_alt:
            parts.append(f"alt_m = {_tv(p.alt_m)}")
    else:
        parts = [f"north_m = {_tv(p.north_m)}", f"east_m = {_tv(p.east_m)}",
                 f"up_m = {_tv(p.up_m)}", f"from = {_tv(p.ref)}"]
    return "{ " + ", ".join(parts) + " }"


def dumps_toml(m: Mission) -> str:
    """The mission in the TOML format (lossless for missions made of segments; raw items
    read from a .plan / WPL file have no TOML form: ValueError naming them)."""
    m.validate()
    for i, seg in enumerate(m.segments):
        if isinstance(seg, Items):
            its = ", ".join(f"{it.seq} ({describe_item(it)})" for it in seg.items[:3])
            raise ValueError(
                f"segment {i} (items): raw mission items (item {its}"
                f"{', ...' if len(seg.items) > 3 else ''}) have no TOML form: "
                f"{m.notes[0] if m.notes else 'the segment model cannot say them'}; "
                "write .plan or .waypoints instead")
    out = [f"# Mission {m.name!r}: quad-trajectory TOML mission format "
           "(see gcs/formats/toml_plan.py).",
           "# Altitudes in metres above home; offsets in metres north / east / up.", "",
           f"name = {_tv(m.name)}", "", "[home]  # WGS84 deg, alt m AMSL",
           f"lat = {_tv(m.home[0])}", f"lon = {_tv(m.home[1])}", f"alt = {_tv(m.home[2])}",
           "", "[settings]"]
    for key in PLAN_KEYS:
        out.append(f"{key} = {_tv(getattr(m.settings, key))}")
    for seg in m.segments:
        out += ["", "[[segment]]", f"type = {_tv(seg.TYPE)}"]
        for k in _SEG_KEYS[seg.TYPE]:
            v = getattr(seg, k)
            if v is not None:
                out.append(f"{k} = {_tv(v)}")
        for k, v in seg.overrides().items():
            out.append(f"{k} = {_tv(v)}")
    for f in m.fence:
        if isinstance(f, FenceCircle):
            out += ["", "[[fence.circle]]", f"centre = {_tpoint(f.centre, False)}",
                    f"radius_m = {_tv(f.radius_m)}", f"inclusion = {_tv(f.inclusion)}"]
    for f in m.fence:
        if isinstance(f, FencePolygon):
            vs = ",\n    ".join(_tpoint(v, False) for v in f.vertices)
            out += ["", "[[fence.polygon]]", f"vertices = [\n    {vs},\n]",
                    f"inclusion = {_tv(f.inclusion)}"]
    for p in m.rally:
        out += ["", "[[rally]]"]
        if isinstance(p, GeoPoint):
            out += [f"lat = {_tv(p.lat_deg)}", f"lon = {_tv(p.lon_deg)}",
                    f"alt_m = {_tv(p.alt_m)}"]
        else:
            out += [f"north_m = {_tv(p.north_m)}", f"east_m = {_tv(p.east_m)}",
                    f"up_m = {_tv(p.up_m)}", f"from = {_tv(p.ref)}"]
    return "\n".join(out) + "\n"

