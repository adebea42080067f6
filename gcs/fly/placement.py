"""Placing a plan where the vehicle is: a plan made of segments (the TOML format: metres from
its home) is placed at the vehicle's home (HOME_POSITION) unless ``keep_home``; a plan of
absolute items (.plan, WPL) stays where the file says.  Either way its first waypoint must lie
within the vehicle's MIS_DIST_1WP of the vehicle's home, and the plan must be feasible where it
is flown (``place``).  Plans start where the vehicle stands (``start_position``)."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

from flightplan.geodesy import geodetic_to_ned

from ..link.constants import M
from ..link.errors import ParamError
from ..link.vehicle import VehicleLink
from ..plan import Mission
from ..plan.feasibility import check as check_feasibility
from ..plan.items import cmd_name as _cmd_name
from ..plan.items import item_has_position

#: PX4's MIS_DIST_1WP default (m), used when the vehicle has no such param.  PX4 up to v1.13
#: (navigator/mission_params.c) defaults to 900 m and refuses a mission whose first waypoint
#: is farther from home; newer PX4 defaults to 10000 m and only warns.  The ground station
#: follows the refusing behaviour: the plan is not uploaded.
PX4_MIS_DIST_1WP_M = 900.0
#: homes closer than this (m, horizontally and vertically) count as the same place
SAME_HOME_M = 1.0

def vehicle_home(link: VehicleLink, timeout_s: float = 5.0) -> tuple[float, float, float]:
    """The vehicle's home (lat, lon deg, alt m AMSL) from HOME_POSITION, asked for until it
    comes (``VehicleLink.wait_home``)."""
    return link.wait_home(timeout_s)


def first_waypoint_limit(link: VehicleLink) -> tuple[float, str | None]:
    """The vehicle's MIS_DIST_1WP (m) and a note if PX4's default had to be assumed."""
    try:
        value, _ = link.param_get("MIS_DIST_1WP")
        return float(value), None
    except ParamError:
        return PX4_MIS_DIST_1WP_M, (f"the vehicle has no MIS_DIST_1WP param: using PX4's "
                                    f"default {PX4_MIS_DIST_1WP_M:g} m")


def _ne_m(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float]:
    """North, east (m) of WGS84 point ``a`` from ``b`` (lat, lon deg)."""
    n, e, _ = geodetic_to_ned(a[0], a[1], 0.0, b[0], b[1], 0.0)
    return float(n), float(e)


def _fmt_pos(p: tuple[float, ...]) -> str:
    return f"({p[0]:.7f}, {p[1]:.7f}" + (f", {p[2]:g} m AMSL)" if len(p) > 2 else ")")


@dataclass
class Placement:
    """Where a plan is flown: the ``mission`` to upload / stream, what was done (``notes``),
    the file's and the vehicle's homes (lat, lon, alt m AMSL), whether the plan was placed at
    the vehicle's home (``placed``) and how far it moved horizontally (``moved_m``), and
    ``error`` (None, or why it must not be flown)."""

    mission: Mission
    notes: list[str]
    plan_home: tuple[float, float, float]
    vehicle_home: tuple[float, float, float]
    moved_m: float = 0.0
    error: str | None = None
    placed: bool = False
    # the vehicle's home in its local NED frame (HOME_POSITION x/y/z) when the plan was placed:
    # the one reference of the flight (the vehicle re-sets home at arming, as PX4 does, a few
    # decimetres off by its estimate)
    vehicle_home_local_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: the feasibility errors of the plan where it is flown (``place``; ``error`` says so)
    infeasible: list[str] = field(default_factory=list)

    def summary(self) -> dict:
        """Fields for the flight summary JSON."""
        return {"plan_home": list(self.plan_home), "vehicle_home": list(self.vehicle_home),
                "placed_at_vehicle_home": self.placed, "plan_moved_m": self.moved_m}


def place_plan(mission: Mission, home: tuple[float, float, float], keep_home: bool = False,
               max_first_wp_m: float = PX4_MIS_DIST_1WP_M) -> Placement:
    """Put ``mission`` at the vehicle's ``home`` (see the module docstring); refuse it
    (``error``) if its first waypoint is farther than ``max_first_wp_m`` (MIS_DIST_1WP; <= 0
    disables the check) from ``home``, naming both positions."""
    plan_home = tuple(float(x) for x in mission.home)
    n, e = _ne_m(home, plan_home)
    dist = math.hypot(n, e)
    differ = dist > SAME_HOME_M or abs(home[2] - plan_home[2]) > SAME_HOME_M
    notes: list[str] = []
    moved = 0.0
    placed = mission
    at_vehicle_home = False
    if mission.source is None and not differ and not keep_home and (
            dist > 1e-3 or abs(home[2] - plan_home[2]) > 1e-3):
        # the same site: still referred to the vehicle's home exactly (set from its estimate,
        # so off the file's by decimetres), as the vehicle flies the items from its home
        placed = mission.moved_to(home)
    elif differ and mission.source is None:
        if keep_home:
            placed = copy.copy(mission)           # the caller's mission stays as it is
            placed.flight_home = (float(home[0]), float(home[1]), float(home[2]))
            notes.append(f"--keep-home: flying the plan where the file says (its home "
                         f"{_fmt_pos(plan_home)}, {dist:.0f} m from the vehicle's home "
                         f"{_fmt_pos(home)})")
        else:
            placed = mission.moved_to(home)
            at_vehicle_home = True
            moved = dist
            notes.append(f"placing the plan at the vehicle's home {_fmt_pos(home)} instead of "
                         f"the file's home {_fmt_pos(plan_home)}, {dist:.0f} m away (the plan "
                         "is defined in metres from its home; --keep-home flies it where the "
                         "file says)")
    elif differ:
        placed = copy.copy(mission)
        placed.flight_home = (float(home[0]), float(home[1]), float(home[2]))
        notes.append(f"the plan's positions are absolute: flown where the file says (its "
                     f"home {_fmt_pos(plan_home)}, the vehicle's {_fmt_pos(home)}, {dist:.0f} "
                     "m apart)")
    out = Placement(placed, notes, plan_home, (float(home[0]), float(home[1]),
                                               float(home[2])), moved,
                    placed=at_vehicle_home)
    first = next((it for it in placed.to_items() if item_has_position(it)
                  and it.frame != M.MAV_FRAME_LOCAL_NED), None)
    if first is not None and max_first_wp_m > 0.0:
        d = math.hypot(*_ne_m((first.lat_deg, first.lon_deg), home))
        if d > max_first_wp_m:
            out.error = (f"the first waypoint (item {first.seq}, {_cmd_name(first.command)}) at "
                         f"{_fmt_pos((first.lat_deg, first.lon_deg))} is {d:.0f} m from the "
                         f"vehicle's home {_fmt_pos(home)}: farther than MIS_DIST_1WP "
                         f"{max_first_wp_m:g} m")
    return out


#: ``Placement.error`` of a plan that is not feasible where it is flown
NOT_FEASIBLE_THERE = "the plan is not feasible where it is flown"


def place(link: VehicleLink, mission: Mission, keep_home: bool = False) -> Placement:
    """``mission`` placed at the vehicle (``place_plan`` at its HOME_POSITION, within its
    MIS_DIST_1WP, a note first when PX4's default is assumed) and checked where it is flown:
    ``error`` says why it must not be flown (the first waypoint too far, or not feasible there:
    the reasons in ``infeasible``)."""
    home = vehicle_home(link)
    home_local = link.state.home_local_ned
    limit, note = first_waypoint_limit(link)
    placement = place_plan(mission, home, keep_home=keep_home, max_first_wp_m=limit)
    placement.vehicle_home_local_ned = home_local
    if note:
        placement.notes.insert(0, note)
    if placement.error is None:
        report = check_feasibility(placement.mission)
        if not report.ok:
            placement.infeasible = list(report.errors)
            placement.error = NOT_FEASIBLE_THERE
    return placement


#: how long (wall s) ``start_position`` waits for the vehicle's LOCAL_POSITION_NED
POSITION_WAIT_S = 10.0


def start_position(link: VehicleLink, in_air: bool = False) -> tuple[float, float, float]:
    """Where the vehicle stands (NED m from home, on the ground; where it is with
    ``in_air``), waited for (LOCAL_POSITION_NED, at most ``POSITION_WAIT_S``; LinkError
    without it): plans start there, as the vehicle's own navigator starts a mission from where
    it is. LOCAL_POSITION_NED is in the vehicle's local frame, whose origin is not home once
    home has moved."""
    link.wait_until(lambda s: math.isfinite(s.local_ned[0]), wall_s=POSITION_WAIT_S,
                    what="LOCAL_POSITION_NED")
    hn, he, hd = link.state.home_local_ned
    n, e = link.state.local_ned[0] - hn, link.state.local_ned[1] - he
    if in_air:
        return (round(n, 2), round(e, 2), round(link.state.local_ned[2] - hd, 2))
    if math.hypot(n, e) < 1.0:
        n, e = 0.0, 0.0                      # at home: plan from home exactly
    return (round(n, 2), round(e, 2), 0.0)
