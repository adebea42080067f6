"""The tracking error of the paper: |S_d(t) - position|, the distance (m) between the plan's
desired state S_d at mission time t and where the vehicle is, now and as a running mean.

S_d comes from the library's planned path (``Mission.planned_path``, NED m from the home the
plan was placed at) once the TUI started the flight (``t0`` in vehicle seconds); without that,
the vehicle's own setpoint (POSITION_TARGET_LOCAL_NED) stands in for it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.plan import PlannedPath


@dataclass
class Reference:
    """A planned path and the vehicle time (s) its t = 0 was flown at."""

    path: PlannedPath
    t0_vehicle_s: float

    def desired(self, t_vehicle_s: float) -> tuple[np.ndarray, float] | None:
        """S_d position (NED m from home) and desired horizontal speed (m/s) at vehicle time
        ``t_vehicle_s``; None before the start."""
        t = t_vehicle_s - self.t0_vehicle_s
        ts = self.path.t_s
        if t < 0.0 or len(ts) == 0:
            return None
        t = min(t, float(ts[-1]))
        k = int(np.searchsorted(ts, t))
        k = min(max(k, 1), len(ts) - 1)
        t_a, t_b = float(ts[k - 1]), float(ts[k])
        w = 0.0 if t_b <= t_a else (t - t_a) / (t_b - t_a)
        pos = (1 - w) * self.path.pos_ned[k - 1] + w * self.path.pos_ned[k]
        vel = (1 - w) * self.path.vel_ned[k - 1] + w * self.path.vel_ned[k]
        return pos, float(math.hypot(vel[0], vel[1]))


class RunningMean:
    """Mean of the values added so far (NaNs skipped)."""

    def __init__(self) -> None:
        self.n = 0
        self.total = 0.0

    def add(self, x: float) -> None:
        if math.isfinite(x):
            self.n += 1
            self.total += x

    @property
    def mean(self) -> float:
        return self.total / self.n if self.n else math.nan
