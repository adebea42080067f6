"""The commander's vocabulary: modes, command results, landed and mission state, the vehicle
status it is fed, offboard setpoints and the events it reports. Positions NED m (local frame)."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from pymavlink.dialects.v20 import common as mavlink


class Mode(enum.Enum):
    HOLD = "hold"
    POSCTL = "posctl"
    TAKEOFF = "takeoff"
    MISSION = "mission"
    RTL = "rtl"
    LAND = "land"
    OFFBOARD = "offboard"
    ORBIT = "orbit"


class CommandResult(enum.Enum):
    ACCEPTED = "accepted"
    TEMPORARILY_REJECTED = "temporarily_rejected"
    DENIED = "denied"
    UNSUPPORTED = "unsupported"
    FAILED = "failed"


class LandedState(enum.Enum):
    ON_GROUND = 1
    IN_AIR = 2
    TAKEOFF = 3
    LANDING = 4


class MissionState(enum.IntEnum):
    """As MAVLink's MISSION_STATE."""

    UNKNOWN = 0
    NO_MISSION = 1
    NOT_STARTED = 2
    ACTIVE = 3
    PAUSED = 4
    COMPLETE = 5


@dataclass
class VehicleStatus:
    """What the commander needs to know of the vehicle at the start of a block."""

    t_s: float
    pos_ned: np.ndarray
    vel_ned: np.ndarray
    yaw_rad: float
    on_ground: bool
    estimator_ok: bool
    battery_remaining: float = 1.0
    wall_s: float = 0.0          # the process's monotonic wall clock (s)
    gcs_heartbeat_t_s: float | None = None     # simulated time of the last GCS HEARTBEAT
    gcs_heartbeat_wall_s: float | None = None  # wall (monotonic) time of it; None: never


@dataclass
class OffboardSetpoint:
    """One offboard setpoint (NED m, m/s, m/s^2, rad, rad/s); None = not commanded. Body-frame
    setpoints arrive already rotated to NED (``vehicle_sim.mavlink.offboard``)."""

    pos: np.ndarray | None = None
    vel: np.ndarray | None = None
    acc: np.ndarray | None = None
    yaw: float | None = None
    yaw_rate: float | None = None
    t_s: float = 0.0
    attitude: tuple[float, float, float, float] | None = None   # roll, pitch, yaw, thrust 0..1
    wall_s: float = 0.0          # wall clock (monotonic s) when it arrived
    attitude_rates: tuple[float, float, float, float] | None = None  # p, q, r rad/s, thrust


@dataclass
class Event:
    """Something the outside world should hear about (STATUSTEXT, MISSION_ITEM_REACHED...)."""

    kind: str            # "text", "mission_current", "mission_reached", "mission_finished",
    #                      "home" (the home position changed)
    text: str = ""
    severity: int = mavlink.MAV_SEVERITY_INFO
    seq: int = -1
