"""Plan segments: fixed-wing-style schedule elements for a quadrocopter (Puls & Hein, IROS
2010, section VI.C): ``Takeoff``, ``Line`` (3D, with climb and sink limits), ``Arc``,
``Circle``, ``GeocentricCircle`` (nose / camera on the centre or on a target), ``Loiter``
(hold), ``Land``, ``ReturnToLaunch`` and ``Items`` (a file's raw mission items).

Every segment may override the mission's speed (``v_cr_mps``), climb / sink rate, ramp,
t_alter and (lines) corner radius.  Points are ``GeoPoint`` / ``Offset`` (``points``);
speeds m/s, times s, angles deg, ``dir`` +1 clockwise seen from above, -1 counter-clockwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from flightplan import checks, mission, trajectory
from flightplan.checks import fmt_number as fmt
from flightplan.mission import MissionItem

from .items import is_nav
from .points import MAX_ALT_M, Point, check_point

__all__ = ["OVERRIDE_FIELDS", "SEGMENT_TYPES", "POINT_FIELDS", "Segment", "Takeoff", "Line",
           "Arc", "Circle", "GeocentricCircle", "Loiter", "Land", "ReturnToLaunch", "Items",
           "starts_on_takeoff"]

#: per-segment override fields (None = the mission's setting).
OVERRIDE_FIELDS: tuple[str, ...] = (
    "v_cr_mps", "climb_rate_mps", "sink_rate_mps", "ramp", "t_alter_s", "corner_radius_m",
)
#: the fields of segments that hold points
POINT_FIELDS: tuple[str, ...] = ("to", "exit", "centre", "target", "at")


@dataclass(kw_only=True)
class Segment:
    """Base of all segments: the optional per-segment overrides (None = mission setting).

    ``v_cr_mps``, ``climb_rate_mps``, ``sink_rate_mps`` (m/s) travel to the vehicle as
    DO_CHANGE_SPEED items; ``ramp`` and ``t_alter_s`` (s) cannot be expressed by standard
    items (``Mission.dropped_for_items``); ``corner_radius_m`` (m, lines only) is the radius
    on which the corner at the end of this line is flown through when a line follows."""

    TYPE: ClassVar[str] = ""
    #: point fields that must be given / may be None (checked by ``check``)
    POINTS: ClassVar[tuple[str, ...]] = ()
    OPTIONAL_POINTS: ClassVar[tuple[str, ...]] = ()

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
                setattr(self, name, checks.positive(name, v, strict=True))
        if self.ramp is not None:
            checks.choice("ramp", self.ramp, trajectory.RAMP_TYPES, "ramp")
        if self.t_alter_s is not None:
            self.t_alter_s = checks.non_negative("t_alter_s", self.t_alter_s, strict=True)
        if self.corner_radius_m is not None:
            if not isinstance(self, Line):
                raise ValueError("corner_radius_m: only lines have corners")
            self.corner_radius_m = checks.non_negative("corner_radius_m",
                                                       self.corner_radius_m, strict=True)

    def check(self) -> None:
        """Validate (and normalise to floats) in place; raises ValueError naming the field."""
        self._check_overrides()
        for name in self.POINTS + self.OPTIONAL_POINTS:
            p = getattr(self, name)
            if p is not None or name in self.POINTS:
                setattr(self, name, check_point(name, p))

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
            self.alt_m = checks.positive("alt_m", self.alt_m, strict=True)
            if self.alt_m > MAX_ALT_M:
                raise ValueError(f"alt_m: must be <= {MAX_ALT_M:g} m (got {fmt(self.alt_m)})")


@dataclass
class Line(Segment):
    """Straight 3D line from the previous end point to ``to`` (horizontal speed <= v_cr,
    vertical <= climb / sink rate), stopping there unless the next segment is a line and a
    corner radius applies (then the corner is flown through on an arc)."""

    TYPE: ClassVar[str] = "line"
    POINTS: ClassVar[tuple[str, ...]] = ("to",)
    to: Point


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
        a = checks.finite("angle_deg", self.angle_deg, strict=True)
        if not 0.0 < a < 360.0:
            raise ValueError(f"angle_deg: must be in (0, 360) (got {fmt(a)}); "
                             "the direction is given by dir")
        self.angle_deg = a
        self.dir = checks.direction("dir", self.dir)
        if (self.exit is None) == (self.centre is None):
            raise ValueError("exit / centre: give exactly one of them")
        if self.exit is not None:
            self.exit = check_point("exit", self.exit)
        else:
            self.centre = check_point("centre", self.centre)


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

    POINTS: ClassVar[tuple[str, ...]] = ("centre",)

    def check(self) -> None:
        super().check()
        _check_turns(self)


def _check_turns(seg: Circle | GeocentricCircle) -> None:
    """The radius, turns and direction of a circle, in place."""
    seg.radius_m = checks.positive("radius_m", seg.radius_m, strict=True)
    seg.turns = checks.positive("turns", seg.turns, strict=True)
    seg.dir = checks.direction("dir", seg.dir)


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
    POINTS: ClassVar[tuple[str, ...]] = ("centre",)
    OPTIONAL_POINTS: ClassVar[tuple[str, ...]] = ("target",)

    def check(self) -> None:
        super().check()
        _check_turns(self)


@dataclass
class Loiter(Segment):
    """Hold at the previous end point for ``time_s`` (s)."""

    TYPE: ClassVar[str] = "loiter"
    time_s: float

    def check(self) -> None:
        super().check()
        self.time_s = checks.non_negative("time_s", self.time_s, strict=True)


@dataclass
class Land(Segment):
    """Land: a line at the current altitude to ``at`` (None = land where the vehicle is;
    the altitude of ``at`` is ignored), then the vertical descent at ``land_speed_mps``."""

    TYPE: ClassVar[str] = "land"
    at: Point | None = None
    OPTIONAL_POINTS: ClassVar[tuple[str, ...]] = ("at",)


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


def starts_on_takeoff(seg: Segment | None) -> bool:
    """True if the segment begins with a take-off (a ``Takeoff``, or raw items whose first
    NAV item is NAV_TAKEOFF): then the vehicle inserts no automatic take-off."""
    if isinstance(seg, Takeoff):
        return True
    if isinstance(seg, Items):
        for it in seg.items:
            if is_nav(it.command):
                return it.command == mission.MAV_CMD_NAV_TAKEOFF
    return False

