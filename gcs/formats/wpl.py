'''QGC WPL 110 (.waypoints / .txt), as MAVProxy's ``mavwp`` and QGroundControl write it.

QGC WPL 110
-----------
Tab separated: header ``QGC WPL 110``, then ``INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON
ALT AUTOCONTINUE``; row 0 is home (frame 0, altitude AMSL) and becomes the mission home.
DO_JUMP param1 is the target's row (row 1 = the first item, MAVLink seq 0), as MAVProxy's
``mavwp`` and QGroundControl number them.  Holds no settings, fence or rally points (listed
as dropped on save); a file is read with the file formats' default settings
(``gcs.formats.common.FILE_DEFAULTS``).

Read as MAVProxy reads it: fields split on any white space, ``#`` lines are comments (kept
with the row they precede and written back), row 0's altitude is the home's whatever its
frame (a warning if not 0), a row 0 at 0, 0 gives no home (``--home`` or the first item's
position stands in, and 0, 0 is written back).  A file of fence or rally items (MAVProxy's
``fence save`` / ``rally save``) is read as the plan's geofence or rally points
(``gcs.formats.mavproxy_fence``), never as a mission.
'''

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from flightplan.mission import MissionItem, frame_name

from ..plan.mission import Mission
from .altitude_modes import losses as altitude_losses
from .common import FILE_DEFAULTS, from_items, settings_dropped, stand_in_home, wnum
from .mavproxy_fence import FENCE_COMMANDS, RALLY_COMMANDS, from_rows

__all__ = ["dumps_wpl", "loads_wpl"]


def dumps_wpl(m: Mission) -> tuple[str, list[str]]:
    """The mission as a QGC WPL 110 text and what it could not hold.  A plan of a fence (or
    of rally points) and no mission items is written as MAVProxy's fence (rally) item list,
    which ``fence load`` (``rally load``) reads and this module reads back as such."""
    items = m.to_items()
    if not items and bool(m.fence) != bool(m.rally):
        return _item_list(m)
    dropped = settings_dropped(m, "QGC WPL", ("corner_radius_m",))
    dropped += m.dropped_for_items()
    dropped += altitude_losses(m, "QGC WPL")
    if m.fence:
        dropped.append(f"fence: {len(m.fence)} geofence shape(s) not stored (QGC WPL holds "
                       "no fence)")
    if m.rally:
        dropped.append(f"rally: {len(m.rally)} rally point(s) not stored (QGC WPL holds no "
                       "rally points)")
    src = m.source
    lat, lon, alt = src.written_home(m.home) if src is not None else m.home
    comments = src.comments if (src is not None and not m.edited) else {}

    def row(k: int, text: str) -> list[str]:
        return ([f"# {comments[k]}"] if k in comments else []) + [text]

    rows = ["QGC WPL 110"]
    rows += row(0, "\t".join(["0", "1", str(mavlink.MAV_FRAME_GLOBAL),
                              str(mavlink.MAV_CMD_NAV_WAYPOINT), "0", "0", "0", "0",
                              wnum(lat), wnum(lon), wnum(alt), "1"]))
    for it in items:
        # DO_JUMP param1: the target's row (row 0 being home), as MAVProxy and QGC number them
        p1 = it.param1 + 1 if it.command == mavlink.MAV_CMD_DO_JUMP else it.param1
        vals = [p1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
        rows += row(it.seq + 1, "\t".join([str(it.seq + 1), "0", str(it.frame),
                                            str(it.command)] + [wnum(v) for v in vals]
                                           + ["1" if it.autocontinue else "0"]))
    return "\n".join(rows) + "\n", dropped


def _item_list(m: Mission) -> tuple[str, list[str]]:
    """A fence-only or rally-only plan as MAVProxy's item list (no home row)."""
    kind = "fence" if m.fence else "rally"
    items = m.fence_items() if m.fence else m.rally_items()
    rows = ["QGC WPL 110"]
    for it in items:
        vals = [it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
        rows.append("\t".join([str(it.seq), "0", str(it.frame), str(it.command)]
                              + [wnum(v) for v in vals] + ["1" if it.autocontinue else "0"]))
    dropped = [f"{kind}: written as MAVProxy's {kind} item list (the plan has no mission "
               f"items; MAVProxy's '{kind} load' reads it); home not stored"]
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


def loads_wpl(text: str, name: str, home: tuple[float, float, float] | None) -> Mission:
    """Parse a QGC WPL 110 text; ``home`` (lat, lon, alt AMSL) stands in for a row 0 at
    (0, 0) (see the module docstring)."""
    lines = text.splitlines()
    first = next((ln.strip() for ln in lines if ln.strip()), "")
    if not first.startswith("QGC WPL 110"):
        why = (": only version 110 is read, the one QGroundControl, MAVProxy and Mission "
               "Planner write" if first.startswith("QGC WPL") else "")
        raise ValueError(f"line 1: expected the header 'QGC WPL 110' (got {first[:40]!r}){why}")
    rows: list[tuple[str, list[Any]]] = []
    comments: dict[int, str] = {}
    comment: list[str] = []
    header_seen = False
    for ln, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        if not header_seen:
            header_seen = True
            continue
        if line.lstrip().startswith("#"):
            comment.append(line.lstrip()[1:].strip())   # mavwp: the comment of the next row
            continue
        cols = line.split()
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
        if comment:
            comments[len(rows)] = " ".join(comment)
            comment = []
        rows.append((where, vals))
    if not rows:
        raise ValueError("row 0: missing (the home position)")
    if any(v[3] in FENCE_COMMANDS or v[3] in RALLY_COMMANDS for _, v in rows):
        return from_rows(rows, name, home)
    where, h = rows[0]
    warnings = []
    if h[2] != mavlink.MAV_FRAME_GLOBAL:
        warnings.append(f"{where} (home): {frame_name(h[2])}: its altitude {wnum(h[10])} m is "
                        "read as the home's AMSL altitude, as QGroundControl and MAVProxy read "
                        "row 0 (frame 0 expected)")
    items = [MissionItem(k, v[3], v[2], *v[4:11], autocontinue=bool(v[11]))
             for k, (_, v) in enumerate(rows[1:])]
    for (where_i, _), it in zip(rows[1:], items, strict=True):
        if it.command == mavlink.MAV_CMD_DO_JUMP:
            if not (math.isfinite(it.param1) and 1 <= it.param1 <= len(items)):
                raise ValueError(f"{where_i} (DO_JUMP): param1: row {wnum(it.param1)} is no "
                                 f"mission item (rows 1 to {len(items)})")
            it.param1 -= 1.0               # the row -> the MAVLink seq (row 1 = seq 0)
    file_home = (float(h[8]), float(h[9]), float(h[10]))
    hm, note = stand_in_home(file_home, home, items)
    if note:
        warnings.append(f"{where} (home): {note}")
    m = from_items(items, hm, name, FILE_DEFAULTS, fmt="QGC WPL")
    assert m.source is not None
    m.source.comments = comments
    if hm != file_home:
        m.source.file_home, m.source.home_stand_in = file_home, m.home
    m.source.warnings = warnings + m.source.warnings
    return m
