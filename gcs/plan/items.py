"""Mission items as the plan sees them: names, comparison, descriptions and diffs, which
items name a place, the preview stand-ins, and ``ItemSource`` (a file's own items).

An item's position and altitude above home come from ``flightplan.mission`` (``item_ned``,
``alt_above_home_m``); LOCAL_NED items carry north / east / down metres from home in their
lat / lon / alt fields.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from flightplan import mission
from flightplan.checks import fmt_number as fmt
from flightplan.mission import MissionItem
from flightplan.mission.items import cmd_name

from .altitudes import ItemAltitude

__all__ = ["ItemSource", "cmd_name", "copy_item", "describe_item", "diff_items", "is_nav",
           "item_has_position", "items_same", "previewable_items"]

_NAN = float("nan")
#: DO_CHANGE_SPEED param2 / param3: "no change" and "back to the vehicle's default speed"
SPEED_NO_CHANGE = -1.0
SPEED_DEFAULT = -2.0


def is_nav(cmd: int) -> bool:
    """NAV commands: the vehicle's, and MAVLink's NAV range (NAV_WAYPOINT .. NAV_LAST)."""
    return (cmd in mission.NAV_COMMANDS
            or mavlink.MAV_CMD_NAV_WAYPOINT <= cmd <= mavlink.MAV_CMD_NAV_LAST)


def items_same(a: Sequence[MissionItem], b: Sequence[MissionItem]) -> bool:
    """Same items in the same order: command, frame, params (NaN equal to NaN), positions
    and autocontinue (seq ignored)."""
    if len(a) != len(b):
        return False
    return all(item_key(x) == item_key(y) for x, y in zip(a, b, strict=True))


def item_key(it: MissionItem) -> tuple:
    """What ``items_same`` compares: command, frame, autocontinue, params and position
    (NaN as "nan" so that NaN equals NaN)."""
    vals = (it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m)
    return (int(it.command), int(it.frame), bool(it.autocontinue),
            tuple("nan" if math.isnan(float(v)) else float(v) for v in vals))


def copy_item(it: MissionItem, seq: int) -> MissionItem:
    """A copy of ``it`` numbered ``seq``, its numbers as plain int / float / bool."""
    return MissionItem(seq, int(it.command), int(it.frame), float(it.param1), float(it.param2),
                       float(it.param3), float(it.param4), float(it.lat_deg),
                       float(it.lon_deg), float(it.alt_m), bool(it.autocontinue))


def describe_item(it: MissionItem) -> str:
    """``COMMAND p1 p2 p3 p4 lat lon alt`` for messages."""
    vals = (it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m)
    return f"{cmd_name(it.command)} [{', '.join(fmt(float(v)) for v in vals)}]"


@dataclass
class ItemSource:
    """The mission items a .plan / WPL file held (MAVLink seq from 0), kept so that an
    unedited mission is written, converted and uploaded item for item.

    ``model_items``: what the segment model made of them when loaded (a mission whose
    ``to_items`` of the model still gives these is unedited); ``owner``: model segment index
    of each item; ``complex``: QGroundControl complex items as they came (``first`` item
    index, ``count`` items, ``raw`` JSON object, ``kind`` complexItemType); ``fmt`` the
    file format the items came from.

    What else the file held, written back when the mission is saved in its format again:
    ``altitudes`` (item index -> the .plan item's altitude keys,
    ``gcs.plan.altitudes.ItemAltitude``), ``fields`` (the .plan's own keys by
    section: "top", "mission", "geoFence", "rallyPoints" -> {key: value}, e.g.
    firmwareType, vehicleType, cruiseSpeed and keys this project does not know),
    ``item_fields`` (item index -> a .plan item's keys this project does not know),
    ``comments`` (WPL ``#`` lines: row index -> text, row 0 being home), ``file_home`` (the
    file's own home, NaN for null, when the mission's home ``home_stand_in`` stands in for
    it: a null altitude, a home at 0, 0 or none at all; written back while the home is not
    changed), ``speed_mps`` (the file's planning speed when the model flies another one: outside the
    vehicle range) and ``warnings`` (what ``gcs plan`` says about the file)."""

    items: list[MissionItem]
    model_items: list[MissionItem]
    owner: list[int]
    complex: list[dict[str, Any]] = field(default_factory=list)
    fmt: str = ""
    altitudes: dict[int, ItemAltitude] = field(default_factory=dict)
    fields: dict[str, dict[str, Any]] = field(default_factory=dict)
    item_fields: dict[int, dict[str, Any]] = field(default_factory=dict)
    comments: dict[int, str] = field(default_factory=dict)
    file_home: tuple[float, float, float] | None = None
    home_stand_in: tuple[float, float, float] | None = None
    speed_mps: float | None = None
    warnings: list[str] = field(default_factory=list)

    def written_home(self, home: tuple[float, float, float]) -> tuple[float, float, float]:
        """The home to write for a mission whose home is ``home``: the file's own (NaN for
        null) while the stand-in is unchanged, else ``home``."""
        if self.file_home is not None and self.home_stand_in == tuple(home):
            return self.file_home
        return home


# --------------------------------------------------------------------------------------


GLOBAL_FRAMES = (mission.MAV_FRAME_GLOBAL, mission.MAV_FRAME_GLOBAL_INT,
                 mission.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                  mission.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)


def item_has_position(it: MissionItem) -> bool:
    """True for items whose lat/lon (or LOCAL_NED x/y) name a place: NAV items and ROI
    locations with a position given."""
    roi = it.command in (mission.MAV_CMD_DO_SET_ROI_LOCATION, mission.MAV_CMD_DO_SET_ROI) and \
        mission.roi_kind(it) == "location"
    if not (is_nav(it.command) or roi):
        return False
    return it.frame in (*GLOBAL_FRAMES, mission.MAV_FRAME_LOCAL_NED) and mission.latlon_given(it)


def previewable_items(items: Sequence[MissionItem]) -> tuple[list[MissionItem], list[str]]:
    """``items`` with the commands the vehicle's navigator does not know replaced for the
    trajectory preview only (same seq): a NAV command with a position becomes a
    NAV_WAYPOINT there, anything else a DO_CHANGE_SPEED that changes nothing (camera
    triggers, gimbal, CONDITION_GATE, ...).  Returns the items and what was replaced."""
    out: list[MissionItem] = []
    notes: list[str] = []
    for it in items:
        if it.command in mission.SUPPORTED_COMMANDS:
            out.append(it)
            continue
        if is_nav(it.command) and item_has_position(it):
            out.append(MissionItem(it.seq, mission.MAV_CMD_NAV_WAYPOINT, it.frame, 0.0, 0.0, 0.0,
                                   _NAN, it.lat_deg, it.lon_deg, it.alt_m, it.autocontinue))
            notes.append(f"item {it.seq} ({cmd_name(it.command)}): previewed as a waypoint")
        else:
            out.append(MissionItem(it.seq, mission.MAV_CMD_DO_CHANGE_SPEED,
                                   mission.MAV_FRAME_MISSION,
                                   float(mavlink.SPEED_TYPE_GROUNDSPEED), SPEED_NO_CHANGE,
                                   SPEED_NO_CHANGE, 0.0, 0.0, 0.0, 0.0, it.autocontinue))
            notes.append(f"item {it.seq} ({cmd_name(it.command)}): no motion in the preview")
    return out, notes


# --------------------------------------------------------------------------------------




def diff_items(old: Sequence[MissionItem], new: Sequence[MissionItem]) -> list[str]:
    """Human-readable changes from ``old`` to ``new`` items (removed, added, changed
    params), naming the items by their seq in ``old`` / ``new``."""
    a = [item_key(it) for it in old]
    b = [item_key(it) for it in new]
    out: list[str] = []
    names = ("param1", "param2", "param3", "param4", "lat", "lon", "alt")
    for op, i1, i2, j1, j2 in difflib.SequenceMatcher(None, a, b, autojunk=False).get_opcodes():
        if op == "equal":
            continue
        if op == "replace" and i2 - i1 == j2 - j1:
            for k in range(i2 - i1):
                x, y = old[i1 + k], new[j1 + k]
                if (x.command, x.frame) != (y.command, y.frame):
                    out.append(f"item {x.seq} ({describe_item(x)}) became "
                               f"{describe_item(y)} (frame {x.frame} -> {y.frame})")
                    continue
                ch = [f"{n} {fmt(float(u))} -> {fmt(float(v))}" for n, u, v in
                      zip(names, a[i1 + k][3], b[j1 + k][3], strict=True) if u != v]
                if x.autocontinue != y.autocontinue:
                    ch.append(f"autocontinue {x.autocontinue} -> {y.autocontinue}")
                out.append(f"item {x.seq} ({cmd_name(x.command)}): " + ", ".join(ch))
            continue
        for it in old[i1:i2]:
            out.append(f"item {it.seq} ({describe_item(it)}) dropped")
        for it in new[j1:j2]:
            out.append(f"new item {it.seq} ({describe_item(it)}) added")
    return out

