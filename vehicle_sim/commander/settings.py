"""The vehicle-only settings of the commander: failsafes, battery thresholds, geofence limits,
data link and auto-disarm, built from the params. The navigation settings are
``flightplan.settings.NavigatorSettings`` (one type for both sides)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["FailsafeSettings"]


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
        )
