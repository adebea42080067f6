"""Whole trajectories: ``Trajectory`` (segments flown one after another) and
``TrajectoryBuilder`` (chains segments, each starting where the previous one ended)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import checks
from .arcs import Arc, Circle, GeocentricCircle
from .corners import CORNER_LAT_ACC_MPS2, SpeedLimits, corner_leg_segments, plan_corner
from .ramps import DEFAULT_RAMP, DEFAULT_T_ALTER_S, Ramp, as_ramp
from .segments import (
    DEFAULT_CLIMB_RATE_MPS,
    DEFAULT_SINK_RATE_MPS,
    DEFAULT_V_CR_MPS,
    Hold,
    Line,
    Segment,
    checked_limits,
)
from .state import DesiredState, bearing_rad, sample_times

# slack (s) so a duration that is a whole number of sample periods gets no extra end sample
_SAMPLE_SLACK_S = 1e-9


class Trajectory:
    """Segments flown one after another.  Time 0 is the start of the first segment.

    Before 0 the first segment's start state (at rest) is returned, after
    ``duration_s`` the last segment's end state (at rest).  At a boundary between two
    segments the later segment is sampled; zero-duration segments are never sampled
    except as the last segment after the end.
    """

    def __init__(self, segments: Sequence[Segment]) -> None:
        segs = list(segments)
        if not segs:
            raise ValueError("segments: must contain at least one segment")
        for i, seg in enumerate(segs):
            if not isinstance(seg, Segment):
                raise ValueError(f"segments: item {i} is not a Segment (got {type(seg)!r})")
        self.segments = segs
        durs = np.array([seg.duration_s for seg in segs], dtype=float)
        self.end_times_s = np.cumsum(durs)
        # each segment starts exactly where the previous one ends (no rounding gap, which
        # matters for segments chained at speed)
        self.start_times_s = np.concatenate([[0.0], self.end_times_s[:-1]])

    @property
    def duration_s(self) -> float:
        """Total duration (s)."""
        return float(self.end_times_s[-1])

    def sample(self, t_s: np.ndarray | float) -> DesiredState:
        """Desired state at trajectory times ``t_s`` (s); see the class docstring."""
        t = sample_times(t_s)
        idx = np.searchsorted(self.end_times_s, t, side="right")
        idx = np.clip(idx, 0, len(self.segments) - 1)
        first = int(idx[0]) if idx.size else 0
        if idx.size and np.all(idx == first):      # the usual case: one controller block
            out = self.segments[first].sample(t - self.start_times_s[first])
            out.t_s = t.copy()
            out.segment = np.full(t.size, first, dtype=int)
            return out
        out = DesiredState.empty(t.size)
        out.t_s = t.copy()
        for i in np.unique(idx):
            m = idx == i
            st = self.segments[i].sample(t[m] - self.start_times_s[i])
            out.pos_ned[m] = st.pos_ned
            out.vel_ned[m] = st.vel_ned
            out.acc_ned[m] = st.acc_ned
            out.yaw_rad[m] = st.yaw_rad
            out.yaw_rate_radps[m] = st.yaw_rate_radps
            out.segment[m] = i
        return out

    def sample_at_rate(self, rate_hz: float = 100.0) -> DesiredState:
        """Sample at ``rate_hz`` from 0 to ``duration_s`` inclusive.  Samples are
        k / rate_hz; if the duration is not a multiple of the period a final sample at
        exactly ``duration_s`` is appended."""
        rate = checks.positive("rate_hz", rate_hz)
        dur = self.duration_s
        n = int(math.floor(dur * rate + _SAMPLE_SLACK_S)) + 1
        t = np.arange(n, dtype=float) / rate
        if dur - t[-1] > _SAMPLE_SLACK_S:
            t = np.append(t, dur)
        return self.sample(t)


_OVERRIDE_KEYS = (
    "v_cr_mps",
    "climb_rate_mps",
    "sink_rate_mps",
    "ramp",
    "t_alter_s",
    "t_alter_up_s",
    "t_alter_down_s",
    "yaw_rad",
)


class TrajectoryBuilder:
    """Chain segments, each starting where the previous one ended.

    Defaults (speeds m/s, ramp times s) and the current yaw (rad) are inherited by every
    segment unless overridden per call with keyword overrides: ``v_cr_mps``,
    ``climb_rate_mps``, ``sink_rate_mps``, ``ramp``, ``t_alter_s`` (sets both up and down),
    ``t_alter_up_s``, ``t_alter_down_s``, ``yaw_rad``.  After each segment the current
    position and yaw become that segment's end position and end yaw.  A yaw override makes
    the desired yaw step at the segment start (no yaw ramp is generated).
    """

    def __init__(
        self,
        start_ned: Sequence[float],
        yaw_rad: float = 0.0,
        v_cr_mps: float = DEFAULT_V_CR_MPS,
        climb_rate_mps: float = DEFAULT_CLIMB_RATE_MPS,
        sink_rate_mps: float = DEFAULT_SINK_RATE_MPS,
        ramp: str | Ramp = DEFAULT_RAMP,
        t_alter_s: float = DEFAULT_T_ALTER_S,
        t_alter_up_s: float | None = None,
        t_alter_down_s: float | None = None,
    ) -> None:
        self._pos = checks.vector("start_ned", start_ned, 3)
        self._yaw = checks.finite("yaw_rad", yaw_rad)
        t_alter = checks.non_negative("t_alter_s", t_alter_s)
        v_cr, climb, sink = checked_limits(v_cr_mps, climb_rate_mps, sink_rate_mps)
        self._defaults = {
            "v_cr_mps": v_cr,
            "climb_rate_mps": climb,
            "sink_rate_mps": sink,
            "ramp": as_ramp(ramp),
            "t_alter_up_s": t_alter
            if t_alter_up_s is None
            else checks.non_negative("t_alter_up_s", t_alter_up_s),
            "t_alter_down_s": t_alter
            if t_alter_down_s is None
            else checks.non_negative("t_alter_down_s", t_alter_down_s),
        }
        self._segments: list[Segment] = []

    @property
    def position_ned(self) -> np.ndarray:
        """Current end position (NED m)."""
        return self._pos.copy()

    @property
    def yaw_rad(self) -> float:
        """Current end yaw (rad)."""
        return self._yaw

    def _params(self, method: str, overrides: dict) -> dict:
        for key in overrides:
            if key not in _OVERRIDE_KEYS:
                raise TypeError(
                    f"{key}: unexpected keyword argument for {method}(); "
                    f"expected one of {', '.join(_OVERRIDE_KEYS)}"
                )
        p = dict(self._defaults)
        if "t_alter_s" in overrides:
            t_alter = checks.non_negative("t_alter_s", overrides["t_alter_s"])
            p["t_alter_up_s"] = p["t_alter_down_s"] = t_alter
        for key in ("v_cr_mps", "climb_rate_mps", "sink_rate_mps", "ramp"):
            if key in overrides:
                p[key] = overrides[key]
        for key in ("t_alter_up_s", "t_alter_down_s"):
            if key in overrides:
                p[key] = overrides[key]
        p["yaw_rad"] = overrides.get("yaw_rad", self._yaw)
        return p

    def _push(self, seg: Segment) -> TrajectoryBuilder:
        self._segments.append(seg)
        self._pos = np.asarray(seg.end_position_ned, dtype=float).copy()
        self._yaw = float(seg.end_yaw_rad)
        return self

    def line_to(
        self,
        end_ned: Sequence[float],
        yaw_target_ne: Sequence[float] | None = None,
        **overrides,
    ) -> TrajectoryBuilder:
        """Straight line from the current point to ``end_ned`` (NED m), from rest to rest.
        ``yaw_target_ne`` (north, east m): point the nose at it (see ``Line``).  Use
        ``path`` for fly-through corners."""
        p = self._params("line_to", overrides)
        return self._push(Line(self._pos, end_ned, **p, yaw_target_ne=yaw_target_ne))

    def path(
        self,
        points: Sequence[Sequence[float]],
        corner_radius_m: float = 0.0,
        corner_lat_acc_mps2: float = CORNER_LAT_ACC_MPS2,
        yaw_target_ne: Sequence[float] | None = None,
        **overrides,
    ) -> TrajectoryBuilder:
        """Fly from the current point through ``points`` (NED m) and stop at the last one.

        With ``corner_radius_m`` > 0 every intermediate point is a fly-through corner:
        Line + tangent Arc + Line (``plan_corner`` / ``corner_leg_segments``), flown at the
        constant horizontal corner speed min(v_cr, sqrt(corner_lat_acc_mps2 * r)) (m/s,
        m/s^2), lines ramping to / from that speed.  The radius is reduced where a leg is
        too short (tangent distance <= half of each adjacent leg); a turn < 1 deg or
        > 175 deg stops at the point.  With radius 0 the path stops at every point (like
        repeated ``line_to``).  Overrides as for ``line_to``; yaw fixed or at
        ``yaw_target_ne``.
        """
        p = self._params("path", overrides)
        radius = checks.non_negative("corner_radius_m", corner_radius_m)
        lat_acc = checks.positive("corner_lat_acc_mps2", corner_lat_acc_mps2)
        limits = SpeedLimits(p["v_cr_mps"], p["climb_rate_mps"], p["sink_rate_mps"])
        pts = [checks.vector(f"points[{i}]", q, 3) for i, q in enumerate(points)]
        v_in = 0.0
        for k, b in enumerate(pts):
            plan = None
            if radius > 0.0 and k + 1 < len(pts):
                plan = plan_corner(self._pos, b, pts[k + 1], radius, limits, None, lat_acc)
            segs = corner_leg_segments(
                self._pos,
                b,
                plan,
                v_in,
                limits,
                p["ramp"],
                p["t_alter_up_s"],
                p["t_alter_down_s"],
                p["yaw_rad"],
                yaw_target_ne,
            )
            for seg in segs:
                self._push(seg)
            v_in = plan.speed_mps if plan is not None and plan.arc is not None else 0.0
        return self

    def line_by(self, d_north: float, d_east: float, d_up: float, **overrides) -> TrajectoryBuilder:
        """Straight line by a relative offset (m north, m east, m UP)."""
        d = checks.vector("offset", [d_north, d_east, d_up], 3)
        end = self._pos + np.array([d[0], d[1], -d[2]])
        return self.line_to(end, **overrides)

    def arc(
        self,
        center_ne: Sequence[float],
        angle_rad: float,
        dir: int,
        end_down_m: float | None = None,
        yaw_mode: str = "fixed",
        target_ne: Sequence[float] | None = None,
        **overrides,
    ) -> TrajectoryBuilder:
        """Arc of ``angle_rad`` around ``center_ne`` from the current point (see ``Arc``)."""
        p = self._params("arc", overrides)
        arc = Arc(self._pos, center_ne, angle_rad, dir, end_down_m=end_down_m, yaw_mode=yaw_mode,
                  target_ne=target_ne, **p)
        return self._push(arc)

    def circle(
        self,
        center_ne: Sequence[float],
        turns: float,
        dir: int,
        geocentric: bool = False,
        target_ne: Sequence[float] | None = None,
        yaw_mode: str | None = None,
        **overrides,
    ) -> TrajectoryBuilder:
        """``turns`` full circles around ``center_ne`` starting (and ending) at the current
        point; radius = horizontal distance current point -> centre.  Yaw mode: explicit
        ``yaw_mode`` if given, else "target" if ``target_ne`` is given, else "centre" if
        ``geocentric``, else "fixed" (current yaw)."""
        p = self._params("circle", overrides)
        c = checks.vector("center_ne", center_ne, 2)
        # no explicit yaw mode: "target" with a target, "centre" when geocentric, else fixed
        if yaw_mode is None and (geocentric or target_ne is not None):
            yaw_mode = GeocentricCircle.default_yaw_mode(target_ne)
        radius = float(np.hypot(*(self._pos[:2] - c)))
        start_bearing = bearing_rad(c, self._pos[:2])
        # a level circle: no climb / sink limits
        level = {k: v for k, v in p.items() if k not in ("climb_rate_mps", "sink_rate_mps")}
        circle = Circle(c, radius, turns, dir, start_bearing, float(self._pos[2]),
                        yaw_mode=yaw_mode, target_ne=target_ne, **level)
        return self._push(circle)

    def hold(self, duration_s: float, yaw_rad: float | None = None) -> TrajectoryBuilder:
        """Stand still at the current point for ``duration_s`` (s)."""
        yaw = self._yaw if yaw_rad is None else yaw_rad
        return self._push(Hold(self._pos, duration_s, yaw))

    def build(self) -> Trajectory:
        """Return the ``Trajectory`` of all segments added so far."""
        return Trajectory(self._segments)
