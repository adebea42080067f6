"""The vehicle-only settings of the commander: failsafes, battery thresholds, geofence limits,
data link, manual control and auto-disarm, built from the params. The navigation settings are
``flightplan.settings.NavigatorSettings`` (one type for both sides)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["FailsafeSettings", "ManualSettings"]


@dataclass(frozen=True)
class FailsafeSettings:
    """Failsafe, battery, geofence, data-link and auto-disarm settings; the action numbering is
    PX4's (``vehicle_sim.commander.failsafe``). Times s, distances m, thresholds 0..1."""

    of_loss_timeout_s: float = 1.0     # COM_OF_LOSS_T
    of_loss_action: int = 0            # COM_OBL_RC_ACT
    of_loss_land_s: float = 0.0        # QT_OBL_LAND_T (not PX4: > 0, the hold fallback then lands)
    pos_fs_eph_m: float = 5.0          # COM_POS_FS_EPH
    disarm_land_s: float = 2.0         # COM_DISARM_LAND
    disarm_preflight_s: float = 10.0   # COM_DISARM_PRFLT
    low_bat_action: int = 3            # COM_LOW_BAT_ACT (PX4 SITL's value)
    bat_low_thr: float = 0.15          # BAT_LOW_THR
    bat_crit_thr: float = 0.07         # BAT_CRIT_THR
    bat_emergen_thr: float = 0.05      # BAT_EMERGEN_THR
    gf_action: int = 2                 # GF_ACTION
    gf_max_hor_dist_m: float = 0.0     # GF_MAX_HOR_DIST (0: no limit)
    gf_max_ver_dist_m: float = 0.0     # GF_MAX_VER_DIST (0: no limit)
    dl_loss_action: int = 0            # NAV_DLL_ACT
    dl_loss_timeout_s: float = 10.0    # COM_DL_LOSS_T
    rc_loss_timeout_s: float = 0.5     # COM_RC_LOSS_T
    rc_loss_action: int = 2            # NAV_RCL_ACT
    rc_loss_except: int = 0            # COM_RCL_EXCEPT (bits: 0 Mission, 1 Hold, 2 Offboard)
    rc_in_mode: int = 1                # COM_RC_IN_MODE (PX4 SITL's value)

    @classmethod
    def from_params(cls, get: Callable[[str], float]) -> FailsafeSettings:
        """The settings from the param values ``get(name)`` returns."""
        return cls(
            of_loss_timeout_s=float(get("COM_OF_LOSS_T")),
            of_loss_action=int(get("COM_OBL_RC_ACT")),
            of_loss_land_s=float(get("QT_OBL_LAND_T")),
            pos_fs_eph_m=float(get("COM_POS_FS_EPH")),
            disarm_land_s=float(get("COM_DISARM_LAND")),
            disarm_preflight_s=float(get("COM_DISARM_PRFLT")),
            low_bat_action=int(get("COM_LOW_BAT_ACT")),
            bat_low_thr=float(get("BAT_LOW_THR")),
            bat_crit_thr=float(get("BAT_CRIT_THR")),
            bat_emergen_thr=float(get("BAT_EMERGEN_THR")),
            gf_action=int(get("GF_ACTION")),
            gf_max_hor_dist_m=float(get("GF_MAX_HOR_DIST")),
            gf_max_ver_dist_m=float(get("GF_MAX_VER_DIST")),
            dl_loss_action=int(get("NAV_DLL_ACT")),
            dl_loss_timeout_s=float(get("COM_DL_LOSS_T")),
            rc_loss_timeout_s=float(get("COM_RC_LOSS_T")),
            rc_loss_action=int(get("NAV_RCL_ACT")),
            rc_loss_except=int(get("COM_RCL_EXCEPT")),
            rc_in_mode=int(get("COM_RC_IN_MODE")),
        )


@dataclass(frozen=True)
class ManualSettings:
    """How sticks become setpoints in Position and Altitude mode (``commander.manual``), PX4's
    parameters: speeds m/s, accelerations m/s^2, jerk m/s^3, angles rad, rates rad/s, the
    deadzone a fraction of the stick's travel."""

    vel_manual_mps: float = 10.0           # MPC_VEL_MANUAL
    acc_hor_mps2: float = 3.0              # MPC_ACC_HOR
    jerk_max_mps3: float = 8.0             # MPC_JERK_MAX
    z_vel_max_up_mps: float = 3.0          # MPC_Z_VEL_MAX_UP
    z_vel_max_dn_mps: float = 1.5          # MPC_Z_VEL_MAX_DN
    acc_up_max_mps2: float = 4.0           # MPC_ACC_UP_MAX
    acc_down_max_mps2: float = 3.0         # MPC_ACC_DOWN_MAX
    yaw_rate_max_radps: float = math.radians(150.0)   # MPC_MAN_Y_MAX
    tilt_max_man_rad: float = math.radians(35.0)      # MPC_MAN_TILT_MAX
    tilt_max_air_rad: float = math.radians(45.0)      # MPC_TILTMAX_AIR
    deadzone: float = 0.1                  # MAN_DEADZONE

    @classmethod
    def from_params(cls, get: Callable[[str], float]) -> ManualSettings:
        """The settings from the param values ``get(name)`` returns (in the params' units)."""
        return cls(
            vel_manual_mps=float(get("MPC_VEL_MANUAL")),
            acc_hor_mps2=float(get("MPC_ACC_HOR")),
            jerk_max_mps3=float(get("MPC_JERK_MAX")),
            z_vel_max_up_mps=float(get("MPC_Z_VEL_MAX_UP")),
            z_vel_max_dn_mps=float(get("MPC_Z_VEL_MAX_DN")),
            acc_up_max_mps2=float(get("MPC_ACC_UP_MAX")),
            acc_down_max_mps2=float(get("MPC_ACC_DOWN_MAX")),
            yaw_rate_max_radps=math.radians(float(get("MPC_MAN_Y_MAX"))),
            tilt_max_man_rad=math.radians(float(get("MPC_MAN_TILT_MAX"))),
            tilt_max_air_rad=math.radians(float(get("MPC_TILTMAX_AIR"))),
            deadzone=float(get("MAN_DEADZONE")),
        )
