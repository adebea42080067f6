'''QGroundControl .plan files (JSON), as QGroundControl writes and reads them.

QGroundControl .plan
--------------------
JSON: fileType "Plan", version 1, mission version 2 (firmwareType 12 PX4, vehicleType 2
quadrotor, cruiseSpeed = hoverSpeed = v_cr, globalPlanAltitudeMode 1, plannedHomePosition
[lat, lon, alt AMSL], SimpleItems from ``Mission.to_items``), geoFence version 2 (circles,
polygons) and rallyPoints version 2 ([lat, lon, alt above home]).  Loading reads hoverSpeed
as v_cr; a survey or corridor scan is read through the simple items QGroundControl stores in
it (``gcs.formats.qgc_complex``); a structure scan (which stores none) is regenerated as
QGroundControl does.
DO_JUMP param1 is the target's doJumpId in the file (seq + 1) and the MAVLink seq in the
model.  Dropped on save: the settings other than v_cr (they travel as vehicle params) and
per-segment ramp / t_alter.

Items read from a .plan or WPL file are kept (``Mission.source``): converting between the
two and uploading gives every item, in order, with its params (speed changes, ROI, DO_JUMP,
commands the model does not know), and an unedited mission writes its complex items as they
came (edited: as simple items, listed in what ``save`` returns).  Items the segment model
cannot say become raw ``Items`` segments.  Only the TOML path normalises (``save`` to .toml
returns each change as "normalised: ..."; raw items have no TOML form).
'''

from __future__ import annotations

import json
import math
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from flightplan.mission import MissionItem

from ..plan.fence import FenceCircle, FencePolygon
from ..plan.mission import Mission
from ..plan.points import GeoPoint
from .common import FILE_DEFAULTS, from_items, settings_dropped, wnum
from .qgc_complex import complex_items

__all__ = ["dumps_plan", "loads_plan"]


_POSITION_FRAMES = (mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_LOCAL_NED,
                    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink.MAV_FRAME_GLOBAL_INT,
                    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
#: QGroundControl's AltitudeMode values
_ALT_MODE_RELATIVE = 1
_ALT_MODE_AMSL = 2


def _plan_item_json(it: MissionItem) -> dict[str, Any]:
    """A SimpleItem as QGroundControl writes it (doJumpId = seq + 1, home being 0; DO_JUMP
    param1 = the target's doJumpId)."""
    p1 = it.param1 + 1 if it.command == mavlink.MAV_CMD_DO_JUMP else it.param1
    params = [p1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
    d: dict[str, Any] = {}
    if it.frame in _POSITION_FRAMES and it.command != mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH:
        d["AMSLAltAboveTerrain"] = None
        d["Altitude"] = None if math.isnan(it.alt_m) else it.alt_m
        d["AltitudeMode"] = (_ALT_MODE_AMSL if it.frame in (mavlink.MAV_FRAME_GLOBAL,
                                                          mavlink.MAV_FRAME_GLOBAL_INT)
                             else _ALT_MODE_RELATIVE)
    d.update({"autoContinue": bool(it.autocontinue), "command": it.command,
              "doJumpId": it.seq + 1, "frame": it.frame,
              "params": [None if math.isnan(x) else x for x in params],
              "type": "SimpleItem"})
    return d


def dumps_plan(m: Mission) -> tuple[str, list[str]]:
    """The mission as a .plan document and what it could not hold."""
    items = m.to_items()
    dropped = settings_dropped(m, ".plan", ("v_cr_mps", "corner_radius_m"))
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
            lat, lon, _ = m.point_position(f.centre)
            circles.append({"circle": {"center": [lat, lon], "radius": f.radius_m},
                            "inclusion": f.inclusion, "version": 1})
        else:
            polygons.append({"inclusion": f.inclusion, "polygon": [
                list(m.point_position(v)[:2]) for v in f.vertices], "version": 1})
    doc = {
        "fileType": "Plan",
        "geoFence": {"circles": circles, "polygons": polygons, "version": 2},
        "groundStation": "quad-trajectory gcs",
        "mission": {
            "cruiseSpeed": m.settings.v_cr_mps,
            "firmwareType": mavlink.MAV_AUTOPILOT_PX4,
            "globalPlanAltitudeMode": 1,
            "hoverSpeed": m.settings.v_cr_mps,
            "items": js_items,
            "plannedHomePosition": list(m.home),
            "vehicleType": mavlink.MAV_TYPE_QUADROTOR,
            "version": 2,
        },
        "rallyPoints": {"points": [list(m.point_position(p)) for p in m.rally], "version": 2},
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


def loads_plan(text: str, name: str) -> Mission:
    """Parse a .plan document (see the module docstring); ``name`` names the mission."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"not valid JSON: line {e.lineno} column {e.colno}: {e.msg}") from None
    except RecursionError:
        raise ValueError("not valid JSON: arrays or objects nested too deeply") from None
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
    settings = FILE_DEFAULTS
    if speed is not None:
        try:
            settings = settings._replace(v_cr_mps=_jnum("mission.hoverSpeed", speed)).checked()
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
    m = from_items(items, home, name, settings, fence, rally, fmt=".plan")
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
    hold, see ``gcs.formats.qgc_complex``) and the complex items as they came.

    DO_JUMP: in a .plan param1 is the doJumpId of the target SimpleItem; QGroundControl
    turns it into the target's sequence number (home = 0) and, for PX4 (which keeps no home
    item), sends seq - 1.  Here param1 becomes that MAVLink seq (item 0 = first item)."""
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
            target = jump_ids.get(int(it.param1)) if math.isfinite(it.param1) else None
            if target is None:
                raise ValueError(f"item {it.seq} (DO_JUMP): param1: doJumpId "
                                 f"{wnum(it.param1)} is no item of the plan")
            it.param1 = float(target)
    return items, cx
