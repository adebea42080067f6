"""The vehicle's telemetry streams: which messages at which default rates (as PX4 SITL's
links send them), and how the ``Telemetry`` snapshot becomes each message. Part of
``MavlinkEndpoint``."""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import common as mavlink

from flightplan import px4
from vehicle_sim.commander.types import Mode
from vehicle_sim.mavlink.fields import UINT16_UNKNOWN, dop_x100, e7, scaled
from vehicle_sim.mavlink.modes import PX4_AUTO_MAIN, PX4_MODES
from vehicle_sim.mavlink.telemetry import Telemetry
from vehicle_sim.payload import gimbal

M = mavlink
SENSOR_BITS = (M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
               | M.MAV_SYS_STATUS_SENSOR_3D_MAG | M.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
               | M.MAV_SYS_STATUS_SENSOR_GPS | M.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
               | M.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
               | M.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
               | M.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL | M.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
               | M.MAV_SYS_STATUS_SENSOR_BATTERY | M.MAV_SYS_STATUS_AHRS)
PREARM_BIT = M.MAV_SYS_STATUS_PREARM_CHECK
#: the simulated gimbal: device id 1 (1..6: a gimbal without MAVLink of its own, managed and
#: answered for by the autopilot component, as PX4's gimbal module does for its outputs)
GIMBAL_DEVICE_ID = 1
GIMBAL_DEVICE_CAPS = (M.GIMBAL_DEVICE_CAP_FLAGS_HAS_NEUTRAL
                      | M.GIMBAL_DEVICE_CAP_FLAGS_HAS_ROLL_AXIS
                      | M.GIMBAL_DEVICE_CAP_FLAGS_HAS_ROLL_LOCK
                      | M.GIMBAL_DEVICE_CAP_FLAGS_HAS_PITCH_AXIS
                      | M.GIMBAL_DEVICE_CAP_FLAGS_HAS_PITCH_LOCK
                      | M.GIMBAL_DEVICE_CAP_FLAGS_HAS_YAW_AXIS
                      | M.GIMBAL_DEVICE_CAP_FLAGS_HAS_YAW_FOLLOW
                      | M.GIMBAL_DEVICE_CAP_FLAGS_HAS_YAW_LOCK
                      | M.GIMBAL_DEVICE_CAP_FLAGS_SUPPORTS_INFINITE_YAW)
GIMBAL_MANAGER_CAPS = GIMBAL_DEVICE_CAPS | M.GIMBAL_MANAGER_CAP_FLAGS_CAN_POINT_LOCATION_GLOBAL
# default stream rates (Hz, simulated time) as PX4 SITL's links send them
DEFAULT_RATES_HZ = {
    "HEARTBEAT": 1.0, "SYS_STATUS": 2.0, "ATTITUDE": 20.0, "ATTITUDE_QUATERNION": 10.0,
    "LOCAL_POSITION_NED": 10.0, "GLOBAL_POSITION_INT": 10.0, "GPS_RAW_INT": 5.0,
    "HOME_POSITION": 0.5, "EXTENDED_SYS_STATE": 2.0, "BATTERY_STATUS": 1.0, "ALTITUDE": 5.0,
    "VFR_HUD": 4.0, "POSITION_TARGET_LOCAL_NED": 10.0, "MISSION_CURRENT": 1.0,
    "HIL_STATE_QUATERNION": 0.0, "TIMESYNC": 0.0, "ATTITUDE_TARGET": 10.0,
    "GIMBAL_DEVICE_ATTITUDE_STATUS": 5.0, "GIMBAL_MANAGER_STATUS": 1.0,
    # gimbal protocol v2 discovery, sent on REQUEST_MESSAGE (MAVSDK asks each component)
    "GIMBAL_MANAGER_INFORMATION": 0.0, "GIMBAL_DEVICE_INFORMATION": 0.0,
}
STREAM_IDS = {name: getattr(M, f"MAVLINK_MSG_ID_{name}") for name in DEFAULT_RATES_HZ}
STREAM_NAMES = {v: k for k, v in STREAM_IDS.items()}


