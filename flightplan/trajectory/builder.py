"""Desired-state trajectory generation (Puls & Hein, IROS 2010, sections VI.C and VII).

The controller of the paper tracks a desired state

    S_d = {x_d, y_d, z_d, x_d', y_d', z_d', x_d'', y_d'', z_d''}

which this module generates, together with a desired yaw angle psi_d and yaw rate, at
arbitrary sample times (the simulator samples at 100 Hz).

Conventions
-----------
* Positions are local NED metres relative to a home point: x north, y east, z down.
  Altitude up is ``-z``.  Velocities are m/s and accelerations m/s^2 in the same frame.
* Angles (yaw, bearings, course ``omega``) are compass style: radians, 0 = north, positive
  clockwise (towards east).  Output yaw is wrapped to (-pi, pi].
* Times are seconds.

Speed along every path is shaped by one of the velocity ramp functions of the paper's
Fig. 5 (``RAMP_TYPES``).  Everything is evaluated analytically (closed-form position,
velocity and acceleration), so there is no numerical integration drift: a segment ends
exactly at its end point, with zero speed unless it was given an end speed (``v_end_mps``,
used to chain a Line -> Arc -> Line fly-through corner at constant speed: ``corner_blend``,
``plan_corner``, ``corner_leg_segments``, ``TrajectoryBuilder.path``).

Piecewise-defined quantities are right-continuous: at a phase boundary (ramp start, ramp
end, segment boundary) the value of the phase that *starts* there is returned; at and after
the final end of a speed profile the state is (L, 0, 0).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..angles import wrap_angle

__all__ = [
    "RAMP_TYPES",
    "YAW_MODES",
    "Ramp",
    "get_ramp",
    "SpeedProfile",
    "DesiredState",
    "Segment",
    "Line",
    "Arc",
    "Circle",
    "GeocentricCircle",
    "Hold",
    "Trajectory",
    "TrajectoryBuilder",
    "bearing_rad",
    "CornerArc",
    "CornerPlan",
    "SpeedLimits",
    "corner_blend",
    "corner_speed_mps",
    "horizontal_speed_limit_mps",
    "plan_corner",
    "corner_leg_segments",
]

RAMP_TYPES: tuple[str, ...] = ("jump", "x", "x2", "-x2", "x3", "cos", "jerk")
YAW_MODES: tuple[str, ...] = ("fixed", "tangent", "centre", "target")

ArrayFn = Callable[[np.ndarray], np.ndarray]


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------
def bearing_rad(from_ne: Sequence[float], to_ne: Sequence[float]) -> float:
    """Compass bearing (rad, 0 = north, clockwise positive) from one (north, east) point
    to another.  Returns 0.0 for coincident points."""
    dn = float(to_ne[0]) - float(from_ne[0])
    de = float(to_ne[1]) - float(from_ne[1])
    if dn == 0.0 and de == 0.0:
        return 0.0
    return math.atan2(de, dn)


def _check_finite(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number (got {value!r})") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite (got {v})")
    return v


def _check_positive(name: str, value: float) -> float:
    v = _check_finite(name, value)
    if not v > 0.0:
        raise ValueError(f"{name}: must be > 0 (got {v})")
    return v


def _check_nonneg(name: str, value: float) -> float:
    v = _check_finite(name, value)
    if v < 0.0:
        raise ValueError(f"{name}: must be >= 0 (got {v})")
    return v


def _check_speed(name: str, value: float, v_max: float) -> float:
    """Speed in [0, v_max]; values above v_max by a relative 1e-9 (rounding) are clamped."""
    v = _check_nonneg(name, value)
    if v > v_max:
        if v <= v_max * (1.0 + 1e-9):
            return v_max
        raise ValueError(f"{name}: must be <= v_cr_mps = {v_max} (got {v})")
    return v


def _check_vec(name: str, value: Sequence[float], n: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a sequence of {n} numbers (got {value!r})") from None
    if arr.shape != (n,):
        raise ValueError(f"{name}: must have {n} elements (got {arr.size})")
    if np.any(np.isnan(arr)):
        raise ValueError(f"{name}: contains NaN")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains a non-finite value")
    return arr.copy()


def _check_dir(value: int) -> int:
    if isinstance(value, bool) or value not in (1, -1):
        raise ValueError(f"dir: must be +1 or -1 (got {value!r})")
    return int(value)


def _as_ramp(ramp: str | Ramp) -> Ramp:
    if isinstance(ramp, Ramp):
        return ramp
    return get_ramp(ramp)


def _times(t_s: np.ndarray | float) -> np.ndarray:
    t = np.atleast_1d(np.asarray(t_s, dtype=float)).reshape(-1)
    if np.any(np.isnan(t)):
        raise ValueError("t_s: contains NaN")
    return t


# --------------------------------------------------------------------------------------
# ramps (Fig. 5)
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Ramp:
    """Normalized velocity ramp shape r(s), s in [0, 1] -> [0, 1] (dimensionless).

    ``r``: shape, ``dr``: derivative dr/ds, ``integral``: R(s) = int_0^s r(u) du.
    ``is_step`` is True only for "jump" (instantaneous velocity change, ramp duration 0).
    The functions are only meaningful for s in [0, 1]; callers clip.
    """

    name: str
    r: ArrayFn
    dr: ArrayFn
    integral: ArrayFn
    is_step: bool = False

    @property
    def integral_1(self) -> float:
        """R(1): area under the ramp; the ramp distance is R(1) * v * t_alter."""
        return float(self.integral(np.array([1.0]))[0])


def _poly(coeffs: Sequence[float]) -> tuple[ArrayFn, ArrayFn, ArrayFn]:
    """r, r', R for r(s) = sum_k coeffs[k] s^k."""
    c = np.asarray(coeffs, dtype=float)
    p = np.polynomial.Polynomial(c)
    dp, ip = p.deriv(), p.integ()
    return (
        lambda s: p(np.asarray(s, dtype=float)),
        lambda s: dp(np.asarray(s, dtype=float)),
        lambda s: ip(np.asarray(s, dtype=float)),
    )


