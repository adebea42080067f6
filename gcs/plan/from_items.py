"""Mission items -> segments: what the segment model makes of a file's or a vehicle's items.

``Importer`` reads the items in order (``flightplan.mission`` semantics, as the vehicle flies
them); ``mission_from_items`` is ``Mission.from_items``.  Positions become ``GeoPoint``s
(alt m above home; LOCAL_NED items ``Offset``s from home).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan import mission
from flightplan.checks import fmt_number as fmt
from flightplan.mission import MissionItem
from flightplan.settings import NavigatorSettings

from .items import SPEED_DEFAULT, ItemSource, cmd_name, copy_item, is_nav
from .points import GeoPoint, Offset, Point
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
)
from .settings import PLAN_DEFAULTS
from .to_items import Resolver

if TYPE_CHECKING:
    from .fence import FenceCircle, FencePolygon
    from .mission import Mission

__all__ = ["Importer", "mission_from_items", "raw_segments"]

#: DO_CHANGE_SPEED speed type (param1) -> the speed field it sets (airspeed: the cruise speed)
_KIND_FIELD = {mavlink.SPEED_TYPE_AIRSPEED: "v_cr_mps", mavlink.SPEED_TYPE_GROUNDSPEED: "v_cr_mps",
               mavlink.SPEED_TYPE_CLIMB_SPEED: "climb_rate_mps",
               mavlink.SPEED_TYPE_DESCENT_SPEED: "sink_rate_mps"}


def mission_from_items(cls: type[Mission], items: Sequence[MissionItem], home: Sequence[float],
                       name: str = "imported", settings: NavigatorSettings | None = None,
                       fence: Sequence[FenceCircle | FencePolygon] = (),
                       rally: Sequence[Point] = (), keep_items: bool = False) -> Mission:
    """``Mission.from_items``: the inverse of ``to_items``, as faithfully as items allow.

    ``keep_items``: the mission keeps ``items`` as its ``source`` (``to_items`` gives
    them back item for item while the mission is not edited), and items the segment
    types cannot say do not raise: the mission is then made of ``Items`` segments (one
    per NAV item with the DO items before it), named in ``notes``.

    Positions become ``GeoPoint``s (LOCAL_NED items ``Offset``s from home); DO_CHANGE_SPEED
    items become overrides of the following segments (a value equal to the mission's
    setting, or -2, ends the override); DO_SET_ROI_LOCATION + NAV_LOITER_TURNS (+
    DO_SET_ROI_NONE) becomes a ``GeocentricCircle`` (``target`` None if the ROI is within
    1 m of the centre); NAV_WAYPOINT with a hold time becomes ``Line`` + ``Loiter``.
    Ignored details (yaw, acceptance radius) are listed in ``notes``.  Items the model
    cannot express raise ValueError naming the item ("item 4 (CONDITION_YAW): ...")."""
    s = (settings or PLAN_DEFAULTS).checked()
    h = (float(home[0]), float(home[1]), float(home[2]))
    src = [copy_item(it, k) for k, it in enumerate(items)]
    imp = Importer(list(src), h, s)
    def raw(e: ValueError) -> tuple[list[Segment], list[int], list[str]]:
        segs, owner = raw_segments([copy_item(it, it.seq) for it in src])
        return segs, owner, [f"{e}: the mission is kept as raw items ({len(segs)} segments, "
                             "one per NAV item), sent and written as they are"]

    try:
        segs = imp.run()
        owner = imp.owner
        notes = imp.notes
    except ValueError as e:
        if not keep_items:
            raise
        segs, owner, notes = raw(e)
    try:
        m = cls(name=name, home=h, settings=s, segments=segs, fence=list(fence),
                rally=list(rally))
    except ValueError as e:
        # e.g. items after a RETURN_TO_LAUNCH: the model cannot say them, the file can
        if not keep_items:
            raise
        segs, owner, notes = raw(e)
        m = cls(name=name, home=h, settings=s, segments=segs, fence=list(fence),
                rally=list(rally))
    m.notes = notes
    if keep_items:
        m.source = ItemSource(src, m.model_items(), owner)
    return m


def raw_segments(items: list[MissionItem]) -> tuple[list[Segment], list[int]]:
    """``Items`` segments, one per NAV item with the DO items before it (DO items after the
    last NAV item join the last segment); the owner segment of each item."""
    groups: list[list[MissionItem]] = []
    cur: list[MissionItem] = []
    for it in items:
        cur.append(it)
        if is_nav(it.command):
            groups.append(cur)
            cur = []
    if cur:
        if groups:
            groups[-1].extend(cur)
        else:
            groups.append(cur)
    segs: list[Segment] = []
    owner: list[int] = []
    for i, g in enumerate(groups):
        navs = [it for it in g if is_nav(it.command)]
        label = cmd_name(navs[-1].command) if navs else "DO items"
        segs.append(Items(items=g, label=label))
        owner += [i] * len(g)
    return segs, owner



class Importer:
    """State machine of ``Mission.from_items``."""

    def __init__(self, items: list[MissionItem], home: tuple[float, float, float],
                 settings: NavigatorSettings) -> None:
        self.items = items
        self.home = home
        self.s = settings
        self.notes: list[str] = []
        self.over: dict[str, float] = {}
        self.roi: tuple[Point, np.ndarray, int] | None = None
        self.segs: list[Segment] = []
        self.res: Resolver | None = None
        self.owner: list[int] = []

    def tag(self, k: int, it: MissionItem) -> str:
        """"item 4 (NAV_WAYPOINT)": how messages name item ``k``."""
        return f"item {k} ({cmd_name(it.command)})"

    def point(self, k: int, it: MissionItem) -> Point | None:
        """The item's position (None for lat/lon 0/0 or NaN: the current position)."""
        if it.frame == mission.MAV_FRAME_LOCAL_NED:
            if any(math.isnan(x) for x in (it.lat_deg, it.lon_deg, it.alt_m)):
                raise ValueError(f"{self.tag(k, it)}: NaN position in frame LOCAL_NED")
            return Offset(it.lat_deg, it.lon_deg, -it.alt_m, "home")
        if it.frame not in (mission.MAV_FRAME_GLOBAL, mission.MAV_FRAME_GLOBAL_INT,
                            mission.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                            mission.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
            raise ValueError(f"{self.tag(k, it)}: frame {it.frame} has no position")
        alt = mission.alt_above_home_m(it, self.home[2])
        if not mission.latlon_given(it):
            prev = self.prev()
            up = 0.0 if alt is None else alt - (-prev[2])
            return None if up == 0.0 else Offset(0.0, 0.0, up, "previous")
        if alt is None:
            alt = -self.prev()[2]
        return GeoPoint(it.lat_deg, it.lon_deg, alt)

    def prev(self) -> np.ndarray:
        """The previous segment's end point (NED m at home; home before the first)."""
        return np.zeros(3) if self.res is None else self.res.prev.copy()

    def push(self, seg: Segment, k: int, it: MissionItem) -> None:
        """Append ``seg`` (made of item ``k``) with the speed overrides in force, checked
        and resolved; errors name the item."""
        for key, v in self.over.items():
            setattr(seg, key, v)
        try:
            seg.check()
            if self.res is None:
                self.res = Resolver(self.home, self.s.takeoff_alt_m, seg)
            self.res.step(seg)
        except ValueError as e:
            raise ValueError(f"{self.tag(k, it)}: {e}") from None
        self.segs.append(seg)

    def next_nav(self, k: int) -> MissionItem | None:
        """The first NAV item after item ``k``, or None."""
        for it in self.items[k + 1:]:
            if it.command in mission.NAV_COMMANDS:
                return it
        return None

    def run(self) -> list[Segment]:
        """The segments of all items (the vehicle's validation first); fills ``owner``."""
        issues = mission.validate_mission(self.items)
        if issues:
            i = issues[0]
            raise ValueError(f"item {i.seq}: {i.reason.mavlink_name}: {i.message}")
        for k, it in enumerate(self.items):
            before = len(self.segs)
            self.one(k, it)
            # DO items belong to the segment they precede; ROI_NONE ends the previous one
            after_prev = it.command == mission.MAV_CMD_DO_SET_ROI_NONE or (
                it.command == mission.MAV_CMD_DO_SET_ROI and mission.roi_kind(it) == "none")
            self.owner.append(before - 1 if after_prev else before)
        n = len(self.segs)
        self.owner = [min(max(o, 0), max(n - 1, 0)) for o in self.owner]
        return self.segs

    def one(self, k: int, it: MissionItem) -> None:
        """Read item ``k``: a NAV item becomes segments, a DO item changes the state."""
        cmd = it.command
        tag = self.tag(k, it)
        if cmd == mission.MAV_CMD_DO_CHANGE_SPEED:
            key = _KIND_FIELD[int(it.param1)]
            v = it.param2
            if v == SPEED_DEFAULT or v == getattr(self.s, key):
                self.over.pop(key, None)
            elif v > 0.0:
                self.over[key] = float(v)
            return
        if cmd in (mission.MAV_CMD_DO_SET_ROI_LOCATION, mission.MAV_CMD_DO_SET_ROI,
                   mission.MAV_CMD_DO_SET_ROI_NONE):
            if mission.roi_kind(it) == "location":
                p = self.point(k, it)
                if p is None:
                    raise ValueError(f"{tag}: a ROI needs a position")
                ned = (self.res or Resolver(self.home, self.s.takeoff_alt_m, None)).ned(p, "roi")
                self.roi = (p, ned, k)
            else:
                self.roi = None
            return
        if cmd == mission.MAV_CMD_NAV_LOITER_TURNS:
            p = self.point(k, it)
            centre = p if p is not None else Offset(0.0, 0.0, 0.0, "previous")
            r, turns, d = abs(it.param3), abs(it.param1), (1 if it.param3 > 0 else -1)
            self.yaw_note(k, it)
            if self.roi is None:
                self.push(Circle(centre, r, turns, d), k, it)
                return
            res = self.res or Resolver(self.home, self.s.takeoff_alt_m, None)
            c_ned = res.ned(centre, "centre")
            roi_p, roi_ned, _ = self.roi
            near = float(np.hypot(*(roi_ned[:2] - c_ned[:2]))) <= mission.ROI_CENTRE_TOLERANCE_M
            self.push(GeocentricCircle(centre, r, turns, d, None if near else roi_p), k, it)
            return
        if cmd in mission.NAV_COMMANDS and self.roi is not None and cmd not in (
            mission.MAV_CMD_NAV_LAND, mission.MAV_CMD_NAV_RETURN_TO_LAUNCH
        ):
            raise ValueError(
                f"{tag}: the ROI of item {self.roi[2]} is active here; the model has a ROI "
                "only on circles (DO_SET_ROI_LOCATION + NAV_LOITER_TURNS = geocentric circle)")
        if cmd == mission.MAV_CMD_NAV_TAKEOFF:
            alt = it.alt_m
            if not math.isnan(alt) and it.frame in (mission.MAV_FRAME_GLOBAL,
                                                    mission.MAV_FRAME_GLOBAL_INT):
                alt -= self.home[2]
            elif it.frame == mission.MAV_FRAME_LOCAL_NED:
                alt = -alt
            self.yaw_note(k, it)
            self.push(Takeoff(None if (math.isnan(alt) or alt == 0.0) else float(alt)), k, it)
        elif cmd == mission.MAV_CMD_NAV_WAYPOINT:
            p = self.point(k, it)
            line = Line(p if p is not None else Offset(0.0, 0.0, 0.0, "previous"))
            nxt = self.next_nav(k)
            r = it.param3 if it.param1 == 0.0 else 0.0
            if nxt is not None and nxt.command == mission.MAV_CMD_NAV_WAYPOINT:
                if r != self.s.corner_radius_m:
                    line.corner_radius_m = float(r)
            elif it.param3 > 0.0:
                self.notes.append(f"{tag}: pass radius {fmt(it.param3)} m ignored (no "
                                  "waypoint follows)")
            if it.param2 > 0.0:
                self.notes.append(f"{tag}: acceptance radius {fmt(it.param2)} m ignored")
            self.yaw_note(k, it)
            self.push(line, k, it)
            if it.param1 > 0.0:
                self.push(Loiter(float(it.param1)), k, it)
        elif cmd == mission.MAV_CMD_NAV_ARC_WAYPOINT:
            p = self.point(k, it)
            assert p is not None
            self.push(Arc(abs(it.param1), exit=p, dir=1 if it.param1 > 0 else -1), k, it)
        elif cmd == mission.MAV_CMD_NAV_LOITER_TIME:
            if it.param3 != 0.0:
                raise ValueError(f"{tag}: param3: loiter radius {fmt(it.param3)} m cannot be "
                                 "expressed (the model's loiter holds at a point: param3 = 0)")
            p = self.point(k, it)
            if p is not None:
                ned = (self.res or Resolver(self.home, self.s.takeoff_alt_m, None)).ned(p, "pos")
                if float(np.linalg.norm(ned - self.prev())) > 1e-3:
                    self.push(Line(p), k, it)
            self.yaw_note(k, it)
            self.push(Loiter(float(it.param1)), k, it)
        elif cmd == mission.MAV_CMD_NAV_LAND:
            p = self.point(k, it) if mission.latlon_given(it) else None
            if p is not None:
                ned = (self.res or Resolver(self.home, self.s.takeoff_alt_m, None)).ned(p, "at")
                if float(np.hypot(*(ned[:2] - self.prev()[:2]))) < 1e-3:
                    p = None  # land where the vehicle is
            if self.roi is not None:
                self.notes.append(f"{tag}: the ROI of item {self.roi[2]} is ignored on landing")
            self.yaw_note(k, it)
            self.push(Land(p), k, it)
        elif cmd == mission.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            self.push(ReturnToLaunch(), k, it)
        else:
            raise ValueError(f"{tag}: command {cmd} cannot be expressed in the mission model "
                             "(takeoff, waypoint, arc, loiter turns / time, land, RTL, speed "
                             "changes and ROI on circles only)")

    def yaw_note(self, k: int, it: MissionItem) -> None:
        """Note a yaw (param4) the model ignores."""
        if not math.isnan(it.param4) and it.command != mission.MAV_CMD_NAV_ARC_WAYPOINT:
            self.notes.append(f"{self.tag(k, it)}: yaw {fmt(it.param4)} deg (param4) ignored")

