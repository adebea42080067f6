"""Distance of flown points to a desired path (a polyline), the figure both sides report as
"path error": the ground station's flight reports and the simulator's sweeps.

Frames are whatever the caller uses for both arrays (NED metres on both sides here).
"""

from __future__ import annotations

import numpy as np

__all__ = ["distance_to_path", "distance_to_path_near"]


def _segments(path: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Start points ``a`` (K, 3), vectors ``ab`` (K, 3) and squared lengths (K,) of the
    polyline's segments (a single point is one segment of length zero)."""
    if path.shape[0] == 1:
        return path, np.zeros((1, 3)), np.ones(1)
    a = path[:-1]
    ab = path[1:] - path[:-1]
    ab2 = np.einsum("ij,ij->i", ab, ab)
    return a, ab, np.where(ab2 > 0.0, ab2, 1.0)


def distance_to_path(points: np.ndarray, path: np.ndarray, chunk: int = 2_000_000) -> np.ndarray:
    """3D distance (m) of each of ``points`` (N, 3) to the polyline through ``path`` (M, 3),
    over the whole path. NaN rows in ``points`` give NaN; an empty path gives NaN everywhere.
    Costs N x M; ``chunk`` bounds the temporary arrays (elements)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    p = np.asarray(path, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    out = np.full(pts.shape[0], np.nan)
    if p.shape[0] == 0 or pts.shape[0] == 0:
        return out
    if p.shape[0] > 1:  # drop repeated points (holds), keep the last
        keep = np.concatenate([np.any(np.diff(p, axis=0) != 0.0, axis=1), [True]])
        p = p[keep]
    a, ab, ab2 = _segments(p)
    ok = np.flatnonzero(np.all(np.isfinite(pts), axis=1))
    step = max(1, chunk // a.shape[0])
    for s in range(0, ok.size, step):
        idx = ok[s:s + step]
        q = pts[idx]
        aq = q[:, None, :] - a[None, :, :]
        tt = np.clip(np.einsum("ijk,jk->ij", aq, ab) / ab2[None, :], 0.0, 1.0)
        d = aq - tt[:, :, None] * ab[None, :, :]
        out[idx] = np.sqrt(np.min(np.einsum("ijk,ijk->ij", d, d), axis=1))
    return out


def distance_to_path_near(points: np.ndarray, path: np.ndarray, window: int) -> np.ndarray:
    """3D distance (m) of ``points[i]`` (N, 3) to the part of the polyline ``path`` (N, 3)
    between samples ``i - window`` and ``i + window``: the path error of a flight sampled on
    the same clock as its desired path (S_d), at N x (2 window + 1) cost instead of N x N.
    Where the vehicle is within ``window`` samples of its setpoint this equals
    ``distance_to_path``; it never matches a far, unrelated part of a path that crosses
    itself. NaN points (or path samples) give NaN."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    p = np.asarray(path, dtype=float).reshape(-1, 3)
    if pts.shape != p.shape:
        raise ValueError(f"points and path: must have the same shape (got {pts.shape} and "
                         f"{p.shape})")
    if window < 0:
        raise ValueError(f"window: must be >= 0 (got {window})")
    n = pts.shape[0]
    if n == 0:
        return np.zeros(0)
    if n == 1:
        return np.linalg.norm(pts - p, axis=1)
    a, ab, ab2 = _segments(p)          # segment j runs from sample j to j + 1
    d2 = np.full(n, np.inf)
    for k in range(-window, window + 1):   # points i against segments j = i + k, as slices
        i0, i1 = max(0, -k), min(n, n - 1 - k)
        if i1 <= i0:
            continue
        q = pts[i0:i1] - a[i0 + k:i1 + k]
        seg = ab[i0 + k:i1 + k]
        tt = np.clip(np.einsum("ij,ij->i", q, seg) / ab2[i0 + k:i1 + k], 0.0, 1.0)
        d = q - tt[:, None] * seg
        np.minimum(d2[i0:i1], np.einsum("ij,ij->i", d, d), out=d2[i0:i1])
    return np.sqrt(d2)
