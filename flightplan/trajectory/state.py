"""The sampled desired state S_d and the helpers every segment shares.

Local NED frame (x north, y east, z down, metres), compass angles (rad, 0 = north, clockwise
positive), times in s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..angles import wrap_angle

# below this a direction component counts as zero (unit-vector fractions, dimensionless)
_ZERO_FRACTION = 1e-12
# below this squared horizontal distance (m^2) a point is on the yaw target
_ON_TARGET_M2 = 1e-12


def bearing_rad(from_ne: Sequence[float], to_ne: Sequence[float]) -> float:
    """Compass bearing (rad, 0 = north, clockwise positive) from one (north, east) point
    to another.  Returns 0.0 for coincident points."""
    dn = float(to_ne[0]) - float(from_ne[0])
    de = float(to_ne[1]) - float(from_ne[1])
    if dn == 0.0 and de == 0.0:
        return 0.0
    return math.atan2(de, dn)


def sample_times(t_s: np.ndarray | float) -> np.ndarray:
    """``t_s`` (s) as a flat float array; NaN is refused (``t_s: contains NaN``)."""
    t = np.atleast_1d(np.asarray(t_s, dtype=float)).reshape(-1)
    if np.any(np.isnan(t)):
        raise ValueError("t_s: contains NaN")
    return t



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


def path_speed_mps(
    horiz_frac: float, vert_frac: float, v_cr_mps: float, climb_mps: float, sink_mps: float
) -> float:
    """Largest path speed (m/s) with horizontal speed <= ``v_cr_mps`` and vertical speed
    <= ``climb_mps`` (up, vert_frac < 0 in NED) or ``sink_mps`` (down, vert_frac > 0).
    Fractions are the components of the unit path direction."""
    v = math.inf
    if horiz_frac > _ZERO_FRACTION:
        v = min(v, v_cr_mps / horiz_frac)
    if vert_frac < -_ZERO_FRACTION:
        v = min(v, climb_mps / -vert_frac)
    elif vert_frac > _ZERO_FRACTION:
        v = min(v, sink_mps / vert_frac)
    if not math.isfinite(v):  # zero-length path
        v = v_cr_mps
    return v


def point_yaw_at(st: DesiredState, target_ne: np.ndarray, fallback_yaw: float) -> None:
    """Set ``st.yaw_rad`` / ``st.yaw_rate_radps`` in place so the nose points from the desired
    positions at ``target_ne``; ``fallback_yaw`` (rate 0) where the point is on the target."""
    dn = target_ne[0] - st.pos_ned[:, 0]
    de = target_ne[1] - st.pos_ned[:, 1]
    q = dn**2 + de**2
    ok = q > _ON_TARGET_M2
    st.yaw_rad = wrap_angle(np.where(ok, np.arctan2(de, dn), fallback_yaw))
    # d/dt atan2(de, dn) with d(dn)/dt = -v_n, d(de)/dt = -v_e
    num = -dn * st.vel_ned[:, 1] + de * st.vel_ned[:, 0]
    st.yaw_rate_radps = np.where(ok, num / np.where(ok, q, 1.0), 0.0)
