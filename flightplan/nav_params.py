"""The navigation and trajectory-generation parameters both sides know: names, meanings, bounds.

One home for these rows: the vehicle's parameter store (``vehicle_sim.params.table``) builds its
entries for them from this table, and the ground station checks mission settings against the
same bounds. Names follow PX4 where PX4 has the parameter (``MIS_TAKEOFF_ALT``,
``RTL_RETURN_ALT``, ``NAV_ACC_RAD``, ``MIS_DIST_1WP``, ``MPC_XY_CRUISE``, ``MPC_Z_V_AUTO_UP``,
``MPC_Z_V_AUTO_DN``, ``MPC_LAND_SPEED``); ``TRJ_*`` are this project's (the ramp of Fig. 5 and
its duration t_alter, Puls & Hein, IROS 2010, section VI.C). A real PX4 vehicle may report
other bounds: ``gcs`` should prefer the vehicle's own values where it has them.
"""

from __future__ import annotations

from typing import NamedTuple

from .trajectory.ramps import RAMP_TYPES

__all__ = ["NavParam", "NAV_PARAMS", "NAV_PARAM_BY_NAME", "REAL32", "INT32"]

REAL32 = "REAL32"
INT32 = "INT32"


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
    NavParam("MIS_TAKEOFF_ALT", REAL32, 2.5, 0.0, 100.0, "m", "Takeoff altitude above home",
             "takeoff_alt_m"),
    NavParam("RTL_RETURN_ALT", REAL32, 30.0, 0.0, 150.0, "m",
             "Return-to-launch altitude above home", "rtl_return_alt_m"),
    NavParam("NAV_ACC_RAD", REAL32, 0.5, 0.05, 200.0, "m", "Waypoint acceptance radius",
             "acceptance_radius_m"),
    NavParam("MIS_DIST_1WP", REAL32, 900.0, 0.0, 10000.0, "m",
             "Mission feasibility: maximal horizontal distance to the first waypoint; 0: off"),
    NavParam("MPC_XY_CRUISE", REAL32, 5.0, 0.1, 20.0, "m/s", "Horizontal cruise speed v_cr",
             "v_cr_mps"),
    NavParam("MPC_Z_V_AUTO_UP", REAL32, 2.0, 0.1, 8.0, "m/s", "Automatic climb rate",
             "climb_rate_mps"),
    NavParam("MPC_Z_V_AUTO_DN", REAL32, 1.5, 0.1, 8.0, "m/s", "Automatic descent (sink) rate",
             "sink_rate_mps"),
    NavParam("MPC_LAND_SPEED", REAL32, 0.7, 0.1, 4.0, "m/s", "Landing descent rate",
             "land_speed_mps"),
    NavParam("TRJ_RAMP", INT32, RAMP_TYPES.index("cos"), 0, len(RAMP_TYPES) - 1, "",
             "Speed ramp of Fig. 5, index into " + "/".join(RAMP_TYPES), "ramp"),
    NavParam("TRJ_T_ALTER", REAL32, 3.0, 0.0, 60.0, "s",
             "Ramp duration t_alter (accelerate, decelerate)", "t_alter_s"),
)
NAV_PARAM_BY_NAME: dict[str, NavParam] = {p.name: p for p in NAV_PARAMS}
