"""QGroundControl complex items (survey, corridor scan, structure scan) in a .plan file.

QGroundControl writes a complex item as one ``"type": "ComplexItem"`` object in
``mission.items``.  The transect-style ones (``complexItemType`` "survey", "CorridorScan")
keep the simple items they generated in ``TransectStyleComplexItem.Items`` (SimpleItem
objects: command, frame, params, autoContinue, doJumpId) and QGroundControl, loading a plan,
sends exactly those items (``TransectStyleComplexItem::_appendLoadedMissionItems``); they are
read here the same way, so the mission flies as QGroundControl would fly it.

A structure scan ("StructureScan", version 3) stores no items, only its polygon, layers
and camera settings; QGroundControl regenerates the items when it loads the plan
(``StructureScanComplexItem::appendMissionItems``) and so does ``structure_scan_items``
here, the same way: the flight polygon is the structure polygon moved out by
CameraCalc.DistanceToSurface (each edge shifted along its outward normal, new vertices where
consecutive shifted edges meet, on a tangent plane at the first vertex; QGroundControl keeps
polygons clockwise), then an entrance waypoint at vertex 0 (EntranceAltitude), a
DO_SET_ROI_WPNEXT_OFFSET (pitch GimbalPitch, yaw offset 90 deg), per layer the vertices from
0 round to 0 again at the layer's altitude with DO_SET_CAM_TRIGG_DIST (AdjustedFootprintSide)
after the first and a trigger stop after the last, DO_SET_ROI_NONE and the exit waypoint at
the entrance.  Layers are AdjustedFootprintFrontal high, from ScanBottomAlt up (or from
StructureHeight down with StartFromTop), each flown at its middle.  Other complex items
(landing patterns) are refused by name.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from flightplan import checks
from flightplan.geodesy import geodetic_to_ned, ned_to_geodetic
from flightplan.mission import MissionItem

__all__ = ["TRANSECT_KINDS", "complex_items", "offset_polygon", "structure_scan_items"]

#: complexItemType values that hold their items in TransectStyleComplexItem.Items
TRANSECT_KINDS = ("survey", "CorridorScan")
#: the survey versions that store their items (TransectStyleComplexItem); QGroundControl
#: reads 2 to 5 (src/MissionManager/SurveyComplexItem.cc, load), 2 and 3 without items
SURVEY_VERSIONS = (4, 5)


def complex_items(where: str, raw: dict[str, Any], home: tuple[float, ...], first_seq: int,
                  parse_simple: Callable[[str, Any, int], tuple[MissionItem, int | None]]
                  ) -> list[MissionItem]:
    """The MAVLink items of one complex item, numbered from ``first_seq``; ValueError naming
    ``where`` and the field for anything that cannot be read."""
    kind = raw.get("complexItemType")
    if kind == "survey" and raw.get("version") not in SURVEY_VERSIONS:
        v = raw.get("version")
        why = ("it stores no items (QGroundControl regenerates them; open and save the plan in "
               "a QGroundControl of 2019 or later)" if v in (2, 3) else
               "QGroundControl reads versions 2 to 5 (SurveyComplexItem::load)")
        raise ValueError(f"{where}: version: survey version {v!r} cannot be read: {why}; "
                         f"versions {', '.join(map(str, SURVEY_VERSIONS))} store their items")
    if kind in TRANSECT_KINDS:
        inner = raw.get("TransectStyleComplexItem")
        if not isinstance(inner, dict):
            raise ValueError(f"{where}: TransectStyleComplexItem: missing (QGroundControl "
                             "stores the generated items there)")
        items = inner.get("Items")
        if not isinstance(items, list) or not items:
            raise ValueError(f"{where}: TransectStyleComplexItem.Items: must be a non-empty "
                             f"list of the generated items (got {items!r})")
        out = []
        for j, r in enumerate(items):
            it, _ = parse_simple(f"{where}: TransectStyleComplexItem.Items[{j}]", r,
                                 first_seq + j)
            out.append(it)
        return out
    if kind == "StructureScan":
        return structure_scan_items(where, raw, first_seq)
    raise ValueError(f"{where}: complex item {kind!r} is not supported (only "
                     f"{', '.join(repr(k) for k in TRANSECT_KINDS)}: their stored items)")


def _num(where: str, obj: dict[str, Any], key: str, default: float | None = None) -> float:
    """``obj[key]`` (or ``default``) as a finite float; errors name ``where`` and ``key``."""
    return checks.finite(f"{where}: {key}", obj.get(key, default), strict=True)


def offset_polygon(vertices: list[tuple[float, float]], distance_m: float
                   ) -> list[tuple[float, float]]:
    """The polygon (lat, lon deg; clockwise) moved out by ``distance_m`` (m), as
    QGroundControl's QGCMapPolygon::offset does it."""
    lat0, lon0 = vertices[0]
    ne = [(0.0, 0.0)] + [tuple(geodetic_to_ned(la, lo, 0.0, lat0, lon0, 0.0)[:2])
                         for la, lo in vertices[1:]]
    n = len(ne)
    edges = []
    for i in range(n):
        (n1, e1), (n2, e2) = ne[i], ne[(i + 1) % n]
        length = math.hypot(n2 - n1, e2 - e1)
        if length == 0.0:
            raise ValueError(f"polygon: vertices {i} and {(i + 1) % n} coincide")
        # left normal in (east, north): outward for a clockwise polygon seen from above
        on, oe = (e2 - e1) / length * distance_m, -(n2 - n1) / length * distance_m
        edges.append(((n1 + on, e1 + oe), (n2 + on, e2 + oe)))
    out = []
    for i in range(n):
        (a1, a2), (b1, b2) = edges[i - 1], edges[i]
        d1 = (a2[0] - a1[0], a2[1] - a1[1])
        d2 = (b2[0] - b1[0], b2[1] - b1[1])
        den = d1[0] * d2[1] - d1[1] * d2[0]
        if abs(den) < 1e-12:
            p = b1                           # parallel edges: the shifted vertex itself
        else:
            t = ((b1[0] - a1[0]) * d2[1] - (b1[1] - a1[1]) * d2[0]) / den
            p = (a1[0] + t * d1[0], a1[1] + t * d1[1])
        la, lo, _ = ned_to_geodetic(p[0], p[1], 0.0, lat0, lon0, 0.0)
        out.append((float(la), float(lo)))
    return out


