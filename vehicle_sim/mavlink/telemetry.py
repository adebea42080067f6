"""Plain data that the vehicle process hands to its MAVLink endpoint: a snapshot of the vehicle.

Units: SI, NED metres in the local frame (origin fixed at start; home is a point in it) for
local positions, WGS84 degrees and metres AMSL for global ones, radians for angles. The endpoint
only converts these to MAVLink's integer units.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

#: dilutions of precision the simulated receiver reports (PX4's SITL GPS, SensorGpsSim, reports
#: these fixed values for a 3D fix); GPS_RAW_INT sends them x100 as eph/epv
SIM_GPS_HDOP = 0.7
SIM_GPS_VDOP = 1.1


def _zeros3() -> np.ndarray:
    """A field defaulting to a fresh zero 3-vector."""
    return field(default_factory=lambda: np.zeros(3))


def _identity_q() -> np.ndarray:
    """A field defaulting to a fresh identity quaternion (w, x, y, z)."""
    return field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))


@dataclass
class Telemetry:
    time_s: float = 0.0
    armed: bool = False
    mode: str = "hold"                    # commander.Mode value
    landed_state: int = mavlink.MAV_LANDED_STATE_ON_GROUND
    # estimate (what the vehicle believes)
    lat_deg: float = 0.0
    lon_deg: float = 0.0
    alt_amsl_m: float = 0.0
    pos_ned_m: np.ndarray = _zeros3()
    vel_ned_mps: np.ndarray = _zeros3()
    euler_rad: np.ndarray = _zeros3()
    rates_radps: np.ndarray = _zeros3()   # estimated, body
    quaternion: np.ndarray = _identity_q()
    acc_ned_mps2: np.ndarray = _zeros3()
    # ground truth
    true_lat_deg: float = 0.0
    true_lon_deg: float = 0.0
    true_alt_amsl_m: float = 0.0
    true_vel_ned_mps: np.ndarray = _zeros3()
    true_quaternion: np.ndarray = _identity_q()
    true_rates_radps: np.ndarray = _zeros3()
    # desired state S_d
    sd_pos_ned_m: np.ndarray = _zeros3()
    sd_vel_ned_mps: np.ndarray = _zeros3()
    sd_acc_ned_mps2: np.ndarray = _zeros3()
    sd_yaw_rad: float = 0.0
    sd_yaw_rate_radps: float = 0.0
    # controller outputs: desired attitude (phi_d, theta_d, psi_d rad, NED) and thrust 0..1 on
    # the scale SET_ATTITUDE_TARGET thrust is read (0.5 = the vehicle's weight)
    att_sp_rad: np.ndarray = _zeros3()
    att_sp_q: np.ndarray = _identity_q()
    thrust_sp: float = 0.0
    # GPS (last fix as the receiver reports it)
    gps_lat_deg: float = 0.0
    gps_lon_deg: float = 0.0
    gps_alt_m: float = 0.0
    gps_vel_ned_mps: np.ndarray = _zeros3()
    gps_fix_type: int = 0
    gps_satellites: int = 0
    gps_eph_m: float = 0.5                # horizontal accuracy (1 sigma)
    gps_epv_m: float = 0.5                # vertical accuracy (1 sigma)
    gps_vel_acc_mps: float = 0.1
    gps_hdop: float = float("nan")        # NaN = unknown (no fix)
    gps_vdop: float = float("nan")
    # battery
    battery_voltage_v: float = 16.8
    battery_current_a: float = 0.0
    battery_remaining: float = 1.0
    battery_consumed_mah: float = 0.0
    battery_charge_state: int = mavlink.MAV_BATTERY_CHARGE_STATE_OK
    n_cells: int = 4
    # health
    estimator_ok: bool = False
    sensors_ok: bool = True
    prearm_ok: bool = False               # a (not forced) arm would be accepted now
    battery_ok: bool = True               # above the critical level
    battery_connected: bool = True        # False: no BATTERY_STATUS, SYS_STATUS says unknown
    manual_control_ok: bool = False       # MANUAL_CONTROL sticks present (SYS_STATUS RC bit)
    throttle: float = 0.0
    # the local frame's origin (alt m AMSL) and the home position (valid once set)
    origin_alt_m: float = 0.0
    home_valid: bool = False
    home_lat_deg: float = 0.0
    home_lon_deg: float = 0.0
    home_alt_m: float = 0.0
    home_ned_m: np.ndarray = _zeros3()
    home_yaw_rad: float = 0.0
    alt_above_home_m: float = 0.0
    # mission
    mission_seq: int = 0
    mission_total: int = 0
    mission_state: int = mavlink.MISSION_STATE_NO_MISSION
    # simulated gimbal: (roll, pitch, yaw relative to the vehicle) as a quaternion (w, x, y, z)
    gimbal_q: np.ndarray = _identity_q()
    gimbal_rates_radps: np.ndarray = _zeros3()
    gimbal_yaw_lock: bool = False
    gimbal_primary_control: tuple[int, int] = (0, 0)
    gimbal_secondary_control: tuple[int, int] = (0, 0)