class Streams:
    """Sends the telemetry streams (mixin of ``MavlinkEndpoint``)."""

    def send_now(self, name: str) -> None:
        """Send one stream message on every link now (e.g. a HEARTBEAT after a mode change)."""
        msg = self._msg(name, self.telemetry())
        if msg is not None:
            self.broadcast(msg)

    def send_mission_current(self) -> None:
        tel = self.telemetry()
        self.broadcast(self._msg("MISSION_CURRENT", tel))

    def send_streams(self, t_s: float) -> None:
        tel = None
        for ln in self.links:
            for name, rate in ln.rates_hz.items():
                if rate <= 0:
                    continue
                if t_s + 1e-9 < ln.next_due_s[name]:
                    continue
                ln.next_due_s[name] = max(ln.next_due_s[name] + 1.0 / rate, t_s)
                if tel is None:
                    tel = self.telemetry()
                msg = self._msg(name, tel)
                if msg is not None:
                    self._send(ln, msg)
        key = (self.commander.mission_current, len(self.missions.get(0, [])),
               int(self.commander.mission_state))
        if key != self.last_mission_current:
            self.last_mission_current = key
            self.send_mission_current()

    def _msg(self, name: str, tel: Telemetry):
        mav = self.mav
        tb = int(tel.time_s * 1000) & 0xFFFFFFFF
        tu = int(tel.time_s * 1e6)
        if name == "HEARTBEAT":
            mode = Mode(tel.mode)
            main, sub = PX4_MODES.get(mode, PX4_MODES[Mode.HOLD])
            base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | M.MAV_MODE_FLAG_STABILIZE_ENABLED \
                | M.MAV_MODE_FLAG_GUIDED_ENABLED
            if main == PX4_AUTO_MAIN:
                base |= M.MAV_MODE_FLAG_AUTO_ENABLED
            if mode in (Mode.POSCTL, Mode.ALTCTL):
                # PX4 (mavlink_messages.cpp get_mavlink_navigation_mode): stick modes set
                # MANUAL_INPUT_ENABLED; Altitude mode is not GUIDED
                base |= M.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
                if mode == Mode.ALTCTL:
                    base &= ~M.MAV_MODE_FLAG_GUIDED_ENABLED
            if tel.armed:
                base |= M.MAV_MODE_FLAG_SAFETY_ARMED
            status = M.MAV_STATE_ACTIVE if tel.armed else M.MAV_STATE_STANDBY
            return mav.heartbeat_encode(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, base,
                                        px4.pack_custom_mode(main, sub), status)
        if name == "SYS_STATUS":
            # the health bits follow the arming checks (PX4 reports its health-and-arming
            # checks here): the GPS bit, which MAVSDK reads as global/local position OK, only
            # once the estimator has converged; PREARM_CHECK only when an arm would succeed
            health = SENSOR_BITS if tel.sensors_ok else 0
            if not tel.estimator_ok:
                health &= ~(M.MAV_SYS_STATUS_SENSOR_GPS
                            | M.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL)
            if not tel.battery_ok:
                health &= ~M.MAV_SYS_STATUS_SENSOR_BATTERY
            if tel.prearm_ok and not tel.armed:
                health |= PREARM_BIT
            present = SENSOR_BITS | PREARM_BIT
            if tel.manual_control_ok:
                # PX4 (SYS_STATUS.hpp, rcAndDataLinkCheck.cpp): the RC receiver bit is present
                # while manual control (here MANUAL_CONTROL) is valid
                present |= M.MAV_SYS_STATUS_SENSOR_RC_RECEIVER
                health |= M.MAV_SYS_STATUS_SENSOR_RC_RECEIVER
            if not tel.battery_connected:           # no pack: unknown, as the spec says
                return mav.sys_status_encode(present, present,
                                             health & ~M.MAV_SYS_STATUS_SENSOR_BATTERY, 250,
                                             UINT16_UNKNOWN, -1, -1, 0, 0, 0, 0, 0, 0)
            return mav.sys_status_encode(present, present, health, 250,
                                         int(tel.battery_voltage_v * 1000),
                                         int(tel.battery_current_a * 100),
                                         int(tel.battery_remaining * 100), 0, 0, 0, 0, 0, 0)
        if name == "ATTITUDE":
            e, r = tel.euler_rad, tel.rates_radps
            return mav.attitude_encode(tb, e[0], e[1], e[2], r[0], r[1], r[2])
        if name == "ATTITUDE_QUATERNION":
            q, r = tel.quaternion, tel.rates_radps
            return mav.attitude_quaternion_encode(tb, q[0], q[1], q[2], q[3], r[0], r[1], r[2])
        if name == "LOCAL_POSITION_NED":
            p, v = tel.pos_ned_m, tel.vel_ned_mps
            return mav.local_position_ned_encode(tb, p[0], p[1], p[2], v[0], v[1], v[2])
        if name == "GLOBAL_POSITION_INT":
            v = tel.vel_ned_mps
            hdg = int(round(math.degrees(tel.euler_rad[2]) % 360.0 * 100)) % 36000
            return mav.global_position_int_encode(
                tb, e7(tel.lat_deg), e7(tel.lon_deg), scaled(tel.alt_amsl_m, 1000),
                scaled(tel.alt_above_home_m, 1000), scaled(v[0], 100), scaled(v[1], 100),
                scaled(v[2], 100), hdg)
        if name == "GPS_RAW_INT":
            # PX4 (GPS_RAW_INT.hpp): eph/epv are HDOP/VDOP x100; the accuracies travel in
            # h_acc/v_acc (mm) and vel_acc (mm/s); no fix: eph/epv/vel/cog unknown
            gv = tel.gps_vel_ned_mps
            fix = tel.gps_fix_type >= 2
            vel = scaled(math.hypot(gv[0], gv[1]), 100) if fix else UINT16_UNKNOWN
            cog = (int(round(math.degrees(math.atan2(gv[1], gv[0])) % 360.0 * 100)) % 36000
                   if fix else UINT16_UNKNOWN)
            return mav.gps_raw_int_encode(
                tu, tel.gps_fix_type, e7(tel.gps_lat_deg), e7(tel.gps_lon_deg),
                scaled(tel.gps_alt_m, 1000), dop_x100(tel.gps_hdop), dop_x100(tel.gps_vdop),
                vel, cog, tel.gps_satellites, scaled(tel.gps_alt_m, 1000),
                scaled(tel.gps_eph_m, 1000) if fix else 0,
                scaled(tel.gps_epv_m, 1000) if fix else 0,
                scaled(tel.gps_vel_acc_mps, 1000) if fix else 0, 0, 0)
        if name == "HOME_POSITION":
            if not tel.home_valid:
                return None                      # PX4 sends it only once home is valid
            h, hy = tel.home_ned_m, tel.home_yaw_rad
            q = [math.cos(hy / 2.0), 0.0, 0.0, math.sin(hy / 2.0)]    # yaw only (v1.14-1.16)
            return mav.home_position_encode(e7(tel.home_lat_deg), e7(tel.home_lon_deg),
                                            scaled(tel.home_alt_m, 1000), float(h[0]),
                                            float(h[1]), float(h[2]), q, 0.0, 0.0, 0.0, tu)
        if name == "EXTENDED_SYS_STATE":
            return mav.extended_sys_state_encode(M.MAV_VTOL_STATE_UNDEFINED, tel.landed_state)
        if name == "BATTERY_STATUS":
            if not tel.battery_connected:
                return None                         # PX4: no battery_status published
            cells = [int(tel.battery_voltage_v / tel.n_cells * 1000)] * tel.n_cells
            cells += [UINT16_UNKNOWN] * (10 - len(cells))
            return mav.battery_status_encode(0, M.MAV_BATTERY_FUNCTION_ALL,
                                             M.MAV_BATTERY_TYPE_LIPO, 2500, cells,
                                             int(tel.battery_current_a * 100),
                                             int(tel.battery_consumed_mah), -1,
                                             int(tel.battery_remaining * 100), 0,
                                             tel.battery_charge_state)
        if name == "ALTITUDE":
            return mav.altitude_encode(tu, tel.alt_amsl_m, tel.alt_amsl_m, -tel.pos_ned_m[2],
                                       tel.alt_above_home_m, float("nan"), float("nan"))
        if name == "VFR_HUD":
            v = tel.vel_ned_mps
            gs = math.hypot(v[0], v[1])
            hdg = int(math.degrees(tel.euler_rad[2]) % 360.0)
            return mav.vfr_hud_encode(gs, gs, hdg, int(tel.throttle * 100), tel.alt_amsl_m,
                                      -v[2])
        if name == "POSITION_TARGET_LOCAL_NED":
            p, v, a = tel.sd_pos_ned_m, tel.sd_vel_ned_mps, tel.sd_acc_ned_mps2
            return mav.position_target_local_ned_encode(tb, M.MAV_FRAME_LOCAL_NED, 0, p[0], p[1],
                                                        p[2], v[0], v[1], v[2], a[0], a[1],
                                                        a[2], tel.sd_yaw_rad,
                                                        tel.sd_yaw_rate_radps)
        if name == "ATTITUDE_TARGET":
            return mav.attitude_target_encode(tb, 0b00000111, list(tel.att_sp_q), 0.0, 0.0, 0.0,
                                              tel.thrust_sp)
        if name == "MISSION_CURRENT":
            return mav.mission_current_encode(tel.mission_seq, tel.mission_total,
                                              tel.mission_state, 0)
        if name == "HIL_STATE_QUATERNION":
            v, r = tel.true_vel_ned_mps, tel.true_rates_radps
            return mav.hil_state_quaternion_encode(
                tu, list(tel.true_quaternion), r[0], r[1], r[2], e7(tel.true_lat_deg),
                e7(tel.true_lon_deg), scaled(tel.true_alt_amsl_m, 1000), scaled(v[0], 100),
                scaled(v[1], 100), scaled(v[2], 100), 0, 0, 0, 0, -1000)
        if name == "TIMESYNC":
            return mav.timesync_encode(0, int(tel.time_s * 1e9))
        if name == "GIMBAL_DEVICE_ATTITUDE_STATUS":
            # PX4 (autopilot-driven gimbal, device id 1): roll / pitch locked to the horizon,
            # yaw in the vehicle frame unless locked to north
            flags = (M.GIMBAL_DEVICE_FLAGS_ROLL_LOCK | M.GIMBAL_DEVICE_FLAGS_PITCH_LOCK
                     | M.GIMBAL_DEVICE_FLAGS_YAW_IN_VEHICLE_FRAME)
            if tel.gimbal_yaw_lock:
                flags |= M.GIMBAL_DEVICE_FLAGS_YAW_LOCK
            r = tel.gimbal_rates_radps
            return mav.gimbal_device_attitude_status_encode(
                0, 0, tb, flags, [float(v) for v in tel.gimbal_q], float(r[0]), float(r[1]),
                float(r[2]), 0, float(tel.euler_rad[2]), float("nan"), GIMBAL_DEVICE_ID)
        if name == "GIMBAL_MANAGER_STATUS":
            flags = M.GIMBAL_MANAGER_FLAGS_ROLL_LOCK | M.GIMBAL_MANAGER_FLAGS_PITCH_LOCK
            if tel.gimbal_yaw_lock:
                flags |= M.GIMBAL_MANAGER_FLAGS_YAW_LOCK
            sysid, compid = tel.gimbal_primary_control
            sys2, comp2 = tel.gimbal_secondary_control
            return mav.gimbal_manager_status_encode(tb, flags, GIMBAL_DEVICE_ID, sysid, compid,
                                                    sys2, comp2)
        if name == "GIMBAL_MANAGER_INFORMATION":
            # the autopilot is the gimbal manager of its (non-MAVLink) gimbal device 1, as
            # PX4's gimbal module announces it
            lim = gimbal.LIMITS_RAD
            return mav.gimbal_manager_information_encode(tb, GIMBAL_MANAGER_CAPS,
                                                         GIMBAL_DEVICE_ID, *lim)
        if name == "GIMBAL_DEVICE_INFORMATION":
            lim = gimbal.LIMITS_RAD
            return mav.gimbal_device_information_encode(
                tb, b"quad-trajectory", b"simulated gimbal", b"", 0, 0, self.uid,
                GIMBAL_DEVICE_CAPS, 0, *lim, GIMBAL_DEVICE_ID)
        return None
