"""Offboard setpoints in: SET_POSITION_TARGET_LOCAL_NED / _GLOBAL_INT and SET_ATTITUDE_TARGET
decoded (frames and masks as PX4 reads them, ``vehicle_sim.mavlink.offboard``) into the
commander's ``OffboardSetpoint``. Part of ``MavlinkEndpoint``; no control math."""

from __future__ import annotations

import math
import time

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan.angles import quat_to_euler
from vehicle_sim.commander.types import OffboardSetpoint
from vehicle_sim.mavlink.commands import GLOBAL_AMSL_FRAMES, GLOBAL_RELATIVE_FRAMES
from vehicle_sim.mavlink.fields import all_finite
from vehicle_sim.mavlink.link import Link, Peer
from vehicle_sim.mavlink.offboard import ACC_BITS, POS_BITS, VEL_BITS, decode_local_ned

M = mavlink
BODY_RATE_BITS = (M.ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE
                  | M.ATTITUDE_TARGET_TYPEMASK_BODY_PITCH_RATE_IGNORE
                  | M.ATTITUDE_TARGET_TYPEMASK_BODY_YAW_RATE_IGNORE)
SETPOINT_ABS_MAX = 1e6        # m, m/s, m/s^2, rad: a position-target field beyond is refused
ATTITUDE_ABS_MAX = 1e3        # quaternion, thrust, rad/s: an attitude-target field beyond


class OffboardInput:
    """The offboard setpoint handlers (mixin of ``MavlinkEndpoint``)."""

    def _on_set_position_target_local_ned(self, link: Link, msg, peer: Peer) -> None:
        """Frames and masks as PX4's receiver reads them (``offboard``): LOCAL_NED and
        BODY_NED; other frames are refused with a STATUSTEXT (PX4 sends no ACK here)."""
        tel = self.telemetry()
        d = decode_local_ned(msg.coordinate_frame, msg.type_mask, (msg.x, msg.y, msg.z),
                             (msg.vx, msg.vy, msg.vz), (msg.afx, msg.afy, msg.afz), msg.yaw,
                             msg.yaw_rate, tuple(float(v) for v in tel.euler_rad))
        if d.error:
            self.statustext(d.error, M.MAV_SEVERITY_WARNING)
            return
        self.offboard_count += 1
        self.commander.offboard_setpoint(OffboardSetpoint(
            pos=d.pos_ned_m, vel=d.vel_ned_mps, acc=d.acc_ned_mps2, yaw=d.yaw_rad,
            yaw_rate=d.yaw_rate_radps, t_s=tel.time_s, wall_s=time.monotonic()))

    def _on_set_position_target_global_int(self, link: Link, msg, peer: Peer) -> None:
        """PX4 reads frames GLOBAL_INT and GLOBAL_RELATIVE_ALT_INT (and their newer non-INT
        numbers 0 and 3); terrain frames and the rest are refused with a STATUSTEXT."""
        if msg.coordinate_frame not in GLOBAL_AMSL_FRAMES + GLOBAL_RELATIVE_FRAMES:
            self.statustext(f"Offboard global: coordinate frame {msg.coordinate_frame} "
                            "unsupported", M.MAV_SEVERITY_WARNING)
            return
        m = msg.type_mask
        pos = None
        if not m & POS_BITS:
            lat, lon = msg.lat_int / 1e7, msg.lon_int / 1e7
            if not (-90 <= lat <= 90 and -180 <= lon <= 180) or not all_finite(msg.alt):
                return
            ned = self.commander.ned_of(lat, lon, self.telemetry().origin_alt_m)
            try:
                ned[2] = self._alt_to_ned_down(msg.alt, msg.coordinate_frame)
            except ValueError:
                self.statustext("Offboard setpoint rejected: altitude out of range",
                                M.MAV_SEVERITY_WARNING)
                return
            pos = tuple(ned)
        self._position_target(m | (POS_BITS if pos is None else 0), pos or (0.0, 0.0, 0.0),
                              (msg.vx, msg.vy, msg.vz), (msg.afx, msg.afy, msg.afz), msg.yaw,
                              msg.yaw_rate)

    def _position_target(self, m: int, pos, vel, acc, yaw, yaw_rate) -> None:
        """One SET_POSITION_TARGET_*: the fields the type_mask marks as used must be finite."""
        use_pos = not m & POS_BITS
        use_vel = not m & VEL_BITS
        use_acc = not m & ACC_BITS
        use_yaw = not m & M.POSITION_TARGET_TYPEMASK_YAW_IGNORE
        use_rate = not m & M.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE
        vals = []
        if use_pos:
            vals += list(pos)
        if use_vel:
            vals += list(vel)
        if use_acc:
            vals += list(acc)
        if use_yaw:
            vals.append(yaw)
        if use_rate:
            vals.append(yaw_rate)
        if not all_finite(*vals) or any(abs(v) > SETPOINT_ABS_MAX for v in vals):
            self.statustext("Offboard setpoint rejected: NaN or out of range",
                            M.MAV_SEVERITY_WARNING)
            return
        sp = OffboardSetpoint(
            pos=np.array(pos, dtype=float) if use_pos else None,
            vel=np.array(vel, dtype=float) if use_vel else None,
            acc=np.array(acc, dtype=float) if use_acc else None,
            yaw=float(yaw) if use_yaw else None,
            yaw_rate=float(yaw_rate) if use_rate else None,
            t_s=self.telemetry().time_s, wall_s=time.monotonic())
        self.offboard_count += 1
        self.commander.offboard_setpoint(sp)

    def _on_set_attitude_target(self, link: Link, msg, peer: Peer) -> None:
        """An attitude quaternion (or body rates, when the attitude is ignored) and thrust."""
        m = msg.type_mask
        use_att = not m & M.ATTITUDE_TARGET_TYPEMASK_ATTITUDE_IGNORE
        use_rates = not m & BODY_RATE_BITS
        use_thrust = not m & M.ATTITUDE_TARGET_TYPEMASK_THROTTLE_IGNORE
        vals = ([*msg.q] if use_att else []) + ([msg.thrust] if use_thrust else []) + (
            [msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate] if use_rates else [])
        if not all_finite(*vals) or any(abs(v) > ATTITUDE_ABS_MAX for v in vals):
            self.statustext("Attitude setpoint rejected: NaN or out of range",
                            M.MAV_SEVERITY_WARNING)
            return
        thrust = min(1.0, max(0.0, msg.thrust)) if use_thrust else 0.5
        now, wall = self.telemetry().time_s, time.monotonic()
        if use_att:
            w, x, y, z = msg.q
            n = math.sqrt(w * w + x * x + y * y + z * z)
            if n < 1e-6:
                self.statustext("Attitude setpoint rejected: zero quaternion",
                                M.MAV_SEVERITY_WARNING)
                return
            roll, pitch, yaw = (float(v) for v in quat_to_euler(np.array([w, x, y, z]) / n)[0])
            sp = OffboardSetpoint(t_s=now, attitude=(roll, pitch, yaw, thrust), wall_s=wall)
        elif use_rates:
            sp = OffboardSetpoint(t_s=now, wall_s=wall, attitude_rates=(
                msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate, thrust))
        else:
            return
        self.commander.offboard_setpoint(sp)
