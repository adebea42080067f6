'''Mission files: the project's TOML, QGroundControl .plan and QGC WPL 110 (.waypoints / .txt).

``load(path) -> Mission`` and ``save(mission, path) -> list[str]`` (what the format could not
hold) choose the format by the file's extension.  Every error is a ``MissionFileError``
(a ValueError) whose message starts with the file name and names the segment or item and
the field, e.g. ``missions/x.toml: segment 2 (line): unknown field 'speed' (did you mean
v_cr_mps?)``.  Segment and item indices count from 0.

The TOML mission format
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
    climb_rate_mps = 2.0    # MPC_Z_V_AUTO_UP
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
Unknown keys are errors.  Fence shapes are kept in the order circles, then polygons.

QGroundControl .plan
--------------------
JSON: fileType "Plan", version 1, mission version 2 (firmwareType 12 PX4, vehicleType 2
quadrotor, cruiseSpeed = hoverSpeed = v_cr, globalPlanAltitudeMode 1, plannedHomePosition
[lat, lon, alt AMSL], SimpleItems from ``Mission.to_items``), geoFence version 2 (circles,
polygons) and rallyPoints version 2 ([lat, lon, alt above home]).  Loading reads hoverSpeed
as v_cr; a survey or corridor scan is read through the simple items QGroundControl stores in
it (``gcs.qgc_complex``); a structure scan (which stores none) is refused with a message.
DO_JUMP param1 is the target's doJumpId in the file (seq + 1) and the MAVLink seq in the
model.  Dropped on save: the settings other than v_cr (they travel as vehicle params) and
per-segment ramp / t_alter.

Items read from a .plan or WPL file are kept (``Mission.source``): converting between the
two and uploading gives every item, in order, with its params (speed changes, ROI, DO_JUMP,
commands the model does not know), and an unedited mission writes its complex items as they
came (edited: as simple items, listed in what ``save`` returns).  Items the segment model
cannot say become raw ``Items`` segments.  Only the TOML path normalises (``save`` to .toml
returns each change as "normalised: ..."; raw items have no TOML form).

QGC WPL 110
-----------
Tab separated: header ``QGC WPL 110``, then ``INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON
ALT AUTOCONTINUE``; row 0 is home (frame 0, altitude AMSL) and becomes the mission home.
DO_JUMP param1 is the target's row (row 1 = the first item, MAVLink seq 0), as MAVProxy's
``mavwp`` and QGroundControl number them.  Holds no settings, fence or rally points (listed
as dropped on save).
'''

from __future__ import annotations

import difflib
import json
import math
import os
import tempfile
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from flightplan.mission import MissionItem

from .model import (
    OVERRIDE_FIELDS,
    SEGMENT_TYPES,
    FenceCircle,
    FencePolygon,
    GeoPoint,
    Items,
    Mission,
    MissionSettings,
    Offset,
    Point,
    Segment,
    describe_item,
)

__all__ = ["MissionFileError", "EXTENSIONS", "load", "save", "dumps_toml", "loads_toml"]

EXTENSIONS: dict[str, str] = {
    ".toml": "toml", ".plan": "plan", ".waypoints": "wpl", ".txt": "wpl",
}


class MissionFileError(ValueError):
    """A mission file could not be read or written; the message names the file, the
    segment / item and the field."""


def _kind(path: Path) -> str:
    k = EXTENSIONS.get(path.suffix.lower())
    if k is None:
        raise MissionFileError(
            f"{path}: unknown mission file extension {path.suffix or '(none)'!r} "
            f"(one of {', '.join(EXTENSIONS)})")
    return k


def load(path: str | os.PathLike[str], home: tuple[float, float, float] | None = None
         ) -> Mission:
    """Read a mission file (format by extension).  ``home`` (lat, lon, alt AMSL) is used
    only when a WPL file's row 0 has no home position (0, 0)."""
    p = Path(path)
    kind = _kind(p)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise MissionFileError(f"{p}: cannot read: {e}") from None
    try:
        if kind == "toml":
            return loads_toml(text, name_hint=p.stem)
        if kind == "plan":
            return _loads_plan(text, p.stem)
        return _loads_wpl(text, p.stem, home)
    except ValueError as e:
        raise MissionFileError(f"{p}: {e}") from None
    except (TypeError, KeyError, IndexError, AttributeError) as e:  # pragma: no cover
        raise MissionFileError(f"{p}: unexpected content ({type(e).__name__}: {e})") from None


