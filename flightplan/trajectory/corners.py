"""Fly-through corners: a path A -> B -> C rounded at B by a tangent arc (line - arc - line
blend), the corner speed under a lateral-acceleration limit, and the segments of one leg.
Local NED metres, speeds in m/s."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .. import checks
from .arcs import Arc
from .ramps import DEFAULT_RAMP, DEFAULT_T_ALTER_S, Ramp
from .segments import DEFAULT_CLIMB_RATE_MPS, DEFAULT_SINK_RATE_MPS, DEFAULT_V_CR_MPS, Line, Segment
from .state import path_speed_mps

CORNER_MIN_TURN_RAD: float = math.radians(1.0)
CORNER_MAX_TURN_RAD: float = math.radians(175.0)
CORNER_MAX_LEG_FRACTION: float = 0.5
_MIN_CORNER_RADIUS_M = 1e-3
# a leg shorter than this horizontally (m) has no direction to blend
_MIN_LEG_M = 1e-9
# default lateral (centripetal) acceleration limit through a corner arc (m/s^2)
CORNER_LAT_ACC_MPS2: float = 2.5


@dataclass(frozen=True)
class CornerArc:
    """Horizontal arc that rounds the corner B of a path A -> B -> C.

    ``start_ned`` (B', on A-B) and ``end_ned`` (B'', on B-C) are the tangent points (NED m;
    their down coordinates are interpolated linearly along each leg), ``center_ne`` the
    centre (north, east m), ``radius_m`` the (possibly reduced) radius, ``angle_rad`` the turn
    angle (0..pi), ``dir`` +1 for a right (clockwise) turn and -1 for a left turn, and
    ``tangent_m`` the horizontal distance B -> B' = B -> B'' = r * tan(angle / 2).
    """

    start_ned: np.ndarray
    end_ned: np.ndarray
    center_ne: np.ndarray
    radius_m: float
    angle_rad: float
    dir: int
    tangent_m: float

    @property
    def horizontal_length_m(self) -> float:
        """Horizontal arc length r * angle (m)."""
        return self.radius_m * self.angle_rad


def corner_blend(
    a_ned: Sequence[float],
    b_ned: Sequence[float],
    c_ned: Sequence[float],
    radius_m: float,
    max_leg_fraction: float = CORNER_MAX_LEG_FRACTION,
) -> tuple[np.ndarray, CornerArc | None, np.ndarray]:
    """Round the corner B of the path A -> B -> C (NED m) with a horizontal arc of radius
    ``radius_m`` (m) tangent to both legs.

    Returns ``(end_of_first_line_ned, arc, start_of_second_line_ned)``: the path becomes
    Line(A -> B') + Arc(B' -> B'') + Line(B'' -> C).  The geometry is horizontal; the down
    coordinates of B' and B'' are interpolated linearly along A-B and B-C.

    * The tangent distance r * tan(turn / 2) may use at most ``max_leg_fraction`` (default
      one half) of the horizontal length of each leg, so that consecutive corners never
      overlap and every straight part keeps some length; if it does not fit, the radius is
      reduced until it does.
    * No arc (``(B, None, B)``, i.e. stop at B) if the turn is < 1 deg or > 175 deg, if a
      leg has no horizontal length, or if the (reduced) radius would be < 1 mm.
    """
    a = checks.vector("a_ned", a_ned, 3)
    b = checks.vector("b_ned", b_ned, 3)
    c = checks.vector("c_ned", c_ned, 3)
    r = checks.non_negative("radius_m", radius_m)
    frac = checks.positive("max_leg_fraction", max_leg_fraction)
    d1 = b[:2] - a[:2]
    d2 = c[:2] - b[:2]
    l1 = float(np.hypot(*d1))
    l2 = float(np.hypot(*d2))
    none = (b.copy(), None, b.copy())
    if r <= 0.0 or l1 <= _MIN_LEG_M or l2 <= _MIN_LEG_M:
        return none
    u1, u2 = d1 / l1, d2 / l2
    cross = float(u1[0] * u2[1] - u1[1] * u2[0])  # > 0: right (clockwise) turn
    dot = float(np.dot(u1, u2))
    turn = math.atan2(abs(cross), dot)
    if turn < CORNER_MIN_TURN_RAD or turn > CORNER_MAX_TURN_RAD:
        return none
    tan_half = math.tan(0.5 * turn)
    d_max = frac * min(l1, l2)
    tangent = r * tan_half
    if tangent > d_max:
        tangent = d_max
        r = tangent / tan_half
    if r < _MIN_CORNER_RADIUS_M:
        return none
    dir_ = 1 if cross > 0 else -1
    p1 = np.empty(3)
    p2 = np.empty(3)
    p1[:2] = b[:2] - tangent * u1
    p2[:2] = b[:2] + tangent * u2
    p1[2] = b[2] + (a[2] - b[2]) * (tangent / l1)
    p2[2] = b[2] + (c[2] - b[2]) * (tangent / l2)
    # centre: to the right of the flight direction for a right turn, left for a left turn
    center = p1[:2] + dir_ * r * np.array([-u1[1], u1[0]])
    arc = CornerArc(p1, p2, center, r, turn, dir_, tangent)
    return p1.copy(), arc, p2.copy()


def corner_speed_mps(
    radius_m: float, v_cr_mps: float, lat_acc_mps2: float = CORNER_LAT_ACC_MPS2
) -> float:
    """Horizontal speed (m/s) through a corner arc of radius ``radius_m`` (m):
    min(v_cr, sqrt(a_lat_max * r)) so the centripetal acceleration stays <= ``lat_acc_mps2``
    (m/s^2)."""
    r = checks.positive("radius_m", radius_m)
    v = checks.positive("v_cr_mps", v_cr_mps)
    a = checks.positive("lat_acc_mps2", lat_acc_mps2)
    return min(v, math.sqrt(a * r))


def horizontal_speed_limit_mps(
    horizontal_m: float,
    down_m: float,
    v_cr_mps: float,
    climb_rate_mps: float,
    sink_rate_mps: float,
) -> float:
    """Largest horizontal speed (m/s) along a straight or helical path that covers
    ``horizontal_m`` (m) horizontally while changing the down coordinate by ``down_m`` (m),
    with horizontal speed <= v_cr and vertical speed <= climb rate (up) / sink rate (down),
    as ``Line`` and ``Arc`` limit their path speed.  0 for a purely vertical path."""
    h = checks.non_negative("horizontal_m", horizontal_m)
    dz = checks.finite("down_m", down_m)
    length = math.hypot(h, dz)
    if h <= 0.0 or length <= 0.0:
        return 0.0
    hf, vf = h / length, dz / length
    return path_speed_mps(hf, vf, v_cr_mps, climb_rate_mps, sink_rate_mps) * hf


@dataclass(frozen=True)
class SpeedLimits:
    """Speed limits of a leg: horizontal cruise ``v_cr_mps``, ``climb_rate_mps``,
    ``sink_rate_mps`` (all m/s, > 0)."""

    v_cr_mps: float = DEFAULT_V_CR_MPS
    climb_rate_mps: float = DEFAULT_CLIMB_RATE_MPS
    sink_rate_mps: float = DEFAULT_SINK_RATE_MPS


class CornerPlan(NamedTuple):
    """Result of ``plan_corner``: tangent points (NED m), the arc (None: stop at the corner)
    and the horizontal speed (m/s) flown through the arc (0 without arc)."""

    end_of_first_line_ned: np.ndarray
    arc: CornerArc | None
    start_of_second_line_ned: np.ndarray
    speed_mps: float


def plan_corner(
    prev_ned: Sequence[float],
    corner_ned: Sequence[float],
    next_ned: Sequence[float],
    radius_m: float,
    limits: SpeedLimits = SpeedLimits(),
    next_limits: SpeedLimits | None = None,
    lat_acc_mps2: float = CORNER_LAT_ACC_MPS2,
) -> CornerPlan:
    """``corner_blend`` plus the corner speed: the horizontal speed through the arc is
    min(v_cr, sqrt(lat_acc * r)) and no more than any of the three pieces (incoming line,
    arc, outgoing line) allows with its climb / sink limits.  ``limits`` apply to the
    incoming line and the arc, ``next_limits`` (default ``limits``) to the outgoing line."""
    nl = limits if next_limits is None else next_limits
    p1, arc, p2 = corner_blend(prev_ned, corner_ned, next_ned, radius_m)
    if arc is None:
        return CornerPlan(p1, None, p2, 0.0)
    a = np.asarray(prev_ned, dtype=float)
    b = np.asarray(corner_ned, dtype=float)
    c = np.asarray(next_ned, dtype=float)
    v = corner_speed_mps(arc.radius_m, limits.v_cr_mps, lat_acc_mps2)
    v = min(v, nl.v_cr_mps)
    for (h, dz, lim) in (
        (float(np.hypot(*(b[:2] - a[:2]))), float(b[2] - a[2]), limits),
        (arc.horizontal_length_m, float(arc.end_ned[2] - arc.start_ned[2]), limits),
        (float(np.hypot(*(c[:2] - b[:2]))), float(c[2] - b[2]), nl),
    ):
        v = min(v, horizontal_speed_limit_mps(h, dz, *_limits_tuple(lim)))
    if not v > 0.0:
        return CornerPlan(b.copy(), None, b.copy(), 0.0)
    return CornerPlan(p1, arc, p2, v)


def _limits_tuple(lim: SpeedLimits) -> tuple[float, float, float]:
    return lim.v_cr_mps, lim.climb_rate_mps, lim.sink_rate_mps


def _path_from_horizontal(start: np.ndarray, end: np.ndarray, v_h: float) -> float:
    """Path speed of a straight line start -> end whose horizontal speed is ``v_h``."""
    if v_h <= 0.0:
        return 0.0
    d = end - start
    h = float(np.hypot(d[0], d[1]))
    length = float(np.linalg.norm(d))
    if h <= 0.0:
        return 0.0
    return v_h * length / h


def corner_leg_segments(
    start_ned: Sequence[float],
    end_ned: Sequence[float],
    plan: CornerPlan | None = None,
    v_start_h_mps: float = 0.0,
    limits: SpeedLimits = SpeedLimits(),
    ramp: str | Ramp = DEFAULT_RAMP,
    t_alter_up_s: float = DEFAULT_T_ALTER_S,
    t_alter_down_s: float = DEFAULT_T_ALTER_S,
    yaw_rad: float = 0.0,
    yaw_target_ne: Sequence[float] | None = None,
) -> list[Segment]:
    """Segments of one leg of a fly-through path, from ``start_ned`` towards the point
    ``end_ned`` (NED m), entered at horizontal speed ``v_start_h_mps`` (m/s; the corner speed
    of the previous corner, 0 from rest).

    * ``plan`` with an arc (from ``plan_corner(start, end, next, ...)``): Line(start -> B')
      ending at the corner speed, then the Arc(B' -> B'') at that constant speed.
    * otherwise: Line(start -> end) stopping at ``end``.

    Speeds are horizontal: the lines' path speeds are chosen so the horizontal velocity is
    continuous through the corner.  The down velocity is continuous too when both legs have
    the same gradient; otherwise it changes step-wise at B' / B'' (altitude is interpolated
    linearly along each piece), and the acceleration steps by the centripetal v^2 / r at the
    tangent points (inherent to line-arc blends).  Yaw: fixed ``yaw_rad``, or pointing at
    ``yaw_target_ne`` (north, east m) on lines and arcs when given.
    """
    s = checks.vector("start_ned", start_ned, 3)
    e = checks.vector("end_ned", end_ned, 3)
    v_in = checks.non_negative("v_start_h_mps", v_start_h_mps)
    lim = _limits_tuple(limits)
    yaw = checks.finite("yaw_rad", yaw_rad)
    kw = dict(ramp=ramp, t_alter_up_s=t_alter_up_s, t_alter_down_s=t_alter_down_s)
    if plan is None or plan.arc is None:
        line = Line(s, e, *lim, **kw, yaw_rad=yaw, v_start_mps=_path_from_horizontal(s, e, v_in),
                    yaw_target_ne=yaw_target_ne)
        return [line]
    arc = plan.arc
    v_c = plan.speed_mps
    line = Line(
        s,
        arc.start_ned,
        *lim,
        **kw,
        yaw_rad=yaw,
        v_start_mps=_path_from_horizontal(s, arc.start_ned, v_in),
        v_end_mps=_path_from_horizontal(s, arc.start_ned, v_c),
        yaw_target_ne=yaw_target_ne,
    )
    dz = float(arc.end_ned[2] - arc.start_ned[2])
    length = math.hypot(arc.horizontal_length_m, dz)
    v_arc = v_c * length / arc.horizontal_length_m
    seg_arc = Arc(
        line.end_position_ned,
        arc.center_ne,
        arc.angle_rad,
        arc.dir,
        v_cr_mps=v_c,
        **kw,
        end_down_m=float(arc.end_ned[2]),
        climb_rate_mps=lim[1],
        sink_rate_mps=lim[2],
        yaw_mode="fixed" if yaw_target_ne is None else "target",
        target_ne=yaw_target_ne,
        yaw_rad=yaw,
        v_start_mps=v_arc,
        v_end_mps=v_arc,
    )
    return [line, seg_arc]
