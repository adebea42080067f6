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
    ALTCTL = "altctl"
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
    """As MAVLink's MAV_LANDED_STATE."""

    ON_GROUND = mavlink.MAV_LANDED_STATE_ON_GROUND
    IN_AIR = mavlink.MAV_LANDED_STATE_IN_AIR
    TAKEOFF = mavlink.MAV_LANDED_STATE_TAKEOFF
    LANDING = mavlink.MAV_LANDED_STATE_LANDING


class MissionState(enum.IntEnum):
    """As MAVLink's MISSION_STATE."""

    UNKNOWN = mavlink.MISSION_STATE_UNKNOWN
    NO_MISSION = mavlink.MISSION_STATE_NO_MISSION
    NOT_STARTED = mavlink.MISSION_STATE_NOT_STARTED
    ACTIVE = mavlink.MISSION_STATE_ACTIVE
    PAUSED = mavlink.MISSION_STATE_PAUSED
    COMPLETE = mavlink.MISSION_STATE_COMPLETE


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
    position_aided: bool = True  # the estimator still aids its horizontal position
    position_eph_m: float = 0.0  # 1-sigma horizontal position uncertainty (m)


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


@dataclass(frozen=True)
class ManualInput:
    """One stick sample (MANUAL_CONTROL as PX4's receiver scales it), each axis -1..1: roll
    (right +), pitch (forward +), yaw (clockwise seen from above +), throttle (up +, 0 =
    centre). ``source`` names the link it came by (PX4 keeps to the first MAVLink channel),
    ``t_s`` / ``wall_s``: when it arrived, simulated / monotonic wall seconds."""

    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    throttle: float = 0.0
    buttons: int = 0
    source: str = ""
    t_s: float = 0.0
    wall_s: float = 0.0


@dataclass
class Event:
    """Something the outside world should hear about (STATUSTEXT, MISSION_ITEM_REACHED...)."""

    kind: str            # "text", "mission_current", "mission_reached", "mission_finished",
    #                      "home" (the home position changed)
    text: str = ""
    severity: int = mavlink.MAV_SEVERITY_INFO
    seq: int = -1
