"""MAVProxy's fence and rally files (pymavlink ``mavwp``), read as a plan's geofence and rally
points: lists of fence or rally items, not missions, so never flown.

* QGC WPL 110 of fence items, as MAVProxy's ``fence save`` writes them
  (``MissionItemProtocol_Fence``): one row per item, numbered from 0, no home row;
  MAV_CMD_NAV_FENCE_RETURN_POINT, _POLYGON_VERTEX_INCLUSION / _EXCLUSION (param1 the vertex
  count, one row per vertex), _CIRCLE_INCLUSION / _EXCLUSION (param1 the radius, m);
* QGC WPL 110 of MAV_CMD_NAV_RALLY_POINT items (``rally save``, ``MissionItemProtocol_Rally``);
* the older fence list (``MAVFenceLoader``): ``lat lon`` per line, the return point first,
  then the inclusion polygon's vertices, the last line closing it (the first vertex again);
* the older rally list (``MAVRallyLoader``): ``RALLY lat lon alt break_alt land_dir flags``
  per line, alt m above home.

``#`` lines are comments, as mavwp reads them.  Such a file gives no home: ``--home``
stands in, else the first point at 0 m AMSL.  The plan's fence has no return point: it is
named as dropped.
"""

from __future__ import annotations

import math
import re
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from flightplan import checks
from flightplan.mission import MissionItem

from ..plan.fence import FenceCircle, FencePolygon, fence_from_items
from ..plan.items import ItemSource, cmd_name
from ..plan.mission import Mission
from ..plan.points import GeoPoint
from .common import FILE_DEFAULTS, wnum

__all__ = ["FENCE_COMMANDS", "RALLY_COMMANDS", "legacy_kind", "loads_legacy", "from_rows"]

FENCE_COMMANDS = frozenset({
    mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT, mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION})
RALLY_COMMANDS = frozenset({mavlink.MAV_CMD_NAV_RALLY_POINT})
_LATLON = re.compile(r"^[-+0-9.eE]+\s+[-+0-9.eE]+$")


def _lines(text: str) -> list[tuple[int, str]]:
    """(line number, stripped text) of the lines that are neither blank nor ``#``."""
    return [(n, ln.strip()) for n, ln in enumerate(text.splitlines(), start=1)
            if ln.strip() and not ln.lstrip().startswith("#")]


def legacy_kind(text: str) -> str | None:
    """"fence" or "rally" for MAVProxy's older fence / rally lists, None for anything else
    (their first line decides, as pymavlink's loaders do)."""
    lines = _lines(text)
    if not lines:
        return None
    first = lines[0][1]
    if _LATLON.match(first):
        return "fence"
    if first.split()[0].upper() == "RALLY":
        return "rally"
    return None


def _num(where: str, name: str, s: str) -> float:
    return checks.finite(f"{where}: {name}", s)


def _mission(name: str, home: tuple[float, float, float], fence: list, rally: list,
             fmt: str, warnings: list[str]) -> Mission:
    m = Mission(name=name or "imported", home=home, settings=FILE_DEFAULTS, segments=[],
                fence=fence, rally=rally)
    m.source = ItemSource([], [], [], fmt=fmt, warnings=warnings)
    m.source.home_stand_in = m.home           # the file has none (nothing to write back)
    return m


def _home(given: tuple[float, float, float] | None, lat: float, lon: float, what: str
          ) -> tuple[tuple[float, float, float], str]:
    if given is not None:
        return given, f"{what} gives no home: --home stands in"
    return (lat, lon, 0.0), (f"{what} gives no home: its first point stands in ({wnum(lat)}, "
                             f"{wnum(lon)}, 0 m AMSL; give --home LAT,LON,ALT for the real one)")


def _summary(fence: list, rally: list) -> str:
    parts = []
    for f in fence:
        kind = "inclusion" if f.inclusion else "exclusion"
        if isinstance(f, FenceCircle):
            parts.append(f"{kind} circle r={wnum(f.radius_m)} m")
        else:
            parts.append(f"{kind} polygon of {len(f.vertices)} vertices")
    if rally:
        parts.append(f"{len(rally)} rally point(s)")
    return ", ".join(parts) or "nothing"


