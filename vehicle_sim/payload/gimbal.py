"""The simulated gimbal: a pure state machine fed by time and the vehicle's heading.

No MAVLink here: ``command`` takes a gimbal command's number and its seven params (mission
item or COMMAND_LONG order), ``update`` moves the gimbal toward its target at the slew rate,
``attitude`` gives what PX4 reports in GIMBAL_DEVICE_ATTITUDE_STATUS: the quaternion
(w, x, y, z) of roll, pitch (earth-stabilised, PX4's default roll/pitch lock) and yaw
relative to the vehicle's heading (PX4 sends YAW_IN_VEHICLE_FRAME), body rates, and whether
the yaw is locked to north (earth frame) or follows the vehicle.

Commands (angles in degrees, NaN = leave that axis):

* DO_GIMBAL_MANAGER_PITCHYAW: p1 pitch (positive up), p2 yaw, p5 GIMBAL_MANAGER_FLAGS:
  YAW_LOCK (16) makes p2 a compass angle (earth frame), else relative to the vehicle;
  RETRACT (1) / NEUTRAL (2) centre the gimbal.
* DO_MOUNT_CONTROL: p1 pitch, p2 roll, p3 yaw (vehicle frame), p7 MAV_MOUNT_MODE: 2
  MAVLINK_TARGETING uses the angles, 0 RETRACT / 1 NEUTRAL centre the gimbal, other modes
  are ignored.
* DO_GIMBAL_MANAGER_CONFIGURE: p1 / p2 primary control sysid / compid (kept for
  GIMBAL_MANAGER_STATUS; negative values leave them).  DO_MOUNT_CONFIGURE: no effect.
"""

from __future__ import annotations

import math

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan.angles import wrap_angle
from vehicle_sim.autopilot.estimation import euler_to_quat
from vehicle_sim.payload.command import command_params

MAV_CMD_DO_MOUNT_CONFIGURE = mavlink.MAV_CMD_DO_MOUNT_CONFIGURE
MAV_CMD_DO_MOUNT_CONTROL = mavlink.MAV_CMD_DO_MOUNT_CONTROL
MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW = mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW
MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE = mavlink.MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE
GIMBAL_COMMANDS = frozenset({MAV_CMD_DO_MOUNT_CONFIGURE, MAV_CMD_DO_MOUNT_CONTROL,
                             MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW,
                             MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE})
_FLAG_RETRACT = mavlink.GIMBAL_MANAGER_FLAGS_RETRACT
_FLAG_NEUTRAL = mavlink.GIMBAL_MANAGER_FLAGS_NEUTRAL
_FLAG_YAW_LOCK = mavlink.GIMBAL_MANAGER_FLAGS_YAW_LOCK
_MOUNT_RETRACT, _MOUNT_NEUTRAL, _MOUNT_MAVLINK_TARGETING = 0, 1, 2

#: slew rate of every axis (rad/s)
SLEW_RATE_RADPS = math.radians(90.0)
#: pitch and roll limits (rad); yaw turns freely
PITCH_LIMIT_RAD = math.radians(90.0)
ROLL_LIMIT_RAD = math.radians(45.0)


class Gimbal:
    """Gimbal state: the angles now (rad), their targets and the yaw mode."""

    def __init__(self) -> None:
        self.roll_rad = 0.0
        self.pitch_rad = 0.0
        self.yaw_rad = 0.0               # relative to the vehicle's heading
        self.target_roll_rad = 0.0
        self.target_pitch_rad = 0.0
        self.target_yaw_rad = 0.0        # compass if yaw_lock, else relative to the vehicle
        self.yaw_lock = False
        self.rates_radps = np.zeros(3)
        self.primary_control: tuple[int, int] = (0, 0)
        self._t: float | None = None

    def command(self, cmd: int, params: tuple[float, ...], t_s: float) -> bool:
        """Apply a gimbal command (``params`` = param1..param7) at time ``t_s`` (s).
        Returns False if ``cmd`` is not a gimbal command."""
        p = command_params(params)
        if cmd == MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW:
            flags = int(p[4]) if p[4] is not None else 0
            if flags & (_FLAG_RETRACT | _FLAG_NEUTRAL):
                self.centre()
                return True
            if p[0] is not None:
                self.target_pitch_rad = self._clip(math.radians(p[0]), PITCH_LIMIT_RAD)
            if p[1] is not None:
                self.yaw_lock = bool(flags & _FLAG_YAW_LOCK)
                self.target_yaw_rad = float(wrap_angle(math.radians(p[1])))
        elif cmd == MAV_CMD_DO_MOUNT_CONTROL:
            mode = p[6]
            if mode in (_MOUNT_RETRACT, _MOUNT_NEUTRAL):
                self.centre()
            elif mode == _MOUNT_MAVLINK_TARGETING:
                if p[0] is not None:
                    self.target_pitch_rad = self._clip(math.radians(p[0]), PITCH_LIMIT_RAD)
                if p[1] is not None:
                    self.target_roll_rad = self._clip(math.radians(p[1]), ROLL_LIMIT_RAD)
                if p[2] is not None:
                    self.yaw_lock = False
                    self.target_yaw_rad = float(wrap_angle(math.radians(p[2])))
        elif cmd == MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE:
            if p[0] is not None and p[0] >= 0 and p[1] is not None and p[1] >= 0:
                self.primary_control = (int(p[0]), int(p[1]))
        elif cmd != MAV_CMD_DO_MOUNT_CONFIGURE:
            return False
        return True

    def centre(self) -> None:
        """Point the gimbal forward and level (its neutral position)."""
        self.target_roll_rad = self.target_pitch_rad = self.target_yaw_rad = 0.0
        self.yaw_lock = False

    @staticmethod
    def _clip(a: float, lim: float) -> float:
        return min(max(a, -lim), lim)

    def update(self, t_s: float, vehicle_yaw_rad: float) -> None:
        """Slew toward the targets up to time ``t_s`` (s); ``vehicle_yaw_rad``: the vehicle's
        heading (compass rad), needed when the yaw is locked to north."""
        t = float(t_s)
        dt = 0.0 if self._t is None else max(t - self._t, 0.0)
        self._t = t
        want_yaw = self.target_yaw_rad
        if self.yaw_lock:
            want_yaw = float(wrap_angle(self.target_yaw_rad - float(vehicle_yaw_rad)))
        step = SLEW_RATE_RADPS * dt
        rates = np.zeros(3)
        for k, (name, want) in enumerate((("roll_rad", self.target_roll_rad),
                                          ("pitch_rad", self.target_pitch_rad),
                                          ("yaw_rad", want_yaw))):
            now = getattr(self, name)
            err = float(wrap_angle(want - now)) if name == "yaw_rad" else want - now
            move = min(max(err, -step), step)
            new = float(wrap_angle(now + move)) if name == "yaw_rad" else now + move
            setattr(self, name, new)
            rates[k] = move / dt if dt > 0.0 else 0.0
        self.rates_radps = rates

    def attitude_q(self) -> np.ndarray:
        """Quaternion (w, x, y, z) of (roll, pitch, yaw relative to the vehicle)."""
        return euler_to_quat(self.roll_rad, self.pitch_rad, self.yaw_rad)
