"""The simulated gimbal: a pure state machine fed by time and the vehicle's heading.

No MAVLink here: ``command`` takes a gimbal command's number and its seven params (mission
item or COMMAND_LONG order), ``update`` moves the gimbal toward its target at the slew rate,
``attitude`` gives what PX4 reports in GIMBAL_DEVICE_ATTITUDE_STATUS: the quaternion
(w, x, y, z) of roll, pitch (earth-stabilised, PX4's default roll/pitch lock) and yaw
relative to the vehicle's heading (PX4 sends YAW_IN_VEHICLE_FRAME), body rates, and whether
the yaw is locked to north (earth frame) or follows the vehicle.

Commands (angles in degrees, NaN = leave that axis), as gimbal protocol v2 defines them:

* DO_GIMBAL_MANAGER_PITCHYAW: p1 pitch (positive up), p2 yaw, or with both NaN p3 / p4 pitch
  and yaw rates (deg/s); p5 GIMBAL_MANAGER_FLAGS: YAW_LOCK (16) makes p2 a compass angle
  (earth frame), else relative to the vehicle; RETRACT (1) / NEUTRAL (2) centre the gimbal.
* DO_MOUNT_CONTROL: p1 pitch, p2 roll, p3 yaw (vehicle frame), p7 MAV_MOUNT_MODE: 2
  MAVLINK_TARGETING uses the angles, 0 RETRACT / 1 NEUTRAL centre the gimbal, other modes
  are ignored.
* DO_GIMBAL_MANAGER_CONFIGURE: p1 / p2 primary, p3 / p4 secondary control sysid / compid
  (kept for GIMBAL_MANAGER_STATUS): >= 0 sets, -1 leaves, -3 releases (0 / 0); -2 "the
  sender" is resolved by the caller, who knows it.  DO_MOUNT_CONFIGURE: no effect.

``set_attitude`` takes GIMBAL_MANAGER_SET_ATTITUDE / _SET_PITCHYAW (an attitude, or rates
while the attitude is NaN); ``set_roi`` points the gimbal at a location (DO_SET_ROI_LOCATION,
as PX4's gimbal module does) until the next angle command or ROI_NONE. Rates move the target
on until the next command, within the axis limits.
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
#: (roll min, max, pitch min, max, yaw min, max) rad, as GIMBAL_*_INFORMATION report them
LIMITS_RAD = (-ROLL_LIMIT_RAD, ROLL_LIMIT_RAD, -PITCH_LIMIT_RAD, PITCH_LIMIT_RAD, -math.pi,
              math.pi)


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
        self.secondary_control: tuple[int, int] = (0, 0)
        self.target_rates_radps: tuple[float, float] | None = None   # pitch, yaw rate mode
        self.roi_ned: np.ndarray | None = None                        # point at this (NED m)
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
            if p[0] is None and p[1] is None and (p[2] is not None or p[3] is not None):
                self._rates(flags, math.radians(p[2] or 0.0), math.radians(p[3] or 0.0))
                return True
            self.set_angles(flags, None if p[0] is None else math.radians(p[0]),
                         None if p[1] is None else math.radians(p[1]))
        elif cmd == MAV_CMD_DO_MOUNT_CONTROL:
            mode = p[6]
            if mode in (_MOUNT_RETRACT, _MOUNT_NEUTRAL):
                self.centre()
            elif mode == _MOUNT_MAVLINK_TARGETING:
                self.target_rates_radps = self.roi_ned = None
                if p[0] is not None:
                    self.target_pitch_rad = self._clip(math.radians(p[0]), PITCH_LIMIT_RAD)
                if p[1] is not None:
                    self.target_roll_rad = self._clip(math.radians(p[1]), ROLL_LIMIT_RAD)
                if p[2] is not None:
                    self.yaw_lock = False
                    self.target_yaw_rad = float(wrap_angle(math.radians(p[2])))
        elif cmd == MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE:
            self.primary_control = self._control(self.primary_control, p[0], p[1])
            self.secondary_control = self._control(self.secondary_control, p[2], p[3])
        elif cmd != MAV_CMD_DO_MOUNT_CONFIGURE:
            return False
        return True

    @staticmethod
    def _control(now: tuple[int, int], sysid: float | None, compid: float | None
                 ) -> tuple[int, int]:
        """DO_GIMBAL_MANAGER_CONFIGURE's rule for one sysid/compid pair: >= 0 sets, -3
        releases, anything else (-1, NaN) leaves it."""
        if sysid is None or compid is None:
            return now
        if sysid >= 0 and compid >= 0:
            return int(sysid), int(compid)
        if sysid == -3 or compid == -3:
            return 0, 0
        return now

    def set_angles(self, flags: int, pitch_rad: float | None, yaw_rad: float | None) -> None:
        """Angle targets (None: leave that axis); ends rate and ROI pointing."""
        self.target_rates_radps = self.roi_ned = None
        if pitch_rad is not None:
            self.target_pitch_rad = self._clip(pitch_rad, PITCH_LIMIT_RAD)
        if yaw_rad is not None:
            self.yaw_lock = bool(flags & _FLAG_YAW_LOCK)
            self.target_yaw_rad = float(wrap_angle(yaw_rad))

    def _rates(self, flags: int, pitch_rate_radps: float, yaw_rate_radps: float) -> None:
        """Move the targets at these rates (rad/s) from where the gimbal is."""
        self.roi_ned = None
        self.yaw_lock = bool(flags & _FLAG_YAW_LOCK)
        self.target_pitch_rad = self.pitch_rad
        self.target_yaw_rad = self.yaw_rad if not self.yaw_lock else self.target_yaw_rad
        self.target_rates_radps = (pitch_rate_radps, yaw_rate_radps)

    def set_attitude(self, flags: int, q: tuple[float, float, float, float] | None,
                     pitch_rate_radps: float | None, yaw_rate_radps: float | None) -> None:
        """GIMBAL_MANAGER_SET_ATTITUDE: the attitude ``q`` (w, x, y, z; yaw in the vehicle
        frame unless YAW_LOCK) if given, else the rates (rad/s, None = 0)."""
        if flags & (_FLAG_RETRACT | _FLAG_NEUTRAL):
            self.centre()
            return
        if q is not None:
            w, x, y, z = q
            pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
            yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
            self.set_angles(flags, pitch, yaw)
        elif pitch_rate_radps is not None or yaw_rate_radps is not None:
            self._rates(flags, pitch_rate_radps or 0.0, yaw_rate_radps or 0.0)

    def set_roi(self, roi_ned: np.ndarray | None) -> None:
        """Point at ``roi_ned`` (NED m, the local frame) from now on; None: stop pointing
        (the gimbal stays where it is)."""
        self.target_rates_radps = None
        if roi_ned is None:
            if self.roi_ned is not None:
                self.roi_ned = None
                self.target_pitch_rad, self.target_yaw_rad = self.pitch_rad, self.yaw_rad
                self.yaw_lock = False
            return
        self.roi_ned = np.array(roi_ned, dtype=float).reshape(3)

    def centre(self) -> None:
        """Point the gimbal forward and level (its neutral position)."""
        self.target_roll_rad = self.target_pitch_rad = self.target_yaw_rad = 0.0
        self.yaw_lock = False
        self.target_rates_radps = self.roi_ned = None

    @staticmethod
    def _clip(a: float, lim: float) -> float:
        return min(max(a, -lim), lim)

    def update(self, t_s: float, vehicle_yaw_rad: float,
               vehicle_pos_ned: np.ndarray | None = None) -> None:
        """Slew toward the targets up to time ``t_s`` (s); ``vehicle_yaw_rad``: the vehicle's
        heading (compass rad), needed when the yaw is locked to north; ``vehicle_pos_ned``
        (NED m), needed to point at a ROI."""
        t = float(t_s)
        dt = 0.0 if self._t is None else max(t - self._t, 0.0)
        self._t = t
        if self.target_rates_radps is not None:
            pr, yr = self.target_rates_radps
            self.target_pitch_rad = self._clip(self.target_pitch_rad + pr * dt, PITCH_LIMIT_RAD)
            self.target_yaw_rad = float(wrap_angle(self.target_yaw_rad + yr * dt))
        if self.roi_ned is not None and vehicle_pos_ned is not None:
            d = self.roi_ned - np.asarray(vehicle_pos_ned, dtype=float)
            horiz = math.hypot(d[0], d[1])
            if horiz > 0.1 or abs(d[2]) > 0.1:
                self.target_pitch_rad = self._clip(math.atan2(-d[2], horiz), PITCH_LIMIT_RAD)
                if horiz > 0.1:
                    self.yaw_lock = True
                    self.target_yaw_rad = math.atan2(d[1], d[0])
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
