"""Arcs around a centre: ``Arc`` (optionally a helix), ``Circle`` and the paper's
``GeocentricCircle`` (Figs. 11, 14), with the yaw modes of ``YAW_MODES``.  Local NED metres,
compass angles in rad, times in s."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import checks
from ..angles import wrap_angle
from .ramps import DEFAULT_RAMP, DEFAULT_T_ALTER_S, Ramp
from .segments import (
    DEFAULT_CLIMB_RATE_MPS,
    DEFAULT_SINK_RATE_MPS,
    DEFAULT_V_CR_MPS,
    Segment,
    checked_limits,
    limited_profile,
)
from .state import DesiredState, bearing_rad, point_yaw_at, sample_times

YAW_MODES: tuple[str, ...] = ("fixed", "tangent", "centre", "target")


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
        v_cr_mps: float = DEFAULT_V_CR_MPS,
        ramp: str | Ramp = DEFAULT_RAMP,
        t_alter_up_s: float = DEFAULT_T_ALTER_S,
        t_alter_down_s: float = DEFAULT_T_ALTER_S,
        end_down_m: float | None = None,
        climb_rate_mps: float = DEFAULT_CLIMB_RATE_MPS,
        sink_rate_mps: float = DEFAULT_SINK_RATE_MPS,
        yaw_mode: str = "fixed",
        target_ne: Sequence[float] | None = None,
        yaw_rad: float | None = None,
        v_start_mps: float = 0.0,
        v_end_mps: float = 0.0,
    ) -> None:
        self.start_position_ned = checks.vector("start_ned", start_ned, 3)
        self.center_ne = checks.vector("center_ne", center_ne, 2)
        self.angle_rad = checks.positive("angle_rad", angle_rad)
        self.dir = checks.direction("dir", dir)
        limits = checked_limits(v_cr_mps, climb_rate_mps, sink_rate_mps)
        if yaw_mode not in YAW_MODES:
            raise ValueError(f"yaw_mode: must be one of {', '.join(YAW_MODES)} (got {yaw_mode!r})")
        self.yaw_mode = yaw_mode
        self.target_ne = None if target_ne is None else checks.vector("target_ne", target_ne, 2)
        if yaw_mode == "target" and self.target_ne is None:
            raise ValueError("target_ne: required when yaw_mode is 'target'")
        self.fixed_yaw_rad = 0.0 if yaw_rad is None else checks.finite("yaw_rad", yaw_rad)

        self.radius_m = checks.positive(
            "radius_m", float(np.hypot(*(self.start_position_ned[:2] - self.center_ne)))
        )
        start_down = float(self.start_position_ned[2])
        end_down = start_down if end_down_m is None else checks.finite("end_down_m", end_down_m)
        self.start_down_m = start_down
        self.end_down_m = end_down
        horiz_len = self.radius_m * self.angle_rad
        dz = end_down - start_down
        length = math.hypot(horiz_len, dz)
        self.length_m = length
        # horizontal and down fractions of the path length (the unit tangent's components)
        self.horizontal_fraction = horiz_len / length
        self.down_fraction = dz / length
        self.profile = limited_profile(length, self.horizontal_fraction, self.down_fraction,
                                       limits, ramp, t_alter_up_s, t_alter_down_s,
                                       v_start_mps, v_end_mps)
        self.path_speed_mps = self.profile.v_cr_mps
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
        t = sample_times(t_local)
        s, sd, sdd = self.profile.eval(t)
        r = self.radius_m
        d = self.dir
        h = self.horizontal_fraction
        omega = self.omega_circle0_rad + d * (s * h) / r  # bearing centre -> point
        cw, sw = np.cos(omega), np.sin(omega)
        # horizontal unit tangent in the flight direction (bearing omega + d*pi/2)
        tan_n, tan_e = -d * sw, d * cw
        vh = sd * h  # horizontal speed
        st = DesiredState.empty(t.size)
        st.t_s = t.copy()
        st.pos_ned[:, 0] = self.center_ne[0] + r * cw
        st.pos_ned[:, 1] = self.center_ne[1] + r * sw
        st.pos_ned[:, 2] = self.start_down_m + s * self.down_fraction
        st.vel_ned[:, 0] = vh * tan_n
        st.vel_ned[:, 1] = vh * tan_e
        st.vel_ned[:, 2] = sd * self.down_fraction
        a_c = vh**2 / r
        st.acc_ned[:, 0] = sdd * h * tan_n - a_c * cw
        st.acc_ned[:, 1] = sdd * h * tan_e - a_c * sw
        st.acc_ned[:, 2] = sdd * self.down_fraction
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
            point_yaw_at(st, self.target_ne, 0.0)
        st.yaw_rad = wrap_angle(st.yaw_rad)
        return st


class Circle(Arc):
    """Full circle(s): an ``Arc`` of angle 2*pi*turns around ``center_ne`` (north, east m)
    with radius ``radius_m`` at constant down coordinate ``down_m``, starting at the point
    whose bearing from the centre is ``start_bearing_rad``.  ``dir`` as in ``Arc``.
    ``yaw_mode`` None takes the class's default (``default_yaw_mode``: "fixed")."""

    def __init__(
        self,
        center_ne: Sequence[float],
        radius_m: float,
        turns: float,
        dir: int,
        start_bearing_rad: float,
        down_m: float,
        v_cr_mps: float = DEFAULT_V_CR_MPS,
        ramp: str | Ramp = DEFAULT_RAMP,
        t_alter_up_s: float = DEFAULT_T_ALTER_S,
        t_alter_down_s: float = DEFAULT_T_ALTER_S,
        yaw_mode: str | None = None,
        target_ne: Sequence[float] | None = None,
        yaw_rad: float | None = None,
    ) -> None:
        c = checks.vector("center_ne", center_ne, 2)
        r = checks.positive("radius_m", radius_m)
        n_turns = checks.positive("turns", turns)
        b = checks.finite("start_bearing_rad", start_bearing_rad)
        down = checks.finite("down_m", down_m)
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
            yaw_mode=self.default_yaw_mode(target_ne) if yaw_mode is None else yaw_mode,
            target_ne=target_ne,
            yaw_rad=yaw_rad,
        )

    @staticmethod
    def default_yaw_mode(target_ne: Sequence[float] | None) -> str:
        """The yaw mode flown when none is given: a plain circle keeps its yaw fixed."""
        return "fixed"


class GeocentricCircle(Circle):
    """The paper's geocentric circle (Figs. 11, 14): a ``Circle`` whose nose (camera) keeps
    pointing at the centre (yaw_mode "centre"), or at ``target_ne`` if one is given
    (yaw_mode "target"); an explicit ``yaw_mode`` overrides that."""

    @staticmethod
    def default_yaw_mode(target_ne: Sequence[float] | None) -> str:
        """"centre" (nose on the centre), or "target" when a ``target_ne`` is given."""
        return "centre" if target_ne is None else "target"
