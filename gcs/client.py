"""MAVLink client of the ground station (the public names; the implementation is ``gcs.link``).

* connection by pymavlink URL (default ``udpin:0.0.0.0:14550``, as MAVProxy's ``--master``);
* a HEARTBEAT from the ground station at 1 Hz with its own sysid;
* one reader per connection: immutable per-sysid ``VehicleState`` snapshots with a sequence
  number, rate-limited state subscriptions, waits on conditions;
* commands (COMMAND_LONG) with ACK handling and retransmission;
* the param protocol (PX4's bitwise INT32 encoding);
* the mission protocol for mission, fence and rally: upload, download, clear, set current, with
  the spec's timeouts and retries, falling back to MISSION_REQUEST/MISSION_ITEM for autopilots
  that do not send MISSION_REQUEST_INT;
* replies matched per request, so concurrent callers never take each other's; cancellation
  (``CancelToken``, ``cancel_all()``) and progress for the long operations;
* every frame in both directions recorded to a .tlog when one is given;
* ``AsyncVehicleLink``: the asyncio face over the same implementation.
"""

from __future__ import annotations

from flightplan.mission import MissionItem

from .link.aio import AsyncVehicleLink
from .link.cancel import CancelToken
from .link.constants import (
    DEFAULT_TIMEOUT_S,
    DEFAULT_URL,
    ITEM_TIMEOUT_S,
    MAX_RETRIES,
    MISSION_MSGS,
    MISSION_RESULT_NAMES,
    MODE_NAMES,
    PX4_MODES,
    RESULT_NAMES,
    M,
)
from .link.errors import Cancelled, CommandError, LinkError, MissionError, ParamError
from .link.state import VehicleState
from .link.subscription import Subscription
from .link.vehicle import VehicleLink

__all__ = ["AsyncVehicleLink", "CancelToken", "Cancelled", "CommandError", "DEFAULT_TIMEOUT_S",
           "DEFAULT_URL", "ITEM_TIMEOUT_S", "LinkError", "M", "MAX_RETRIES", "MISSION_MSGS",
           "MISSION_RESULT_NAMES", "MODE_NAMES", "MissionError", "MissionItem", "PX4_MODES",
           "ParamError", "RESULT_NAMES", "Subscription", "VehicleLink", "VehicleState"]
