"""A .plan item's altitude keys (``AltitudeMode``, ``Altitude``, ``AMSLAltAboveTerrain``,
QGroundControl's ``SimpleMissionItem::save`` / ``load``) read and written, and what the
other formats can keep of an item's altitude mode (``gcs.plan.altitudes``).

A .plan keeps every mode; QGC WPL 110 keeps modes 1, 2 and 4 in the item's frame, and mode 3
("calc above terrain") only as its AMSL altitude; the TOML format keeps neither terrain mode.
``losses`` names what each format drops, item by item.
"""

from __future__ import annotations

import math
from typing import Any

from flightplan import mission
from flightplan.checks import fmt_number as fmt

from ..plan.altitudes import (
    ALT_MODE_TERRAIN_FRAME,
    MODE_NAMES,
    ItemAltitude,
    mode_of_frame,
)
from ..plan.items import cmd_name
from ..plan.mission import Mission

__all__ = ["altitude_keys", "losses", "read_altitude"]

_KEYS = ("AltitudeMode", "Altitude", "AMSLAltAboveTerrain")


def _num_or_null(where: str, key: str, v: Any) -> float:
    if v is None:
        return math.nan
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{where}: {key}: must be a number or null (got {v!r})")
    return float(v)


def read_altitude(where: str, raw: dict[str, Any]) -> ItemAltitude | None:
    """The altitude keys of a SimpleItem object (None if it has none); ValueError naming
    ``where`` and the key for a value QGroundControl would not read."""
    if not any(k in raw for k in _KEYS):
        return None
    mode = raw.get("AltitudeMode")
    if isinstance(mode, bool) or not isinstance(mode, (int, float)) or \
            not float(mode).is_integer() or int(mode) not in MODE_NAMES:
        raise ValueError(f"{where}: AltitudeMode: must be one of "
                         f"{', '.join(f'{k} ({v})' for k, v in MODE_NAMES.items())} "
                         f"(got {mode!r})")
    return ItemAltitude(int(mode), _num_or_null(where, "Altitude", raw.get("Altitude")),
                        _num_or_null(where, "AMSLAltAboveTerrain",
                                     raw.get("AMSLAltAboveTerrain")))


def _json(x: float) -> float | None:
    return None if math.isnan(x) else x


def altitude_keys(it: mission.MissionItem, alt: ItemAltitude | None) -> dict[str, Any]:
    """The altitude keys QGroundControl writes for item ``it``: ``alt`` as the file gave
    them, else from the item's frame and param7 (empty for items without an altitude)."""
    if alt is None:
        mode = mode_of_frame(it.frame)
        if mode is None or it.command == mission.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            return {}
        alt = ItemAltitude(mode, float(it.alt_m), math.nan)
    return {"AMSLAltAboveTerrain": _json(alt.amsl_above_terrain_m),
            "Altitude": _json(alt.altitude_m), "AltitudeMode": alt.mode}


def losses(m: Mission, fmt_name: str) -> list[str]:
    """What format ``fmt_name`` (".plan", "QGC WPL", "TOML") cannot keep of the items'
    terrain altitude modes, one line per item."""
    src = m.source
    if src is None or not src.altitudes:
        return []
    out = []
    edited = m.edited
    for k, alt in sorted(src.altitudes.items()):
        if not alt.above_terrain or k >= len(src.items):
            continue
        it = src.items[k]
        tag = f"item {k} ({cmd_name(it.command)}): {alt.describe()}"
        alt_m = float(it.alt_m)
        if edited:
            out.append(f"{tag} not kept: the mission was edited (written as the segment "
                       "model's altitude above home)")
        elif fmt_name == ".plan" or (alt.mode == ALT_MODE_TERRAIN_FRAME and fmt_name != "TOML"):
            continue                     # kept (WPL: in the item's frame 10)
        elif alt.mode == ALT_MODE_TERRAIN_FRAME:
            out.append(f"{tag}: no TOML form (the segment model has no terrain altitudes)")
        elif math.isnan(alt_m):
            out.append(f"{tag} not stored in {fmt_name}: its AMSL altitude was never "
                       "computed (QGroundControl had no terrain data): written with altitude "
                       "NaN, which the vehicle refuses")
        elif fmt_name == "TOML":
            out.append(f"{tag} not stored in TOML: written as {fmt(alt_m - m.home[2])} m "
                       f"above home (its AMSL altitude {fmt(alt_m)} m)")
        else:
            out.append(f"{tag} not stored in {fmt_name}: written as its AMSL altitude "
                       f"{fmt(alt_m)} m (frame 0)")
    return out
