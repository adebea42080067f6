"""Segments -> mission items: the geometry as the vehicle flies it, and the items it flies.

``Resolver`` steps through the segments, resolving their points to local NED metres at home
(x north, y east, z down; converted from WGS84 with ``flightplan.geodesy``) and the
geometry of arcs and circles; ``build_items`` writes the mission's items (positions in
GLOBAL_RELATIVE_ALT, alt m above home; DO items in frame MISSION; NaN yaw = keep the yaw),
the owner segment of each item and what items cannot say.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan import mission, trajectory
from flightplan.checks import fmt_number as fmt
from flightplan.geodesy import geodetic_to_ned, ned_to_geodetic
from flightplan.mission import MissionItem, item_end_ned

from .items import SPEED_NO_CHANGE, copy_item
from .points import GeoPoint, Point, check_point
from .segments import (
    Arc,
    Circle,
    GeocentricCircle,
    Items,
    Land,
    Line,
    Loiter,
    ReturnToLaunch,
    Segment,
    Takeoff,
    starts_on_takeoff,
)

if TYPE_CHECKING:
    from .mission import Mission

__all__ = ["Geo", "Resolver", "SPEED_KIND", "build_items", "item_pos", "point_position"]

_NAN = float("nan")
#: DO_CHANGE_SPEED speed type (param1) of each speed field
SPEED_KIND: dict[str, int] = {"v_cr_mps": mavlink.SPEED_TYPE_GROUNDSPEED,
                              "climb_rate_mps": mavlink.SPEED_TYPE_CLIMB_SPEED,
                              "sink_rate_mps": mavlink.SPEED_TYPE_DESCENT_SPEED}


@dataclass
class Geo:
    """Resolved geometry of one segment (NED m relative to home)."""

    start: np.ndarray
    end: np.ndarray
    centre: np.ndarray | None = None   # arc / circle centre (down = circle altitude)
    entry: np.ndarray | None = None    # circle entry point
    target: np.ndarray | None = None   # geocentric target (NED), the centre if none given


class Resolver:
    """Steps through segments and resolves their points, as the vehicle will fly them:
    ``home`` (lat deg, lon deg, alt m AMSL), the mission's ``takeoff_alt_m`` (m above home)
    and its ``first`` segment (None: resolve points from home only)."""

    def __init__(self, home: tuple[float, float, float], takeoff_alt_m: float,
                 first: Segment | None) -> None:
        self.home = home
        self.takeoff_alt_m = takeoff_alt_m
        self.prev = np.zeros(3)
        if first is not None and not starts_on_takeoff(first):
            self.prev[2] = -takeoff_alt_m

    def ned(self, p: Point, name: str) -> np.ndarray:
        """NED m at home of point ``p`` (an offset "previous" from the last end point)."""
        if isinstance(p, GeoPoint):
            lat0, lon0, alt0 = self.home
            return np.array(geodetic_to_ned(p.lat_deg, p.lon_deg, alt0 + p.alt_m,
                                            lat0, lon0, alt0))
        base = self.prev if p.ref == "previous" else np.zeros(3)
        return base + np.array([p.north_m, p.east_m, -p.up_m])

    def item_end(self, it: MissionItem, pos: np.ndarray) -> np.ndarray:
        """Where a raw item leaves the vehicle (NED m) when it starts at ``pos``, as the
        vehicle's navigator flies it (``flightplan.mission.item_end_ned``)."""
        return item_end_ned(it, self.home, pos, self.takeoff_alt_m)

    def _above_home(self, name: str, v: np.ndarray) -> None:
        if -v[2] < -1e-6:
            raise ValueError(f"{name}: altitude {fmt(-v[2])} m is below home")

    def step(self, seg: Segment) -> Geo:
        """The geometry of the next segment ``seg``; raises ValueError naming the field."""
        prev = self.prev.copy()
        g: Geo
        if isinstance(seg, Takeoff):
            alt = self.takeoff_alt_m if seg.alt_m is None else seg.alt_m
            end = prev.copy()
            end[2] = min(prev[2], -alt)
            g = Geo(prev, end)
        elif isinstance(seg, Line):
            end = self.ned(seg.to, "to")
            self._above_home("to", end)
            g = Geo(prev, end)
        elif isinstance(seg, Arc):
            ang = math.radians(seg.angle_deg)
            if seg.exit is not None:
                end = self.ned(seg.exit, "exit")
                self._above_home("exit", end)
                chord = end[:2] - prev[:2]
                c_len = float(np.hypot(*chord))
                if c_len < 1e-6:
                    raise ValueError("exit: coincides (horizontally) with the start point")
                r = c_len / (2.0 * math.sin(0.5 * ang))
                u = chord / c_len
                right = np.array([-u[1], u[0]])
                c_ne = 0.5 * (prev[:2] + end[:2]) + seg.dir * r * math.cos(0.5 * ang) * right
                centre = np.array([c_ne[0], c_ne[1], end[2]])
            else:
                assert seg.centre is not None
                centre = self.ned(seg.centre, "centre")
                self._above_home("centre", centre)
                r = float(np.hypot(*(prev[:2] - centre[:2])))
                if r < 1e-6:
                    raise ValueError("centre: coincides (horizontally) with the start point")
                b = trajectory.bearing_rad(centre[:2], prev[:2]) + seg.dir * ang
                end = np.array([centre[0] + r * math.cos(b), centre[1] + r * math.sin(b),
                                centre[2]])
            g = Geo(prev, end, centre=centre)
        elif isinstance(seg, (Circle, GeocentricCircle)):
            centre = self.ned(seg.centre, "centre")
            self._above_home("centre", centre)
            r = seg.radius_m
            rel = prev[:2] - centre[:2]
            b = trajectory.bearing_rad(centre[:2],
                                       prev[:2]) if float(np.hypot(*rel)) > 1e-9 else 0.0
            entry = np.array([centre[0] + r * math.cos(b), centre[1] + r * math.sin(b),
                              centre[2]])
            be = b + seg.dir * 2.0 * math.pi * seg.turns
            end = np.array([centre[0] + r * math.cos(be), centre[1] + r * math.sin(be),
                            centre[2]])
            target = None
            if isinstance(seg, GeocentricCircle):
                target = centre.copy() if seg.target is None else self.ned(seg.target, "target")
            g = Geo(prev, end, centre=centre, entry=entry, target=target)
        elif isinstance(seg, Loiter):
            g = Geo(prev, prev.copy())
        elif isinstance(seg, Land):
            end = prev.copy()
            if seg.at is not None:
                end[:2] = self.ned(seg.at, "at")[:2]
            end[2] = 0.0
            g = Geo(prev, end)
        elif isinstance(seg, ReturnToLaunch):
            g = Geo(prev, np.zeros(3))
        elif isinstance(seg, Items):
            end = prev.copy()
            for it in seg.items:
                end = self.item_end(it, end)
            g = Geo(prev, end)
        else:  # pragma: no cover - checked before
            raise ValueError(f"unknown segment {seg!r}")
        self.prev = g.end.copy()
        return g



