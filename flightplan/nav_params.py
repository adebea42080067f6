"""The navigation and trajectory-generation parameters both sides know: names, meanings, bounds.

One home for these rows: the vehicle's parameter store (``vehicle_sim.params.table``) builds its
entries for them from this table, and the ground station checks mission settings against the same
bounds. Names follow PX4 where PX4 has the parameter (``MIS_TAKEOFF_ALT``, ``RTL_RETURN_ALT``,
``NAV_ACC_RAD``, ``MIS_DIST_1WP``, ``MPC_XY_CRUISE``, ``MPC_Z_V_AUTO_UP``, ``MPC_Z_V_AUTO_DN``,
``MPC_LAND_SPEED``), with PX4's meaning, unit, default and range (PX4 v1.16's metadata: navigator
mission_params.c, rtl_params.c, navigator_params.c, mc_pos_control; an infinite bound where PX4
gives none), except: NAV_ACC_RAD 2 m and RTL_RETURN_ALT 30 m, the defaults
ROMFS/px4fmu_common/init.d/rc.mc_defaults gives every PX4 multicopter (PX4's metadata: 10 m and 60
m), and MPC_XY_CRUISE's minimum 0.1 m/s (PX4's: 3 m/s; the paper's Fig. 13 flies 2.4 m/s
horizontally). ``TRJ_*`` are this project's (the ramp of Fig. 5 and its duration t_alter, Puls &
Hein, IROS 2010, section VI.C), not PX4's. A real PX4 vehicle may report other bounds: ``gcs``
should prefer the vehicle's own values where it has them.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from .trajectory.ramps import RAMP_TYPES

__all__ = ["NavParam", "NAV_PARAMS", "NAV_PARAM_BY_NAME", "REAL32", "INT32", "PROJECT_PREFIXES",
           "PROJECT_NOTE"]

REAL32 = "REAL32"
INT32 = "INT32"
#: name prefixes of this project's own params (PX4 has none of them): TRJ_ the paper's
#: trajectory controller and generator, QT_ the rest
PROJECT_PREFIXES: tuple[str, ...] = ("TRJ_", "QT_")
#: what the description of every project param says
PROJECT_NOTE = "not in PX4"


class NavParam(NamedTuple):
    """One parameter: wire name, type (``REAL32``/``INT32``), default and bounds in ``unit``,
    meaning, and ``nav_key``: its key among the navigator settings (``""``: read by name)."""

    name: str
    type: str
    default: float | int
    min: float | int
    max: float | int
    unit: str
    description: str
    nav_key: str = ""


NAV_PARAMS: tuple[NavParam, ...] = (
    NavParam("MIS_TAKEOFF_ALT", REAL32, 2.5, 0.0, math.inf, "m",
             "Default take-off altitude above home", "takeoff_alt_m"),
    NavParam("RTL_RETURN_ALT", REAL32, 30.0, 0.0, 150.0, "m",
             "Return altitude above home (PX4 multicopter default)", "rtl_return_alt_m"),
    NavParam("NAV_ACC_RAD", REAL32, 2.0, 0.05, 200.0, "m",
             "Waypoint acceptance radius (PX4 multicopter default)", "acceptance_radius_m"),
    NavParam("MIS_DIST_1WP", REAL32, 10000.0, -1.0, 100000.0, "m",
             "Warn when the first waypoint is further than this from home (no effect on "
             "mission validity); <= 0: off"),
    NavParam("MPC_XY_CRUISE", REAL32, 5.0, 0.1, 20.0, "m/s",
             "Horizontal cruise speed v_cr (min 0.1 here, 3 in PX4)", "v_cr_mps"),
    NavParam("MPC_Z_V_AUTO_UP", REAL32, 3.0, 0.5, 8.0, "m/s", "Ascent velocity in auto modes",
             "climb_rate_mps"),
    NavParam("MPC_Z_V_AUTO_DN", REAL32, 1.5, 0.5, 4.0, "m/s", "Descent velocity in auto modes",
             "sink_rate_mps"),
    NavParam("MPC_LAND_SPEED", REAL32, 0.7, 0.6, math.inf, "m/s", "Landing descent rate",
             "land_speed_mps"),
    NavParam("TRJ_RAMP", INT32, RAMP_TYPES.index("cos"), 0, len(RAMP_TYPES) - 1, "",
             "Speed ramp of Fig. 5, index into " + "/".join(RAMP_TYPES) + "; " + PROJECT_NOTE,
             "ramp"),
    NavParam("TRJ_T_ALTER", REAL32, 3.0, 0.0, 60.0, "s",
             "Ramp duration t_alter (accelerate, decelerate); " + PROJECT_NOTE, "t_alter_s"),
)
NAV_PARAM_BY_NAME: dict[str, NavParam] = {p.name: p for p in NAV_PARAMS}
