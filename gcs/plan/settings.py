"""The plan's mission-wide settings: the one navigator-settings type
(``flightplan.settings.NavigatorSettings``) and the share of it a plan sends to the vehicle.

A plan carries ``PLAN_KEYS`` (speeds, ramp and its time, corner radius, take-off altitude,
land speed); the mission-wide ones that have a navigation param travel as that param
(``vehicle_params``); the corner radius travels in the waypoints (param3).  The other
navigator settings (RTL altitude, acceptance radius, lateral acceleration limit) are the
vehicle's.
"""

from __future__ import annotations

from flightplan import trajectory
from flightplan.settings import SETTING_PARAM, NavigatorSettings

__all__ = ["PLAN_DEFAULTS", "PLAN_KEYS", "PARAM_KEYS", "NavigatorSettings", "vehicle_params"]

#: a plan's settings when it gives none: the navigation params' defaults, but a take-off
#: altitude of 10 m above home (the ground station's plans, and the TOML format, have
#: always taken off to 10 m; the vehicle's own MIS_TAKEOFF_ALT default is 2.5 m)
PLAN_DEFAULTS = NavigatorSettings(takeoff_alt_m=10.0)

#: the settings a plan (and its TOML file) holds, in file order
PLAN_KEYS: tuple[str, ...] = ("v_cr_mps", "climb_rate_mps", "sink_rate_mps", "ramp",
                              "t_alter_s", "corner_radius_m", "takeoff_alt_m", "land_speed_mps")
#: the plan settings sent as vehicle params, in upload order
PARAM_KEYS: tuple[str, ...] = ("ramp", "t_alter_s", "v_cr_mps", "climb_rate_mps",
                               "sink_rate_mps", "land_speed_mps", "takeoff_alt_m")


def vehicle_params(s: NavigatorSettings) -> dict[str, int | float]:
    """The plan's mission-wide settings as vehicle params (PX4 names, ``flightplan.nav_params``):
    TRJ_RAMP (int index into ``trajectory.RAMP_TYPES``), TRJ_T_ALTER (s), MPC_XY_CRUISE,
    MPC_Z_V_AUTO_UP, MPC_Z_V_AUTO_DN, MPC_LAND_SPEED (m/s), MIS_TAKEOFF_ALT (m above home)."""
    out: dict[str, int | float] = {}
    for key in PARAM_KEYS:
        v = getattr(s, key)
        out[SETTING_PARAM[key].name] = trajectory.RAMP_TYPES.index(v) if key == "ramp" else float(v)
    return out
