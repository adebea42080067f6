"""What the hostile-link tests and benchmark share: seeded missions whose every value survives
MISSION_ITEM_INT exactly, and the wire form two missions are compared in (byte-identical means
the same MISSION_ITEM_INT fields, bit for bit)."""

from __future__ import annotations

import random
import struct

from pymavlink.dialects.v20 import common as mavlink

from flightplan.mission import MissionItem
from flightplan.wire import encode_mission_xy

from .proxy import Impairment

#: the issue's link: 30 % loss each way, 5 % duplicates and 5 % reordering
HOSTILE = Impairment(loss=0.3, duplicate=0.05, reorder=0.05)
#: PX4 SITL's home (WGS84 deg)
HOME_LAT_DEG, HOME_LON_DEG = 47.397742, 8.545594
_ITEM = struct.Struct("<HHB4fiifB")


def random_mission(n: int, seed: int, lat_deg: float = HOME_LAT_DEG,
                   lon_deg: float = HOME_LON_DEG) -> list[MissionItem]:
    """A takeoff and ``n - 1`` waypoints within ~100 m of (lat, lon), altitudes 5-60 m above
    home; params and positions on the float32 / 1e-7 deg grids, so nothing is rounded."""
    rng = random.Random(seed)
    rel = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    lat0, lon0 = round(lat_deg * 1e7), round(lon_deg * 1e7)
    out = [MissionItem(0, mavlink.MAV_CMD_NAV_TAKEOFF, rel, 0.0, 0.0, 0.0, float("nan"),
                       lat0 / 1e7, lon0 / 1e7, 10.0)]
    for seq in range(1, n):
        out.append(MissionItem(
            seq, mavlink.MAV_CMD_NAV_WAYPOINT, rel, float(rng.randint(0, 5)),
            rng.choice((0.5, 1.0, 2.0)), 0.0, float("nan"),
            (lat0 + rng.randint(-9000, 9000)) / 1e7, (lon0 + rng.randint(-9000, 9000)) / 1e7,
            float(rng.randint(5, 60))))
    return out


def wire_bytes(items: list[MissionItem]) -> bytes:
    """The items as MISSION_ITEM_INT carries them (seq, command, frame, params 1-4 as float32,
    x/y as int32, z as float32, autocontinue), concatenated."""
    out = bytearray()
    for it in items:
        x, y = encode_mission_xy(it.frame, it.lat_deg, it.lon_deg)
        out += _ITEM.pack(it.seq, it.command, it.frame, it.param1, it.param2, it.param3,
                          it.param4, x, y, it.alt_m, int(it.autocontinue))
    return bytes(out)
