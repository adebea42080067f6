"""The ground station's mission model: fixed-wing-style schedules for a quadrocopter.

A ``Mission`` is a home position, mission-wide ``MissionSettings`` and a list of segments in
the sense of Puls & Hein (IROS 2010, section VI.C): ``Takeoff``, ``Line`` (3D, with climb and
sink limits), ``Arc``, ``Circle``, ``GeocentricCircle`` (nose / camera on the centre or on a
target), ``Loiter`` (hold), ``Land`` and ``ReturnToLaunch``.  Every segment may override the
mission's speed (``v_cr_mps``), climb / sink rate, ramp, t_alter and corner radius.

Missions read from item files (.plan, WPL; ``Mission.from_items(..., keep_items=True)``)
keep the file's items (``ItemSource``): ``to_items`` gives them back item for item while the
segments are not edited; items the segment types cannot say (DO_JUMP, camera items, unknown
commands, ...) make the mission of raw ``Items`` segments, sent as they are.

Conventions
-----------
* Local frame: NED metres relative to home (x north, y east, z down; altitude up = -z),
  converted from WGS84 with ``flightplan.geodesy`` (pymap3d tangent plane at home).
* Home = (latitude deg, longitude deg, altitude m AMSL).  Point altitudes (``alt_m``,
  ``up_m``) are metres above home, as the items' GLOBAL_RELATIVE_ALT frame.
* Speeds m/s (``v_cr_mps`` horizontal, climb / sink vertical), times s, angles deg in the
  model (compass style: 0 = north, clockwise positive), ``dir`` +1 clockwise seen from
  above, -1 counter-clockwise (the paper's convention).
* Segment indices count from 0 (as in ``segment_table`` and every error message).
* Points: ``GeoPoint(lat_deg, lon_deg, alt_m)`` (absolute) or ``Offset(north_m, east_m,
  up_m, ref)`` with ``ref`` "home" or "previous" (the previous segment's nominal end point:
  the waypoint itself, not a fly-through corner's tangent point).  The "previous" point of
  segment 0 is home on the ground if segment 0 is a ``Takeoff``, else home at
  ``takeoff_alt_m`` (the vehicle inserts a takeoff when a mission starts on the ground).

The vehicle flies what ``to_items`` produces (``flightplan.mission`` semantics), and
``trajectory`` is exactly that flight's nominal desired state S_d (``legs_preview``), so the
ground station's offboard stream and the vehicle's own mission agree.  What standard items
cannot say (per-segment ramp and t_alter) is listed by ``dropped_for_items``; the
mission-wide ramp, t_alter, speeds and takeoff altitude travel as vehicle parameters
(``vehicle_params``).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan import fence as fp_fence
from flightplan import mission as vm
from flightplan import trajectory as tj
from flightplan.geodesy import geodetic_to_ned, ned_to_geodetic
from flightplan.mission import MissionItem, NavigatorSettings, legs_preview
from flightplan.nav_params import NAV_PARAM_BY_NAME

__all__ = [
    "DEFAULT_HOME",
    "OVERRIDE_FIELDS",
    "SEGMENT_TYPES",
    "GeoPoint",
    "Offset",
    "Point",
    "MissionSettings",
    "Segment",
    "Takeoff",
    "Line",
    "Arc",
    "Circle",
    "GeocentricCircle",
    "Loiter",
    "Land",
    "ReturnToLaunch",
    "Items",
    "ItemSource",
    "FenceCircle",
    "FencePolygon",
    "PlannedPath",
    "Mission",
]

#: the project's default home: lat deg, lon deg, alt m AMSL.
DEFAULT_HOME: tuple[float, float, float] = (53.1467, 8.1811, 10.0)
#: per-segment override fields (None = the mission's setting).
OVERRIDE_FIELDS: tuple[str, ...] = (
    "v_cr_mps", "climb_rate_mps", "sink_rate_mps", "ramp", "t_alter_s", "corner_radius_m",
)
_NAN = float("nan")
# DO_CHANGE_SPEED speed types (param1) for the three speed fields
_SPEED_KIND = {"v_cr_mps": 1, "climb_rate_mps": 2, "sink_rate_mps": 3}
_KIND_FIELD = {0: "v_cr_mps", 1: "v_cr_mps", 2: "climb_rate_mps", 3: "sink_rate_mps"}
_CMD_NAMES = {
    v: k[len("MAV_CMD_"):] for k, v in vars(mavlink).items()
    if k.startswith("MAV_CMD_") and isinstance(v, int) and not k.endswith("ENUM_END")
}
_CMD_NAMES.update({
    v: k[len("MAV_CMD_"):] for k, v in vars(vm).items()
    if k.startswith("MAV_CMD_") and isinstance(v, int)
})


# --------------------------------------------------------------------------------------
# value checks (each raises ValueError("field: ..."))
# --------------------------------------------------------------------------------------
def _fmt(v: float) -> str:
    return f"{v:g}"


def _num(name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{name}: must be a number (got {v!r})")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{name}: must be finite (got {x})")
    return x


def _pos(name: str, v: Any) -> float:
    x = _num(name, v)
    if not x > 0.0:
        raise ValueError(f"{name}: must be > 0 (got {_fmt(x)})")
    return x


def _nonneg(name: str, v: Any) -> float:
    x = _num(name, v)
    if x < 0.0:
        raise ValueError(f"{name}: must be >= 0 (got {_fmt(x)})")
    return x


def _ramp(name: str, v: Any) -> str:
    if not isinstance(v, str) or v not in tj.RAMP_TYPES:
        raise ValueError(f"{name}: unknown ramp {v!r} (one of {', '.join(tj.RAMP_TYPES)})")
    return v


def _dir(name: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v not in (1, -1):
        raise ValueError(f"{name}: must be +1 (clockwise) or -1 (counter-clockwise) (got {v!r})")
    return int(v)


# --------------------------------------------------------------------------------------
# points
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class GeoPoint:
    """Absolute point: WGS84 ``lat_deg``, ``lon_deg`` (deg) and ``alt_m`` (m above home)."""

    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0

    def check(self) -> GeoPoint:
        """Validated copy with float fields; raises ValueError naming the field."""
        lat = _num("lat_deg", self.lat_deg)
        lon = _num("lon_deg", self.lon_deg)
        if abs(lat) > 90.0:
            raise ValueError(f"lat_deg: must be in [-90, 90] (got {_fmt(lat)})")
        if abs(lon) > 180.0:
            raise ValueError(f"lon_deg: must be in [-180, 180] (got {_fmt(lon)})")
        return GeoPoint(lat, lon, _num("alt_m", self.alt_m))


@dataclass(frozen=True)
class Offset:
    """Point given as an offset (m) north / east / up from ``ref``: "home" (home on the
    ground, so ``up_m`` is the altitude above home) or "previous" (the previous segment's end
    point)."""

    north_m: float = 0.0
    east_m: float = 0.0
    up_m: float = 0.0
    ref: str = "home"

    def check(self) -> Offset:
        """Validated copy with float fields; raises ValueError naming the field."""
        if self.ref not in ("home", "previous"):
            raise ValueError(f"from: must be 'home' or 'previous' (got {self.ref!r})")
        return Offset(_num("north_m", self.north_m), _num("east_m", self.east_m),
                      _num("up_m", self.up_m), self.ref)


Point = GeoPoint | Offset


def _check_point(name: str, p: Any, allow_previous: bool = True) -> Point:
    if not isinstance(p, (GeoPoint, Offset)):
        raise ValueError(f"{name}: must be a GeoPoint or an Offset (got {p!r})")
    try:
        q = p.check()
    except ValueError as e:
        raise ValueError(f"{name}: {e}") from None
    if isinstance(q, Offset) and q.ref == "previous" and not allow_previous:
        raise ValueError(f"{name}: from: only 'home' is allowed here (got 'previous')")
    return q


# --------------------------------------------------------------------------------------
# settings
# --------------------------------------------------------------------------------------
# setting -> vehicle parameter whose range it must respect
_SETTING_PARAM = {
    "v_cr_mps": "MPC_XY_CRUISE",
    "climb_rate_mps": "MPC_Z_V_AUTO_UP",
    "sink_rate_mps": "MPC_Z_V_AUTO_DN",
    "t_alter_s": "TRJ_T_ALTER",
    "takeoff_alt_m": "MIS_TAKEOFF_ALT",
    "land_speed_mps": "MPC_LAND_SPEED",
}


@dataclass
class MissionSettings:
    """Mission-wide values: ``v_cr_mps`` horizontal cruise speed, ``climb_rate_mps`` /
    ``sink_rate_mps`` vertical rate limits, ``land_speed_mps`` land descent rate (all m/s),
    ``ramp`` (one of ``trajectory.RAMP_TYPES``), ``t_alter_s`` ramp time (s),
    ``corner_radius_m`` radius (m) on which line-line corners are flown through (0 = stop at
    corners), ``takeoff_alt_m`` (m above home)."""

    v_cr_mps: float = 5.0
    climb_rate_mps: float = 2.0
    sink_rate_mps: float = 1.5
    ramp: str = "cos"
    t_alter_s: float = 3.0
    corner_radius_m: float = 0.0
    takeoff_alt_m: float = 10.0
    land_speed_mps: float = 0.7

    def check(self) -> MissionSettings:
        """Validated copy; raises ValueError naming the field (values that become vehicle
        parameters must lie in the parameter's range)."""
        vals: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "ramp":
                vals[f.name] = _ramp("ramp", v)
                continue
            x = _nonneg(f.name, v)
            pname = _SETTING_PARAM.get(f.name)
            if pname is not None:
                d = NAV_PARAM_BY_NAME[pname]
                lo = max(float(d.min), 1e-9) if f.name != "t_alter_s" else float(d.min)
                if not lo <= x <= float(d.max):
                    raise ValueError(
                        f"{f.name}: must be in [{_fmt(d.min)}, {_fmt(d.max)}] {d.unit} "
                        f"(vehicle param {pname}) (got {_fmt(x)})")
            vals[f.name] = x
        return MissionSettings(**vals)


# --------------------------------------------------------------------------------------
# segments
# --------------------------------------------------------------------------------------
@dataclass(kw_only=True)
class Segment:
    """Base of all segments: the optional per-segment overrides (None = mission setting).

    ``v_cr_mps``, ``climb_rate_mps``, ``sink_rate_mps`` (m/s) travel to the vehicle as
    DO_CHANGE_SPEED items; ``ramp`` and ``t_alter_s`` (s) cannot be expressed by standard
    items (``Mission.dropped_for_items``); ``corner_radius_m`` (m, lines only) is the radius
    on which the corner at the end of this line is flown through when a line follows."""

    TYPE: ClassVar[str] = ""

    v_cr_mps: float | None = None
    climb_rate_mps: float | None = None
    sink_rate_mps: float | None = None
    ramp: str | None = None
    t_alter_s: float | None = None
    corner_radius_m: float | None = None

    def _check_overrides(self) -> None:
        for name in ("v_cr_mps", "climb_rate_mps", "sink_rate_mps"):
            v = getattr(self, name)
            if v is not None:
                setattr(self, name, _pos(name, v))
        if self.ramp is not None:
            _ramp("ramp", self.ramp)
        if self.t_alter_s is not None:
            self.t_alter_s = _nonneg("t_alter_s", self.t_alter_s)
        if self.corner_radius_m is not None:
            if not isinstance(self, Line):
                raise ValueError("corner_radius_m: only lines have corners")
            self.corner_radius_m = _nonneg("corner_radius_m", self.corner_radius_m)

    def check(self) -> None:
        """Validate (and normalise to floats) in place; raises ValueError naming the field."""
        self._check_overrides()

    def overrides(self) -> dict[str, Any]:
        """The overrides that are set."""
        return {k: getattr(self, k) for k in OVERRIDE_FIELDS if getattr(self, k) is not None}


@dataclass
class Takeoff(Segment):
    """Vertical climb at the climb rate to ``alt_m`` (m above home; None = the mission's
    ``takeoff_alt_m``).  Complete at once if already at or above it."""

    TYPE: ClassVar[str] = "takeoff"
    alt_m: float | None = None

    def check(self) -> None:
        super().check()
        if self.alt_m is not None:
            self.alt_m = _pos("alt_m", self.alt_m)


@dataclass
class Line(Segment):
    """Straight 3D line from the previous end point to ``to`` (horizontal speed <= v_cr,
    vertical <= climb / sink rate), stopping there unless the next segment is a line and a
    corner radius applies (then the corner is flown through on an arc)."""

    TYPE: ClassVar[str] = "line"
    to: Point

    def check(self) -> None:
        super().check()
        self.to = _check_point("to", self.to)


@dataclass
class Arc(Segment):
    """Arc from the previous end point sweeping ``angle_deg`` (0 < angle < 360) in direction
    ``dir`` (+1 clockwise), given by its ``exit`` point (the radius follows from the chord)
    or by its ``centre`` (the exit follows; its altitude is the centre point's altitude, a
    helix if that differs from the start).  Exactly one of ``exit`` / ``centre``."""

    TYPE: ClassVar[str] = "arc"
    angle_deg: float
    exit: Point | None = None
    centre: Point | None = None
    dir: int = 1

    def check(self) -> None:
        super().check()
        a = _num("angle_deg", self.angle_deg)
        if not 0.0 < a < 360.0:
            raise ValueError(f"angle_deg: must be in (0, 360) (got {_fmt(a)}); "
                             "the direction is given by dir")
        self.angle_deg = a
        self.dir = _dir("dir", self.dir)
        if (self.exit is None) == (self.centre is None):
            raise ValueError("exit / centre: give exactly one of them")
        if self.exit is not None:
            self.exit = _check_point("exit", self.exit)
        else:
            self.centre = _check_point("centre", self.centre)


@dataclass
class Circle(Segment):
    """``turns`` turns of radius ``radius_m`` (m) around ``centre`` (its altitude is the
    circle's), direction ``dir`` (+1 clockwise).  As the vehicle flies NAV_LOITER_TURNS:
    first a line to the nearest point on the circle, then the turns; yaw kept."""

    TYPE: ClassVar[str] = "circle"
    centre: Point
    radius_m: float
    turns: float = 1.0
    dir: int = 1

    def check(self) -> None:
        super().check()
        self.centre = _check_point("centre", self.centre)
        self.radius_m = _pos("radius_m", self.radius_m)
        self.turns = _pos("turns", self.turns)
        self.dir = _dir("dir", self.dir)


@dataclass
class GeocentricCircle(Segment):
    """The paper's geocentric circle (Figs. 11, 14): a ``Circle`` with the nose (camera) on
    the centre, or on ``target`` if given (also during the line to the circle)."""

    TYPE: ClassVar[str] = "geocentric_circle"
    centre: Point
    radius_m: float
    turns: float = 1.0
    dir: int = 1
    target: Point | None = None

    def check(self) -> None:
        super().check()
        self.centre = _check_point("centre", self.centre)
        self.radius_m = _pos("radius_m", self.radius_m)
        self.turns = _pos("turns", self.turns)
        self.dir = _dir("dir", self.dir)
        if self.target is not None:
            self.target = _check_point("target", self.target)


@dataclass
class Loiter(Segment):
    """Hold at the previous end point for ``time_s`` (s)."""

    TYPE: ClassVar[str] = "loiter"
    time_s: float

    def check(self) -> None:
        super().check()
        self.time_s = _nonneg("time_s", self.time_s)


@dataclass
class Land(Segment):
    """Land: a line at the current altitude to ``at`` (None = land where the vehicle is;
    the altitude of ``at`` is ignored), then the vertical descent at ``land_speed_mps``."""

    TYPE: ClassVar[str] = "land"
    at: Point | None = None

    def check(self) -> None:
        super().check()
        if self.at is not None:
            self.at = _check_point("at", self.at)


@dataclass
class ReturnToLaunch(Segment):
    """Climb to the vehicle's RTL_RETURN_ALT if lower, fly home, land."""

    TYPE: ClassVar[str] = "rtl"


@dataclass
class Items(Segment):
    """Mission items the model does not interpret (imported from a .plan / WPL file whose
    items the other segment types cannot say: DO_JUMP, camera items, unknown commands, ...):
    sent to the vehicle as they are and flown as the vehicle flies them.  ``items`` keep
    their ``seq`` from the file (DO_JUMP targets refer to it); ``label`` names the NAV
    command the group ends with."""

    TYPE: ClassVar[str] = "items"
    items: list[MissionItem] = field(default_factory=list)
    label: str = ""

    def check(self) -> None:
        super().check()
        if self.overrides():
            raise ValueError("raw items take no overrides (their own DO items set speeds)")
        if not self.items or not all(isinstance(it, MissionItem) for it in self.items):
            raise ValueError("items: must be a non-empty list of MissionItem")


SEGMENT_TYPES: dict[str, type[Segment]] = {
    c.TYPE: c
    for c in (Takeoff, Line, Arc, Circle, GeocentricCircle, Loiter, Land, ReturnToLaunch,
              Items)
}


def _starts_on_takeoff(seg: Segment | None) -> bool:
    """True if the segment begins with a take-off (a ``Takeoff``, or raw items whose first
    NAV item is NAV_TAKEOFF): then the vehicle inserts no automatic take-off."""
    if isinstance(seg, Takeoff):
        return True
    if isinstance(seg, Items):
        for it in seg.items:
            if _is_nav(it.command):
                return it.command == vm.MAV_CMD_NAV_TAKEOFF
    return False


def _is_nav(cmd: int) -> bool:
    """NAV commands: the vehicle's, and MAVLink's NAV range (16..95, MAV_CMD_NAV_LAST)."""
    return cmd in vm.NAV_COMMANDS or 16 <= cmd <= 95


def items_same(a: Sequence[MissionItem], b: Sequence[MissionItem]) -> bool:
    """Same items in the same order: command, frame, params (NaN equal to NaN), positions
    and autocontinue (seq ignored)."""
    if len(a) != len(b):
        return False
    return all(_item_key(x) == _item_key(y) for x, y in zip(a, b, strict=True))


def _item_key(it: MissionItem) -> tuple:
    vals = (it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m)
    return (int(it.command), int(it.frame), bool(it.autocontinue),
            tuple("nan" if math.isnan(float(v)) else float(v) for v in vals))


def _copy_item(it: MissionItem, seq: int) -> MissionItem:
    return MissionItem(seq, int(it.command), int(it.frame), float(it.param1), float(it.param2),
                       float(it.param3), float(it.param4), float(it.lat_deg),
                       float(it.lon_deg), float(it.alt_m), bool(it.autocontinue))


def describe_item(it: MissionItem) -> str:
    """``COMMAND p1 p2 p3 p4 lat lon alt`` for messages."""
    vals = (it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m)
    return f"{_cmd_name(it.command)} [{', '.join(_fmt(float(v)) for v in vals)}]"


@dataclass
class ItemSource:
    """The mission items a .plan / WPL file held (MAVLink seq from 0), kept so that an
    unedited mission is written, converted and uploaded item for item.

    ``model_items``: what the segment model made of them when loaded (a mission whose
    ``to_items`` of the model still gives these is unedited); ``owner``: model segment index
    of each item; ``complex``: QGroundControl complex items as they came (``first`` item
    index, ``count`` items, ``raw`` JSON object, ``kind`` complexItemType); ``fmt`` the
    file format the items came from."""

    items: list[MissionItem]
    model_items: list[MissionItem]
    owner: list[int]
    complex: list[dict[str, Any]] = field(default_factory=list)
    fmt: str = ""


# --------------------------------------------------------------------------------------
# fence and rally
# --------------------------------------------------------------------------------------
@dataclass
class FenceCircle:
    """Circular geofence around ``centre`` (altitude ignored) of ``radius_m`` (m);
    ``inclusion`` True: stay inside, False: stay outside."""

    centre: Point
    radius_m: float
    inclusion: bool = True


@dataclass
class FencePolygon:
    """Polygon geofence (>= 3 ``vertices``, altitudes ignored); ``inclusion`` as above."""

    vertices: list[Point]
    inclusion: bool = True


# --------------------------------------------------------------------------------------
# geometry resolution
# --------------------------------------------------------------------------------------
@dataclass
class _Geo:
    """Resolved geometry of one segment (NED m relative to home)."""

    start: np.ndarray
    end: np.ndarray
    centre: np.ndarray | None = None   # arc / circle centre (down = circle altitude)
    entry: np.ndarray | None = None    # circle entry point
    target: np.ndarray | None = None   # geocentric target (NED), the centre if none given
    chord_ok: bool = True


class _Resolver:
    """Steps through segments and resolves their points, as the vehicle will fly them."""

    def __init__(self, home: tuple[float, float, float], settings: MissionSettings,
                 first: Segment | None) -> None:
        self.home = home
        self.settings = settings
        self.prev = np.zeros(3)
        if first is not None and not _starts_on_takeoff(first):
            self.prev[2] = -settings.takeoff_alt_m

    def ned(self, p: Point, name: str) -> np.ndarray:
        if isinstance(p, GeoPoint):
            lat0, lon0, alt0 = self.home
            return np.array(geodetic_to_ned(p.lat_deg, p.lon_deg, alt0 + p.alt_m,
                                            lat0, lon0, alt0))
        base = self.prev if p.ref == "previous" else np.zeros(3)
        return base + np.array([p.north_m, p.east_m, -p.up_m])

    def item_end(self, it: MissionItem, pos: np.ndarray) -> np.ndarray:
        """Where a raw item leaves the vehicle (NED m) when it starts at ``pos``: the
        position of NAV items that carry one, the take-off altitude, the ground for land,
        home for RTL; ``pos`` for everything else."""
        cmd = it.command
        if cmd == vm.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            return np.zeros(3)
        if not _is_nav(cmd):
            return pos
        alt = item_alt_above_home(it, self.home)
        out = pos.copy()
        if it.frame == vm.MAV_FRAME_LOCAL_NED:
            if not any(math.isnan(x) for x in (it.lat_deg, it.lon_deg)):
                out[:2] = (it.lat_deg, it.lon_deg)
        elif it.frame in _GLOBAL_FRAMES and vm._latlon_given(it):
            lat0, lon0, alt0 = self.home
            n, e, _ = geodetic_to_ned(it.lat_deg, it.lon_deg, alt0, lat0, lon0, alt0)
            out[:2] = (n, e)
        if cmd == vm.MAV_CMD_NAV_LAND:
            out[2] = 0.0
        elif cmd == vm.MAV_CMD_NAV_TAKEOFF:
            a = self.settings.takeoff_alt_m if (alt is None or alt == 0.0) else alt
            out[2] = min(pos[2], -a)
        elif alt is not None:
            out[2] = -alt
        return out

    def _above_home(self, name: str, v: np.ndarray) -> None:
        if -v[2] < -1e-6:
            raise ValueError(f"{name}: altitude {_fmt(-v[2])} m is below home")

    def step(self, seg: Segment) -> _Geo:
        prev = self.prev.copy()
        g: _Geo
        if isinstance(seg, Takeoff):
            alt = self.settings.takeoff_alt_m if seg.alt_m is None else seg.alt_m
            end = prev.copy()
            end[2] = min(prev[2], -alt)
            g = _Geo(prev, end)
        elif isinstance(seg, Line):
            end = self.ned(seg.to, "to")
            self._above_home("to", end)
            g = _Geo(prev, end)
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
                b = tj.bearing_rad(centre[:2], prev[:2]) + seg.dir * ang
                end = np.array([centre[0] + r * math.cos(b), centre[1] + r * math.sin(b),
                                centre[2]])
            g = _Geo(prev, end, centre=centre)
        elif isinstance(seg, (Circle, GeocentricCircle)):
            centre = self.ned(seg.centre, "centre")
            self._above_home("centre", centre)
            r = seg.radius_m
            rel = prev[:2] - centre[:2]
            b = tj.bearing_rad(centre[:2], prev[:2]) if float(np.hypot(*rel)) > 1e-9 else 0.0
            entry = np.array([centre[0] + r * math.cos(b), centre[1] + r * math.sin(b),
                              centre[2]])
            be = b + seg.dir * 2.0 * math.pi * seg.turns
            end = np.array([centre[0] + r * math.cos(be), centre[1] + r * math.sin(be),
                            centre[2]])
            target = None
            if isinstance(seg, GeocentricCircle):
                target = centre.copy() if seg.target is None else self.ned(seg.target, "target")
            g = _Geo(prev, end, centre=centre, entry=entry, target=target)
        elif isinstance(seg, Loiter):
            g = _Geo(prev, prev.copy())
        elif isinstance(seg, Land):
            end = prev.copy()
            if seg.at is not None:
                end[:2] = self.ned(seg.at, "at")[:2]
            end[2] = 0.0
            g = _Geo(prev, end)
        elif isinstance(seg, ReturnToLaunch):
            g = _Geo(prev, np.zeros(3))
        elif isinstance(seg, Items):
            end = prev.copy()
            for it in seg.items:
                end = self.item_end(it, end)
            g = _Geo(prev, end)
        else:  # pragma: no cover - checked before
            raise ValueError(f"unknown segment {seg!r}")
        self.prev = g.end.copy()
        return g


_GLOBAL_FRAMES = (vm.MAV_FRAME_GLOBAL, vm.MAV_FRAME_GLOBAL_INT, vm.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                  vm.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)


def item_alt_above_home(it: MissionItem, home: Sequence[float]) -> float | None:
    """An item's altitude in metres above home (``home`` = lat, lon, alt m AMSL), None if
    its frame has no altitude or it is NaN."""
    if math.isnan(float(it.alt_m)):
        return None
    if it.frame in (vm.MAV_FRAME_GLOBAL, vm.MAV_FRAME_GLOBAL_INT):
        return float(it.alt_m) - float(home[2])
    if it.frame in (vm.MAV_FRAME_GLOBAL_RELATIVE_ALT, vm.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
        return float(it.alt_m)
    if it.frame == vm.MAV_FRAME_LOCAL_NED:
        return -float(it.alt_m)
    return None


def item_has_position(it: MissionItem) -> bool:
    """True for items whose lat/lon (or LOCAL_NED x/y) name a place: NAV items and ROI
    locations with a position given."""
    roi = it.command in (vm.MAV_CMD_DO_SET_ROI_LOCATION, vm.MAV_CMD_DO_SET_ROI) and \
        vm._roi_kind(it) == "location"
    if not (_is_nav(it.command) or roi):
        return False
    if it.frame == vm.MAV_FRAME_LOCAL_NED:
        return not any(math.isnan(x) for x in (it.lat_deg, it.lon_deg))
    return it.frame in _GLOBAL_FRAMES and vm._latlon_given(it)


def previewable_items(items: Sequence[MissionItem]) -> tuple[list[MissionItem], list[str]]:
    """``items`` with the commands the vehicle's navigator does not know replaced for the
    trajectory preview only (same seq): a NAV command with a position becomes a
    NAV_WAYPOINT there, anything else a DO_CHANGE_SPEED that changes nothing (camera
    triggers, gimbal, CONDITION_GATE, ...).  Returns the items and what was replaced."""
    out: list[MissionItem] = []
    notes: list[str] = []
    for it in items:
        if it.command in vm.SUPPORTED_COMMANDS:
            out.append(it)
            continue
        if _is_nav(it.command) and item_has_position(it):
            out.append(MissionItem(it.seq, vm.MAV_CMD_NAV_WAYPOINT, it.frame, 0.0, 0.0, 0.0,
                                   _NAN, it.lat_deg, it.lon_deg, it.alt_m, it.autocontinue))
            notes.append(f"item {it.seq} ({_cmd_name(it.command)}): previewed as a waypoint")
        else:
            out.append(MissionItem(it.seq, vm.MAV_CMD_DO_CHANGE_SPEED, vm.MAV_FRAME_MISSION,
                                   1.0, -1.0, -1.0, 0.0, 0.0, 0.0, 0.0, it.autocontinue))
            notes.append(f"item {it.seq} ({_cmd_name(it.command)}): no motion in the preview")
    return out, notes


# --------------------------------------------------------------------------------------
# planned path
# --------------------------------------------------------------------------------------
@dataclass
class PlannedPath:
    """The mission's nominal S_d sampled at a fixed rate (NED m, m/s, m/s^2, compass rad).

    ``segment``: model segment index of each sample (-1: the automatic takeoff the vehicle
    inserts, attributed to no segment); ``item_seq``: mission item seq; ``target_ne``
    (N, 2): where the nose should point (north, east m) on geocentric segments, NaN
    elsewhere; ``segment_types``: the model's segment type names by index;
    ``item_to_segment``: mission item seq -> model segment index.  (Same fields and
    ``n_segments`` / ``segment_target`` as ``gcs.analysis.metrics.PlannedPath``.)"""

    t_s: np.ndarray
    pos_ned: np.ndarray
    vel_ned: np.ndarray
    acc_ned: np.ndarray
    yaw_rad: np.ndarray
    yaw_rate_radps: np.ndarray
    segment: np.ndarray
    item_seq: np.ndarray
    target_ne: np.ndarray
    segment_types: list[str] = field(default_factory=list)
    item_to_segment: dict[int, int] = field(default_factory=dict)

    @property
    def n_segments(self) -> int:
        """Number of model segments."""
        return len(self.segment_types)

    def segment_target(self, k: int) -> np.ndarray | None:
        """(north, east) m of segment ``k``'s nose target, or None if it is not geocentric."""
        rows = self.target_ne[self.segment == k]
        ok = rows[np.all(np.isfinite(rows), axis=1)]
        return ok[0].copy() if ok.size else None


# --------------------------------------------------------------------------------------
# the mission
# --------------------------------------------------------------------------------------
def _cmd_name(cmd: int) -> str:
    return _CMD_NAMES.get(cmd, f"command {cmd}")


@dataclass
class Mission:
    """A mission: ``name``, ``home`` (lat deg, lon deg, alt m AMSL), ``settings``,
    ``segments``, ``fence`` (``FenceCircle`` / ``FencePolygon``), ``rally`` points.

    Validated on construction (``validate``): ValueError whose message names the segment
    index and type and the field, e.g. "segment 3 (circle): radius_m: must be > 0 (got 0)".
    ``notes`` (not compared) holds what ``from_items`` had to ignore."""

    name: str
    home: tuple[float, float, float] = DEFAULT_HOME
    settings: MissionSettings = field(default_factory=MissionSettings)
    segments: list[Segment] = field(default_factory=list)
    fence: list[FenceCircle | FencePolygon] = field(default_factory=list)
    rally: list[Point] = field(default_factory=list)
    notes: list[str] = field(default_factory=list, compare=False, repr=False)
    #: the items of the .plan / WPL file this mission was read from (None: made here)
    source: ItemSource | None = field(default=None, compare=False, repr=False)
    #: the vehicle's home (lat, lon, alt AMSL) when it differs from ``home`` and the items
    #: keep their absolute positions: the trajectory is planned from it (NED at its home)
    flight_home: tuple[float, float, float] | None = field(default=None, compare=False,
                                                          repr=False)

    def __post_init__(self) -> None:
        self.validate()

    # ------------------------------------------------------------------ validation
    def validate(self) -> None:
        """Check everything (normalising numbers to float in place); raises ValueError."""
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"name: must be a non-empty string (got {self.name!r})")
        try:
            h = tuple(self.home)
        except TypeError:
            raise ValueError(f"home: must be (lat, lon, alt) (got {self.home!r})") from None
        if len(h) != 3:
            raise ValueError(f"home: must be (lat, lon, alt) (got {self.home!r})")
        try:
            g = GeoPoint(*h).check()
        except ValueError as e:
            msg = str(e)
            for a, b in (("lat_deg", "lat"), ("lon_deg", "lon"), ("alt_m", "alt")):
                msg = msg.replace(a, b)
            raise ValueError(f"home: {msg}") from None
        self.home = (g.lat_deg, g.lon_deg, g.alt_m)
        if not isinstance(self.settings, MissionSettings):
            raise ValueError(f"settings: must be a MissionSettings (got {self.settings!r})")
        try:
            self.settings = self.settings.check()
        except ValueError as e:
            raise ValueError(f"settings: {e}") from None
        self.segments = list(self.segments)
        for i, seg in enumerate(self.segments):
            if not isinstance(seg, Segment) or type(seg) not in SEGMENT_TYPES.values():
                raise ValueError(f"segment {i}: not a segment (got {seg!r})")
            try:
                seg.check()
            except ValueError as e:
                raise ValueError(f"segment {i} ({seg.TYPE}): {e}") from None
            if i > 0 and isinstance(self.segments[i - 1], (Land, ReturnToLaunch)):
                raise ValueError(
                    f"segment {i} ({seg.TYPE}): follows segment {i - 1} "
                    f"({self.segments[i - 1].TYPE}), after which the vehicle is on the ground"
                )
        self._geometry()
        # circles first, then polygons (the order every file format stores them in)
        self.fence = [f for f in self.fence if isinstance(f, FenceCircle)] + [
            f for f in self.fence if not isinstance(f, FenceCircle)]
        for i, f in enumerate(self.fence):
            where = f"fence {i}"
            try:
                if isinstance(f, FenceCircle):
                    f.centre = _check_point("centre", f.centre, allow_previous=False)
                    f.radius_m = _pos("radius_m", f.radius_m)
                elif isinstance(f, FencePolygon):
                    where = f"fence {i} (polygon)"
                    f.vertices = [_check_point(f"vertices[{k}]", p, allow_previous=False)
                                  for k, p in enumerate(f.vertices)]
                    if len(f.vertices) < 3:
                        raise ValueError(
                            f"vertices: needs at least 3 (got {len(f.vertices)})")
                else:
                    raise ValueError(f"not a FenceCircle / FencePolygon (got {f!r})")
                if not isinstance(f.inclusion, bool):
                    raise ValueError(f"inclusion: must be true or false (got {f.inclusion!r})")
            except ValueError as e:
                if isinstance(f, FenceCircle):
                    where = f"fence {i} (circle)"
                raise ValueError(f"{where}: {e}") from None
        self.rally = [_check_point(f"rally {k}", p, allow_previous=False)
                      for k, p in enumerate(self.rally)]

    def _geometry(self) -> list[_Geo]:
        res = _Resolver(self.home, self.settings, self.segments[0] if self.segments else None)
        out = []
        for i, seg in enumerate(self.segments):
            try:
                out.append(res.step(seg))
            except ValueError as e:
                raise ValueError(f"segment {i} ({seg.TYPE}): {e}") from None
        return out

    def effective(self, i: int) -> MissionSettings:
        """Settings in force on segment ``i``: the mission's with the segment's overrides."""
        s = self.settings
        vals = {f.name: getattr(s, f.name) for f in fields(s)}
        vals.update(self.segments[i].overrides())
        return MissionSettings(**vals)

    def geometry(self) -> list[dict[str, Any]]:
        """Resolved geometry per segment (NED m): start, end and, for arcs / circles, centre,
        entry (circle entry point) and target (geocentric nose target)."""
        return [
            {k: (None if v is None else np.asarray(v).copy())
             for k, v in (("start", g.start), ("end", g.end), ("centre", g.centre),
                          ("entry", g.entry), ("target", g.target))}
            for g in self._geometry()
        ]

    # ------------------------------------------------------------------ items
    def _item_pos(self, ned: np.ndarray, src: Point | None = None) -> tuple[float, float, float]:
        """Item lat, lon (deg), alt (m above home) of a point: exact for a GeoPoint."""
        if isinstance(src, GeoPoint):
            return src.lat_deg, src.lon_deg, src.alt_m
        lat0, lon0, alt0 = self.home
        if ned[0] == 0.0 and ned[1] == 0.0:  # above home: home's own numbers (no round-off)
            return lat0, lon0, -float(ned[2])
        lat, lon, alt = ned_to_geodetic(float(ned[0]), float(ned[1]), float(ned[2]),
                                        lat0, lon0, alt0)
        # 1e-10 deg (~0.01 mm) and 1e-6 m: readable files, far below any tolerance
        return round(lat, 10), round(lon, 10), round(alt - alt0, 6)

    def point_position(self, p: Point) -> tuple[float, float, float]:
        """lat, lon (deg) and alt (m above home) of a point given from home (fence, rally)."""
        q = _check_point("point", p, allow_previous=False)
        return self._item_pos(_Resolver(self.home, self.settings, None).ned(q, "point"), q)

    def fence_items(self) -> list[MissionItem]:
        """The geofence as MAVLink fence items (mission_type FENCE, ``flightplan.fence``)."""
        shapes: list[fp_fence.GeoCircle | fp_fence.GeoPolygon] = []
        for f in self.fence:
            if isinstance(f, FenceCircle):
                lat, lon, _ = self.point_position(f.centre)
                shapes.append(fp_fence.GeoCircle(lat, lon, float(f.radius_m), f.inclusion))
            else:
                verts = tuple(self.point_position(v)[:2] for v in f.vertices)
                shapes.append(fp_fence.GeoPolygon(verts, f.inclusion))
        return fp_fence.fence_to_items(shapes)

    def rally_items(self) -> list[MissionItem]:
        """Rally points as MAVLink RALLY_POINT items (frame GLOBAL_RELATIVE_ALT)."""
        return fp_fence.rally_to_items([self.point_position(p) for p in self.rally])

    @staticmethod
    def fence_from_items(items: Sequence[MissionItem]) -> list[FenceCircle | FencePolygon]:
        """The inverse of ``fence_items``."""
        out: list[FenceCircle | FencePolygon] = []
        for f in fp_fence.fence_from_items(items):
            if isinstance(f, fp_fence.GeoCircle):
                out.append(FenceCircle(GeoPoint(f.lat_deg, f.lon_deg, 0.0), f.radius_m,
                                       f.inclusion))
            else:
                out.append(FencePolygon([GeoPoint(lat, lon, 0.0) for lat, lon in f.vertices],
                                        f.inclusion))
        return out

    @staticmethod
    def rally_from_items(items: Sequence[MissionItem]) -> list[GeoPoint]:
        """The inverse of ``rally_items`` (altitudes above home)."""
        return [GeoPoint(*p) for p in fp_fence.rally_from_items(items)]

    def _build(self) -> tuple[list[MissionItem], list[int], list[str]]:
        self.validate()
        geo = self._geometry()
        items: list[MissionItem] = []
        owner: list[int] = []
        dropped: list[str] = []
        s = self.settings
        cur = {k: getattr(s, k) for k in _SPEED_KIND}

        def add(i: int, cmd: int, frame: int, p1: float = 0.0, p2: float = 0.0,
                p3: float = 0.0, p4: float = 0.0, pos: tuple[float, float, float] = (0, 0, 0)
                ) -> None:
            items.append(MissionItem(len(items), cmd, frame, float(p1), float(p2), float(p3),
                                     float(p4), float(pos[0]), float(pos[1]), float(pos[2])))
            owner.append(i)

        def speeds_to(i: int, target: dict[str, float]) -> None:
            for k, kind in _SPEED_KIND.items():
                if target[k] != cur[k]:
                    add(i, vm.MAV_CMD_DO_CHANGE_SPEED, vm.MAV_FRAME_MISSION, kind, target[k], -1)
                    cur[k] = target[k]

        rel = vm.MAV_FRAME_GLOBAL_RELATIVE_ALT
        n = len(self.segments)
        raw_seq: dict[int, int] = {}       # file seq of raw items -> seq here
        jumps: list[MissionItem] = []
        for i, (seg, g) in enumerate(zip(self.segments, geo, strict=True)):
            eff = self.effective(i)
            speeds_to(i, {k: getattr(eff, k) for k in _SPEED_KIND})
            tag = f"segment {i} ({seg.TYPE})"
            if seg.ramp is not None and seg.ramp != s.ramp:
                dropped.append(f"{tag}: ramp {seg.ramp!r} cannot be sent in mission items; "
                               f"the vehicle flies the mission's ramp {s.ramp!r} (TRJ_RAMP)")
            if seg.t_alter_s is not None and seg.t_alter_s != s.t_alter_s:
                dropped.append(f"{tag}: t_alter_s {_fmt(seg.t_alter_s)} s cannot be sent in "
                               f"mission items; the vehicle uses {_fmt(s.t_alter_s)} s "
                               "(TRJ_T_ALTER)")
            if isinstance(seg, Takeoff):
                lat, lon, _ = self._item_pos(g.start)
                add(i, vm.MAV_CMD_NAV_TAKEOFF, rel, 0, 0, 0, _NAN, (lat, lon, -g.end[2]))
            elif isinstance(seg, Line):
                nxt = self.segments[i + 1] if i + 1 < n else None
                r = eff.corner_radius_m if isinstance(nxt, Line) else 0.0
                if seg.corner_radius_m and not isinstance(nxt, Line):
                    dropped.append(f"{tag}: corner_radius_m {_fmt(seg.corner_radius_m)} m "
                                   "unused: the next segment is not a line")
                add(i, vm.MAV_CMD_NAV_WAYPOINT, rel, 0, 0, r, _NAN, self._item_pos(g.end, seg.to))
            elif isinstance(seg, Arc):
                add(i, vm.MAV_CMD_NAV_ARC_WAYPOINT, rel, seg.dir * seg.angle_deg, 0, 0, 0,
                    self._item_pos(g.end, seg.exit))
            elif isinstance(seg, (Circle, GeocentricCircle)):
                assert g.centre is not None
                if isinstance(seg, GeocentricCircle):
                    if seg.target is None:
                        lat, lon, _ = self._item_pos(g.centre, seg.centre)
                        roi = (lat, lon, 0.0)
                    else:
                        assert g.target is not None
                        roi = self._item_pos(g.target, seg.target)
                    add(i, vm.MAV_CMD_DO_SET_ROI_LOCATION, rel, pos=roi)
                add(i, vm.MAV_CMD_NAV_LOITER_TURNS, rel, seg.turns, 0, seg.dir * seg.radius_m,
                    _NAN, self._item_pos(g.centre, seg.centre))
                if isinstance(seg, GeocentricCircle):
                    add(i, vm.MAV_CMD_DO_SET_ROI_NONE, vm.MAV_FRAME_MISSION)
            elif isinstance(seg, Loiter):
                add(i, vm.MAV_CMD_NAV_LOITER_TIME, rel, seg.time_s, 0, 0, _NAN,
                    self._item_pos(g.end))
            elif isinstance(seg, Land):
                lat, lon, _ = self._item_pos(g.end, seg.at)
                add(i, vm.MAV_CMD_NAV_LAND, rel, 0, 0, 0, _NAN, (lat, lon, 0.0))
            elif isinstance(seg, ReturnToLaunch):
                add(i, vm.MAV_CMD_NAV_RETURN_TO_LAUNCH, vm.MAV_FRAME_MISSION)
            elif isinstance(seg, Items):
                for it in seg.items:
                    raw_seq[it.seq] = len(items)
                    items.append(_copy_item(it, len(items)))
                    owner.append(i)
                    if it.command == vm.MAV_CMD_DO_JUMP:
                        jumps.append(items[-1])
        for it in jumps:                   # DO_JUMP targets follow their items
            if it.param1 in raw_seq:
                it.param1 = float(raw_seq[int(it.param1)])
        if n and not isinstance(self.segments[-1], (Land, ReturnToLaunch, Items)):
            speeds_to(n - 1, {k: getattr(s, k) for k in _SPEED_KIND})
        return items, owner, dropped

    def to_items(self) -> list[MissionItem]:
        """The mission as MAVLink mission items (seq from 0): positions in frame
        GLOBAL_RELATIVE_ALT (3, alt m above home), DO items in frame MISSION (2); NaN yaw
        (param4) = keep the yaw.

        Takeoff -> NAV_TAKEOFF; Line -> NAV_WAYPOINT (param3 = corner radius when a line
        follows); Arc -> NAV_ARC_WAYPOINT (param1 = dir * angle deg, position = exit);
        Circle -> NAV_LOITER_TURNS (param1 turns, param3 = dir * radius); GeocentricCircle
        -> DO_SET_ROI_LOCATION (centre at ground level, or the target) + NAV_LOITER_TURNS +
        DO_SET_ROI_NONE; Loiter -> NAV_LOITER_TIME (param3 0: hold at the point); Land ->
        NAV_LAND; ReturnToLaunch -> NAV_RETURN_TO_LAUNCH.  Speed / climb / sink overrides:
        DO_CHANGE_SPEED (param1 1 / 2 / 3, param2 m/s) before the segment whenever the value
        in force changes, and back to the mission's value after the last segment that
        overrides it (consecutive segments with the same override share one item).
        ``Items`` segments give their items as they are.

        A mission read from a .plan / WPL file and not edited since gives the file's items,
        item for item (``source``)."""
        built = self._build()[0]
        src = self.source
        if src is not None and items_same(built, src.model_items):
            return [_copy_item(it, k) for k, it in enumerate(src.items)]
        return built

    @property
    def edited(self) -> bool:
        """True if the mission came from a .plan / WPL file and its segments no longer give
        that file's items (False for missions made here)."""
        src = self.source
        return src is not None and not items_same(self._build()[0], src.model_items)

    def model_items(self) -> list[MissionItem]:
        """The items of the segment model (``to_items`` without the file's own items)."""
        return self._build()[0]

    def normalisation(self) -> list[str]:
        """What writing this file-read mission through the segment model (TOML) changes in
        its items, one line per change (empty if nothing, or if not read from a file)."""
        if self.source is None:
            return []
        return diff_items(self.source.items, self._build()[0])

    def moved_to(self, home: Sequence[float]) -> Mission:
        """A copy placed at ``home`` (lat, lon, alt m AMSL): every point keeps its offset (m)
        from home (a plan defined in metres from its home), absolute points become offsets
        from home; altitudes stay metres above home.  The file's items (``source``) are not
        carried over."""
        h = (float(home[0]), float(home[1]), float(home[2]))
        old = _Resolver(self.home, self.settings, None)

        def conv(p: Point | None) -> Point | None:
            if p is None:
                return None
            if isinstance(p, GeoPoint):
                ned = old.ned(p, "p")
                return Offset(round(float(ned[0]), 6), round(float(ned[1]), 6), p.alt_m,
                              "home")
            return p

        segs = []
        for seg in self.segments:
            kw = {f.name: getattr(seg, f.name) for f in fields(seg)}
            for k in ("to", "exit", "centre", "target", "at"):
                if k in kw:
                    kw[k] = conv(kw[k])
            segs.append(type(seg)(**kw))
        fence: list[FenceCircle | FencePolygon] = []
        for f in self.fence:
            if isinstance(f, FenceCircle):
                fence.append(FenceCircle(conv(f.centre), f.radius_m, f.inclusion))
            else:
                fence.append(FencePolygon([conv(v) for v in f.vertices], f.inclusion))
        return Mission(self.name, h, MissionSettings(**{
            f.name: getattr(self.settings, f.name) for f in fields(self.settings)}),
            segs, fence, [conv(p) for p in self.rally])

    def dropped_for_items(self) -> list[str]:
        """Human-readable list of what ``to_items`` cannot express (per-segment ramp /
        t_alter, unused corner radii)."""
        return self._build()[2]

    def segment_of_item(self) -> dict[int, int]:
        """Mission item seq (of ``to_items``) -> model segment index (DO items belong to
        their segment)."""
        built, owner, _ = self._build()
        src = self.source
        if src is not None and items_same(built, src.model_items):
            return dict(enumerate(src.owner))
        return dict(enumerate(owner))

    def vehicle_params(self) -> dict[str, int | float]:
        """The mission-wide settings as vehicle parameters (PX4 names): TRJ_RAMP (int index
        into ``trajectory.RAMP_TYPES``), TRJ_T_ALTER (s), MPC_XY_CRUISE, MPC_Z_V_AUTO_UP,
        MPC_Z_V_AUTO_DN, MPC_LAND_SPEED (m/s), MIS_TAKEOFF_ALT (m above home)."""
        s = self.settings
        return {
            "TRJ_RAMP": tj.RAMP_TYPES.index(s.ramp),
            "TRJ_T_ALTER": float(s.t_alter_s),
            "MPC_XY_CRUISE": float(s.v_cr_mps),
            "MPC_Z_V_AUTO_UP": float(s.climb_rate_mps),
            "MPC_Z_V_AUTO_DN": float(s.sink_rate_mps),
            "MPC_LAND_SPEED": float(s.land_speed_mps),
            "MIS_TAKEOFF_ALT": float(s.takeoff_alt_m),
        }

    def navigator_settings(self) -> NavigatorSettings:
        """The vehicle navigator's settings this mission assumes (vehicle defaults for the
        rest: RTL altitude, acceptance radius, lateral acceleration limit)."""
        s = self.settings
        return NavigatorSettings(
            v_cr_mps=s.v_cr_mps, climb_rate_mps=s.climb_rate_mps,
            sink_rate_mps=s.sink_rate_mps, land_speed_mps=s.land_speed_mps, ramp=s.ramp,
            t_alter_s=s.t_alter_s, takeoff_alt_m=s.takeoff_alt_m,
        )

    # ------------------------------------------------------------------ trajectory
    def trajectory(self, start_pos_ned: Sequence[float] = (0.0, 0.0, 0.0),
                   on_ground: bool = True) -> tj.Trajectory:
        """The trajectory the vehicle flies (``legs_preview`` of ``to_items`` with
        ``navigator_settings``) from ``start_pos_ned`` (NED m); time 0 = mission start.
        Carries ``segment_item_seq`` (item seq of each trajectory segment, -1 for the
        inserted automatic takeoff)."""
        if not self.segments:
            raise ValueError("segments: the mission has no segments")
        items, _ = previewable_items(self.to_items())
        return legs_preview(items, self.flight_home or self.home, self.navigator_settings(),
                            start_pos_ned, on_ground=on_ground)

    def planned_path(self, rate_hz: float = 10.0,
                     start_pos_ned: Sequence[float] = (0.0, 0.0, 0.0),
                     on_ground: bool = True) -> PlannedPath:
        """``trajectory`` sampled at ``rate_hz`` (Hz) with the model segment index and, on
        geocentric segments, the nose target (north, east m) per sample."""
        traj = self.trajectory(start_pos_ned, on_ground)
        st = traj.sample_at_rate(rate_hz)
        seqs = np.asarray(traj.segment_item_seq, dtype=int)[st.segment]
        model = self.model_index_of_segments(traj, on_ground)[st.segment]
        target = np.full((len(st), 2), np.nan)
        geo = self._geometry()
        for i, g in enumerate(geo):
            if g.target is not None:
                target[model == i] = g.target[:2]
        return PlannedPath(st.t_s, st.pos_ned, st.vel_ned, st.acc_ned, st.yaw_rad,
                           st.yaw_rate_radps, model, seqs, target,
                           [seg.TYPE for seg in self.segments], self.segment_of_item())

    def trajectory_segments_by_model(
        self, traj: tj.Trajectory | None = None, on_ground: bool = True
    ) -> dict[int, list[tj.Segment]]:
        """Trajectory segments grouped by model segment index (-1: automatic takeoff);
        ``traj`` defaults to ``trajectory()`` (``on_ground`` must match how it was made)."""
        traj = self.trajectory() if traj is None else traj
        idx = self.model_index_of_segments(traj, on_ground)
        out: dict[int, list[tj.Segment]] = {}
        for seg, i in zip(traj.segments, idx, strict=True):
            out.setdefault(int(i), []).append(seg)
        return out

    def model_index_of_segments(self, traj: tj.Trajectory, on_ground: bool = True
                                ) -> np.ndarray:
        """Model segment index of each of ``traj``'s segments (-1: the automatic takeoff the
        vehicle inserts when starting on the ground without a ``Takeoff`` first; its
        trajectory segment carries the start item's seq in ``segment_item_seq``, so it is
        recognised here as the first trajectory segment)."""
        seg_of = self.segment_of_item()
        idx = np.array([seg_of.get(int(q), -1) for q in traj.segment_item_seq], dtype=int)
        if on_ground and self.segments and not _starts_on_takeoff(self.segments[0]):
            idx[0] = -1
        return idx

    def segment_table(self) -> list[dict[str, Any]]:
        """One row per segment for ``gcs plan`` (plus index -1 for an automatic takeoff):
        index, type, start_ned / end_ned (NED m, as flown), length_m (path length), duration_s,
        v_cr_mps, ramp, t_alter_s, climb_rate_mps, sink_rate_mps, notes (remarks joined by
        "; ", empty if none)."""
        traj = self.trajectory()
        groups = self.trajectory_segments_by_model(traj)
        geo = self._geometry()
        rows = []
        dropped = self.dropped_for_items()
        for i in sorted(groups):
            segs = groups[i]
            notes: list[str] = []
            if i < 0:
                typ = "takeoff (automatic)"
                eff = self.settings
                notes.append(f"inserted by the vehicle: climb to {_fmt(eff.takeoff_alt_m)} m")
            else:
                seg = self.segments[i]
                typ = seg.TYPE
                eff = self.effective(i)
                notes += [d.split(": ", 1)[1] for d in dropped
                          if d.startswith(f"segment {i} (")]
                notes += _segment_notes(seg, geo[i], segs, eff)
            rows.append({
                "index": i,
                "type": typ,
                "start_ned": tuple(float(x) for x in segs[0].start_position_ned),
                "end_ned": tuple(float(x) for x in segs[-1].end_position_ned),
                "length_m": float(sum(getattr(s, "length_m", 0.0) for s in segs)),
                "duration_s": float(sum(s.duration_s for s in segs)),
                "v_cr_mps": eff.v_cr_mps,
                "ramp": eff.ramp,
                "t_alter_s": eff.t_alter_s,
                "climb_rate_mps": eff.climb_rate_mps,
                "sink_rate_mps": eff.sink_rate_mps,
                "notes": "; ".join(notes),
            })
        return rows

    # ------------------------------------------------------------------ import
    @classmethod
    def from_items(cls, items: Sequence[MissionItem], home: Sequence[float],
                   name: str = "imported", settings: MissionSettings | None = None,
                   fence: Sequence[FenceCircle | FencePolygon] = (),
                   rally: Sequence[Point] = (), keep_items: bool = False) -> Mission:
        """The inverse of ``to_items``, as faithfully as items allow.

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
        s = (settings or MissionSettings()).check()
        h = (float(home[0]), float(home[1]), float(home[2]))
        src = [_copy_item(it, k) for k, it in enumerate(items)]
        imp = _Importer(list(src), h, s)
        try:
            segs = imp.run()
            owner = imp.owner
            notes = imp.notes
        except ValueError as e:
            if not keep_items:
                raise
            segs, owner = _raw_segments([_copy_item(it, it.seq) for it in src])
            notes = [f"{e}: the mission is kept as raw items ({len(segs)} segments, one per "
                     "NAV item), sent and written as they are"]
        m = cls(name=name, home=h, settings=s, segments=segs, fence=list(fence),
                rally=list(rally))
        m.notes = notes
        if keep_items:
            m.source = ItemSource(src, m._build()[0], owner)
        return m


def _raw_segments(items: list[MissionItem]) -> tuple[list[Segment], list[int]]:
    """``Items`` segments, one per NAV item with the DO items before it (DO items after the
    last NAV item join the last segment); the owner segment of each item."""
    groups: list[list[MissionItem]] = []
    cur: list[MissionItem] = []
    for it in items:
        cur.append(it)
        if _is_nav(it.command):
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
        navs = [it for it in g if _is_nav(it.command)]
        label = _cmd_name(navs[-1].command) if navs else "DO items"
        segs.append(Items(items=g, label=label))
        owner += [i] * len(g)
    return segs, owner


def diff_items(old: Sequence[MissionItem], new: Sequence[MissionItem]) -> list[str]:
    """Human-readable changes from ``old`` to ``new`` items (removed, added, changed
    params), naming the items by their seq in ``old`` / ``new``."""
    a = [_item_key(it) for it in old]
    b = [_item_key(it) for it in new]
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
                ch = [f"{n} {_fmt(float(u))} -> {_fmt(float(v))}" for n, u, v in
                      zip(names, a[i1 + k][3], b[j1 + k][3], strict=True) if u != v]
                if x.autocontinue != y.autocontinue:
                    ch.append(f"autocontinue {x.autocontinue} -> {y.autocontinue}")
                out.append(f"item {x.seq} ({_cmd_name(x.command)}): " + ", ".join(ch))
            continue
        for it in old[i1:i2]:
            out.append(f"item {it.seq} ({describe_item(it)}) dropped")
        for it in new[j1:j2]:
            out.append(f"new item {it.seq} ({describe_item(it)}) added")
    return out


def _segment_notes(seg: Segment, g: _Geo, segs: list[tj.Segment],
                   eff: MissionSettings) -> list[str]:
    """Human-readable remarks on how the vehicle flies a segment."""
    notes: list[str] = []
    for ts in segs:
        if isinstance(ts, tj.Arc) and (isinstance(seg, Line) or ts.profile.v_start_mps > 0):
            v = ts.profile.v_peak_mps * ts._h
            notes.append(f"fly-through corner r={ts.radius_m:.1f} m at {v:.1f} m/s")
    if isinstance(seg, (Circle, GeocentricCircle, Arc)):
        arcs = [ts for ts in segs if isinstance(ts, tj.Arc)]
        lines = [ts for ts in segs if isinstance(ts, tj.Line) and ts.length_m > 1e-6]
        if lines:
            notes.append(f"line of {lines[0].length_m:.1f} m to the circle first")
        for a in arcs:
            v = a.profile.v_peak_mps * a._h
            if v < eff.v_cr_mps - 1e-6:
                notes.append(f"flown at {v:.2f} m/s, not {_fmt(eff.v_cr_mps)} m/s "
                             f"(r={a.radius_m:.1f} m, vehicle lateral limit "
                             f"{NavigatorSettings().corner_lat_acc_mps2:g} m/s^2)")
    if isinstance(seg, GeocentricCircle):
        notes.append("nose on the centre" if seg.target is None else "nose on the target")
    if isinstance(seg, (Land, ReturnToLaunch)):
        notes.append(f"descent at {_fmt(eff.land_speed_mps)} m/s to touchdown")
    if isinstance(seg, Items):
        names = [_cmd_name(it.command) for it in seg.items]
        notes.append(f"raw items {seg.items[0].seq}-{seg.items[-1].seq}: " + ", ".join(names))
    return notes


class _Importer:
    """State machine of ``Mission.from_items``."""

    def __init__(self, items: list[MissionItem], home: tuple[float, float, float],
                 settings: MissionSettings) -> None:
        self.items = items
        self.home = home
        self.s = settings
        self.notes: list[str] = []
        self.over: dict[str, float] = {}
        self.roi: tuple[Point, np.ndarray, int] | None = None
        self.segs: list[Segment] = []
        self.res: _Resolver | None = None
        self.owner: list[int] = []

    def tag(self, k: int, it: MissionItem) -> str:
        return f"item {k} ({_cmd_name(it.command)})"

    def point(self, k: int, it: MissionItem) -> Point | None:
        """The item's position (None for lat/lon 0/0 or NaN: the current position)."""
        if it.frame == vm.MAV_FRAME_LOCAL_NED:
            if any(math.isnan(x) for x in (it.lat_deg, it.lon_deg, it.alt_m)):
                raise ValueError(f"{self.tag(k, it)}: NaN position in frame LOCAL_NED")
            return Offset(it.lat_deg, it.lon_deg, -it.alt_m, "home")
        if it.frame not in (vm.MAV_FRAME_GLOBAL, vm.MAV_FRAME_GLOBAL_INT,
                            vm.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                            vm.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
            raise ValueError(f"{self.tag(k, it)}: frame {it.frame} has no position")
        alt = it.alt_m
        if it.frame in (vm.MAV_FRAME_GLOBAL, vm.MAV_FRAME_GLOBAL_INT) and not math.isnan(alt):
            alt = alt - self.home[2]
        if not vm._latlon_given(it):
            prev = self.prev()
            up = 0.0 if math.isnan(alt) else alt - (-prev[2])
            return None if up == 0.0 else Offset(0.0, 0.0, up, "previous")
        if math.isnan(alt):
            alt = -self.prev()[2]
        return GeoPoint(it.lat_deg, it.lon_deg, alt)

    def prev(self) -> np.ndarray:
        return np.zeros(3) if self.res is None else self.res.prev.copy()

    def push(self, seg: Segment, k: int, it: MissionItem) -> None:
        for key, v in self.over.items():
            setattr(seg, key, v)
        try:
            seg.check()
            if self.res is None:
                self.res = _Resolver(self.home, self.s, seg)
            self.res.step(seg)
        except ValueError as e:
            raise ValueError(f"{self.tag(k, it)}: {e}") from None
        self.segs.append(seg)

    def next_nav(self, k: int) -> MissionItem | None:
        for it in self.items[k + 1:]:
            if it.command in vm.NAV_COMMANDS:
                return it
        return None

    def run(self) -> list[Segment]:
        issues = vm.validate_mission(self.items)
        if issues:
            i = issues[0]
            raise ValueError(f"item {i.seq}: {i.reason.mavlink_name}: {i.message}")
        for k, it in enumerate(self.items):
            before = len(self.segs)
            self.one(k, it)
            # DO items belong to the segment they precede; ROI_NONE ends the previous one
            after_prev = it.command == vm.MAV_CMD_DO_SET_ROI_NONE or (
                it.command == vm.MAV_CMD_DO_SET_ROI and vm._roi_kind(it) == "none")
            self.owner.append(before - 1 if after_prev else before)
        n = len(self.segs)
        self.owner = [min(max(o, 0), max(n - 1, 0)) for o in self.owner]
        return self.segs

    def one(self, k: int, it: MissionItem) -> None:
        cmd = it.command
        tag = self.tag(k, it)
        if cmd == vm.MAV_CMD_DO_CHANGE_SPEED:
            key = _KIND_FIELD[int(it.param1)]
            v = it.param2
            if v == -2.0 or v == getattr(self.s, key):
                self.over.pop(key, None)
            elif v > 0.0:
                self.over[key] = float(v)
            return
        if cmd in (vm.MAV_CMD_DO_SET_ROI_LOCATION, vm.MAV_CMD_DO_SET_ROI,
                   vm.MAV_CMD_DO_SET_ROI_NONE):
            if vm._roi_kind(it) == "location":
                p = self.point(k, it)
                if p is None:
                    raise ValueError(f"{tag}: a ROI needs a position")
                ned = (self.res or _Resolver(self.home, self.s, None)).ned(p, "roi")
                self.roi = (p, ned, k)
            else:
                self.roi = None
            return
        if cmd == vm.MAV_CMD_NAV_LOITER_TURNS:
            p = self.point(k, it)
            centre = p if p is not None else Offset(0.0, 0.0, 0.0, "previous")
            r, turns, d = abs(it.param3), abs(it.param1), (1 if it.param3 > 0 else -1)
            self.yaw_note(k, it)
            if self.roi is None:
                self.push(Circle(centre, r, turns, d), k, it)
                return
            res = self.res or _Resolver(self.home, self.s, None)
            c_ned = res.ned(centre, "centre")
            roi_p, roi_ned, _ = self.roi
            near = float(np.hypot(*(roi_ned[:2] - c_ned[:2]))) <= vm.ROI_CENTRE_TOLERANCE_M
            self.push(GeocentricCircle(centre, r, turns, d, None if near else roi_p), k, it)
            return
        if cmd in vm.NAV_COMMANDS and self.roi is not None and cmd not in (
            vm.MAV_CMD_NAV_LAND, vm.MAV_CMD_NAV_RETURN_TO_LAUNCH
        ):
            raise ValueError(
                f"{tag}: the ROI of item {self.roi[2]} is active here; the model has a ROI "
                "only on circles (DO_SET_ROI_LOCATION + NAV_LOITER_TURNS = geocentric circle)")
        if cmd == vm.MAV_CMD_NAV_TAKEOFF:
            alt = it.alt_m
            if not math.isnan(alt) and it.frame in (vm.MAV_FRAME_GLOBAL, vm.MAV_FRAME_GLOBAL_INT):
                alt -= self.home[2]
            elif it.frame == vm.MAV_FRAME_LOCAL_NED:
                alt = -alt
            self.yaw_note(k, it)
            self.push(Takeoff(None if (math.isnan(alt) or alt == 0.0) else float(alt)), k, it)
        elif cmd == vm.MAV_CMD_NAV_WAYPOINT:
            p = self.point(k, it)
            line = Line(p if p is not None else Offset(0.0, 0.0, 0.0, "previous"))
            nxt = self.next_nav(k)
            r = it.param3 if it.param1 == 0.0 else 0.0
            if nxt is not None and nxt.command == vm.MAV_CMD_NAV_WAYPOINT:
                if r != self.s.corner_radius_m:
                    line.corner_radius_m = float(r)
            elif it.param3 > 0.0:
                self.notes.append(f"{tag}: pass radius {_fmt(it.param3)} m ignored (no "
                                  "waypoint follows)")
            if it.param2 > 0.0:
                self.notes.append(f"{tag}: acceptance radius {_fmt(it.param2)} m ignored")
            self.yaw_note(k, it)
            self.push(line, k, it)
            if it.param1 > 0.0:
                self.push(Loiter(float(it.param1)), k, it)
        elif cmd == vm.MAV_CMD_NAV_ARC_WAYPOINT:
            p = self.point(k, it)
            assert p is not None
            self.push(Arc(abs(it.param1), exit=p, dir=1 if it.param1 > 0 else -1), k, it)
        elif cmd == vm.MAV_CMD_NAV_LOITER_TIME:
            if it.param3 != 0.0:
                raise ValueError(f"{tag}: param3: loiter radius {_fmt(it.param3)} m cannot be "
                                 "expressed (the model's loiter holds at a point: param3 = 0)")
            p = self.point(k, it)
            if p is not None:
                ned = (self.res or _Resolver(self.home, self.s, None)).ned(p, "pos")
                if float(np.linalg.norm(ned - self.prev())) > 1e-3:
                    self.push(Line(p), k, it)
            self.yaw_note(k, it)
            self.push(Loiter(float(it.param1)), k, it)
        elif cmd == vm.MAV_CMD_NAV_LAND:
            p = self.point(k, it) if vm._latlon_given(it) else None
            if p is not None:
                ned = (self.res or _Resolver(self.home, self.s, None)).ned(p, "at")
                if float(np.hypot(*(ned[:2] - self.prev()[:2]))) < 1e-3:
                    p = None  # land where the vehicle is
            if self.roi is not None:
                self.notes.append(f"{tag}: the ROI of item {self.roi[2]} is ignored on landing")
            self.yaw_note(k, it)
            self.push(Land(p), k, it)
        elif cmd == vm.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            self.push(ReturnToLaunch(), k, it)
        else:
            raise ValueError(f"{tag}: command {cmd} cannot be expressed in the mission model "
                             "(takeoff, waypoint, arc, loiter turns / time, land, RTL, speed "
                             "changes and ROI on circles only)")

    def yaw_note(self, k: int, it: MissionItem) -> None:
        if not math.isnan(it.param4) and it.command != vm.MAV_CMD_NAV_ARC_WAYPOINT:
            self.notes.append(f"{self.tag(k, it)}: yaw {_fmt(it.param4)} deg (param4) ignored")
