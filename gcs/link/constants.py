"""MAVLink names and protocol constants shared by the link modules."""

from __future__ import annotations

from pymavlink import mavutil  # noqa: E402

from flightplan.px4 import PX4_MODES  # noqa: E402
from flightplan.wire import (  # noqa: E402
    MISSION_DEFAULT_TIMEOUT_S,
    MISSION_ITEM_TIMEOUT_S,
    MISSION_MAX_RETRIES,
)

M = mavutil.mavlink
DEFAULT_URL = "udpin:0.0.0.0:14550"
#: the ground station's own system id (MAVLink's convention for a GCS) and component id
GCS_SYSID = 255
GCS_COMPID = M.MAV_COMP_ID_MISSIONPLANNER
#: the component requests go to: the vehicle's autopilot
AP_COMP = M.MAV_COMP_ID_AUTOPILOT1
#: COMPONENT_ARM_DISARM param2 that forces arming / disarming (PX4, ArduPilot)
FORCE_ARM_DISARM = 21196
#: GLOBAL_POSITION_INT.hdg when the heading is unknown (UINT16_MAX)
HEADING_UNKNOWN = 65535
MODE_NAMES = {v: k for k, v in PX4_MODES.items() if k != "LOITER"}
RESULT_NAMES = {getattr(M, n): n[len("MAV_RESULT_"):] for n in dir(M)
                if n.startswith("MAV_RESULT_") and not n.endswith("ENUM_END")}
MISSION_RESULT_NAMES = {getattr(M, n): n[len("MAV_MISSION_"):] for n in dir(M)
                        if n.startswith("MAV_MISSION_") and not n.startswith("MAV_MISSION_TYPE")
                        and isinstance(getattr(M, n), int) and not n.endswith("ENUM_END")}
#: MAV_LANDED_STATE in words (the TUI's status panel, flight errors)
LANDED_STATE_NAMES = {M.MAV_LANDED_STATE_UNDEFINED: "unknown",
                      M.MAV_LANDED_STATE_ON_GROUND: "on ground",
                      M.MAV_LANDED_STATE_IN_AIR: "in air",
                      M.MAV_LANDED_STATE_TAKEOFF: "taking off",
                      M.MAV_LANDED_STATE_LANDING: "landing"}
MISSION_STATE_NAMES = {getattr(M, n): n[len("MISSION_STATE_"):] for n in dir(M)
                       if n.startswith("MISSION_STATE_") and not n.endswith("ENUM_END")}
MISSION_MSGS = ("MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK", "MISSION_COUNT",
                "MISSION_ITEM_INT", "MISSION_ITEM")
# mission protocol timeouts (MAVLink devguide, services/mission; flightplan.wire)
DEFAULT_TIMEOUT_S = MISSION_DEFAULT_TIMEOUT_S
ITEM_TIMEOUT_S = MISSION_ITEM_TIMEOUT_S
MAX_RETRIES = MISSION_MAX_RETRIES