def _make_ramps() -> dict[str, Ramp]:
    ramps: dict[str, Ramp] = {}
    one = lambda s: np.ones_like(np.asarray(s, dtype=float))  # noqa: E731
    zero = lambda s: np.zeros_like(np.asarray(s, dtype=float))  # noqa: E731
    ramps["jump"] = Ramp("jump", one, zero, lambda s: np.asarray(s, dtype=float), is_step=True)
    ramps["x"] = Ramp("x", *_poly([0.0, 1.0]))
    ramps["x2"] = Ramp("x2", *_poly([0.0, 0.0, 1.0]))
    # -x2: 1 - (1 - s)^2 = 2s - s^2
    ramps["-x2"] = Ramp("-x2", *_poly([0.0, 2.0, -1.0]))
    # x3: the smoothstep cubic 3s^2 - 2s^3 (acceleration continuous at both ends)
    ramps["x3"] = Ramp("x3", *_poly([0.0, 0.0, 3.0, -2.0]))
    ramps["cos"] = Ramp(
        "cos",
        lambda s: 0.5 * (1.0 - np.cos(np.pi * np.asarray(s, dtype=float))),
        lambda s: 0.5 * np.pi * np.sin(np.pi * np.asarray(s, dtype=float)),
        lambda s: (
            0.5 * np.asarray(s, dtype=float)
            - np.sin(np.pi * np.asarray(s, dtype=float)) / (2.0 * np.pi)
        ),
    )
    # jerk: minimum-jerk quintic 10s^3 - 15s^4 + 6s^5 (acceleration and jerk continuous)
    ramps["jerk"] = Ramp("jerk", *_poly([0.0, 0.0, 0.0, 10.0, -15.0, 6.0]))
    return ramps


_RAMPS = _make_ramps()


def get_ramp(name: str) -> Ramp:
    """Return the ramp shape called ``name`` (one of ``RAMP_TYPES``).

    Shapes (s in [0, 1]):

    * ``jump``: r = 1 (velocity step; t_alter ignored, ramp duration 0)
    * ``x``: r = s
    * ``x2``: r = s^2 (acceleration jumps at the end of the ramp)
    * ``-x2``: r = 1 - (1 - s)^2 (acceleration jumps at the start of the ramp)
    * ``x3``: r = 3s^2 - 2s^3.  The paper names "x^3" as one of the continuous ramps; a
      bare s^3 would have r'(1) = 3 (acceleration step into cruise), so we use the cubic
      that is continuous in acceleration at both ends.
    * ``cos``: r = (1 - cos(pi s)) / 2
    * ``jerk``: r = 10s^3 - 15s^4 + 6s^5 (minimum-jerk; acceleration and jerk continuous)
    """
    if isinstance(name, str) and name in _RAMPS:
        return _RAMPS[name]
    raise ValueError(f"ramp: unknown ramp type {name!r}; expected one of {', '.join(RAMP_TYPES)}")


