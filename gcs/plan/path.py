"""The planned flight, densely sampled: what the flight figures (``gcs.analysis.metrics``) and
the report compare a flight with, made by ``Mission.planned_path`` or from any trajectory
(``PlannedPath.from_trajectory``).

Frames: local NED metres relative to home (x north, y east, z down), m/s, m/s^2, compass
angles in rad (0 = north, clockwise positive).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["MAX_SAMPLES", "PlannedPath", "sample_rate_hz"]

#: the most samples a whole-mission sampling takes (100000: 2.8 h at 10 Hz); a longer
#: mission (a loiter of 10^7 s in a file) is sampled more coarsely instead of filling memory
MAX_SAMPLES = 100_000


def sample_rate_hz(duration_s: float, rate_hz: float, max_samples: int = MAX_SAMPLES
                   ) -> float:
    """``rate_hz`` (Hz), or the lower rate at which ``duration_s`` (s) gives at most
    ``max_samples`` samples."""
    if duration_s * rate_hz <= max_samples - 2:
        return rate_hz
    return (max_samples - 2) / duration_s


@dataclass
class PlannedPath:
    """The planned flight, densely sampled (e.g. a ``Trajectory`` at 10-100 Hz).

    * ``t_s`` (N,) s: plan time; 0 = mission start (mission mode) or first offboard
      setpoint (offboard mode: samples are attributed to segments by this time);
    * ``pos_ned`` (N, 3) m: planned position, NED relative to home;
    * ``segment`` (N,) int: index of the planned segment of each sample (-1: the automatic
      takeoff the vehicle inserts, attributed to no segment);
    * ``segment_types`` list[str]: type name of each segment ("line", "arc", "circle",
      "geocentric_circle", "loiter"...), indexed by segment;
    * ``target_ne`` (N, 2) m: (north, east) of the point the nose should point at, NaN where
      the segment is not geocentric;
    * ``item_to_segment``: mission item seq -> segment index (mission mode);
    * optional, per sample (empty when not known): ``vel_ned`` (N, 3) m/s, ``acc_ned`` (N, 3)
      m/s^2, ``yaw_rad`` and ``yaw_rate_radps`` (N,), ``item_seq`` (N,) mission item seq.
    """

    t_s: np.ndarray
    pos_ned: np.ndarray
    segment: np.ndarray
    segment_types: list[str]
    target_ne: np.ndarray
    item_to_segment: dict[int, int] = field(default_factory=dict)
    vel_ned: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    acc_ned: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    yaw_rad: np.ndarray = field(default_factory=lambda: np.zeros(0))
    yaw_rate_radps: np.ndarray = field(default_factory=lambda: np.zeros(0))
    item_seq: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    def __post_init__(self) -> None:
        self.t_s = np.asarray(self.t_s, dtype=float).reshape(-1)
        n = self.t_s.size
        self.pos_ned = np.asarray(self.pos_ned, dtype=float).reshape(-1, 3)
        self.segment = np.asarray(self.segment, dtype=int).reshape(-1)
        self.target_ne = np.asarray(self.target_ne, dtype=float).reshape(-1, 2)
        self.segment_types = [str(s) for s in self.segment_types]
        self.item_to_segment = {int(k): int(v) for k, v in dict(self.item_to_segment).items()}
        self.vel_ned = np.asarray(self.vel_ned, dtype=float).reshape(-1, 3)
        self.acc_ned = np.asarray(self.acc_ned, dtype=float).reshape(-1, 3)
        self.yaw_rad = np.asarray(self.yaw_rad, dtype=float).reshape(-1)
        self.yaw_rate_radps = np.asarray(self.yaw_rate_radps, dtype=float).reshape(-1)
        self.item_seq = np.asarray(self.item_seq, dtype=int).reshape(-1)
        for name in ("pos_ned", "segment", "target_ne"):
            if getattr(self, name).shape[0] != n:
                raise ValueError(f"{name}: must have {n} rows like t_s "
                                 f"(got {getattr(self, name).shape[0]})")
        for name in ("vel_ned", "acc_ned", "yaw_rad", "yaw_rate_radps", "item_seq"):
            rows = getattr(self, name).shape[0]
            if rows not in (0, n):
                raise ValueError(f"{name}: must have {n} rows like t_s or none (got {rows})")
        if n and (self.segment.min() < -1 or self.segment.max() >= len(self.segment_types)):
            raise ValueError("segment: indices must be -1 (automatic takeoff) or "
                             "< len(segment_types)")

    @property
    def n_segments(self) -> int:
        """Number of planned segments."""
        return len(self.segment_types)

    def segment_target(self, k: int) -> np.ndarray | None:
        """(north, east) m of segment ``k``'s target, or None if it is not geocentric."""
        rows = self.target_ne[self.segment == k]
        ok = rows[np.all(np.isfinite(rows), axis=1)]
        return ok[0].copy() if ok.size else None

    @classmethod
    def from_trajectory(
        cls,
        traj: Any,
        rate_hz: float = 20.0,
        item_to_segment: Mapping[int, int] | None = None,
    ) -> PlannedPath:
        """Sample a ``flightplan.trajectory.Trajectory`` at ``rate_hz`` (Hz), one planned
        segment per trajectory segment.  Segment types come from the segment classes (an
        Arc / Circle with yaw mode "centre" or "target" is "geocentric_..."), targets from
        their centre / ``target_ne`` / ``yaw_target_ne``.  ``item_to_segment`` defaults to
        the first segment of each item of ``traj.segment_item_seq``
        (``flightplan.mission.legs_preview``)."""
        st = traj.sample_at_rate(rate_hz)
        types: list[str] = []
        targets: list[np.ndarray | None] = []
        for seg in traj.segments:
            name = _snake(type(seg).__name__)
            mode = getattr(seg, "yaw_mode", None)
            tgt = None
            if mode == "centre":
                tgt = getattr(seg, "center_ne", None)
            elif mode == "target":
                tgt = getattr(seg, "target_ne", None)
            elif getattr(seg, "yaw_target_ne", None) is not None:
                tgt = seg.yaw_target_ne
            if tgt is not None and not name.startswith("geocentric"):
                name = "geocentric_" + name
            types.append(name)
            targets.append(None if tgt is None else np.asarray(tgt, dtype=float))
        target_ne = np.full((len(st), 2), np.nan)
        for k, tgt in enumerate(targets):
            if tgt is not None:
                target_ne[st.segment == k] = tgt
        seqs = list(getattr(traj, "segment_item_seq", []) or [])
        if item_to_segment is None:
            item_to_segment = {}
            for k, seq in enumerate(seqs):
                if seq >= 0 and seq not in item_to_segment:
                    item_to_segment[int(seq)] = k
        item_seq = (np.asarray(seqs, dtype=int)[st.segment] if len(seqs) == len(traj.segments)
                    else np.zeros(0, dtype=int))
        return cls(st.t_s, st.pos_ned, st.segment, types, target_ne, dict(item_to_segment),
                   st.vel_ned, st.acc_ned, st.yaw_rad, st.yaw_rate_radps, item_seq)


def _snake(name: str) -> str:
    out = []
    for i, c in enumerate(name):
        if c.isupper() and i:
            out.append("_")
        out.append(c.lower())
    return "".join(out)
