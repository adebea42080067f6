"""Geofence checks in the local frame: the home-distance and altitude limits (``GF_MAX_*``) and
the uploaded inclusion / exclusion circles and polygons (NE metres). The wire encoding of fences
is ``flightplan.fence``; this module only decides whether a point violates one."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["point_in_polygon", "fence_violation"]


def point_in_polygon(p: np.ndarray, poly: np.ndarray) -> bool:
    """Whether the NE point ``p`` (m) lies inside the polygon ``poly`` ((N, 2) NE m); ray
    casting."""
    inside = False
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        if (a[1] > p[1]) != (b[1] > p[1]):
            x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            if p[0] < x:
                inside = not inside
    return inside


def fence_violation(pos_ned: np.ndarray, home_ned: np.ndarray, max_hor_dist_m: float,
                    max_ver_dist_m: float,
                    circles: Sequence[tuple[np.ndarray, float, bool]],
                    polygons: Sequence[tuple[np.ndarray, bool]]) -> str | None:
    """Which fence ``pos_ned`` (NED m) breaks, in words, or None. ``max_*_dist_m`` <= 0: no
    limit; ``circles`` (centre NE m, radius m, inclusion), ``polygons`` (vertices NE m,
    inclusion)."""
    pos, h = pos_ned, home_ned
    if max_hor_dist_m > 0 and math.hypot(pos[0] - h[0], pos[1] - h[1]) > max_hor_dist_m:
        return "maximum distance from home"
    if max_ver_dist_m > 0 and h[2] - pos[2] > max_ver_dist_m:
        return "maximum altitude"
    for centre, r, inclusion in circles:
        inside = math.hypot(pos[0] - centre[0], pos[1] - centre[1]) <= r
        if inclusion and not inside:
            return "outside an inclusion circle"
        if not inclusion and inside:
            return "inside an exclusion circle"
    for poly, inclusion in polygons:
        inside = point_in_polygon(pos[:2], poly)
        if inclusion and not inside:
            return "outside an inclusion polygon"
        if not inclusion and inside:
            return "inside an exclusion polygon"
    return None