def item_pos(home: Sequence[float], ned: np.ndarray, src: Point | None = None
             ) -> tuple[float, float, float]:
    """Item lat, lon (deg), alt (m above home) of a point at ``ned`` (NED m at ``home``, lat
    deg, lon deg, alt m AMSL): exact for a GeoPoint ``src``."""
    if isinstance(src, GeoPoint):
        return src.lat_deg, src.lon_deg, src.alt_m
    lat0, lon0, alt0 = (float(v) for v in home)
    if ned[0] == 0.0 and ned[1] == 0.0:  # above home: home's own numbers (no round-off)
        return lat0, lon0, -float(ned[2])
    lat, lon, alt = ned_to_geodetic(float(ned[0]), float(ned[1]), float(ned[2]),
                                    lat0, lon0, alt0)
    # 1e-10 deg (~0.01 mm) and 1e-6 m: readable files, far below any tolerance
    return round(lat, 10), round(lon, 10), round(alt - alt0, 6)

def point_position(home: Sequence[float], p: Point) -> tuple[float, float, float]:
    """lat, lon (deg) and alt (m above home) of a point given from ``home`` (fence, rally)."""
    q = check_point("point", p, allow_previous=False)
    h = (float(home[0]), float(home[1]), float(home[2]))
    return item_pos(h, Resolver(h, 0.0, None).ned(q, "point"), q)


