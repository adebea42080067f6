"""Decoding of SET_POSITION_TARGET_LOCAL_NED (84) into NED setpoints, as PX4's MAVLink receiver
reads it (``handle_message_set_position_target_local_ned``; px4-semantics.md §5). Pure
functions: no I/O, no vehicle state beyond the attitude handed in.

This follows PX4, not the wider MAVLink spec, and says so:

* MAV_FRAME_LOCAL_NED (1): position, velocity and acceleration are NED (local origin) as given.
* MAV_FRAME_BODY_NED (8): a position is never used (PX4 drops it, whatever the mask); the
  velocity is rotated by the current yaw only (vz unchanged); the acceleration is rotated by
  the full attitude (body FRD -> NED).
* Every other frame, LOCAL_OFFSET_NED (7) and BODY_OFFSET_NED (9) included, is refused with a
  STATUSTEXT, as PX4 refuses them ("SET_POSITION_TARGET_LOCAL_NED coordinate frame N
  unsupported"; shortened here to fit one 50-character STATUSTEXT). The spec defines 7 and 9
  as offsets from the vehicle; PX4 implements neither.
* yaw and yaw_rate are absolute NED values in every frame.
* FORCE (type_mask bit 9) with a used acceleration: the whole message is refused, as PX4 does.

Masks, as PX4: in frame 1 each ignore bit makes only its own axis NaN ("not set"), so e.g.
position x/y with a climb rate vz is one setpoint; in frame 8 any of a group's bits drops the
whole velocity or acceleration. A vector with some axes used comes out with NaN in the others;
what a NaN axis means for the flight (PX4's PositionControl: not controlled by that kind of
setpoint) is the offboard source's business (``vehicle_sim.commander.sources``). The used
fields must be finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

M = mavlink
POS_BITS = 0b000000111
VEL_BITS = 0b000111000
ACC_BITS = 0b111000000
FORCE_BIT = M.POSITION_TARGET_TYPEMASK_FORCE_SET          # 512
YAW_BIT = M.POSITION_TARGET_TYPEMASK_YAW_IGNORE           # 1024
YAW_RATE_BIT = M.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE  # 2048
SUPPORTED_FRAMES = (M.MAV_FRAME_LOCAL_NED, M.MAV_FRAME_BODY_NED)


@dataclass
class LocalTarget:
    """A decoded setpoint in NED (m, m/s, m/s^2, rad, rad/s); None = not commanded, a NaN axis
    = that axis not commanded. ``error`` is the STATUSTEXT to send when the message is refused
    (then nothing else is set)."""

    pos_ned_m: np.ndarray | None = None
    vel_ned_mps: np.ndarray | None = None
    acc_ned_mps2: np.ndarray | None = None
    yaw_rad: float | None = None
    yaw_rate_radps: float | None = None
    error: str = ""


def rotation_body_to_ned(roll_rad: float, pitch_rad: float, yaw_rad: float) -> np.ndarray:
    """R (3x3) taking body FRD vectors to NED (ZYX Euler angles)."""
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([
        [cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy],
        [cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy],
        [-sp, sr * cp, cr * cp]])


def _axes(mask: int, bits: int) -> list[bool]:
    """Which of the three axes of one type_mask group are used (their ignore bit clear)."""
    low = bits & -bits
    return [not mask & (low << k) for k in range(3)]


def _masked(v: tuple[float, float, float], use: list[bool]) -> np.ndarray:
    """The vector with NaN in its unused axes."""
    return np.array([float(x) if u else math.nan for x, u in zip(v, use, strict=True)])


def decode_local_ned(frame: int, type_mask: int, pos: tuple[float, float, float],
                     vel: tuple[float, float, float], acc: tuple[float, float, float],
                     yaw: float, yaw_rate: float,
                     attitude_rad: tuple[float, float, float]) -> LocalTarget:
    """One SET_POSITION_TARGET_LOCAL_NED as PX4 reads it; ``attitude_rad`` = the vehicle's
    current (roll, pitch, yaw) estimate, used to rotate body-frame vectors to NED."""
    if frame not in SUPPORTED_FRAMES:
        return LocalTarget(error=f"Offboard: coordinate frame {frame} unsupported")
    use_pos, use_vel, use_acc = (_axes(type_mask, b) for b in (POS_BITS, VEL_BITS, ACC_BITS))
    body = frame == M.MAV_FRAME_BODY_NED
    if body:
        # PX4: any ignore bit drops the whole body-frame velocity / acceleration; a position
        # in BODY_NED is never used
        use_pos = [False] * 3
        use_vel = [all(use_vel)] * 3
        use_acc = [all(use_acc)] * 3
    if any(use_acc) and type_mask & FORCE_BIT:
        return LocalTarget(error="Offboard: force setpoints not supported")
    used = [v for v, u in zip((*pos, *vel, *acc), use_pos + use_vel + use_acc, strict=True)
            if u]
    use_yaw = not type_mask & YAW_BIT
    use_rate = not type_mask & YAW_RATE_BIT
    if use_yaw:
        used.append(yaw)
    if use_rate:
        used.append(yaw_rate)
    if not all(isinstance(v, int | float) and math.isfinite(v) and abs(v) <= 1e6
               for v in used):
        return LocalTarget(error="Offboard setpoint rejected: NaN or out of range")
    out = LocalTarget(yaw_rad=float(yaw) if use_yaw else None,
                      yaw_rate_radps=float(yaw_rate) if use_rate else None)
    if any(use_pos):
        out.pos_ned_m = _masked(pos, use_pos)
    if any(use_vel):
        v = _masked(vel, use_vel)
        if body:
            c, s = math.cos(attitude_rad[2]), math.sin(attitude_rad[2])
            v = np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])
        out.vel_ned_mps = v
    if any(use_acc):
        a = _masked(acc, use_acc)
        if body:
            a = rotation_body_to_ned(*attitude_rad) @ a
        out.acc_ned_mps2 = a
    return out