def save(mission: Mission, path: str | os.PathLike[str]) -> list[str]:
    """Write ``mission`` (format by extension, atomically); returns what the format could
    not hold (human-readable strings; empty for TOML)."""
    p = Path(path)
    kind = _kind(p)
    try:
        if kind == "toml":
            text = dumps_toml(mission)
            dropped = [f"normalised: {d}" for d in mission.normalisation()]
        elif kind == "plan":
            text, dropped = _dumps_plan(mission)
        else:
            text, dropped = _dumps_wpl(mission)
    except ValueError as e:
        raise MissionFileError(f"{p}: {e}") from None
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=p.name + ".", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.replace(tmp, p)
    except OSError as e:
        raise MissionFileError(f"{p}: cannot write: {e}") from None
    return dropped


# --------------------------------------------------------------------------------------
# TOML: reading
# --------------------------------------------------------------------------------------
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
_SETTINGS_KEYS = tuple(f.name for f in fields(MissionSettings))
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
    if typ not in _SEG_KEYS:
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
    _check_keys("settings", st, _SETTINGS_KEYS)
    try:
        settings = MissionSettings(**st).check()
    except (ValueError, TypeError) as e:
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
    out = [f"# Mission {m.name!r}: quad-trajectory TOML mission format (see gcs/formats.py).",
           "# Altitudes in metres above home; offsets in metres north / east / up.", "",
           f"name = {_tv(m.name)}", "", "[home]  # WGS84 deg, alt m AMSL",
           f"lat = {_tv(m.home[0])}", f"lon = {_tv(m.home[1])}", f"alt = {_tv(m.home[2])}",
           "", "[settings]"]
    for f in fields(MissionSettings):
        out.append(f"{f.name} = {_tv(getattr(m.settings, f.name))}")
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


# --------------------------------------------------------------------------------------
# shared by .plan and WPL
# --------------------------------------------------------------------------------------
def _geo_of(m: Mission, p: Point) -> tuple[float, float, float]:
    """lat, lon (deg), alt (m above home) of a fence / rally point."""
    if isinstance(p, GeoPoint):
        return p.lat_deg, p.lon_deg, p.alt_m
    return m.point_position(p)


def _settings_dropped(m: Mission, fmt: str, keep: tuple[str, ...]) -> list[str]:
    d = MissionSettings()
    params = {"v_cr_mps": "MPC_XY_CRUISE", "climb_rate_mps": "MPC_Z_V_AUTO_UP",
              "sink_rate_mps": "MPC_Z_V_AUTO_DN", "ramp": "TRJ_RAMP", "t_alter_s": "TRJ_T_ALTER",
              "takeoff_alt_m": "MIS_TAKEOFF_ALT", "land_speed_mps": "MPC_LAND_SPEED"}
    out = []
    for f in fields(MissionSettings):
        v = getattr(m.settings, f.name)
        if f.name in keep or v == getattr(d, f.name):
            continue
        how = (f"set vehicle param {params[f.name]}" if f.name in params
               else "already in the waypoints' pass radius")
        out.append(f"settings.{f.name} = {v!r} not stored in {fmt} ({how})")
    return out


def _nan(v: Any) -> float:
    return float("nan") if v is None else float(v)


# --------------------------------------------------------------------------------------
# QGroundControl .plan
# --------------------------------------------------------------------------------------
_POSITION_FRAMES = (0, 1, 3, 5, 6)


