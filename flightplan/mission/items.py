"""Mission items and their vocabulary: the MAV_CMD / MAV_FRAME numbers this library flies
(pymavlink's), ``MissionItem`` (decoded from MISSION_ITEM_INT by ``flightplan.wire``),
``MissionEvent``, and the validation result types ``MissionResult`` / ``MissionIssue``.

Frames: GLOBAL / GLOBAL_INT (alt AMSL), GLOBAL_RELATIVE_ALT / ..._INT (alt above home),
MISSION (no position), LOCAL_NED (the position fields hold NED metres relative to home:
``lat_deg`` = x north, ``lon_deg`` = y east, ``alt_m`` = z down).  GLOBAL_TERRAIN_ALT /
..._INT (alt above the terrain under the item) are named here but not flown: the vehicle
has no terrain data and refuses them, as PX4 does (``TERRAIN_FRAMES``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import NamedTuple

from pymavlink.dialects.v20 import common as mavlink

# MAV_FRAME
MAV_FRAME_GLOBAL: int = mavlink.MAV_FRAME_GLOBAL
MAV_FRAME_LOCAL_NED: int = mavlink.MAV_FRAME_LOCAL_NED
MAV_FRAME_MISSION: int = mavlink.MAV_FRAME_MISSION
MAV_FRAME_GLOBAL_RELATIVE_ALT: int = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
MAV_FRAME_GLOBAL_INT: int = mavlink.MAV_FRAME_GLOBAL_INT
MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: int = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
MAV_FRAME_GLOBAL_TERRAIN_ALT: int = mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT
MAV_FRAME_GLOBAL_TERRAIN_ALT_INT: int = mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT
#: altitude (m) above the terrain under the item: needs a terrain database.  PX4 refuses an
#: item in these frames with MAV_MISSION_UNSUPPORTED_FRAME (src/modules/mavlink/
#: mavlink_mission.cpp, parse_mavlink_mission_item: only GLOBAL, GLOBAL_RELATIVE_ALT, their
#: _INT forms and MISSION are read), and so does this library: never flown as AMSL
TERRAIN_FRAMES: frozenset[int] = frozenset(
    {MAV_FRAME_GLOBAL_TERRAIN_ALT, MAV_FRAME_GLOBAL_TERRAIN_ALT_INT})

# MAV_CMD
MAV_CMD_NAV_WAYPOINT: int = mavlink.MAV_CMD_NAV_WAYPOINT
MAV_CMD_NAV_LOITER_UNLIM: int = mavlink.MAV_CMD_NAV_LOITER_UNLIM
MAV_CMD_NAV_LOITER_TURNS: int = mavlink.MAV_CMD_NAV_LOITER_TURNS
MAV_CMD_NAV_LOITER_TIME: int = mavlink.MAV_CMD_NAV_LOITER_TIME
MAV_CMD_NAV_RETURN_TO_LAUNCH: int = mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH
MAV_CMD_NAV_LAND: int = mavlink.MAV_CMD_NAV_LAND
MAV_CMD_NAV_TAKEOFF: int = mavlink.MAV_CMD_NAV_TAKEOFF
MAV_CMD_NAV_ARC_WAYPOINT: int = mavlink.MAV_CMD_NAV_ARC_WAYPOINT
MAV_CMD_NAV_DELAY: int = mavlink.MAV_CMD_NAV_DELAY
MAV_CMD_CONDITION_YAW: int = mavlink.MAV_CMD_CONDITION_YAW
MAV_CMD_DO_JUMP: int = mavlink.MAV_CMD_DO_JUMP
MAV_CMD_DO_CHANGE_SPEED: int = mavlink.MAV_CMD_DO_CHANGE_SPEED
MAV_CMD_DO_SET_ROI_LOCATION: int = mavlink.MAV_CMD_DO_SET_ROI_LOCATION
MAV_CMD_DO_SET_ROI_NONE: int = mavlink.MAV_CMD_DO_SET_ROI_NONE
MAV_CMD_DO_SET_ROI: int = mavlink.MAV_CMD_DO_SET_ROI
MAV_CMD_NAV_LOITER_TO_ALT: int = mavlink.MAV_CMD_NAV_LOITER_TO_ALT
MAV_CMD_CONDITION_GATE: int = mavlink.MAV_CMD_CONDITION_GATE

# CONDITION_YAW params (MAVLink has no enum for them): p3 direction, p4 relative flag
YAW_DIRECTION_CCW: int = -1
YAW_DIRECTIONS: tuple[int, ...] = (-1, 0, 1)  # -1 counter-clockwise, 0 shortest, 1 clockwise
YAW_RELATIVE: int = 1
YAW_ABSOLUTE: int = 0

#: Camera, gimbal, servo, gripper, winch and marker items.  PX4 accepts all of them for a
#: multicopter (src/modules/mavlink/mavlink_mission.cpp parse_mavlink_mission_item and
#: navigator/MissionFeasibility/FeasibilityChecker.cpp checkMissionItemValidity).  The
#: navigator passes them like any DO item ("current" + "reached" at the start of the next
#: leg); the vehicle hands the camera and gimbal items to ``vehicle_sim.payload.camera`` /
#: ``vehicle_sim.payload.gimbal``.  Servo, actuator, gripper, winch, DO_SET_HOME, DO_LAND_START,
#: camera mode/zoom/focus/source and ROI_WPNEXT_OFFSET have no simulated effect.
PAYLOAD_COMMANDS: frozenset[int] = frozenset(
    {
        mavlink.MAV_CMD_DO_SET_HOME,  # (accepted; home stays where it is in this simulator)
        mavlink.MAV_CMD_DO_SET_SERVO,
        mavlink.MAV_CMD_DO_SET_ACTUATOR,
        mavlink.MAV_CMD_DO_LAND_START,
        mavlink.MAV_CMD_DO_SET_ROI_WPNEXT_OFFSET,
        mavlink.MAV_CMD_DO_CONTROL_VIDEO,
        mavlink.MAV_CMD_DO_DIGICAM_CONTROL,
        mavlink.MAV_CMD_DO_MOUNT_CONFIGURE,
        mavlink.MAV_CMD_DO_MOUNT_CONTROL,
        mavlink.MAV_CMD_DO_SET_CAM_TRIGG_DIST,
        mavlink.MAV_CMD_DO_GRIPPER,
        mavlink.MAV_CMD_DO_SET_CAM_TRIGG_INTERVAL,
        mavlink.MAV_CMD_OBLIQUE_SURVEY,
        mavlink.MAV_CMD_SET_CAMERA_MODE,
        mavlink.MAV_CMD_SET_CAMERA_ZOOM,
        mavlink.MAV_CMD_SET_CAMERA_FOCUS,
        mavlink.MAV_CMD_SET_CAMERA_SOURCE,
        mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW,
        mavlink.MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE,
        mavlink.MAV_CMD_IMAGE_START_CAPTURE,
        mavlink.MAV_CMD_IMAGE_STOP_CAPTURE,
        mavlink.MAV_CMD_DO_TRIGGER_CONTROL,
        mavlink.MAV_CMD_VIDEO_START_CAPTURE,
        mavlink.MAV_CMD_VIDEO_STOP_CAPTURE,
        mavlink.MAV_CMD_DO_WINCH,
        MAV_CMD_CONDITION_GATE,  # a fixed-wing gate: passed at once by a multicopter
    }
)


NAV_COMMANDS: frozenset[int] = frozenset(
    {
        MAV_CMD_NAV_WAYPOINT,
        MAV_CMD_NAV_LOITER_UNLIM,
        MAV_CMD_NAV_LOITER_TURNS,
        MAV_CMD_NAV_LOITER_TIME,
        MAV_CMD_NAV_RETURN_TO_LAUNCH,
        MAV_CMD_NAV_LAND,
        MAV_CMD_NAV_TAKEOFF,
        MAV_CMD_NAV_ARC_WAYPOINT,
        MAV_CMD_NAV_DELAY,
        MAV_CMD_NAV_LOITER_TO_ALT,
    }
)
SUPPORTED_COMMANDS: frozenset[int] = NAV_COMMANDS | PAYLOAD_COMMANDS | {
    MAV_CMD_CONDITION_YAW,
    MAV_CMD_DO_JUMP,
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_DO_SET_ROI_LOCATION,
    MAV_CMD_DO_SET_ROI_NONE,
    MAV_CMD_DO_SET_ROI,
}
_GLOBAL_FRAMES = frozenset(
    {
        MAV_FRAME_GLOBAL,
        MAV_FRAME_GLOBAL_RELATIVE_ALT,
        MAV_FRAME_GLOBAL_INT,
        MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    }
)
_POSITION_FRAMES = _GLOBAL_FRAMES | {MAV_FRAME_LOCAL_NED}
SUPPORTED_FRAMES: frozenset[int] = _POSITION_FRAMES | {MAV_FRAME_MISSION}
# commands whose item carries a position (frame must be a position frame)
_POSITION_COMMANDS = frozenset(
    {
        MAV_CMD_NAV_WAYPOINT,
        MAV_CMD_NAV_LOITER_UNLIM,
        MAV_CMD_NAV_LOITER_TURNS,
        MAV_CMD_NAV_LOITER_TIME,
        MAV_CMD_NAV_LAND,
        MAV_CMD_NAV_ARC_WAYPOINT,
        MAV_CMD_DO_SET_ROI_LOCATION,
        MAV_CMD_NAV_LOITER_TO_ALT,
    }
)


class MissionResult(IntEnum):
    """MAV_MISSION_RESULT values (pymavlink's numbers) used as validation reasons."""

    ACCEPTED = mavlink.MAV_MISSION_ACCEPTED
    ERROR = mavlink.MAV_MISSION_ERROR
    UNSUPPORTED_FRAME = mavlink.MAV_MISSION_UNSUPPORTED_FRAME
    UNSUPPORTED = mavlink.MAV_MISSION_UNSUPPORTED
    NO_SPACE = mavlink.MAV_MISSION_NO_SPACE
    INVALID = mavlink.MAV_MISSION_INVALID
    INVALID_PARAM1 = mavlink.MAV_MISSION_INVALID_PARAM1
    INVALID_PARAM2 = mavlink.MAV_MISSION_INVALID_PARAM2
    INVALID_PARAM3 = mavlink.MAV_MISSION_INVALID_PARAM3
    INVALID_PARAM4 = mavlink.MAV_MISSION_INVALID_PARAM4
    INVALID_PARAM5_X = mavlink.MAV_MISSION_INVALID_PARAM5_X
    INVALID_PARAM6_Y = mavlink.MAV_MISSION_INVALID_PARAM6_Y
    INVALID_PARAM7 = mavlink.MAV_MISSION_INVALID_PARAM7
    INVALID_SEQUENCE = mavlink.MAV_MISSION_INVALID_SEQUENCE
    DENIED = mavlink.MAV_MISSION_DENIED

    @property
    def mavlink_name(self) -> str:
        """The MAVLink enum entry name, e.g. "MAV_MISSION_INVALID_PARAM5_X"."""
        return "MAV_MISSION_" + self.name



class MissionIssue(tuple):
    """One validation error: a 2-tuple ``(seq, reason)`` (reason a ``MissionResult``) with an
    extra human-readable ``message`` attribute."""

    def __new__(cls, seq: int, reason: MissionResult, message: str = "") -> MissionIssue:
        self = super().__new__(cls, (int(seq), MissionResult(reason)))
        self.message = message
        return self

    @property
    def seq(self) -> int:
        return self[0]

    @property
    def reason(self) -> MissionResult:
        return self[1]

    def __repr__(self) -> str:
        return f"MissionIssue(seq={self.seq}, reason={self.reason.name}, {self.message!r})"


@dataclass
class MissionItem:
    """One mission item.  ``lat_deg`` / ``lon_deg`` are degrees (already converted from the
    1e7 integers) in global frames, metres north / east in LOCAL_NED; ``alt_m`` is metres in
    the frame's altitude reference (AMSL, above home, or z down for LOCAL_NED)."""

    seq: int
    command: int
    frame: int
    param1: float
    param2: float
    param3: float
    param4: float
    lat_deg: float
    lon_deg: float
    alt_m: float
    autocontinue: bool = True


class MissionEvent(NamedTuple):
    """``kind``: "current" (seq became current), "reached" (item complete: for
    MISSION_ITEM_REACHED) or "finished" (mission over); ``t_s``: simulator time (s)."""

    kind: str
    seq: int
    t_s: float


#: MAV_CMD id -> its name without the prefix ("NAV_WAYPOINT"), from pymavlink's definitions
_CMD_NAMES: dict[int, str] = {
    v: k[len("MAV_CMD_"):] for k, v in vars(mavlink).items()
    if k.startswith("MAV_CMD_") and isinstance(v, int) and not k.endswith("ENUM_END")
}


def cmd_name(cmd: int) -> str:
    """The MAV_CMD name without its prefix ("NAV_WAYPOINT"), or "command N" if unknown."""
    return _CMD_NAMES.get(cmd, f"command {cmd}")


#: MAV_FRAME id -> its name without the prefix ("GLOBAL_TERRAIN_ALT"), from pymavlink
_FRAME_NAMES: dict[int, str] = {
    v: k[len("MAV_FRAME_"):] for k, v in vars(mavlink).items()
    if k.startswith("MAV_FRAME_") and isinstance(v, int) and not k.endswith("ENUM_END")
}


def frame_name(frame: int) -> str:
    """``frame N (NAME)`` for messages, e.g. "frame 10 (GLOBAL_TERRAIN_ALT: altitude above
    terrain)"; "frame N" if pymavlink does not know it."""
    name = _FRAME_NAMES.get(frame)
    if name is None:
        return f"frame {frame}"
    if frame in TERRAIN_FRAMES:
        name += ": altitude above terrain"
    return f"frame {frame} ({name})"
