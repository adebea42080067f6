"""A cruise-speed change in the middle of a leg (MAV_CMD_DO_CHANGE_SPEED as a command).

The rest of the leg keeps its path (line, arc, circle) and only its speed profile changes:
from the path speed the vehicle has now, v_0, the speed goes to the new cruise speed v_1 with
the paper's velocity ramp over t_alter (Puls & Hein, section VI.C, Fig. 5),
v = v_0 + (v_1 - v_0) r(tau / t_alter), up or down, then cruises at v_1 and ramps to the
leg's end speed as before. A speed step never happens (unless the ramp is "jump").

``change_trajectory_speed`` re-times the segment flown at a given time and returns a new
``Trajectory`` whose time 0 is the same as the old one's, so the caller keeps its start time.
Pure: no MAVLink, no modes.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from . import trajectory
from .trajectory.state import path_speed_mps

__all__ = ["RampedProfile", "change_trajectory_speed"]

# a leg steeper than this horizontal fraction counts as vertical: no cruise speed to change
_MIN_HORIZONTAL_FRACTION = 1e-6
# below this new cruise speed (m/s) a change is not flown; slack (m) of the fit check
_MIN_CRUISE_MPS = 0.05
_FIT_SLACK_M = 1e-9


class RampedProfile:
    """Arc-length profile of the rest of a path, as ``trajectory.SpeedProfile.eval``.

    Starts (t = 0) at arc length ``s0_m`` with path speed ``v0_mps``, ramps to ``v1_mps``
    over ``t_alter_s`` (up or down), cruises, and ramps down to ``v_end_mps`` over
    ``t_alter_s`` to arrive at ``length_m``. ``v1_mps`` is lowered if the rest is too short
    for both ramps; ``ok`` is False if not even that fits (the caller keeps the old profile).
    """

    def __init__(self, length_m: float, s0_m: float, v0_mps: float, v1_mps: float,
                 ramp: str, t_alter_s: float, v_end_mps: float = 0.0) -> None:
        self.ramp = trajectory.get_ramp(ramp)
        t_a = 0.0 if self.ramp.is_step else max(0.0, float(t_alter_s))
        r1 = self.ramp.integral_1
        self.length_m, self.s0_m = float(length_m), float(s0_m)
        self.v0, self.ve, self.t_a, self.r1 = float(v0_mps), float(v_end_mps), t_a, r1
        self.v_end_mps = self.ve
        rest = self.length_m - self.s0_m

        def ramps_m(v1: float) -> float:
            return t_a * (self.v0 + r1 * (v1 - self.v0)) + t_a * (self.ve + r1 * (v1 - self.ve))

        v1 = float(v1_mps)
        if ramps_m(v1) > rest and t_a > 0.0:
            v1 = (rest / t_a - (1.0 - r1) * (self.v0 + self.ve)) / (2.0 * r1)
        self.ok = (rest > 0.0 and v1 > max(_MIN_CRUISE_MPS, self.ve)
                   and ramps_m(v1) <= rest + _FIT_SLACK_M)
        self.v1 = v1
        self.t_cruise_s = max(0.0, (rest - ramps_m(v1)) / v1) if v1 > 0 else 0.0
        self.duration_s = 2.0 * t_a + self.t_cruise_s

    def eval(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s m, s_dot m/s, s_ddot m/s^2) at times ``t`` (s from the change); (L, 0, 0) after
        the end, as ``SpeedProfile``."""
        t = np.maximum(np.atleast_1d(np.asarray(t, dtype=float)).reshape(-1), 0.0)
        rp, t_a, r1 = self.ramp, self.t_a, self.r1
        v0, v1, ve = self.v0, self.v1, self.ve
        s = np.zeros_like(t)
        sd = np.zeros_like(t)
        sdd = np.zeros_like(t)
        t2 = t_a + self.t_cruise_s
        s1 = self.s0_m + t_a * (v0 + r1 * (v1 - v0))
        if t_a > 0.0:
            m = t < t_a
            u = t[m] / t_a
            s[m] = self.s0_m + t_a * (v0 * u + (v1 - v0) * rp.integral(u))
            sd[m] = v0 + (v1 - v0) * rp.r(u)
            sdd[m] = (v1 - v0) / t_a * rp.dr(u)
        m = (t >= t_a) & (t < t2)
        s[m] = s1 + v1 * (t[m] - t_a)
        sd[m] = v1
        if t_a > 0.0:
            m = (t >= t2) & (t < self.duration_s)
            tau = t[m] - t2
            u = np.clip(1.0 - tau / t_a, 0.0, 1.0)
            s[m] = s1 + v1 * self.t_cruise_s + ve * tau + (v1 - ve) * t_a * (r1 - rp.integral(u))
            sd[m] = ve + (v1 - ve) * rp.r(u)
            sdd[m] = -(v1 - ve) / t_a * rp.dr(u)
        m = t >= self.duration_s
        s[m], sd[m], sdd[m] = self.length_m, 0.0, 0.0
        np.clip(s, 0.0, self.length_m, out=s)
        return s, sd, sdd


