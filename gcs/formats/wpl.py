'''QGC WPL 110 (.waypoints / .txt), as MAVProxy's ``mavwp`` and QGroundControl write it.

QGC WPL 110
-----------
Tab separated: header ``QGC WPL 110``, then ``INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON
ALT AUTOCONTINUE``; row 0 is home (frame 0, altitude AMSL) and becomes the mission home.
DO_JUMP param1 is the target's row (row 1 = the first item, MAVLink seq 0), as MAVProxy's
``mavwp`` and QGroundControl number them.  Holds no settings, fence or rally points (listed
as dropped on save); a file is read with the file formats' default settings
(``gcs.formats.common.FILE_DEFAULTS``).
'''

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from flightplan.mission import MissionItem

from ..plan.mission import Mission
from .common import FILE_DEFAULTS, from_items, settings_dropped, wnum

__all__ = ["dumps_wpl", "loads_wpl"]


def dumps_wpl(m: Mission) -> tuple[str, list[str]]:
    """The mission as a QGC WPL 110 text and what it could not hold."""
    items = m.to_items()
    dropped = settings_dropped(m, "QGC WPL", ("corner_radius_m",))
    dropped += m.dropped_for_items()
    if m.fence:
        dropped.append(f"fence: {len(m.fence)} geofence shape(s) not stored (QGC WPL holds "
                       "no fence)")
    if m.rally:
        dropped.append(f"rally: {len(m.rally)} rally point(s) not stored (QGC WPL holds no "
                       "rally points)")
    lat, lon, alt = m.home
    rows = ["QGC WPL 110",
            "\t".join(["0", "1", str(mavlink.MAV_FRAME_GLOBAL),
                       str(mavlink.MAV_CMD_NAV_WAYPOINT), "0", "0", "0", "0", wnum(lat),
                       wnum(lon), wnum(alt), "1"])]
    for it in items:
        # DO_JUMP param1: the target's row (row 0 being home), as MAVProxy and QGC number them
        p1 = it.param1 + 1 if it.command == mavlink.MAV_CMD_DO_JUMP else it.param1
        vals = [p1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
        rows.append("\t".join([str(it.seq + 1), "0", str(it.frame), str(it.command)]
                              + [wnum(v) for v in vals] + ["1" if it.autocontinue else "0"]))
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
    (0, 0)."""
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
                raise ValueError(f"{where} (DO_JUMP): param1: row {wnum(it.param1)} is no "
                                 f"mission item (rows 1 to {len(items)})")
            it.param1 -= 1.0               # the row -> the MAVLink seq (row 1 = seq 0)
    return from_items(items, hm, name, FILE_DEFAULTS, fmt="QGC WPL")
