'''QGroundControl .plan files (JSON), as QGroundControl writes and reads them.

QGroundControl .plan
--------------------
JSON: fileType "Plan", version 1, mission version 2 (plannedHomePosition [lat, lon, alt
AMSL], SimpleItems from ``Mission.to_items``), geoFence version 2 (circles, polygons) and
rallyPoints version 2 ([lat, lon, alt above home]).  Loading reads hoverSpeed (else
cruiseSpeed) as v_cr; a survey or corridor scan is read through the simple items
QGroundControl stores in it (``gcs.formats.qgc_complex``); a structure scan (which stores
none) is regenerated as QGroundControl does.  Items are read in both of QGroundControl's
forms: ``params`` of 7, and the older ``params`` of 4 with ``coordinate`` [lat, lon, alt]
(QGroundControl's MissionItem::_convertJsonV2ToV3); null stands for NaN everywhere a number
goes, as QGroundControl reads it, the home altitude included (0 m AMSL stands in for it in
the preview, and it is written back as null).  Each item's altitude mode (AltitudeMode,
Altitude, AMSLAltAboveTerrain; ``gcs.formats.altitude_modes``) is kept.

The file's own fields are written back as they came: firmwareType, vehicleType, cruiseSpeed,
globalPlanAltitudeMode and every key of the document this project does not know; a file
made here is PX4 (12), quadrotor (2), cruiseSpeed = hoverSpeed = v_cr, altitude mode 1.  A
planning speed outside the vehicle range (a plan made for another vehicle type) is kept in
the file, previewed at the nearest speed in the range with a warning, and refused only by
``gcs upload`` / ``gcs fly`` for a vehicle whose range it exceeds.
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

import copy
import json
import math
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from flightplan.mission import MissionItem
from flightplan.settings import SETTING_PARAM

from ..plan.altitudes import ItemAltitude
from ..plan.fence import FenceCircle, FencePolygon
from ..plan.mission import Mission
from ..plan.points import GeoPoint
from .altitude_modes import altitude_keys, read_altitude
from .altitude_modes import losses as altitude_losses
from .common import FILE_DEFAULTS, from_items, settings_dropped, stand_in_home, wnum
from .qgc_complex import complex_items

__all__ = ["clamp_speed", "dumps_plan", "loads_mission", "loads_plan"]


#: the keys of each section this module writes itself (the rest is the file's, written back)
_OWN_KEYS = {"top": ("fileType", "version", "mission", "geoFence", "rallyPoints",
                     "groundStation"),
             "mission": ("version", "items", "plannedHomePosition", "hoverSpeed"),
             "geoFence": ("version", "circles", "polygons", "polygon"),
             "rallyPoints": ("version", "points")}


#: ``_plan_item_json``'s ``alt`` for an item a .plan gave no altitude keys: none written
_NO_KEYS = ItemAltitude(-1, math.nan, math.nan)


def _plan_item_json(it: MissionItem, alt: ItemAltitude | None = None,
                    extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """A SimpleItem as QGroundControl writes it (doJumpId = seq + 1, home being 0; DO_JUMP
    param1 = the target's doJumpId); ``alt`` the altitude keys the file gave it (None: from
    the frame, ``_NO_KEYS``: none), ``extra`` the item's keys this project does not know."""
    p1 = it.param1 + 1 if it.command == mavlink.MAV_CMD_DO_JUMP else it.param1
    params = [p1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
    d: dict[str, Any] = dict(extra or {})
    if alt is not _NO_KEYS:
        d.update(altitude_keys(it, alt))
    d.update({"autoContinue": bool(it.autocontinue), "command": it.command,
              "doJumpId": it.seq + 1, "frame": it.frame,
              "params": [None if math.isnan(x) else x for x in params],
              "type": "SimpleItem"})
    return dict(sorted(d.items(), key=lambda kv: kv[0].lower()))


def _planned_speed(m: Mission) -> tuple[float, float]:
    """(hoverSpeed, cruiseSpeed) to write: the model's v_cr, or the file's own numbers while
    the speed is not edited."""
    v = m.settings.v_cr_mps
    src = m.source
    fields = (src.fields.get("mission", {}) if src is not None else {})
    hover = v
    if src is not None and src.speed_mps is not None and v == clamp_speed(src.speed_mps)[0]:
        hover = src.speed_mps
    cruise = fields.get("cruiseSpeed", hover)
    return hover, cruise


def dumps_plan(m: Mission) -> tuple[str, list[str]]:
    """The mission as a .plan document and what it could not hold."""
    items = m.to_items()
    dropped = settings_dropped(m, ".plan", ("v_cr_mps", "corner_radius_m"))
    dropped += m.dropped_for_items()
    dropped += altitude_losses(m, ".plan")
    src = m.source
    edited = m.edited
    cx = {c["first"]: c for c in (src.complex if src is not None else [])}
    keep_complex = bool(cx) and not edited
    if cx and not keep_complex:
        for c in cx.values():
            dropped.append(f"complex item {c['index']} ({c['kind']}): written as simple items "
                           "(the mission was edited)")
    alts = src.altitudes if (src is not None and not edited) else {}
    item_extra = src.item_fields if (src is not None and not edited) else {}
    # a .plan's own items keep the keys they had (QGroundControl's own output has them all)
    from_plan = src is not None and not edited and src.fmt in (".plan", ".mission")
    js_items = []
    k = 0
    while k < len(items):
        c = cx.get(k)
        if keep_complex and c is not None:
            js_items.append(c["raw"])
            k += c["count"]
            continue
        alt = alts.get(k, _NO_KEYS if from_plan else None)
        js_items.append(_plan_item_json(items[k], alt, item_extra.get(k)))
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
    hover, cruise = _planned_speed(m)
    written = src.written_home(m.home) if src is not None else m.home
    home = [None if math.isnan(x) else x for x in written]   # the file's nulls, as they came
    fields = src.fields if src is not None else {}
    mission: dict[str, Any] = {
        "cruiseSpeed": cruise, "firmwareType": mavlink.MAV_AUTOPILOT_PX4,
        "globalPlanAltitudeMode": 1, "vehicleType": mavlink.MAV_TYPE_QUADROTOR}
    mission.update(fields.get("mission", {}))
    mission.update({"cruiseSpeed": cruise, "hoverSpeed": hover, "items": js_items,
                    "plannedHomePosition": home, "version": 2})
    geofence = dict(fields.get("geoFence", {}))
    geofence.update({"circles": circles, "polygons": polygons, "version": 2})
    rally = dict(fields.get("rallyPoints", {}))
    rally.update({"points": [list(m.point_position(p)) for p in m.rally], "version": 2})
    doc = dict(fields.get("top", {}))
    doc.update({"fileType": "Plan", "geoFence": geofence,
                "groundStation": "quad-trajectory gcs", "mission": dict(sorted(mission.items())),
                "rallyPoints": rally, "version": 1})
    return json.dumps(_qgc_numbers(dict(sorted(doc.items()))), indent=4,
                      allow_nan=False) + "\n", dropped


def _qgc_numbers(v: Any) -> Any:
    """``v`` with whole floats as integers, as QGroundControl writes its doubles (20, not
    20.0)."""
    if isinstance(v, float) and v.is_integer() and abs(v) < 2.0**53:
        return int(v)
    if isinstance(v, dict):
        return {k: _qgc_numbers(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_qgc_numbers(x) for x in v]
    return v


def _jnum(where: str, v: Any, allow_null: bool = False) -> float:
    if v is None and allow_null:
        return float("nan")
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{where}: must be a number{' or null' if allow_null else ''} "
                         f"(got {v!r})")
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


def clamp_speed(v: float) -> tuple[float, str]:
    """The planning speed ``v`` (m/s) brought into the vehicle range of v_cr (the
    navigation param table's MPC_XY_CRUISE), and a note when it had to move ("" if not)."""
    p = SETTING_PARAM["v_cr_mps"]
    lo, hi = float(p.min), float(p.max)
    if lo <= v <= hi:
        return v, ""
    near = min(max(v, lo), hi)
    return near, (f"{wnum(v)} m/s is outside the vehicle range of {p.name} [{wnum(lo)}, "
                  f"{wnum(hi)}] m/s (a plan made for another vehicle type?): previewed at "
                  f"{wnum(near)} m/s; gcs upload and gcs fly refuse it for a vehicle whose "
                  "range it exceeds")


def _json_error(text: str, e: json.JSONDecodeError) -> ValueError:
    """"not valid JSON: line L column C: why", naming a ``//`` or ``/*`` comment there (JSON
    has none: QGroundControl refuses such a file, as this reader does)."""
    near = text[max(0, e.pos - 80):e.pos + 2]
    hint = ""
    if "//" in near or "/*" in near:
        hint = (" (a comment? JSON has none: QGroundControl refuses the file too; remove "
                "it)")
    return ValueError(f"not valid JSON: line {e.lineno} column {e.colno}: {e.msg}{hint}")


def _sections(doc: dict[str, Any], mis: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The file's own keys of each section (what ``dumps_plan`` writes back)."""
    out: dict[str, dict[str, Any]] = {}
    for name, obj in (("top", doc), ("mission", mis), ("geoFence", doc.get("geoFence")),
                      ("rallyPoints", doc.get("rallyPoints"))):
        if isinstance(obj, dict):
            extra = {k: copy.deepcopy(v) for k, v in obj.items() if k not in _OWN_KEYS[name]}
            if extra:
                out[name] = extra
    return out


def loads_plan(text: str, name: str,
               given_home: tuple[float, float, float] | None = None) -> Mission:
    """Parse a .plan document (see the module docstring); ``name`` names the mission;
    ``given_home`` (lat, lon, alt AMSL) stands in for a home the file does not give."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise _json_error(text, e) from None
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
    warnings: list[str] = []
    hp = _jlist("mission.plannedHomePosition", mis.get("plannedHomePosition"), 3)
    file_home = tuple(_jnum(f"mission.plannedHomePosition[{k}]", x, allow_null=True)
                      for k, x in enumerate(hp))
    speed_key = "hoverSpeed" if "hoverSpeed" in mis else "cruiseSpeed"
    settings = FILE_DEFAULTS
    file_speed = None
    if mis.get(speed_key) is not None:
        where = f"mission.{speed_key}"
        v = _jnum(where, mis[speed_key])
        if not (math.isfinite(v) and v > 0.0):
            raise ValueError(f"{where}: must be a speed > 0 m/s (got {wnum(v)})")
        near, note = clamp_speed(v)
        if note:
            warnings.append(f"{where}: {note}")
            file_speed = v
        settings = settings._replace(v_cr_mps=near).checked()
    items, cx, alts, extras = _plan_items(_jlist("mission.items", mis.get("items", [])),
                                  tuple(0.0 if math.isnan(x) else x for x in file_home))
    home, note = stand_in_home(file_home, given_home, items)
    if note:
        warnings.append(f"mission.plannedHomePosition: {note}")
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
    if gf.get("version") == 1 and gf.get("polygon"):
        # QGroundControl's geoFence version 1: one inclusion polygon of [lat, lon]
        vs1 = []
        for j, v in enumerate(_jlist("geoFence.polygon", gf["polygon"])):
            v = _jlist(f"geoFence.polygon[{j}]", v, 2)
            vs1.append(GeoPoint(_jnum(f"geoFence.polygon[{j}][0]", v[0]),
                                _jnum(f"geoFence.polygon[{j}][1]", v[1])))
        fence.append(FencePolygon(vs1, True))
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
    m.source.complex = cx
    m.source.altitudes = alts
    m.source.fields = _sections(doc, mis)
    m.source.item_fields = extras
    if home != file_home:
        m.source.file_home, m.source.home_stand_in = file_home, m.home
    m.source.speed_mps = file_speed
    m.source.warnings = warnings + m.source.warnings
    return m


def loads_mission(text: str, name: str,
                  given_home: tuple[float, float, float] | None = None) -> Mission:
    """QGroundControl's older .mission file (its MissionController JSON before the .plan:
    the .plan's ``mission`` object at the top level, items often in the ``coordinate``
    form), read as the .plan it became; ``name`` and ``given_home`` as for ``loads_plan``."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise _json_error(text, e) from None
    except RecursionError:
        raise ValueError("not valid JSON: arrays or objects nested too deeply") from None
    doc = _jobj("top level", doc)
    if doc.get("fileType", "Mission") != "Mission":
        raise ValueError(f"fileType: expected 'Mission' or none (got {doc.get('fileType')!r})")
    if doc.get("version") != 2:
        raise ValueError(f"version: mission version 2 is read (got {doc.get('version')!r}; "
                         "open and save version 1 files in QGroundControl)")
    mis = {k: v for k, v in doc.items() if k not in ("fileType", "groundStation")}
    plan = {"fileType": "Plan", "version": 1, "mission": mis}
    m = loads_plan(json.dumps(plan), name, given_home)
    assert m.source is not None
    m.source.fmt = ".mission"
    return m


#: the keys of QGroundControl's oldest item form (MissionItem::_convertJsonV1ToV2)
_V1_PARAM_KEYS = ("param1", "param2", "param3", "param4")
#: the SimpleItem keys this module reads (any other is the file's, written back)
_ITEM_KEYS = frozenset({"AMSLAltAboveTerrain", "Altitude", "AltitudeMode", "autoContinue",
                        "command", "coordinate", "doJumpId", "frame", "params", "type",
                        *_V1_PARAM_KEYS})


def _item_params(where: str, raw: dict[str, Any]) -> list[Any]:
    """The 7 params of a SimpleItem in any of QGroundControl's forms: ``params`` of 7;
    ``params`` of 4 (or ``param1`` .. ``param4``) with ``coordinate`` [lat, lon, alt]."""
    if "params" not in raw and all(k in raw for k in _V1_PARAM_KEYS):
        params = [raw[k] for k in _V1_PARAM_KEYS]
    else:
        params = raw.get("params")
    if "coordinate" in raw:
        params = _jlist(f"{where}: params", params, 4)
        coord = _jlist(f"{where}: coordinate", raw["coordinate"], 3)
        return list(params) + list(coord)
    return _jlist(f"{where}: params", params, 7)


def _plan_simple(where: str, raw: Any, seq: int) -> tuple[MissionItem, int | None]:
    """A SimpleItem object (QGroundControl's MissionItem JSON) -> item, its doJumpId."""
    raw = _jobj(where, raw)
    typ = raw.get("type", "SimpleItem")
    if typ not in ("SimpleItem", "missionItem"):
        raise ValueError(f"{where}: type: expected 'SimpleItem' (got {typ!r})")
    cmd = _jint(f"{where}: command", raw.get("command"))
    where = f"{where} (command {cmd})"
    frame = _jint(f"{where}: frame", raw.get("frame"))
    params = _item_params(where, raw)
    names = ("params[0]", "params[1]", "params[2]", "params[3]", "params[4]", "params[5]",
             "params[6]") if "coordinate" not in raw else (
        "params[0]", "params[1]", "params[2]", "params[3]", "coordinate[0]", "coordinate[1]",
        "coordinate[2]")
    p = [_jnum(f"{where}: {n}", x, allow_null=True) for n, x in zip(names, params,
                                                                   strict=True)]
    ac = raw.get("autoContinue", True)
    if not isinstance(ac, bool):
        raise ValueError(f"{where}: autoContinue: must be true or false (got {ac!r})")
    jid = raw.get("doJumpId")
    jump_id = None if jid is None else _jint(f"{where}: doJumpId", jid)
    return MissionItem(seq, cmd, frame, *p, autocontinue=ac), jump_id


def _plan_items(raw_items: list[Any], home: tuple[float, ...]
                ) -> tuple[list[MissionItem], list[dict[str, Any]], dict[int, ItemAltitude],
                           dict[int, dict[str, Any]]]:
    """The MAVLink items of a .plan's mission.items (complex items through the items they
    hold, see ``gcs.formats.qgc_complex``), the complex items as they came, the simple
    items' altitude keys and their keys this project does not know (by item index).

    DO_JUMP: in a .plan param1 is the doJumpId of the target SimpleItem; QGroundControl
    turns it into the target's sequence number (home = 0) and, for PX4 (which keeps no home
    item), sends seq - 1.  Here param1 becomes that MAVLink seq (item 0 = first item)."""
    items: list[MissionItem] = []
    cx: list[dict[str, Any]] = []
    alts: dict[int, ItemAltitude] = {}
    extras: dict[int, dict[str, Any]] = {}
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
        alt = read_altitude(f"{where} (command {it.command})", raw)
        if alt is not None:
            alts[len(items)] = alt
        extra = {k: copy.deepcopy(v) for k, v in raw.items() if k not in _ITEM_KEYS}
        if extra:
            extras[len(items)] = extra
        jump_ids[jid if jid is not None else len(items) + 1] = len(items)
        items.append(it)
    for it in items:
        if it.command == mavlink.MAV_CMD_DO_JUMP and not math.isnan(it.param1):
            target = jump_ids.get(int(it.param1)) if math.isfinite(it.param1) else None
            if target is None:
                raise ValueError(f"item {it.seq} (DO_JUMP): param1: doJumpId "
                                 f"{wnum(it.param1)} is no item of the plan")
            it.param1 = float(target)
    return items, cx, alts, extras
