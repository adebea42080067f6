"""Braking into a new trajectory: the lead-in of every trajectory that starts in flight.

A mode switch at speed (RTL, LAND, goto, ORBIT, MISSION start or resume, HOLD, an offboard
failsafe) must not make the desired state S_d jump to the switch point with zero velocity:
the vehicle would overshoot and swing back. Instead the new mode's trajectory is preceded by
a ``Brake`` segment that starts at the vehicle's current S_d state (position, velocity,
acceleration, yaw, yaw rate) and brings it to rest with the velocity ramps of the paper
(section VI.C), within the ramp's peak acceleration; the new trajectory then starts at the
rest point, from rest, exactly as it would from a hover.

PX4 does the same in spirit: an auto flight task re-initialises its jerk-limited position
smoothing from the last setpoint (or the vehicle state when there is none) when it is
activated, so the setpoint stays continuous through a mode switch.

Frames and units as in ``trajectory``: NED metres, m/s, m/s^2, compass radians, seconds.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import checks, trajectory
from .angles import wrap_angle
from .trajectory.ramps import as_ramp
from .trajectory.state import sample_times

REST_SPEED_MPS = 0.05       # below this speed (and REST_ACC_MPS2) the state counts as rest
REST_ACC_MPS2 = 0.05
FALLBACK_ACC_MPS2 = 2.5     # peak deceleration when the ramp gives none (jump ramp, t_alter 0)
_SMOOTH_RAMPS = ("x3", "cos", "jerk")   # continuous in acceleration at both ends
_N_CHECK = 101
_MIN_SPEED_MPS = 1e-3       # brake limits are computed for at least this speed
# brake search: the shortest brake first (no shorter than _MIN_BRAKE_S, long enough for the
# acceleration a0 to die away at the jerk limit in _JERK_TIMES times a0 / j), lengthened by
# _BRAKE_GROWTH until its peak deceleration is within the bound (plus _ACC_SLACK, relative)
_MIN_BRAKE_S = 0.1
_JERK_TIMES = 4.0
_BRAKE_GROWTH = 1.1
_MAX_BRAKE_TRIES = 40
_ACC_SLACK = 1e-6


def _peak(fn, n: int = _N_CHECK) -> float:
    s = np.linspace(0.0, 1.0, n)
    return float(np.max(np.abs(fn(s))))


def _brake_shape(ramp: str | trajectory.Ramp) -> trajectory.Ramp:
    """The ramp a brake uses: the configured one if it is continuous in acceleration at both
    ends, else the cos ramp."""
    rp = as_ramp(ramp)
    return rp if rp.name in _SMOOTH_RAMPS else trajectory.get_ramp("cos")


def brake_limits(ramp: str | trajectory.Ramp, v_cr_mps: float, t_alter_s: float) -> tuple[float,
                                                                                          float]:
    """Peak acceleration (m/s^2) of the configured velocity ramp when it changes the speed by
    ``v_cr_mps`` over ``t_alter_s`` (``FALLBACK_ACC_MPS2`` for a jump ramp or a zero ramp
    time, which have none), and the peak jerk (m/s^3) of the brake's ramp shape
    (``_brake_shape``) reaching that acceleration: the limits a brake keeps to."""
    rp = as_ramp(ramp)
    v = max(float(v_cr_mps), _MIN_SPEED_MPS)
    t = float(t_alter_s)
    acc = FALLBACK_ACC_MPS2 if (rp.is_step or t <= 0.0) else v / t * _peak(rp.dr)
    shape = _brake_shape(rp)
    t_shape = v * _peak(shape.dr) / acc
    s = np.linspace(0.0, 1.0, _N_CHECK)
    jerk = v / (t_shape * t_shape) * float(np.max(np.abs(np.gradient(shape.dr(s), s))))
    return acc, jerk


class Brake(trajectory.Segment):
    """From the state (``start_ned``, ``vel_ned``, ``acc_ned``) to rest in ``duration_s``.

    With s = t / T: v(t) = v0 r(1 - s) + a0 T s (1 - s)^2, where r is a velocity ramp
    continuous in acceleration (r'(0) = r'(1) = 0), so the velocity leaves v0 with the
    acceleration a0 and arrives at 0 with acceleration 0: S_d is continuous in position,
    velocity and acceleration at both ends. The speed along v0 never changes sign (no swing
    back); a0 across v0 (the centripetal acceleration of a circle) makes the path curve on a
    little while the turn dies away. Position is the closed-form integral. Yaw continues with
    the yaw rate ``yaw_rate_radps`` ramped down the same way and then holds.
    """

    def __init__(self, start_ned: Sequence[float], vel_ned: Sequence[float],
                 acc_ned: Sequence[float], duration_s: float, ramp: str | trajectory.Ramp = "cos",
                 yaw_rad: float = 0.0, yaw_rate_radps: float = 0.0) -> None:
        self.start_position_ned = checks.vector("start_ned", start_ned, 3)
        self.v0 = checks.vector("vel_ned", vel_ned, 3)
        self.a0 = checks.vector("acc_ned", acc_ned, 3)
        self.duration_s = checks.non_negative("duration_s", duration_s)
        self.ramp = _brake_shape(ramp)
        self.start_yaw_rad = float(wrap_angle(checks.finite("yaw_rad", yaw_rad)))
        self.yaw_rate0 = checks.finite("yaw_rate_radps", yaw_rate_radps)
        end = self._eval(np.array([1.0]))
        self.end_position_ned = end[0][0].copy()
        self.end_yaw_rad = float(end[3][0])

    def _eval(self, s: np.ndarray):
        """(pos, vel, acc, yaw, yaw rate) at normalised times s in [0, 1]."""
        T = self.duration_s
        rp = self.ramp
        r1 = rp.integral_1
        u = 1.0 - s
        fv = rp.r(u)                         # v0 share of the velocity
        fp = r1 - rp.integral(u)             # its integral / T
        h = s * u * u                        # a0 share / T
        hp = s * s / 2.0 - 2.0 * s ** 3 / 3.0 + s ** 4 / 4.0
        pos = self.start_position_ned + (T * fp)[:, None] * self.v0 \
            + (T * T * hp)[:, None] * self.a0
        vel = fv[:, None] * self.v0 + (T * h)[:, None] * self.a0
        dh = u * (1.0 - 3.0 * s)
        acc = (-rp.dr(u) / T)[:, None] * self.v0 + dh[:, None] * self.a0 if T > 0 \
            else np.zeros((s.size, 3))
        yaw = wrap_angle(self.start_yaw_rad + self.yaw_rate0 * T * fp)
        rate = self.yaw_rate0 * fv
        return pos, vel, acc, yaw, rate

    def sample(self, t_local: np.ndarray) -> trajectory.DesiredState:
        """Desired state at segment-local times ``t_local`` (s); at rest at the end point
        from ``duration_s`` on, at the start state before 0."""
        t = sample_times(t_local)
        T = self.duration_s
        s = np.clip(t / T, 0.0, 1.0) if T > 0 else np.ones_like(t)
        pos, vel, acc, yaw, rate = self._eval(s)
        after = t >= T
        vel[after] = 0.0
        acc[after] = 0.0
        rate[after] = 0.0
        pos[after] = self.end_position_ned
        yaw[after] = self.end_yaw_rad
        st = trajectory.DesiredState.empty(t.size)
        st.t_s = t.copy()
        st.pos_ned, st.vel_ned, st.acc_ned = pos, vel, acc
        st.yaw_rad, st.yaw_rate_radps = yaw, rate
        return st

    @property
    def peak_acc_mps2(self) -> float:
        """Largest |acceleration| (m/s^2) along the brake."""
        return float(np.max(np.linalg.norm(self._eval(np.linspace(0, 1, _N_CHECK))[2], axis=1)))


def plan_brake(pos_ned: Sequence[float], vel_ned: Sequence[float], acc_ned: Sequence[float],
               yaw_rad: float, yaw_rate_radps: float, ramp: str | trajectory.Ramp, v_cr_mps: float,
               t_alter_s: float) -> Brake | None:
    """The brake from the given state to rest, or None if the state is at rest already
    (speed below ``REST_SPEED_MPS`` and acceleration below ``REST_ACC_MPS2``).

    Its duration is the shortest for which the deceleration stays within the peak
    acceleration of the configured ramp (``brake_limits``; no less than |a0| if the state
    already accelerates harder) and the acceleration a0 dies away within the ramp's jerk.
    """
    v0 = checks.vector("vel_ned", vel_ned, 3)
    a0 = checks.vector("acc_ned", acc_ned, 3)
    speed, acc = float(np.linalg.norm(v0)), float(np.linalg.norm(a0))
    if speed < REST_SPEED_MPS and acc < REST_ACC_MPS2:
        return None
    # limits of a ramp to or from the speed being braked (at least v_cr): the ramp that
    # brought the vehicle to this speed had them
    a_lim, j_lim = brake_limits(ramp, max(float(v_cr_mps), speed), t_alter_s)
    shape = _brake_shape(ramp)
    t = max(speed * _peak(shape.dr) / a_lim, _JERK_TIMES * acc / j_lim, _MIN_BRAKE_S)
    bound = max(a_lim, acc) * (1.0 + _ACC_SLACK)
    for _ in range(_MAX_BRAKE_TRIES):
        b = Brake(pos_ned, v0, a0, t, shape, yaw_rad, yaw_rate_radps)
        if b.peak_acc_mps2 <= bound:
            return b
        t *= _BRAKE_GROWTH
    return b


def with_lead_in(brake: Brake | None,
                 segments: Sequence[trajectory.Segment]) -> list[trajectory.Segment]:
    """``segments`` preceded by ``brake`` (when there is one)."""
    return ([brake] if brake is not None else []) + list(segments)


BLEND_MAX_SIN = 0.02         # new line within about 1.1 deg of the flight direction: blend
BLEND_MAX_ACC_MPS2 = 0.2     # ... and the state not accelerating more than this (no turn)


def blend_line(brake: Brake, end_ned: Sequence[float], v_cr_mps: float, climb_rate_mps: float,
               sink_rate_mps: float, ramp: str | trajectory.Ramp, t_alter_s: float,
               yaw_rad: float) -> trajectory.Line | None:
    """A line from the brake's start state straight on to ``end_ned`` (NED m), entered at the
    current speed instead of stopping first, when the line continues the flight: its
    direction within ``BLEND_MAX_SIN`` of the velocity, the state not accelerating (below
    ``BLEND_MAX_ACC_MPS2``), the speed within the line's path speed and the line long enough
    to come to rest at the end with the ramp. None otherwise (then brake, and start anew).
    The velocity then changes at most by speed * ``BLEND_MAX_SIN`` across the path."""
    p0, v0 = brake.start_position_ned, brake.v0
    end = checks.vector("end_ned", end_ned, 3)
    d = end - p0
    length, speed = float(np.linalg.norm(d)), float(np.linalg.norm(v0))
    if length <= 0.0 or speed <= 0.0 or float(np.linalg.norm(brake.a0)) > BLEND_MAX_ACC_MPS2:
        return None
    cross = float(np.linalg.norm(np.cross(d / length, v0 / speed)))
    if cross > BLEND_MAX_SIN or float(np.dot(d, v0)) <= 0.0:
        return None
    line = trajectory.Line(p0, end, v_cr_mps, climb_rate_mps, sink_rate_mps, ramp, t_alter_s,
                           t_alter_s,
                   yaw_rad=yaw_rad)
    rp = line.profile.ramp
    stop_m = 0.0 if rp.is_step else t_alter_s * rp.integral_1 * speed
    if speed > line.path_speed_mps or length < stop_m:
        return None
    return trajectory.Line(p0, end, v_cr_mps, climb_rate_mps, sink_rate_mps, ramp, t_alter_s,
                           t_alter_s,
                   yaw_rad=yaw_rad, v_start_mps=speed)
