"""The discrete records of a flight log: the vehicle's status texts, and the offboard setpoints
and commands the ground station sent (vehicle times in s, as ``gcs.analysis.flightlog``)."""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["StatusText", "OffboardSetpoint", "GcsCommand"]


class StatusText(NamedTuple):
    """A STATUSTEXT of the vehicle (chunks joined): vehicle time (s), MAV_SEVERITY, text."""

    t_s: float
    severity: int
    text: str


class OffboardSetpoint(NamedTuple):
    """A SET_POSITION_TARGET_LOCAL_NED the GCS sent: log time (Unix s), vehicle time (s),
    MAV_FRAME, POSITION_TARGET_TYPEMASK, position (NED m), velocity (NED m/s), acceleration
    (NED m/s^2), yaw (rad), yaw rate (rad/s).  Ignored fields are as sent (often 0 or NaN)."""

    t_log_s: float
    t_s: float
    frame: int
    type_mask: int
    pos_ned: tuple[float, float, float]
    vel_ned: tuple[float, float, float]
    acc_ned: tuple[float, float, float]
    yaw: float
    yaw_rate: float


class GcsCommand(NamedTuple):
    """A COMMAND_LONG / COMMAND_INT the GCS sent: log time (Unix s), vehicle time (s), MAV_CMD
    and its seven parameters (COMMAND_INT: x, y as sent, integers)."""

    t_log_s: float
    t_s: float
    command: int
    params: tuple[float, ...]