def structure_scan_items(where: str, raw: dict[str, Any], first_seq: int
                         ) -> list[MissionItem]:
    """The items QGroundControl generates for a structure scan (see the module
    docstring), numbered from ``first_seq``."""
    version = raw.get("version")
    if version != 3:
        raise ValueError(f"{where}: version: structure scan version 3 is supported (got "
                         f"{version!r})")
    cam = raw.get("CameraCalc")
    if not isinstance(cam, dict):
        raise ValueError(f"{where}: CameraCalc: must be an object (got {cam!r})")
    entrance = _num(where, raw, "EntranceAltitude")
    bottom = _num(where, raw, "ScanBottomAlt")
    height = _num(where, raw, "StructureHeight")
    layers = _num(where, raw, "Layers")
    pitch = _num(where, raw, "GimbalPitch", 0.0)
    top = raw.get("StartFromTop", False)
    if not isinstance(top, bool):
        raise ValueError(f"{where}: StartFromTop: must be true or false (got {top!r})")
    frontal = _num(f"{where}: CameraCalc", cam, "AdjustedFootprintFrontal")
    side = _num(f"{where}: CameraCalc", cam, "AdjustedFootprintSide")
    dist = _num(f"{where}: CameraCalc", cam, "DistanceToSurface")
    if not layers.is_integer() or layers < 1:
        raise ValueError(f"{where}: Layers: must be an integer >= 1 (got {layers:g})")
    poly_raw = raw.get("polygon")
    if not isinstance(poly_raw, list) or len(poly_raw) < 3:
        raise ValueError(f"{where}: polygon: must be a list of >= 3 [lat, lon] (got "
                         f"{poly_raw!r})")
    poly = []
    for j, v in enumerate(poly_raw):
        if not (isinstance(v, list) and len(v) >= 2 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in v[:2])):
            raise ValueError(f"{where}: polygon[{j}]: must be [lat, lon] (got {v!r})")
        poly.append((float(v[0]), float(v[1])))
    try:
        flight = offset_polygon(poly, dist)
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
    rel, msn, nan = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink.MAV_FRAME_MISSION, math.nan
    out: list[MissionItem] = []

    def add(cmd: int, frame: int, *p: float) -> None:
        out.append(MissionItem(first_seq + len(out), cmd, frame, *(float(x) for x in p)))

    wp = mavlink.MAV_CMD_NAV_WAYPOINT
    trig = mavlink.MAV_CMD_DO_SET_CAM_TRIGG_DIST
    add(wp, rel, 0, 0, 0, nan, flight[0][0], flight[0][1], entrance)
    add(mavlink.MAV_CMD_DO_SET_ROI_WPNEXT_OFFSET, msn, 0, 0, 0, 0, pitch, 0, 90)
    half = frontal / 2.0
    alt = (height - half) if top else (bottom + half)
    for _ in range(int(layers)):
        for k in range(len(flight) + 1):
            la, lo = flight[k % len(flight)]
            add(wp, rel, 0, 0, 0, nan, la, lo, alt)
            if k == 0:
                add(trig, msn, side, 0, 1, 0, 0, 0, 0)
        add(trig, msn, 0, 0, 0, 0, 0, 0, 0)
        alt += -2.0 * half if top else 2.0 * half
    add(mavlink.MAV_CMD_DO_SET_ROI_NONE, msn, 0, 0, 0, 0, 0, 0, 0)
    add(wp, rel, 0, 0, 0, nan, flight[0][0], flight[0][1], entrance)
    return out
