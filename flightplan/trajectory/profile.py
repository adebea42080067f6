"""Arc-length speed profile s(t) along a path, shaped by a ramp of Fig. 5 (m, m/s, m/s^2)."""

from __future__ import annotations

import numpy as np

from .. import checks
from .ramps import DEFAULT_RAMP, DEFAULT_T_ALTER_S, Ramp, as_ramp
from .state import sample_times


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
        ramp: str | Ramp = DEFAULT_RAMP,
        t_alter_up_s: float = DEFAULT_T_ALTER_S,
        t_alter_down_s: float = DEFAULT_T_ALTER_S,
        v_start_mps: float = 0.0,
        v_end_mps: float = 0.0,
    ) -> None:
        self.length_m = checks.non_negative("length_m", length_m)
        self.v_cr_mps = checks.positive("v_cr_mps", v_cr_mps)
        self.ramp = as_ramp(ramp)
        v0 = checks.speed_upto("v_start_mps", v_start_mps, self.v_cr_mps)
        ve = checks.speed_upto("v_end_mps", v_end_mps, self.v_cr_mps)
        self.v_start_mps = v0
        self.v_end_mps = ve
        t_up = checks.non_negative("t_alter_up_s", t_alter_up_s)
        t_dn = checks.non_negative("t_alter_down_s", t_alter_down_s)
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
        t = sample_times(t)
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

