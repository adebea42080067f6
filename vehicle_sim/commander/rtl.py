"""Where RTL goes: PX4's RTL_TYPE 0, the closest of home and the rally points.

As PX4's navigator (rtl.cpp, v1.15+): distances are horizontal only, a candidate replaces
the best so far only if it is more than ``MIN_DIST_THRESHOLD_M`` closer, and rally points
within ``RALLY_NEAR_HOME_M`` of home are ignored. Pure: NED metres relative to home.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["MIN_DIST_THRESHOLD_M", "RALLY_NEAR_HOME_M", "rtl_destination_ne"]

MIN_DIST_THRESHOLD_M = 2.0
RALLY_NEAR_HOME_M = 10.0


def rtl_destination_ne(pos_ne: Sequence[float], rally_ne: Sequence[Sequence[float]],
                       home_ne: Sequence[float] = (0.0, 0.0)) -> np.ndarray:
    """The (north, east) m to return to from ``pos_ne``: home or the closest rally point."""
    p = np.asarray(pos_ne, dtype=float)[:2]
    home = np.asarray(home_ne, dtype=float)[:2]
    best = home.copy()
    best_d = float(np.hypot(*(p - best)))
    for r in rally_ne:
        q = np.asarray(r, dtype=float)[:2]
        if not np.all(np.isfinite(q)) or math.hypot(*(q - home)) < RALLY_NEAR_HOME_M:
            continue
        d = float(np.hypot(*(p - q)))
        if d < best_d - MIN_DIST_THRESHOLD_M:
            best, best_d = q.copy(), d
    return best