def loads_legacy(text: str, name: str, home: tuple[float, float, float] | None) -> Mission:
    """MAVProxy's older fence or rally list (``legacy_kind``) as a plan without mission
    items."""
    kind = legacy_kind(text)
    lines = _lines(text)
    if kind == "fence":
        pts = []
        for n, ln in lines:
            cols = ln.split()
            if len(cols) != 2:
                raise ValueError(f"line {n}: a fence list line is 'lat lon' (got {ln!r})")
            pts.append((_num(f"line {n}", "lat", cols[0]), _num(f"line {n}", "lon", cols[1])))
        if len(pts) < 5:
            raise ValueError(f"fence list: needs the return point, at least 3 vertices and the "
                             f"closing point (5 lines, got {len(pts)}), as MAVProxy reads it")
        ret, verts = pts[0], pts[1:-1]
        h, note = _home(home, ret[0], ret[1], "a fence list")
        fence: list[FenceCircle | FencePolygon] = [
            FencePolygon([GeoPoint(la, lo) for la, lo in verts], inclusion=True)]
        warnings = [f"file: a MAVProxy fence list (lat lon per line), not a mission: read as "
                    f"the plan's geofence ({_summary(fence, [])}); it has no mission items",
                    f"fence: return point ({wnum(ret[0])}, {wnum(ret[1])}) not kept (the "
                    "plan's geofence has no return point)", f"home: {note}"]
        return _mission(name, h, fence, [], "MAVProxy fence list", warnings)
    if kind != "rally":
        raise ValueError("not a MAVProxy fence or rally list")
    rally = []
    for n, ln in lines:
        cols = ln.split()
        if len(cols) != 7 or cols[0].upper() != "RALLY":
            raise ValueError(f"line {n}: a rally list line is 'RALLY lat lon alt break_alt "
                             f"land_dir flags' (got {ln!r})")
        w = f"line {n}"
        rally.append(GeoPoint(_num(w, "lat", cols[1]), _num(w, "lon", cols[2]),
                              _num(w, "alt", cols[3])))
    h, note = _home(home, rally[0].lat_deg, rally[0].lon_deg, "a rally list")
    warnings = [f"file: a MAVProxy rally list (RALLY lines), not a mission: read as the plan's "
                f"{len(rally)} rally point(s); it has no mission items; break_alt, land_dir and "
                "flags not kept (ArduPilot's, no MAVLink rally item field)", f"home: {note}"]
    return _mission(name, h, [], rally, "MAVProxy rally list", warnings)


def from_rows(rows: list[tuple[str, list[Any]]], name: str,
              home: tuple[float, float, float] | None) -> Mission:
    """A QGC WPL 110 of fence or rally items (rows: (where, the 12 values)) as a plan
    without mission items; ValueError naming the row for anything else among them.  A
    first row that is no fence or rally item is a home row (Mission Planner writes one):
    its position is the home unless ``home`` (``--home``) is given."""
    home_row = ""
    first = rows[0][1]
    if first[3] not in FENCE_COMMANDS | RALLY_COMMANDS and len(rows) > 1:
        where0, _ = rows[0]
        rows = rows[1:]
        if home is None and not (first[8] == 0.0 and first[9] == 0.0):
            home = (float(first[8]), float(first[9]), float(first[10]))
            home_row = f"{where0} (home) gives the home"
    items = [MissionItem(k, v[3], v[2], *v[4:11], autocontinue=bool(v[11]))
             for k, (_, v) in enumerate(rows)]
    fence_rows = [it for it in items if it.command in FENCE_COMMANDS]
    kind = "fence" if fence_rows else "rally"
    want = FENCE_COMMANDS if fence_rows else RALLY_COMMANDS
    for (where, _), it in zip(rows, items, strict=True):
        if it.command not in want:
            raise ValueError(
                f"{where} ({cmd_name(it.command)}): a {kind} item list holds only {kind} items "
                f"(MAVProxy '{kind} save'), and a mission none: "
                f"{cmd_name(it.command)} does not belong here")
    first_it = items[0]
    h, note = _home(home, first_it.lat_deg, first_it.lon_deg, f"a {kind} item list")
    note = home_row or note
    warnings = []
    if kind == "fence":
        rets = [it for it in items if it.command == mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT]
        k = 0
        while k < len(items):                 # a polygon's vertex count as its items say it
            it = items[k]
            if it.command in (mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                              mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION):
                run = 1
                while k + run < len(items) and items[k + run].command == it.command:
                    run += 1
                n = int(it.param1) if math.isfinite(it.param1) else 0
                take = n if 3 <= n <= run else run    # fewer follow than declared: those
                if take != n:
                    warnings.append(f"fence: a polygon's items declare {wnum(it.param1)} "
                                    f"vertices (param1) and {run} follow: read with {take}")
                for v in items[k:k + take]:
                    v.param1 = float(take)
                k += take
            else:
                k += 1
        try:
            shapes = fence_from_items([it for it in items if it not in rets])
        except (ValueError, IndexError) as e:
            raise ValueError(f"fence items: {e}") from None
        fence: list[FenceCircle | FencePolygon] = list(shapes)
        warnings.append(f"file: a MAVProxy fence item list (QGC WPL 110 of fence items, as "
                        f"'fence save' writes it), not a mission: read as the plan's geofence "
                        f"({_summary(fence, [])}); it has no mission items")
        for r in rets:
            warnings.append(f"fence: return point ({wnum(r.lat_deg)}, {wnum(r.lon_deg)}) not "
                            "kept (the plan's geofence has no return point)")
        warnings.append(f"home: {note}")
        return _mission(name, h, fence, [], "MAVProxy fence items", warnings)
    rally = []
    for it in items:
        alt = float(it.alt_m)
        if it.frame in (mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_GLOBAL_INT):
            alt -= h[2]
        rally.append(GeoPoint(it.lat_deg, it.lon_deg, alt))
    warnings = [f"file: a MAVProxy rally item list (QGC WPL 110 of rally items, as 'rally "
                f"save' writes it), not a mission: read as the plan's {len(rally)} rally "
                "point(s); it has no mission items", f"home: {note}"]
    return _mission(name, h, [], rally, "MAVProxy rally items", warnings)