def build_items(m: Mission) -> tuple[list[MissionItem], list[int], list[str]]:
    """The items of ``m``'s segments (seq from 0; ``Mission.to_items`` documents the
    mapping), the owner segment of each and what items cannot say (``dropped_for_items``)."""
    m.validate()
    geo = m.resolved_geometry()
    items: list[MissionItem] = []
    owner: list[int] = []
    dropped: list[str] = []
    s = m.settings
    cur = {k: getattr(s, k) for k in SPEED_KIND}

    def add(i: int, cmd: int, frame: int, p1: float = 0.0, p2: float = 0.0,
            p3: float = 0.0, p4: float = 0.0, pos: tuple[float, float, float] = (0, 0, 0)
            ) -> None:
        items.append(MissionItem(len(items), cmd, frame, float(p1), float(p2), float(p3),
                                 float(p4), float(pos[0]), float(pos[1]), float(pos[2])))
        owner.append(i)

    def speeds_to(i: int, target: dict[str, float]) -> None:
        for k, kind in SPEED_KIND.items():
            if target[k] != cur[k]:
                add(i, mission.MAV_CMD_DO_CHANGE_SPEED, mission.MAV_FRAME_MISSION, kind, target[k],
                    SPEED_NO_CHANGE)
                cur[k] = target[k]

    rel = mission.MAV_FRAME_GLOBAL_RELATIVE_ALT
    n = len(m.segments)
    raw_seq: dict[int, int] = {}       # file seq of raw items -> seq here
    jumps: list[MissionItem] = []
    for i, (seg, g) in enumerate(zip(m.segments, geo, strict=True)):
        eff = m.effective(i)
        speeds_to(i, {k: getattr(eff, k) for k in SPEED_KIND})
        tag = f"segment {i} ({seg.TYPE})"
        if seg.ramp is not None and seg.ramp != s.ramp:
            dropped.append(f"{tag}: ramp {seg.ramp!r} cannot be sent in mission items; "
                           f"the vehicle flies the mission's ramp {s.ramp!r} (TRJ_RAMP)")
        if seg.t_alter_s is not None and seg.t_alter_s != s.t_alter_s:
            dropped.append(f"{tag}: t_alter_s {fmt(seg.t_alter_s)} s cannot be sent in "
                           f"mission items; the vehicle uses {fmt(s.t_alter_s)} s "
                           "(TRJ_T_ALTER)")
        if isinstance(seg, Takeoff):
            lat, lon, _ = item_pos(m.home, g.start)
            add(i, mission.MAV_CMD_NAV_TAKEOFF, rel, 0, 0, 0, _NAN, (lat, lon, -g.end[2]))
        elif isinstance(seg, Line):
            nxt = m.segments[i + 1] if i + 1 < n else None
            r = eff.corner_radius_m if isinstance(nxt, Line) else 0.0
            if seg.corner_radius_m and not isinstance(nxt, Line):
                dropped.append(f"{tag}: corner_radius_m {fmt(seg.corner_radius_m)} m "
                               "unused: the next segment is not a line")
            add(i, mission.MAV_CMD_NAV_WAYPOINT, rel, 0, 0, r, _NAN, item_pos(m.home, g.end,
                                                                              seg.to))
        elif isinstance(seg, Arc):
            add(i, mission.MAV_CMD_NAV_ARC_WAYPOINT, rel, seg.dir * seg.angle_deg, 0, 0, 0,
                item_pos(m.home, g.end, seg.exit))
        elif isinstance(seg, (Circle, GeocentricCircle)):
            assert g.centre is not None
            if isinstance(seg, GeocentricCircle):
                if seg.target is None:
                    lat, lon, _ = item_pos(m.home, g.centre, seg.centre)
                    roi = (lat, lon, 0.0)
                else:
                    assert g.target is not None
                    roi = item_pos(m.home, g.target, seg.target)
                add(i, mission.MAV_CMD_DO_SET_ROI_LOCATION, rel, pos=roi)
            add(i, mission.MAV_CMD_NAV_LOITER_TURNS, rel, seg.turns, 0, seg.dir * seg.radius_m,
                _NAN, item_pos(m.home, g.centre, seg.centre))
            if isinstance(seg, GeocentricCircle):
                add(i, mission.MAV_CMD_DO_SET_ROI_NONE, mission.MAV_FRAME_MISSION)
        elif isinstance(seg, Loiter):
            add(i, mission.MAV_CMD_NAV_LOITER_TIME, rel, seg.time_s, 0, 0, _NAN,
                item_pos(m.home, g.end))
        elif isinstance(seg, Land):
            lat, lon, _ = item_pos(m.home, g.end, seg.at)
            add(i, mission.MAV_CMD_NAV_LAND, rel, 0, 0, 0, _NAN, (lat, lon, 0.0))
        elif isinstance(seg, ReturnToLaunch):
            add(i, mission.MAV_CMD_NAV_RETURN_TO_LAUNCH, mission.MAV_FRAME_MISSION)
        elif isinstance(seg, Items):
            for it in seg.items:
                raw_seq[it.seq] = len(items)
                items.append(copy_item(it, len(items)))
                owner.append(i)
                if it.command == mission.MAV_CMD_DO_JUMP:
                    jumps.append(items[-1])
    for it in jumps:                   # DO_JUMP targets follow their items
        if it.param1 in raw_seq:
            it.param1 = float(raw_seq[int(it.param1)])
    if n and not isinstance(m.segments[-1], (Land, ReturnToLaunch, Items)):
        speeds_to(n - 1, {k: getattr(s, k) for k in SPEED_KIND})
    return items, owner, dropped
