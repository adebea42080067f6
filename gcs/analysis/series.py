"""Time-series helpers of the flight log: linear interpolation that leaves gaps as NaN, the same
for angles, and zero-order hold for discrete streams (times in s, ascending)."""

from __future__ import annotations

import numpy as np

from flightplan.angles import wrap_angle

__all__ = ["interp", "interp_angle", "step_at"]


def interp(
    t_src: np.ndarray, y_src: np.ndarray, t_dst: np.ndarray, max_gap_s: float = 1.0
) -> np.ndarray:
    """Linear interpolation of ``y_src`` (N,) or (N, k) sampled at ``t_src`` (s, ascending)
    onto ``t_dst`` (s).  NaN outside [t_src[0], t_src[-1]] and inside gaps between source
    samples longer than ``max_gap_s`` (s): no stream is invented where it was not sent."""
    t_src = np.asarray(t_src, dtype=float)
    y = np.asarray(y_src, dtype=float)
    t_dst = np.asarray(t_dst, dtype=float)
    trailing = y.shape[1:]
    out = np.full((t_dst.size, *trailing), np.nan)
    if t_src.size == 0 or t_dst.size == 0:
        return out
    y2 = y.reshape(t_src.size, -1)
    o2 = out.reshape(t_dst.size, -1)
    for k in range(y2.shape[1]):
        o2[:, k] = np.interp(t_dst, t_src, y2[:, k])
    inside = (t_dst >= t_src[0]) & (t_dst <= t_src[-1])
    if t_src.size > 1:
        j = np.clip(np.searchsorted(t_src, t_dst, side="right"), 1, t_src.size - 1)
        gap = t_src[j] - t_src[j - 1]
        exact = np.isin(t_dst, t_src)
        inside &= (gap <= max_gap_s) | exact
    o2[~inside] = np.nan
    return o2.reshape(out.shape)


def interp_angle(
    t_src: np.ndarray, a_src: np.ndarray, t_dst: np.ndarray, max_gap_s: float = 1.0
) -> np.ndarray:
    """``interp`` for angles (rad): interpolated on the unwrapped angle, result wrapped to
    (-pi, pi]."""
    a = np.asarray(a_src, dtype=float)
    if a.size == 0:
        return interp(t_src, a, t_dst, max_gap_s)
    return wrap_angle(interp(t_src, np.unwrap(a, axis=0), t_dst, max_gap_s))


def step_at(t_src: np.ndarray, v_src: np.ndarray, t_dst: np.ndarray, default=0) -> np.ndarray:
    """Zero-order hold: the last value of ``v_src`` sent at or before each ``t_dst`` (s);
    ``default`` before the first sample (or everywhere if the stream is empty)."""
    t_src = np.asarray(t_src, dtype=float)
    v = np.asarray(v_src)
    t_dst = np.asarray(t_dst, dtype=float)
    if t_src.size == 0:
        return np.full(t_dst.shape, default, dtype=np.result_type(v.dtype, type(default)))
    i = np.searchsorted(t_src, t_dst, side="right") - 1
    out = np.where(i >= 0, v[np.clip(i, 0, None)], default)
    return out
