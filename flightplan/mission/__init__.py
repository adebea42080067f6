"""MAVLink missions flown "the fixed-wing way": mission items -> trajectory segments.

Mission items (``MissionItem``, already decoded from MISSION_ITEM_INT by
``flightplan.wire``; the MAV_CMD / MAV_FRAME numbers are pymavlink's) are turned into legs of
``flightplan.trajectory`` segments (Puls & Hein, IROS 2010, section VI.C: lines, arcs and
(geocentric) circles flown with a velocity ramp).  One leg builder, ``LegBuilder`` (its
``legs`` generate ``Leg`` s), is shared by the vehicle's
``vehicle_sim.commander.navigator.MissionNavigator`` (online) and ``legs_preview`` (offline,
the ground station's display); for the same start both produce the same desired state S_d.

Modules, one concern each: ``items`` (``MissionItem``, ``MissionEvent``, ``MissionResult``,
``MissionIssue`` and the MAV_CMD / MAV_FRAME vocabulary), ``geometry`` (an item's NED
position and altitude above home, ``latlon_given``: one rule for "not given"),
``validation`` (``validate_mission`` and the item checks), ``planner`` (``LegBuilder`` and
the behaviour of every command), ``preview`` (``legs_preview``).  ``NavigatorSettings`` lives in
``flightplan.settings`` and is re-exported here with the public names of the modules.

Conventions: local NED metres relative to home (x north, y east, z down), compass radians
(0 = north, clockwise positive), times in seconds of the simulator clock.
"""

from __future__ import annotations

from ..settings import NavigatorSettings
from .geometry import (
    LAND_BELOW_GROUND_M,
    alt_above_home_m,
    item_end_ned,
    item_ned,
    latlon_given,
    roi_kind,
    takeoff_alt_above_home_m,
)
from .items import (
    MAV_CMD_CONDITION_GATE,
    MAV_CMD_CONDITION_YAW,
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_DO_JUMP,
    MAV_CMD_DO_SET_ROI,
    MAV_CMD_DO_SET_ROI_LOCATION,
    MAV_CMD_DO_SET_ROI_NONE,
    MAV_CMD_NAV_ARC_WAYPOINT,
    MAV_CMD_NAV_DELAY,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_LOITER_TIME,
    MAV_CMD_NAV_LOITER_TO_ALT,
    MAV_CMD_NAV_LOITER_TURNS,
    MAV_CMD_NAV_LOITER_UNLIM,
    MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL,
    MAV_FRAME_GLOBAL_INT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    MAV_FRAME_GLOBAL_TERRAIN_ALT,
    MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
    MAV_FRAME_LOCAL_NED,
    MAV_FRAME_MISSION,
    NAV_COMMANDS,
    PAYLOAD_COMMANDS,
    SUPPORTED_COMMANDS,
    SUPPORTED_FRAMES,
    TERRAIN_FRAMES,
    MissionEvent,
    MissionIssue,
    MissionItem,
    MissionResult,
    frame_name,
)
from .planner import DO_JUMP_FOREVER_CAP, ROI_CENTRE_TOLERANCE_M, Leg, LegBuilder
from .preview import legs_preview
from .validation import validate_mission

__all__ = [
    "MAV_FRAME_GLOBAL",
    "MAV_FRAME_LOCAL_NED",
    "MAV_FRAME_MISSION",
    "MAV_FRAME_GLOBAL_RELATIVE_ALT",
    "MAV_FRAME_GLOBAL_INT",
    "MAV_FRAME_GLOBAL_RELATIVE_ALT_INT",
    "MAV_FRAME_GLOBAL_TERRAIN_ALT",
    "MAV_FRAME_GLOBAL_TERRAIN_ALT_INT",
    "TERRAIN_FRAMES",
    "frame_name",
    "MAV_CMD_NAV_WAYPOINT",
    "MAV_CMD_NAV_LOITER_UNLIM",
    "MAV_CMD_NAV_LOITER_TURNS",
    "MAV_CMD_NAV_LOITER_TIME",
    "MAV_CMD_NAV_RETURN_TO_LAUNCH",
    "MAV_CMD_NAV_LAND",
    "MAV_CMD_NAV_TAKEOFF",
    "MAV_CMD_NAV_ARC_WAYPOINT",
    "MAV_CMD_NAV_DELAY",
    "MAV_CMD_CONDITION_YAW",
    "MAV_CMD_DO_JUMP",
    "MAV_CMD_DO_CHANGE_SPEED",
    "MAV_CMD_DO_SET_ROI_LOCATION",
    "MAV_CMD_DO_SET_ROI_NONE",
    "MAV_CMD_DO_SET_ROI",
    "MAV_CMD_NAV_LOITER_TO_ALT",
    "MAV_CMD_CONDITION_GATE",
    "PAYLOAD_COMMANDS",
    "SUPPORTED_COMMANDS",
    "SUPPORTED_FRAMES",
    "NAV_COMMANDS",
    "DO_JUMP_FOREVER_CAP",
    "LAND_BELOW_GROUND_M",
    "ROI_CENTRE_TOLERANCE_M",
    "MissionResult",
    "MissionIssue",
    "MissionItem",
    "MissionEvent",
    "NavigatorSettings",
    "validate_mission",
    "legs_preview",
    "Leg",
    "LegBuilder",
    "latlon_given",
    "roi_kind",
    "alt_above_home_m",
    "item_ned",
    "item_end_ned",
    "takeoff_alt_above_home_m",
]