# --------------------------------------------------------------------------------------
# speed profile along a path
# --------------------------------------------------------------------------------------
class SpeedProfile:
    """Arc-length profile s(t) along a path of length ``length_m`` (m).

    Accelerate from ``v_start_mps`` to ``v_peak_mps`` with ``ramp`` over ``t_alter_up_s``,
    v = v_start + (v_peak - v_start) * r(tau / t_alter_up), cruise, then decelerate to
    ``v_end_mps`` over ``t_alter_down_s`` with the time-reversed ramp,
    v = v_end + (v_peak - v_end) * r(1 - tau / t_alter_down), arriving exactly at
    ``length_m``.  The ramp distances are t_alter * (v_0 + R(1) * (v_peak - v_0)).  A ramp
    whose end speeds are equal (v_start == v_peak or v_end == v_peak) has zero duration.
    The defaults v_start = v_end = 0 give the paper's rest-to-rest profile.  All speeds are
    path speeds (m/s along the path); 0 <= v_start, v_end <= v_cr.

    Short paths: if the path is too short for both ramps at ``v_cr_mps``, ``v_peak_mps`` is
    lowered (ramp times kept, no cruise phase), but never below max(v_start, v_end).  If
    even that does not fit, v_peak = max(v_start, v_end) and the remaining ramp time(s) are
    shortened proportionally (same factor for both) so the profile still ends exactly at
    ``length_m`` with ``v_end_mps`` (the acceleration then exceeds the nominal ramp's).

    For ``ramp="jump"`` the ramp times are ignored (0): speed steps v_start -> v_cr -> v_end
    and the reported acceleration is 0 everywhere (the steps are discontinuities, not
    modelled as impulses).  A ramp time of 0 for any ramp behaves the same way for that end.

    A zero-length path has ``duration_s == 0``.  Outside [0, duration_s) the state is
    clamped to (0, 0, 0) before the start and (L, 0, 0) at and after the end, also when
    v_start / v_end are non-zero: such a profile is meant to be chained with segments that
    continue at that speed (``Trajectory`` samples the later segment at a boundary).
    """

    def __init__(
        self,
        length_m: float,
        v_cr_mps: float,
        ramp: str | Ramp = "cos",
        t_alter_up_s: float = 6.0,
        t_alter_down_s: float = 6.0,
        v_start_mps: float = 0.0,
        v_end_mps: float = 0.0,
    ) -> None:
        self.length_m = _check_nonneg("length_m", length_m)
        self.v_cr_mps = _check_positive("v_cr_mps", v_cr_mps)
        self.ramp = _as_ramp(ramp)
        v0 = _check_speed("v_start_mps", v_start_mps, self.v_cr_mps)
        ve = _check_speed("v_end_mps", v_end_mps, self.v_cr_mps)
        self.v_start_mps = v0
        self.v_end_mps = ve
        t_up = _check_nonneg("t_alter_up_s", t_alter_up_s)
        t_dn = _check_nonneg("t_alter_down_s", t_alter_down_s)
        if self.ramp.is_step:
            t_up = t_dn = 0.0
        L = self.length_m
        r1 = self.ramp.integral_1
        self._r1 = r1

        def ramp_dist(vp: float, t1: float, t2: float) -> float:
            return t1 * (v0 + r1 * (vp - v0)) + t2 * (ve + r1 * (vp - ve))

        def ramp_times(vp: float) -> tuple[float, float]:
            return (t_up if vp > v0 else 0.0), (t_dn if vp > ve else 0.0)

        if L == 0.0:
            vp, t1, t2 = 0.0, 0.0, 0.0
        else:
            vp = self.v_cr_mps
            t1, t2 = ramp_times(vp)
            if ramp_dist(vp, t1, t2) > L:
                # lower the peak speed with both ramp times kept (here v_peak > v0, ve)
                vm = max(v0, ve)
                den = r1 * (t_up + t_dn)
                vp = (L - (1.0 - r1) * (t_up * v0 + t_dn * ve)) / den if den > 0 else vm
                if vp > vm:
                    t1, t2 = t_up, t_dn
                else:
                    vp = vm
                    t1, t2 = ramp_times(vp)
                    d = ramp_dist(vp, t1, t2)
                    if d > L:  # shorten the remaining ramp time(s) proportionally
                        t1, t2 = t1 * L / d, t2 * L / d
        self.v_peak_mps = vp
        self.t_up_s = t1
        self.t_down_s = t2
        if L == 0.0 or vp <= 0.0:
            self.t_cruise_s = 0.0
        else:
            self.t_cruise_s = max(0.0, (L - ramp_dist(vp, t1, t2)) / vp)

    @property
    def duration_s(self) -> float:
        """Total time from start to arrival (s)."""
        return self.t_up_s + self.t_cruise_s + self.t_down_s

    def eval(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return (s [m], s_dot [m/s], s_ddot [m/s^2]) at times ``t`` (s, 0 = start).

        Clamped to (0, 0, 0) for t < 0 and (L, 0, 0) for t >= duration_s.
        """
        t = _times(t)
        v = self.v_peak_mps
        v0 = self.v_start_mps
        ve = self.v_end_mps
        L = self.length_m
        t1 = self.t_up_s
        t2 = t1 + self.t_cruise_s
        t3 = t2 + self.t_down_s
        r1 = self._r1
        rp = self.ramp
        s = np.zeros_like(t)
        sd = np.zeros_like(t)
        sdd = np.zeros_like(t)
        s1 = t1 * (v0 + r1 * (v - v0))  # distance at the end of the start ramp

        if t1 > 0.0:
            m = (t >= 0.0) & (t < t1)
            if np.any(m):
                u = np.clip(t[m] / t1, 0.0, 1.0)
                s[m] = t1 * (v0 * u + (v - v0) * rp.integral(u))
                sd[m] = v0 + (v - v0) * rp.r(u)
                sdd[m] = ((v - v0) / t1) * rp.dr(u)
        m = (t >= t1) & (t < t2)
        if np.any(m):
            s[m] = s1 + v * (t[m] - t1)
            sd[m] = v
        if self.t_down_s > 0.0:
            m = (t >= t2) & (t < t3)
            if np.any(m):
                td = self.t_down_s
                tau = t[m] - t2
                u = np.clip(1.0 - tau / td, 0.0, 1.0)
                s2 = s1 + v * self.t_cruise_s
                s[m] = s2 + ve * tau + (v - ve) * td * (r1 - rp.integral(u))
                sd[m] = ve + (v - ve) * rp.r(u)
                sdd[m] = -((v - ve) / td) * rp.dr(u)
        m = t >= t3
        s[m] = L
        sd[m] = 0.0
        sdd[m] = 0.0
        np.clip(s, 0.0, L, out=s)
        return s, sd, sdd


# --------------------------------------------------------------------------------------
# desired state container
# --------------------------------------------------------------------------------------
@dataclass
class DesiredState:
    """Sampled desired state S_d plus yaw (local NED frame, see module docstring).

    Attributes: ``t_s`` (N,) s; ``pos_ned`` (N, 3) m; ``vel_ned`` (N, 3) m/s;
    ``acc_ned`` (N, 3) m/s^2; ``yaw_rad`` (N,) compass rad wrapped to (-pi, pi];
    ``yaw_rate_radps`` (N,) rad/s (positive = clockwise seen from above);
    ``segment`` (N,) int index of the trajectory segment each sample belongs to.
    """

    t_s: np.ndarray
    pos_ned: np.ndarray
    vel_ned: np.ndarray
    acc_ned: np.ndarray
    yaw_rad: np.ndarray
    yaw_rate_radps: np.ndarray
    segment: np.ndarray

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    @classmethod
    def empty(cls, n: int) -> DesiredState:
        """All-zero state with ``n`` samples."""
        return cls(
            t_s=np.zeros(n),
            pos_ned=np.zeros((n, 3)),
            vel_ned=np.zeros((n, 3)),
            acc_ned=np.zeros((n, 3)),
            yaw_rad=np.zeros(n),
            yaw_rate_radps=np.zeros(n),
            segment=np.zeros(n, dtype=int),
        )


# --------------------------------------------------------------------------------------
# segments
# --------------------------------------------------------------------------------------
def _path_speed(
    horiz_frac: float, vert_frac: float, v_cr: float, climb: float, sink: float
) -> float:
    """Largest path speed with horizontal speed <= v_cr and vertical speed <= climb (up,
    vert_frac < 0 in NED) or sink (down, vert_frac > 0).  Fractions are the components of
    the unit path direction."""
    v = math.inf
    if horiz_frac > 1e-12:
        v = min(v, v_cr / horiz_frac)
    if vert_frac < -1e-12:
        v = min(v, climb / -vert_frac)
    elif vert_frac > 1e-12:
        v = min(v, sink / vert_frac)
    if not math.isfinite(v):  # zero-length path
        v = v_cr
    return v


def _target_yaw(st: DesiredState, target_ne: np.ndarray, fallback_yaw: float) -> None:
    """Set ``st.yaw_rad`` / ``st.yaw_rate_radps`` in place so the nose points from the desired
    positions at ``target_ne``; ``fallback_yaw`` (rate 0) where the point is on the target."""
    dn = target_ne[0] - st.pos_ned[:, 0]
    de = target_ne[1] - st.pos_ned[:, 1]
    q = dn**2 + de**2
    ok = q > 1e-12
    st.yaw_rad = wrap_angle(np.where(ok, np.arctan2(de, dn), fallback_yaw))
    # d/dt atan2(de, dn) with d(dn)/dt = -v_n, d(de)/dt = -v_e
    num = -dn * st.vel_ned[:, 1] + de * st.vel_ned[:, 0]
    st.yaw_rate_radps = np.where(ok, num / np.where(ok, q, 1.0), 0.0)


class Segment:
    """Base class of trajectory segments.  Subclasses set ``duration_s``,
    ``start_position_ned``, ``start_yaw_rad``, ``end_position_ned`` and ``end_yaw_rad`` and
    implement ``sample(t_local)`` (t_local in s from the segment start; before the start /
    after the end the segment's start / end state at rest is returned)."""

    duration_s: float
    start_position_ned: np.ndarray
    start_yaw_rad: float
    end_position_ned: np.ndarray
    end_yaw_rad: float

    def sample(self, t_local: np.ndarray) -> DesiredState:  # pragma: no cover - abstract
        raise NotImplementedError


class Line(Segment):
    """Straight 3D line from ``start_ned`` to ``end_ned`` (NED m).

    The path speed along the line is the largest for which the horizontal speed is
    <= ``v_cr_mps`` and the vertical speed is <= ``climb_rate_mps`` (going up) or
    ``sink_rate_mps`` (going down); a vertical line flies at the climb/sink rate, a level
    line at v_cr.  Velocity = s_dot * unit vector, acceleration = s_ddot * unit vector.
    The course omega_d is the constant start bearing (``bearing_rad``; 0 for vertical lines).
    Yaw is constant ``yaw_rad`` (None -> 0.0), yaw rate 0, unless ``yaw_target_ne``
    (north, east m) is given: then the nose points from the desired position at the target
    (region of interest), with the yaw rate from exact differentiation of that bearing;
    where the desired point is (horizontally) on the target, ``yaw_rad`` is reported.

    ``v_start_mps`` / ``v_end_mps``: path speed (m/s along the line, <= the line's path
    speed) at the start / end, for chaining at speed (see ``SpeedProfile``).
    """

    def __init__(
        self,
        start_ned: Sequence[float],
        end_ned: Sequence[float],
        v_cr_mps: float = 5.0,
        climb_rate_mps: float = 2.0,
        sink_rate_mps: float = 1.5,
        ramp: str | Ramp = "cos",
        t_alter_up_s: float = 6.0,
        t_alter_down_s: float = 6.0,
        yaw_rad: float | None = None,
        v_start_mps: float = 0.0,
        v_end_mps: float = 0.0,
        yaw_target_ne: Sequence[float] | None = None,
    ) -> None:
        self.start_position_ned = _check_vec("start_ned", start_ned, 3)
        self.end_position_ned = _check_vec("end_ned", end_ned, 3)
        self.yaw_target_ne = (
            None if yaw_target_ne is None else _check_vec("yaw_target_ne", yaw_target_ne, 2)
        )
        v_cr = _check_positive("v_cr_mps", v_cr_mps)
        climb = _check_positive("climb_rate_mps", climb_rate_mps)
        sink = _check_positive("sink_rate_mps", sink_rate_mps)
        yaw = 0.0 if yaw_rad is None else _check_finite("yaw_rad", yaw_rad)
        delta = self.end_position_ned - self.start_position_ned
        length = float(np.linalg.norm(delta))
        self.length_m = length
        self.unit = delta / length if length > 0.0 else np.zeros(3)
        horiz = float(np.hypot(self.unit[0], self.unit[1]))
        self.path_speed_mps = _path_speed(horiz, float(self.unit[2]), v_cr, climb, sink)
        self.horizontal_fraction = horiz
        self.profile = SpeedProfile(
            length,
            self.path_speed_mps,
            ramp,
            t_alter_up_s,
            t_alter_down_s,
            v_start_mps=v_start_mps,
            v_end_mps=v_end_mps,
        )
        self.bearing_rad = bearing_rad(self.start_position_ned[:2], self.end_position_ned[:2])
        self.duration_s = self.profile.duration_s
        self.fixed_yaw_rad = yaw
        if self.yaw_target_ne is None:
            self.start_yaw_rad = float(wrap_angle(yaw))
            self.end_yaw_rad = self.start_yaw_rad
        else:
            self.start_yaw_rad = float(self.sample(np.array([-1.0])).yaw_rad[0])
            self.end_yaw_rad = float(self.sample(np.array([self.duration_s + 1.0])).yaw_rad[0])

    def sample(self, t_local: np.ndarray) -> DesiredState:
        """Desired state at segment-local times ``t_local`` (s)."""
        t = _times(t_local)
        s, sd, sdd = self.profile.eval(t)
        st = DesiredState.empty(t.size)
        st.t_s = t.copy()
        st.pos_ned = self.start_position_ned + s[:, None] * self.unit
        st.vel_ned = sd[:, None] * self.unit
        st.acc_ned = sdd[:, None] * self.unit
        # exact end point (no rounding from start + L * unit)
        st.pos_ned[t >= self.duration_s] = self.end_position_ned
        if self.yaw_target_ne is None:
            st.yaw_rad[:] = self.start_yaw_rad
        else:
            _target_yaw(st, self.yaw_target_ne, self.fixed_yaw_rad)
        return st


class Arc(Segment):
    """Arc (optionally a helix) around ``center_ne`` (north, east m) starting at
    ``start_ned``, sweeping ``angle_rad`` > 0 in direction ``dir``.

    ``dir`` = +1: clockwise seen from above (bearing from the centre increases), -1:
    counter-clockwise (paper footnote 1).  Radius r = horizontal distance start -> centre.
    Following the paper, omega_circle = pi + omega_start + dir * int(v / r) dt is the
    bearing from the centre to the desired point (omega_start = bearing start -> centre),
    and the flight direction is omega_d = omega_circle + dir * pi / 2.  (The paper prints
    "pi * dir", but the tangent of a circle is perpendicular to the radius, i.e. pi/2.)

    If ``end_down_m`` is given the down coordinate changes linearly with arc length to
    ``end_down_m`` (helix); the path speed is then limited like ``Line`` by v_cr
    (horizontal) and climb/sink rate (vertical).  Position is computed analytically as
    centre + r (cos omega_circle, sin omega_circle); velocity = s_dot * tangent;
    acceleration = s_ddot * tangent + centripetal (v_h^2 / r towards the centre).

    ``yaw_mode``:
      * "fixed": constant ``yaw_rad`` (None -> 0.0), yaw rate 0;
      * "tangent": nose along the flight direction omega_d, rate dir * v_h / r;
      * "centre": geocentric, nose at the centre, psi = omega_circle + pi, rate dir * v_h / r;
      * "target": nose at ``target_ne`` from the desired position, rate by exact
        differentiation of the bearing.  Where the desired point coincides with the target
        the bearing is undefined; yaw 0 and rate 0 are reported there.

    ``v_start_mps`` / ``v_end_mps``: path speed (m/s, <= the arc's path speed) at the start /
    end (see ``SpeedProfile``); equal to the path speed for a constant-speed corner arc.
    """

    def __init__(
        self,
        start_ned: Sequence[float],
        center_ne: Sequence[float],
        angle_rad: float,
        dir: int,
        v_cr_mps: float = 5.0,
        ramp: str | Ramp = "cos",
        t_alter_up_s: float = 6.0,
        t_alter_down_s: float = 6.0,
        end_down_m: float | None = None,
        climb_rate_mps: float = 2.0,
        sink_rate_mps: float = 1.5,
        yaw_mode: str = "fixed",
        target_ne: Sequence[float] | None = None,
        yaw_rad: float | None = None,
        v_start_mps: float = 0.0,
        v_end_mps: float = 0.0,
    ) -> None:
        self.start_position_ned = _check_vec("start_ned", start_ned, 3)
        self.center_ne = _check_vec("center_ne", center_ne, 2)
        self.angle_rad = _check_positive("angle_rad", angle_rad)
        self.dir = _check_dir(dir)
        v_cr = _check_positive("v_cr_mps", v_cr_mps)
        climb = _check_positive("climb_rate_mps", climb_rate_mps)
        sink = _check_positive("sink_rate_mps", sink_rate_mps)
        if yaw_mode not in YAW_MODES:
            raise ValueError(f"yaw_mode: must be one of {', '.join(YAW_MODES)} (got {yaw_mode!r})")
        self.yaw_mode = yaw_mode
        self.target_ne = None if target_ne is None else _check_vec("target_ne", target_ne, 2)
        if yaw_mode == "target" and self.target_ne is None:
            raise ValueError("target_ne: required when yaw_mode is 'target'")
        self.fixed_yaw_rad = 0.0 if yaw_rad is None else _check_finite("yaw_rad", yaw_rad)

        self.radius_m = _check_positive(
            "radius_m", float(np.hypot(*(self.start_position_ned[:2] - self.center_ne)))
        )
        start_down = float(self.start_position_ned[2])
        end_down = start_down if end_down_m is None else _check_finite("end_down_m", end_down_m)
        self.start_down_m = start_down
        self.end_down_m = end_down
        horiz_len = self.radius_m * self.angle_rad
        dz = end_down - start_down
        length = math.hypot(horiz_len, dz)
        self.length_m = length
        self._h = horiz_len / length  # horizontal fraction of path length
        self._vz = dz / length  # down fraction of path length
        self.path_speed_mps = _path_speed(self._h, self._vz, v_cr, climb, sink)
        self.profile = SpeedProfile(
            length,
            self.path_speed_mps,
            ramp,
            t_alter_up_s,
            t_alter_down_s,
            v_start_mps=v_start_mps,
            v_end_mps=v_end_mps,
        )
        # omega_start: bearing from the start point to the centre
        self.omega_start_rad = bearing_rad(self.start_position_ned[:2], self.center_ne)
        # bearing from centre to the start point
        self.omega_circle0_rad = math.pi + self.omega_start_rad
        self.duration_s = self.profile.duration_s

        end_omega = self.omega_circle0_rad + self.dir * self.angle_rad
        self.end_position_ned = np.array(
            [
                self.center_ne[0] + self.radius_m * math.cos(end_omega),
                self.center_ne[1] + self.radius_m * math.sin(end_omega),
                end_down,
            ]
        )
        st0 = self.sample(np.array([-1.0]))
        st1 = self.sample(np.array([self.duration_s + 1.0]))
        self.start_yaw_rad = float(st0.yaw_rad[0])
        self.end_yaw_rad = float(st1.yaw_rad[0])

    def sample(self, t_local: np.ndarray) -> DesiredState:
        """Desired state at segment-local times ``t_local`` (s)."""
        t = _times(t_local)
        s, sd, sdd = self.profile.eval(t)
        r = self.radius_m
        d = self.dir
        h = self._h
        omega = self.omega_circle0_rad + d * (s * h) / r  # bearing centre -> point
        cw, sw = np.cos(omega), np.sin(omega)
        # horizontal unit tangent in the flight direction (bearing omega + d*pi/2)
        tan_n, tan_e = -d * sw, d * cw
        vh = sd * h  # horizontal speed
        st = DesiredState.empty(t.size)
        st.t_s = t.copy()
        st.pos_ned[:, 0] = self.center_ne[0] + r * cw
        st.pos_ned[:, 1] = self.center_ne[1] + r * sw
        st.pos_ned[:, 2] = self.start_down_m + s * self._vz
        st.vel_ned[:, 0] = vh * tan_n
        st.vel_ned[:, 1] = vh * tan_e
        st.vel_ned[:, 2] = sd * self._vz
        a_c = vh**2 / r
        st.acc_ned[:, 0] = sdd * h * tan_n - a_c * cw
        st.acc_ned[:, 1] = sdd * h * tan_e - a_c * sw
        st.acc_ned[:, 2] = sdd * self._vz
        omega_rate = d * vh / r
        if self.yaw_mode == "fixed":
            st.yaw_rad[:] = self.fixed_yaw_rad
        elif self.yaw_mode == "tangent":
            st.yaw_rad = omega + d * 0.5 * np.pi
            st.yaw_rate_radps = omega_rate
        elif self.yaw_mode == "centre":
            st.yaw_rad = omega + np.pi
            st.yaw_rate_radps = omega_rate
        else:  # target
            assert self.target_ne is not None
            _target_yaw(st, self.target_ne, 0.0)
        st.yaw_rad = wrap_angle(st.yaw_rad)
        return st


class Circle(Arc):
    """Full circle(s): an ``Arc`` of angle 2*pi*turns around ``center_ne`` (north, east m)
    with radius ``radius_m`` at constant down coordinate ``down_m``, starting at the point
    whose bearing from the centre is ``start_bearing_rad``.  ``dir`` as in ``Arc``."""

    def __init__(
        self,
        center_ne: Sequence[float],
        radius_m: float,
        turns: float,
        dir: int,
        start_bearing_rad: float,
        down_m: float,
        v_cr_mps: float = 5.0,
        ramp: str | Ramp = "cos",
        t_alter_up_s: float = 6.0,
        t_alter_down_s: float = 6.0,
        yaw_mode: str = "fixed",
        target_ne: Sequence[float] | None = None,
        yaw_rad: float | None = None,
    ) -> None:
        c = _check_vec("center_ne", center_ne, 2)
        r = _check_positive("radius_m", radius_m)
        n_turns = _check_positive("turns", turns)
        b = _check_finite("start_bearing_rad", start_bearing_rad)
        down = _check_finite("down_m", down_m)
        start = [c[0] + r * math.cos(b), c[1] + r * math.sin(b), down]
        self.turns = n_turns
        super().__init__(
            start,
            c,
            2.0 * math.pi * n_turns,
            dir,
            v_cr_mps=v_cr_mps,
            ramp=ramp,
            t_alter_up_s=t_alter_up_s,
            t_alter_down_s=t_alter_down_s,
            yaw_mode=yaw_mode,
            target_ne=target_ne,
            yaw_rad=yaw_rad,
        )


class GeocentricCircle(Circle):
    """The paper's geocentric circle (Figs. 11, 14): a ``Circle`` whose nose (camera) keeps
    pointing at the centre (yaw_mode "centre"), or at ``target_ne`` if one is given
    (yaw_mode "target")."""

    def __init__(
        self,
        center_ne: Sequence[float],
        radius_m: float,
        turns: float,
        dir: int,
        start_bearing_rad: float,
        down_m: float,
        v_cr_mps: float = 5.0,
        ramp: str | Ramp = "cos",
        t_alter_up_s: float = 6.0,
        t_alter_down_s: float = 6.0,
        yaw_mode: str | None = None,
        target_ne: Sequence[float] | None = None,
        yaw_rad: float | None = None,
    ) -> None:
        if yaw_mode is None:
            yaw_mode = "centre" if target_ne is None else "target"
        super().__init__(
            center_ne,
            radius_m,
            turns,
            dir,
            start_bearing_rad,
            down_m,
            v_cr_mps=v_cr_mps,
            ramp=ramp,
            t_alter_up_s=t_alter_up_s,
            t_alter_down_s=t_alter_down_s,
            yaw_mode=yaw_mode,
            target_ne=target_ne,
            yaw_rad=yaw_rad,
        )


class Hold(Segment):
    """Stand still at ``position_ned`` (NED m) for ``duration_s`` (s) with yaw ``yaw_rad``."""

    def __init__(
        self, position_ned: Sequence[float], duration_s: float, yaw_rad: float = 0.0
    ) -> None:
        self.start_position_ned = _check_vec("position_ned", position_ned, 3)
        self.end_position_ned = self.start_position_ned.copy()
        self.duration_s = _check_nonneg("duration_s", duration_s)
        self.start_yaw_rad = float(wrap_angle(_check_finite("yaw_rad", yaw_rad)))
        self.end_yaw_rad = self.start_yaw_rad

    def sample(self, t_local: np.ndarray) -> DesiredState:
        """Desired state at segment-local times ``t_local`` (s)."""
        t = _times(t_local)
        st = DesiredState.empty(t.size)
        st.t_s = t.copy()
        st.pos_ned[:] = self.start_position_ned
        st.yaw_rad[:] = self.start_yaw_rad
        return st


# --------------------------------------------------------------------------------------
# fly-through corners (line - arc - line blends)
# --------------------------------------------------------------------------------------
CORNER_MIN_TURN_RAD: float = math.radians(1.0)
CORNER_MAX_TURN_RAD: float = math.radians(175.0)
CORNER_MAX_LEG_FRACTION: float = 0.5
_MIN_CORNER_RADIUS_M = 1e-3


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
    a = _check_vec("a_ned", a_ned, 3)
    b = _check_vec("b_ned", b_ned, 3)
    c = _check_vec("c_ned", c_ned, 3)
    r = _check_nonneg("radius_m", radius_m)
    frac = _check_positive("max_leg_fraction", max_leg_fraction)
    d1 = b[:2] - a[:2]
    d2 = c[:2] - b[:2]
    l1 = float(np.hypot(*d1))
    l2 = float(np.hypot(*d2))
    none = (b.copy(), None, b.copy())
    if r <= 0.0 or l1 <= 1e-9 or l2 <= 1e-9:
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


def corner_speed_mps(radius_m: float, v_cr_mps: float, lat_acc_mps2: float = 2.5) -> float:
    """Horizontal speed (m/s) through a corner arc of radius ``radius_m`` (m):
    min(v_cr, sqrt(a_lat_max * r)) so the centripetal acceleration stays <= ``lat_acc_mps2``
    (m/s^2)."""
    r = _check_positive("radius_m", radius_m)
    v = _check_positive("v_cr_mps", v_cr_mps)
    a = _check_positive("lat_acc_mps2", lat_acc_mps2)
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
    h = _check_nonneg("horizontal_m", horizontal_m)
    dz = _check_finite("down_m", down_m)
    length = math.hypot(h, dz)
    if h <= 0.0 or length <= 0.0:
        return 0.0
    hf, vf = h / length, dz / length
    return _path_speed(hf, vf, v_cr_mps, climb_rate_mps, sink_rate_mps) * hf


@dataclass(frozen=True)
class SpeedLimits:
    """Speed limits of a leg: horizontal cruise ``v_cr_mps``, ``climb_rate_mps``,
    ``sink_rate_mps`` (all m/s, > 0)."""

    v_cr_mps: float = 5.0
    climb_rate_mps: float = 2.0
    sink_rate_mps: float = 1.5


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
    lat_acc_mps2: float = 2.5,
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
    ramp: str | Ramp = "cos",
    t_alter_up_s: float = 6.0,
    t_alter_down_s: float = 6.0,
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
    s = _check_vec("start_ned", start_ned, 3)
    e = _check_vec("end_ned", end_ned, 3)
    v_in = _check_nonneg("v_start_h_mps", v_start_h_mps)
    lim = _limits_tuple(limits)
    yaw = _check_finite("yaw_rad", yaw_rad)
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


# --------------------------------------------------------------------------------------
# trajectory
# --------------------------------------------------------------------------------------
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
        t = _times(t_s)
        idx = np.searchsorted(self.end_times_s, t, side="right")
        idx = np.clip(idx, 0, len(self.segments) - 1)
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
        rate = _check_positive("rate_hz", rate_hz)
        dur = self.duration_s
        n = int(math.floor(dur * rate + 1e-9)) + 1
        t = np.arange(n, dtype=float) / rate
        if dur - t[-1] > 1e-9:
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
        v_cr_mps: float = 5.0,
        climb_rate_mps: float = 2.0,
        sink_rate_mps: float = 1.5,
        ramp: str | Ramp = "cos",
        t_alter_s: float = 6.0,
        t_alter_up_s: float | None = None,
        t_alter_down_s: float | None = None,
    ) -> None:
        self._pos = _check_vec("start_ned", start_ned, 3)
        self._yaw = _check_finite("yaw_rad", yaw_rad)
        t_alter = _check_nonneg("t_alter_s", t_alter_s)
        self._defaults = {
            "v_cr_mps": _check_positive("v_cr_mps", v_cr_mps),
            "climb_rate_mps": _check_positive("climb_rate_mps", climb_rate_mps),
            "sink_rate_mps": _check_positive("sink_rate_mps", sink_rate_mps),
            "ramp": _as_ramp(ramp),
            "t_alter_up_s": t_alter
            if t_alter_up_s is None
            else _check_nonneg("t_alter_up_s", t_alter_up_s),
            "t_alter_down_s": t_alter
            if t_alter_down_s is None
            else _check_nonneg("t_alter_down_s", t_alter_down_s),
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
            t_alter = _check_nonneg("t_alter_s", overrides["t_alter_s"])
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
        corner_lat_acc_mps2: float = 2.5,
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
        radius = _check_nonneg("corner_radius_m", corner_radius_m)
        lat_acc = _check_positive("corner_lat_acc_mps2", corner_lat_acc_mps2)
        limits = SpeedLimits(p["v_cr_mps"], p["climb_rate_mps"], p["sink_rate_mps"])
        pts = [_check_vec(f"points[{i}]", q, 3) for i, q in enumerate(points)]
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
        d = _check_vec("offset", [d_north, d_east, d_up], 3)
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
        return self._push(
            Arc(
                self._pos,
                center_ne,
                angle_rad,
                dir,
                v_cr_mps=p["v_cr_mps"],
                ramp=p["ramp"],
                t_alter_up_s=p["t_alter_up_s"],
                t_alter_down_s=p["t_alter_down_s"],
                end_down_m=end_down_m,
                climb_rate_mps=p["climb_rate_mps"],
                sink_rate_mps=p["sink_rate_mps"],
                yaw_mode=yaw_mode,
                target_ne=target_ne,
                yaw_rad=p["yaw_rad"],
            )
        )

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
        c = _check_vec("center_ne", center_ne, 2)
        if yaw_mode is None:
            if target_ne is not None:
                yaw_mode = "target"
            elif geocentric:
                yaw_mode = "centre"
            else:
                yaw_mode = "fixed"
        radius = float(np.hypot(*(self._pos[:2] - c)))
        start_bearing = bearing_rad(c, self._pos[:2])
        return self._push(
            Circle(
                c,
                radius,
                turns,
                dir,
                start_bearing,
                float(self._pos[2]),
                v_cr_mps=p["v_cr_mps"],
                ramp=p["ramp"],
                t_alter_up_s=p["t_alter_up_s"],
                t_alter_down_s=p["t_alter_down_s"],
                yaw_mode=yaw_mode,
                target_ne=target_ne,
                yaw_rad=p["yaw_rad"],
            )
        )

    def hold(self, duration_s: float, yaw_rad: float | None = None) -> TrajectoryBuilder:
        """Stand still at the current point for ``duration_s`` (s)."""
        yaw = self._yaw if yaw_rad is None else yaw_rad
        return self._push(Hold(self._pos, duration_s, yaw))

    def build(self) -> Trajectory:
        """Return the ``Trajectory`` of all segments added so far."""
        return Trajectory(self._segments)
