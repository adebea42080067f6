"""Mission validation before an upload is accepted: each item's command, frame and params,
reported as ``MissionIssue`` (seq, MAV_MISSION_RESULT reason, message)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from pymavlink.dialects.v20 import common as mavlink

from .geometry import latlon_given, roi_kind
from .items import (
    _GLOBAL_FRAMES,
    _POSITION_COMMANDS,
    _POSITION_FRAMES,
    MAV_CMD_CONDITION_YAW,
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_DO_JUMP,
    MAV_CMD_DO_SET_ROI,
    MAV_CMD_DO_SET_ROI_LOCATION,
    MAV_CMD_NAV_ARC_WAYPOINT,
    MAV_CMD_NAV_DELAY,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_LOITER_TIME,
    MAV_CMD_NAV_LOITER_TO_ALT,
    MAV_CMD_NAV_LOITER_TURNS,
    MAV_CMD_NAV_LOITER_UNLIM,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    SUPPORTED_COMMANDS,
    SUPPORTED_FRAMES,
    TERRAIN_FRAMES,
    YAW_ABSOLUTE,
    YAW_DIRECTIONS,
    YAW_RELATIVE,
    MissionIssue,
    MissionItem,
    MissionResult,
    frame_name,
)

#: DO_CHANGE_SPEED param 2 values that are no speed: keep the current one, back to the setting
SPEED_NO_CHANGE: float = -1.0
SPEED_DEFAULT: float = -2.0
#: DO_CHANGE_SPEED param 1 (SPEED_TYPE) values this library flies
SPEED_TYPES: tuple[int, ...] = (
    mavlink.SPEED_TYPE_AIRSPEED,
    mavlink.SPEED_TYPE_GROUNDSPEED,
    mavlink.SPEED_TYPE_CLIMB_SPEED,
    mavlink.SPEED_TYPE_DESCENT_SPEED,
)
#: DO_JUMP param 2 (repeat count) for "forever"
JUMP_FOREVER: int = -1
#: the largest arc a NAV_ARC_WAYPOINT may sweep (deg, exclusive)
ARC_MAX_DEG = 360.0
#: |altitude| (m, AMSL or above home or terrain) beyond which an item's altitude is absurd: far
#: above any multicopter's reach, and past it the int32 millimetres of GLOBAL_POSITION_INT
#: would overflow on the way
ALT_ABS_MAX_M = 50000.0

def _is_int(x: float) -> bool:
    return math.isfinite(x) and float(x).is_integer()



_PARAM_RESULT = {
    1: MissionResult.INVALID_PARAM1,
    2: MissionResult.INVALID_PARAM2,
    3: MissionResult.INVALID_PARAM3,
    4: MissionResult.INVALID_PARAM4,
    5: MissionResult.INVALID_PARAM5_X,
    6: MissionResult.INVALID_PARAM6_Y,
    7: MissionResult.INVALID_PARAM7,
}


def _item_issues(it: MissionItem, n_items: int) -> list[MissionIssue]:
    out: list[MissionIssue] = []
    seq = it.seq

    def bad(k: int, msg: str) -> None:
        out.append(MissionIssue(seq, _PARAM_RESULT[k], msg))

    if it.command not in SUPPORTED_COMMANDS:
        return [MissionIssue(seq, MissionResult.UNSUPPORTED, f"command {it.command} unsupported")]
    if it.frame not in SUPPORTED_FRAMES:
        why = (": no terrain data (PX4 refuses terrain frames too)"
               if it.frame in TERRAIN_FRAMES else "")
        return [MissionIssue(seq, MissionResult.UNSUPPORTED_FRAME,
                             f"{frame_name(it.frame)} unsupported{why}")]
    vals = [it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m]
    for k, v in enumerate(vals, start=1):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            bad(k, f"param{k} is not a number")
    if out:
        return out
    for k, v in enumerate(vals, start=1):
        if math.isinf(v):
            bad(k, f"param{k} is infinite")
    if out:
        return out
    cmd = it.command
    p1, p2, p3, p4 = it.param1, it.param2, it.param3, it.param4
    needs_pos = cmd in _POSITION_COMMANDS or (
        cmd == MAV_CMD_DO_SET_ROI and roi_kind(it) == "location"
    )
    if needs_pos and it.frame not in _POSITION_FRAMES:
        return [MissionIssue(seq, MissionResult.UNSUPPORTED_FRAME, "position needs a frame")]

    # position (params 5..7)
    optional_pos = cmd in (
        MAV_CMD_NAV_LOITER_UNLIM,
        MAV_CMD_NAV_LOITER_TURNS,
        MAV_CMD_NAV_LOITER_TIME,
        MAV_CMD_NAV_LAND,
    )
    if needs_pos:
        pos_used = not optional_pos or latlon_given(it)
        if pos_used:
            if math.isnan(it.lat_deg):
                bad(5, "x / latitude is NaN")
            elif it.frame in _GLOBAL_FRAMES and abs(it.lat_deg) > 90.0:
                bad(5, "latitude out of range")
            if math.isnan(it.lon_deg):
                bad(6, "y / longitude is NaN")
            elif it.frame in _GLOBAL_FRAMES and abs(it.lon_deg) > 180.0:
                bad(6, "longitude out of range")
        if math.isnan(it.alt_m) and cmd in (
            MAV_CMD_NAV_WAYPOINT,
            MAV_CMD_NAV_LOITER_TO_ALT,
            MAV_CMD_NAV_ARC_WAYPOINT,
            MAV_CMD_DO_SET_ROI_LOCATION,
            MAV_CMD_DO_SET_ROI,
        ):
            bad(7, "altitude is NaN")
        elif not math.isnan(it.alt_m) and not abs(it.alt_m) <= ALT_ABS_MAX_M:
            bad(7, "altitude out of range")

    def nonneg(k: int, v: float, what: str) -> None:
        if math.isnan(v) or v < 0.0:
            bad(k, f"{what} must be >= 0 (got {v})")

    if cmd == MAV_CMD_NAV_WAYPOINT:
        nonneg(1, p1, "hold time")
        if math.isnan(p2):
            bad(2, "acceptance radius is NaN")
        if math.isnan(p3):
            bad(3, "pass radius is NaN")
    elif cmd == MAV_CMD_NAV_LOITER_TURNS:
        if math.isnan(p1) or p1 <= 0.0:
            bad(1, f"turns must be > 0 (got {p1})")
        if math.isnan(p3) or p3 == 0.0:
            bad(3, f"radius must be non-zero (got {p3})")
    elif cmd == MAV_CMD_NAV_LOITER_TIME:
        nonneg(1, p1, "loiter time")
        if math.isnan(p3):
            bad(3, "radius is NaN")
    elif cmd == MAV_CMD_NAV_TAKEOFF:
        if not math.isnan(it.alt_m) and it.frame in (
            MAV_FRAME_GLOBAL_RELATIVE_ALT,
            MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        ) and it.alt_m < 0.0:
            bad(7, "takeoff altitude below home")
    elif cmd == MAV_CMD_NAV_ARC_WAYPOINT:
        if math.isnan(p1) or p1 == 0.0 or abs(p1) >= ARC_MAX_DEG:
            bad(1, f"arc angle must be in (-360, 0) or (0, 360) deg (got {p1})")
    elif cmd == MAV_CMD_NAV_DELAY:
        nonneg(1, p1, "delay (time-of-day delays unsupported)")
    elif cmd == MAV_CMD_DO_JUMP:
        if not _is_int(p1) or not 0 <= p1 < n_items:
            bad(1, f"jump target {p1} is not a mission seq")
        if not _is_int(p2) or p2 < JUMP_FOREVER:
            bad(2, f"repeat count must be an integer >= -1 (got {p2})")
    elif cmd == MAV_CMD_DO_CHANGE_SPEED:
        if p1 not in SPEED_TYPES:
            bad(1, f"speed type {p1} unsupported")
        if not (p2 > 0.0 or p2 in (SPEED_NO_CHANGE, SPEED_DEFAULT)):
            bad(2, f"speed must be > 0, -1 or -2 (got {p2})")
    elif cmd == MAV_CMD_CONDITION_YAW:
        if math.isnan(p1):
            bad(1, "yaw angle is NaN")
        if math.isnan(p2) or p2 < 0.0:
            bad(2, "yaw rate must be >= 0")
        if p3 not in YAW_DIRECTIONS:
            bad(3, "direction must be -1, 0 or 1")
        if p4 not in (YAW_ABSOLUTE, YAW_RELATIVE):
            bad(4, "relative must be 0 or 1")
    elif cmd == MAV_CMD_DO_SET_ROI:
        if roi_kind(it) == "invalid":
            bad(1, f"ROI mode {p1} unsupported")
    return out


def validate_item(item: MissionItem, n_items: int) -> list[MissionIssue]:
    """The issues of one item of an ``n_items`` mission (``validate_mission``'s per-item
    checks, without the sequence check): what a vehicle can refuse as the item arrives."""
    return _item_issues(item, n_items)


def validate_mission(items: Sequence[MissionItem]) -> list[MissionIssue]:
    """Check a mission before accepting an upload.  Returns the errors, empty if the
    mission is fine.  Each is a ``MissionIssue`` = ``(seq, reason)`` with
    ``reason`` a ``MissionResult`` (MAV_MISSION_RESULT number) and a ``message``:

    * unsupported command -> UNSUPPORTED; unsupported frame (or a frame without position for
      a command that needs one) -> UNSUPPORTED_FRAME; the terrain frames (altitude above
      terrain) among them, as PX4 refuses them (``items.TERRAIN_FRAMES``);
    * non-finite (inf; NaN where a value is needed) or invalid param k -> INVALID_PARAMk
      (k = 5 / 6 / 7 for x-latitude / y-longitude / z-altitude; latitude outside +-90 deg ->
      INVALID_PARAM5_X, longitude outside +-180 deg -> INVALID_PARAM6_Y);
    * ``items[i].seq != i`` -> INVALID_SEQUENCE.

    NaN is accepted for yaw (param 4 of NAV items: keep the yaw), for lat/lon of
    LOITER_*/LAND (current position; so are 0/0) and for their altitude (current altitude)
    and the takeoff altitude (default).  Parameters a command does not use are ignored.
    """
    issues: list[MissionIssue] = []
    n = len(items)
    for i, it in enumerate(items):
        if it.seq != i:
            issues.append(MissionIssue(it.seq, MissionResult.INVALID_SEQUENCE, f"expected {i}"))
            continue
        issues.extend(_item_issues(it, n))
    return issues
