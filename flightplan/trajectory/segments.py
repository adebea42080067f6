"""Straight segments: the ``Segment`` base, ``Line`` (with climb/sink limits and an optional
yaw target) and ``Hold``.  Local NED metres, compass yaw in rad, times in s."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import checks
from ..angles import wrap_angle
from .profile import SpeedProfile
from .ramps import DEFAULT_RAMP, DEFAULT_T_ALTER_S, Ramp
from .state import DesiredState, bearing_rad, path_speed_mps, point_yaw_at, sample_times

#: the speed limits (m/s) a segment gets unless told otherwise: horizontal cruise speed v_cr,
#: climb rate (up) and sink rate (down)
DEFAULT_V_CR_MPS: float = 5.0
DEFAULT_CLIMB_RATE_MPS: float = 2.0
DEFAULT_SINK_RATE_MPS: float = 1.5


def checked_limits(
    v_cr_mps: float, climb_rate_mps: float, sink_rate_mps: float
) -> tuple[float, float, float]:
    """The speed limits (m/s) horizontal v_cr, climb rate and sink rate, each checked > 0."""
    return (
        checks.positive("v_cr_mps", v_cr_mps),
        checks.positive("climb_rate_mps", climb_rate_mps),
        checks.positive("sink_rate_mps", sink_rate_mps),
    )


def limited_profile(
    length_m: float,
    horiz_frac: float,
    down_frac: float,
    limits: tuple[float, float, float],
    ramp: str | Ramp,
    t_alter_up_s: float,
    t_alter_down_s: float,
    v_start_mps: float,
    v_end_mps: float,
) -> SpeedProfile:
    """Speed profile along a path of ``length_m`` (m) whose unit direction has the horizontal
    and down components ``horiz_frac`` / ``down_frac``, cruising at the largest path speed the
    ``limits`` (v_cr, climb, sink; m/s) allow (``path_speed_mps``)."""
    return SpeedProfile(
        length_m,
        path_speed_mps(horiz_frac, down_frac, *limits),
        ramp,
        t_alter_up_s,
        t_alter_down_s,
        v_start_mps=v_start_mps,
        v_end_mps=v_end_mps,
    )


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
        v_cr_mps: float = DEFAULT_V_CR_MPS,
        climb_rate_mps: float = DEFAULT_CLIMB_RATE_MPS,
        sink_rate_mps: float = DEFAULT_SINK_RATE_MPS,
        ramp: str | Ramp = DEFAULT_RAMP,
        t_alter_up_s: float = DEFAULT_T_ALTER_S,
        t_alter_down_s: float = DEFAULT_T_ALTER_S,
        yaw_rad: float | None = None,
        v_start_mps: float = 0.0,
        v_end_mps: float = 0.0,
        yaw_target_ne: Sequence[float] | None = None,
    ) -> None:
        self.start_position_ned = checks.vector("start_ned", start_ned, 3)
        self.end_position_ned = checks.vector("end_ned", end_ned, 3)
        self.yaw_target_ne = (
            None if yaw_target_ne is None else checks.vector("yaw_target_ne", yaw_target_ne, 2)
        )
        limits = checked_limits(v_cr_mps, climb_rate_mps, sink_rate_mps)
        yaw = 0.0 if yaw_rad is None else checks.finite("yaw_rad", yaw_rad)
        delta = self.end_position_ned - self.start_position_ned
        length = float(np.linalg.norm(delta))
        self.length_m = length
        self.unit = delta / length if length > 0.0 else np.zeros(3)
        horiz = float(np.hypot(self.unit[0], self.unit[1]))
        self.horizontal_fraction = horiz
        self.down_fraction = float(self.unit[2])
        self.profile = limited_profile(length, horiz, self.down_fraction, limits, ramp,
                                       t_alter_up_s, t_alter_down_s, v_start_mps, v_end_mps)
        self.path_speed_mps = self.profile.v_cr_mps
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
        t = sample_times(t_local)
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
            point_yaw_at(st, self.yaw_target_ne, self.fixed_yaw_rad)
        return st


class Hold(Segment):
    """Stand still at ``position_ned`` (NED m) for ``duration_s`` (s) with yaw ``yaw_rad``."""

    def __init__(
        self, position_ned: Sequence[float], duration_s: float, yaw_rad: float = 0.0
    ) -> None:
        self.start_position_ned = checks.vector("position_ned", position_ned, 3)
        self.end_position_ned = self.start_position_ned.copy()
        self.duration_s = checks.non_negative("duration_s", duration_s)
        self.start_yaw_rad = float(wrap_angle(checks.finite("yaw_rad", yaw_rad)))
        self.end_yaw_rad = self.start_yaw_rad

    def sample(self, t_local: np.ndarray) -> DesiredState:
        """Desired state at segment-local times ``t_local`` (s)."""
        t = sample_times(t_local)
        st = DesiredState.empty(t.size)
        st.t_s = t.copy()
        st.pos_ned[:] = self.start_position_ned
        st.yaw_rad[:] = self.start_yaw_rad
        return st


# --------------------------------------------------------------------------------------