def _plan_item_json(it: MissionItem) -> dict[str, Any]:
    """A SimpleItem as QGroundControl writes it (doJumpId = seq + 1, home being 0; DO_JUMP
    param1 = the target's doJumpId)."""
    p1 = it.param1 + 1 if it.command == mavlink.MAV_CMD_DO_JUMP else it.param1
    params = [p1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
    d: dict[str, Any] = {}
    if it.frame in _POSITION_FRAMES and it.command != 20:
        d["AMSLAltAboveTerrain"] = None
        d["Altitude"] = None if math.isnan(it.alt_m) else it.alt_m
        d["AltitudeMode"] = 2 if it.frame in (0, 5) else 1
    d.update({"autoContinue": bool(it.autocontinue), "command": it.command,
              "doJumpId": it.seq + 1, "frame": it.frame,
              "params": [None if math.isnan(x) else x for x in params],
              "type": "SimpleItem"})
    return d


def _dumps_plan(m: Mission) -> tuple[str, list[str]]:
    items = m.to_items()
    dropped = _settings_dropped(m, ".plan", ("v_cr_mps", "corner_radius_m"))
    dropped += m.dropped_for_items()
    cx = {c["first"]: c for c in (m.source.complex if m.source is not None else [])}
    keep_complex = bool(cx) and not m.edited
    if cx and not keep_complex:
        for c in cx.values():
            dropped.append(f"complex item {c['index']} ({c['kind']}): written as simple items "
                           "(the mission was edited)")
    js_items = []
    k = 0
    while k < len(items):
        c = cx.get(k)
        if keep_complex and c is not None:
            js_items.append(c["raw"])
            k += c["count"]
            continue
        js_items.append(_plan_item_json(items[k]))
        k += 1
    circles, polygons = [], []
    for f in m.fence:
        if isinstance(f, FenceCircle):
            lat, lon, _ = _geo_of(m, f.centre)
            circles.append({"circle": {"center": [lat, lon], "radius": f.radius_m},
                            "inclusion": f.inclusion, "version": 1})
        else:
            polygons.append({"inclusion": f.inclusion, "polygon": [
                list(_geo_of(m, v)[:2]) for v in f.vertices], "version": 1})
    doc = {
        "fileType": "Plan",
        "geoFence": {"circles": circles, "polygons": polygons, "version": 2},
        "groundStation": "quad-trajectory gcs",
        "mission": {
            "cruiseSpeed": m.settings.v_cr_mps,
            "firmwareType": 12,
            "globalPlanAltitudeMode": 1,
            "hoverSpeed": m.settings.v_cr_mps,
            "items": js_items,
            "plannedHomePosition": list(m.home),
            "vehicleType": 2,
            "version": 2,
        },
        "rallyPoints": {"points": [list(_geo_of(m, p)) for p in m.rally], "version": 2},
        "version": 1,
    }
    return json.dumps(doc, indent=4, allow_nan=False) + "\n", dropped


def _jnum(where: str, v: Any, allow_null: bool = False) -> float:
    if v is None and allow_null:
        return float("nan")
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{where}: must be a number (got {v!r})")
    return float(v)


def _jint(where: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not float(v).is_integer():
        raise ValueError(f"{where}: must be an integer (got {v!r})")
    return int(v)


def _jlist(where: str, v: Any, n: int | None = None) -> list[Any]:
    if not isinstance(v, list) or (n is not None and len(v) != n):
        want = f"a list of {n}" if n is not None else "a list"
        raise ValueError(f"{where}: must be {want} (got {v!r})")
    return v


def _jobj(where: str, v: Any) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise ValueError(f"{where}: must be an object (got {v!r})")
    return v


def _loads_plan(text: str, name: str) -> Mission:
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"not valid JSON: line {e.lineno} column {e.colno}: {e.msg}") from None
    doc = _jobj("top level", doc)
    if doc.get("fileType") != "Plan":
        raise ValueError(f"fileType: expected 'Plan' (got {doc.get('fileType')!r})")
    if doc.get("version") != 1:
        raise ValueError(f"version: expected 1 (got {doc.get('version')!r})")
    mis = _jobj("mission", doc.get("mission"))
    if mis.get("version") != 2:
        raise ValueError(f"mission.version: expected 2 (got {mis.get('version')!r})")
    hp = _jlist("mission.plannedHomePosition", mis.get("plannedHomePosition"), 3)
    home = tuple(_jnum(f"mission.plannedHomePosition[{k}]", x) for k, x in enumerate(hp))
    speed = mis.get("hoverSpeed", mis.get("cruiseSpeed"))
    settings = MissionSettings()
    if speed is not None:
        settings.v_cr_mps = _jnum("mission.hoverSpeed", speed)
        try:
            settings = settings.check()
        except ValueError as e:
            raise ValueError(f"mission.hoverSpeed: {e}") from None
    items, complex_items = _plan_items(_jlist("mission.items", mis.get("items", [])), home)
    fence: list[FenceCircle | FencePolygon] = []
    gf = _jobj("geoFence", doc.get("geoFence", {"circles": [], "polygons": []}))
    for k, c in enumerate(_jlist("geoFence.circles", gf.get("circles", []))):
        where = f"geoFence.circles[{k}]"
        c = _jobj(where, c)
        cc = _jobj(f"{where}.circle", c.get("circle"))
        ctr = _jlist(f"{where}.circle.center", cc.get("center"), 2)
        fence.append(FenceCircle(
            GeoPoint(_jnum(f"{where}.circle.center[0]", ctr[0]),
                     _jnum(f"{where}.circle.center[1]", ctr[1])),
            _jnum(f"{where}.circle.radius", cc.get("radius")), c.get("inclusion", True)))
    for k, poly in enumerate(_jlist("geoFence.polygons", gf.get("polygons", []))):
        where = f"geoFence.polygons[{k}]"
        poly = _jobj(where, poly)
        vs = []
        for j, v in enumerate(_jlist(f"{where}.polygon", poly.get("polygon"))):
            v = _jlist(f"{where}.polygon[{j}]", v, 2)
            vs.append(GeoPoint(_jnum(f"{where}.polygon[{j}][0]", v[0]),
                               _jnum(f"{where}.polygon[{j}][1]", v[1])))
        fence.append(FencePolygon(vs, poly.get("inclusion", True)))
    rally = []
    rp = _jobj("rallyPoints", doc.get("rallyPoints", {"points": []}))
    for k, pt in enumerate(_jlist("rallyPoints.points", rp.get("points", []))):
        pt = _jlist(f"rallyPoints.points[{k}]", pt, 3)
        rally.append(GeoPoint(*(_jnum(f"rallyPoints.points[{k}][{j}]", x)
                                for j, x in enumerate(pt))))
    m = _from_items(items, home, name, settings, fence, rally, fmt=".plan")
    assert m.source is not None
    m.source.complex = complex_items
    return m


def _plan_simple(where: str, raw: Any, seq: int) -> tuple[MissionItem, int | None]:
    """A SimpleItem object (QGroundControl's MissionItem JSON) -> item, its doJumpId."""
    raw = _jobj(where, raw)
    typ = raw.get("type", "SimpleItem")
    if typ != "SimpleItem":
        raise ValueError(f"{where}: type: expected 'SimpleItem' (got {typ!r})")
    cmd = _jint(f"{where}: command", raw.get("command"))
    where = f"{where} (command {cmd})"
    frame = _jint(f"{where}: frame", raw.get("frame"))
    params = _jlist(f"{where}: params", raw.get("params"), 7)
    p = [_jnum(f"{where}: params[{j}]", x, allow_null=True) for j, x in enumerate(params)]
    ac = raw.get("autoContinue", True)
    if not isinstance(ac, bool):
        raise ValueError(f"{where}: autoContinue: must be true or false (got {ac!r})")
    jid = raw.get("doJumpId")
    jump_id = None if jid is None else _jint(f"{where}: doJumpId", jid)
    return MissionItem(seq, cmd, frame, *p, autocontinue=ac), jump_id


def _plan_items(raw_items: list[Any], home: tuple[float, ...]
                ) -> tuple[list[MissionItem], list[dict[str, Any]]]:
    """The MAVLink items of a .plan's mission.items (complex items through the items they
    hold, see ``gcs.qgc_complex``) and the complex items as they came.

    DO_JUMP: in a .plan param1 is the doJumpId of the target SimpleItem; QGroundControl
    turns it into the target's sequence number (home = 0) and, for PX4 (which keeps no home
    item), sends seq - 1.  Here param1 becomes that MAVLink seq (item 0 = first item)."""
    from .qgc_complex import complex_items

    items: list[MissionItem] = []
    cx: list[dict[str, Any]] = []
    jump_ids: dict[int, int] = {}
    for k, raw in enumerate(raw_items):
        where = f"mission.items[{k}]"
        raw = _jobj(where, raw)
        if raw.get("type") == "ComplexItem":
            kind = raw.get("complexItemType", "?")
            inner = complex_items(f"{where} ({kind})", raw, home, len(items), _plan_simple)
            cx.append({"first": len(items), "count": len(inner), "raw": raw,
                       "kind": str(kind), "index": k})
            items += inner
            continue
        it, jid = _plan_simple(where, raw, len(items))
        jump_ids[jid if jid is not None else len(items) + 1] = len(items)
        items.append(it)
    for it in items:
        if it.command == mavlink.MAV_CMD_DO_JUMP and not math.isnan(it.param1):
            target = jump_ids.get(int(it.param1))
            if target is None:
                raise ValueError(f"item {it.seq} (DO_JUMP): param1: doJumpId "
                                 f"{_wnum(it.param1)} is no item of the plan")
            it.param1 = float(target)
    return items, cx


def _from_items(items: list[MissionItem], home: tuple[float, ...], name: str,
                settings: MissionSettings, fence: list[FenceCircle | FencePolygon] | None = None,
                rally: list[Point] | None = None, fmt: str = "") -> Mission:
    """The mission of a file's items; it keeps them (``Mission.source``) so that an unedited
    mission is written and uploaded item for item."""
    h = (float(home[0]), float(home[1]), float(home[2]))
    m = Mission.from_items(items, h, name=name or "imported", settings=settings,
                           fence=fence or [], rally=rally or [], keep_items=True)
    assert m.source is not None
    m.source.fmt = fmt
    return m


# --------------------------------------------------------------------------------------
# QGC WPL 110
# --------------------------------------------------------------------------------------
def _wnum(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


def _dumps_wpl(m: Mission) -> tuple[str, list[str]]:
    items = m.to_items()
    dropped = _settings_dropped(m, "QGC WPL", ("corner_radius_m",))
    dropped += m.dropped_for_items()
    if m.fence:
        dropped.append(f"fence: {len(m.fence)} geofence shape(s) not stored (QGC WPL holds "
                       "no fence)")
    if m.rally:
        dropped.append(f"rally: {len(m.rally)} rally point(s) not stored (QGC WPL holds no "
                       "rally points)")
    lat, lon, alt = m.home
    rows = ["QGC WPL 110",
            "\t".join(["0", "1", "0", "16", "0", "0", "0", "0", _wnum(lat), _wnum(lon),
                       _wnum(alt), "1"])]
    for it in items:
        # DO_JUMP param1: the target's row (row 0 being home), as MAVProxy and QGC number them
        p1 = it.param1 + 1 if it.command == mavlink.MAV_CMD_DO_JUMP else it.param1
        vals = [p1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
        rows.append("\t".join([str(it.seq + 1), "0", str(it.frame), str(it.command)]
                              + [_wnum(v) for v in vals] + ["1" if it.autocontinue else "0"]))
    return "\n".join(rows) + "\n", dropped


def _wfield(where: str, name: str, s: str, conv: Callable[[str], Any]) -> Any:
    try:
        v = conv(s)
    except ValueError:
        raise ValueError(f"{where}: {name}: not a number ({s!r})") from None
    return v


def _wint(s: str) -> int:
    f = float(s)
    if not f.is_integer():
        raise ValueError(s)
    return int(f)


_WPL_FIELDS = ("index", "current", "frame", "command", "param1", "param2", "param3",
               "param4", "lat", "lon", "alt", "autocontinue")


def _loads_wpl(text: str, name: str, home: tuple[float, float, float] | None) -> Mission:
    lines = text.splitlines()
    if not lines or not lines[0].strip().startswith("QGC WPL 110"):
        first = lines[0].strip() if lines else ""
        raise ValueError(f"line 1: expected the header 'QGC WPL 110' (got {first!r})")
    rows = []
    for ln, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cols = line.split("\t") if "\t" in line else line.split()
        cols = [c.strip() for c in cols]
        where = f"line {ln} (row {len(rows)})"
        if len(cols) != 12:
            raise ValueError(f"{where}: expected 12 tab-separated fields "
                             f"({' '.join(_WPL_FIELDS)}), got {len(cols)}")
        vals = []
        for j, (fname, c) in enumerate(zip(_WPL_FIELDS, cols, strict=True)):
            conv = _wint if j in (0, 1, 2, 3, 11) else float
            vals.append(_wfield(where, fname, c, conv))
        if vals[0] != len(rows):
            raise ValueError(f"{where}: index: expected {len(rows)} (got {vals[0]})")
        rows.append((where, vals))
    if not rows:
        raise ValueError("row 0: missing (the home position)")
    where, h = rows[0]
    if h[2] != 0:
        raise ValueError(f"{where} (home): frame: expected 0 (global, altitude AMSL) "
                         f"(got {h[2]})")
    if h[8] == 0.0 and h[9] == 0.0:
        if home is None:
            raise ValueError(f"{where} (home): lat/lon: home position not set (0, 0)")
        hm = home
    else:
        hm = (h[8], h[9], h[10])
    items = [MissionItem(k, v[3], v[2], *v[4:11], autocontinue=bool(v[11]))
             for k, (_, v) in enumerate(rows[1:])]
    for (where, _), it in zip(rows[1:], items, strict=True):
        if it.command == mavlink.MAV_CMD_DO_JUMP:
            if not (math.isfinite(it.param1) and 1 <= it.param1 <= len(items)):
                raise ValueError(f"{where} (DO_JUMP): param1: row {_wnum(it.param1)} is no "
                                 f"mission item (rows 1 to {len(items)})")
            it.param1 -= 1.0               # the row -> the MAVLink seq (row 1 = seq 0)
    return _from_items(items, hm, name, MissionSettings(), fmt="QGC WPL")
