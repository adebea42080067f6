"""The offline preview of a mission: the whole nominal trajectory the vehicle's navigator
flies, built by the same leg builder (``planner``).  Local NED metres relative to home."""

from __future__ import annotations

from collections.abc import Sequence

from .. import trajectory
from ..settings import NavigatorSettings
from .items import MissionItem
from .planner import LegBuilder
from .validation import validate_mission

__all__ = ["MAX_PREVIEW_LEGS", "PreviewTooLong", "legs_preview"]

#: the most trajectory segments a preview builds (about 5 s of work): DO_JUMP repeat counts
#: of a file (1e9) would otherwise unroll without end; the vehicle flies such a mission leg
#: by leg and never unrolls it
MAX_PREVIEW_LEGS = 10_000


class PreviewTooLong(ValueError):
    """The mission unrolls into more than ``MAX_PREVIEW_LEGS`` segments (DO_JUMP repeats)."""


def legs_preview(
    items: Sequence[MissionItem],
    home: tuple[float, float, float],
    settings: NavigatorSettings | None = None,
    start_pos_ned: Sequence[float] = (0.0, 0.0, 0.0),
    start_seq: int = 0,
    yaw_rad: float = 0.0,
    on_ground: bool = False,
) -> trajectory.Trajectory:
    """The whole mission's nominal trajectory (time 0 = mission start), built by the same
    leg builder as ``MissionNavigator``: DO_JUMP unrolled (forever capped at
    ``DO_JUMP_FOREVER_CAP``), NAV_LOITER_UNLIM a 0 s hold, acceptance gates assumed
    satisfied on time, ending with the land descent (to ``LAND_BELOW_GROUND_M`` below home) or
    the final hold.
    ``PreviewTooLong`` (a ValueError) past ``MAX_PREVIEW_LEGS`` segments.
    ``home`` = (lat deg, lon deg, alt m AMSL).  ``MissionNavigator.start(start_seq,
    start_pos_ned, yaw_rad, t0, on_ground)`` then samples the same S_d at t0 + t.

    The returned trajectory carries ``segment_item_seq``: for each of its segments, the seq of
    the mission item that segment flies (-1 for an inserted automatic takeoff)."""
    issues = validate_mission(items)
    if issues:
        raise ValueError(f"items: invalid mission: {issues}")
    s = NavigatorSettings() if settings is None else settings
    builder = LegBuilder(items, home, s)
    segs: list[trajectory.Segment] = []
    seqs: list[int] = []
    for leg in builder.legs(start_seq, start_pos_ned, yaw_rad, on_ground):
        segs.extend(leg.segments)
        seqs.extend([-1 if leg.auto_takeoff else leg.seq] * len(leg.segments))
        if len(segs) > MAX_PREVIEW_LEGS:
            raise PreviewTooLong(
                f"items: more than {MAX_PREVIEW_LEGS} legs to preview (item {leg.seq} "
                "reached again and again: DO_JUMP repeat counts); the preview stops there")
    traj = trajectory.Trajectory(segs)
    traj.segment_item_seq = seqs
    return traj