def _path_speed(seg: trajectory.Line | trajectory.Arc, v_cr_mps: float, climb_mps: float,
                sink_mps: float) -> float:
    """Path speed of ``seg`` with horizontal cruise speed ``v_cr_mps``; 0: no horizontal part."""
    if seg.horizontal_fraction < _MIN_HORIZONTAL_FRACTION:
        return 0.0
    return path_speed_mps(seg.horizontal_fraction, seg.down_fraction, v_cr_mps, climb_mps,
                          sink_mps)


def change_trajectory_speed(traj: trajectory.Trajectory, t_local_s: float, v_cr_mps: float,
                            climb_mps: float, sink_mps: float, ramp: str,
                            t_alter_s: float) -> trajectory.Trajectory | None:
    """``traj`` with the segment flown at ``t_local_s`` (s from its start) re-timed from then
    on to horizontal cruise speed ``v_cr_mps`` (later segments unchanged). None if there is
    nothing to change: a hold, a vertical line, a segment already ending or ended."""
    if not math.isfinite(t_local_s) or t_local_s >= traj.duration_s:
        return None
    k = int(np.clip(np.searchsorted(traj.end_times_s, t_local_s, side="right"), 0,
                    len(traj.segments) - 1))
    seg = traj.segments[k]
    t_seg = t_local_s - float(traj.start_times_s[k])
    t_in = t_seg
    before = seg
    if isinstance(seg, _Shifted):          # changed before: change the changed one again
        seg, t_in = seg.inner, t_seg - seg.t_shift_s
    if not isinstance(seg, trajectory.Line | trajectory.Arc):
        return None
    v1 = _path_speed(seg, v_cr_mps, climb_mps, sink_mps)
    if v1 <= 0.0:
        return None
    s0, sd0, _ = seg.profile.eval(np.array([t_in]))
    prof = RampedProfile(seg.length_m, float(s0[0]), float(sd0[0]), v1, ramp, t_alter_s,
                         seg.profile.v_end_mps)
    if not prof.ok:
        return None
    new = copy.copy(seg)
    new.profile = prof
    new.duration_s = prof.duration_s
    # the segment keeps its start time and the part already flown; its re-timed rest
    # begins at t_seg
    segs = list(traj.segments)
    segs[k] = _Shifted(new, t_seg, before)
    return trajectory.Trajectory(segs)


class _Shifted(trajectory.Segment):
    """``before`` (the segment as it was) until local time ``t_shift_s``, ``inner`` (its
    re-timed rest, local time 0 at the change) from then on."""

    def __init__(self, inner: trajectory.Segment, t_shift_s: float,
                 before: trajectory.Segment) -> None:
        self.inner, self.t_shift_s, self.before = inner, t_shift_s, before
        self.duration_s = t_shift_s + inner.duration_s
        self.start_position_ned = before.start_position_ned
        self.start_yaw_rad = before.start_yaw_rad
        self.end_position_ned = inner.end_position_ned
        self.end_yaw_rad = inner.end_yaw_rad
        self.length_m = inner.length_m

    def sample(self, t_local: np.ndarray) -> trajectory.DesiredState:
        t = np.atleast_1d(np.asarray(t_local, dtype=float)).reshape(-1)
        out = self.inner.sample(t - self.t_shift_s)
        m = t < self.t_shift_s
        if np.any(m):
            b = self.before.sample(t[m])
            for name in ("pos_ned", "vel_ned", "acc_ned", "yaw_rad", "yaw_rate_radps"):
                getattr(out, name)[m] = getattr(b, name)
        return out
