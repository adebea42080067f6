"""ORBIT (PX4's multicopter orbit): DO_ORBIT's circle, its parameters kept as PX4 keeps them
(``vehicle_sim.commander.orbit``). Positions NED m in the local frame, yaw compass rad."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan import trajectory
from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.orbit import (
    YAW_FRONT_TANGENT,
    YAW_HOLD_INITIAL_HEADING,
    YAW_RC_CONTROLLED,
    YAW_UNCONTROLLED,
    OrbitLimits,
    OrbitState,
    apply_orbit_command,
    start_orbit,
)
from vehicle_sim.commander.sources import ChainSource, OrbitSource, TrajectorySource
from vehicle_sim.commander.types import CommandResult, Mode

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander

ORBIT_ON_CIRCLE_M = 1.0      # farther than this from the circle's nearest point: fly there first
MIN_ORBIT_MPS = 0.05         # an orbit slower than this waits on the circle


class OrbitMode(FlightMode):
    """DO_ORBIT: approach the circle's nearest point, then circle until the mode changes."""

    mode = Mode.ORBIT
    resumable = False

    def activate(self, c: Commander) -> tuple[CommandResult, str]:
        return CommandResult.TEMPORARILY_REJECTED, "Orbit needs DO_ORBIT"

    def command(self, c: Commander, radius_m: float, speed_mps: float, yaw_behaviour: float,
              centre_ne: np.ndarray | None, centre_down_m: float | None,
              limits: OrbitLimits | None = None) -> tuple[CommandResult, str]:
        """DO_ORBIT as PX4's multicopter orbit (``vehicle_sim.commander.orbit``): p1 radius
        (+ clockwise), p2 speed, p3 yaw behaviour, the centre (NE m; None: keep, or where the
        vehicle is when the orbit starts) and its down (m; None: keep); NaN keeps a value.
        Off the circle the vehicle first flies to its nearest point at the centre's altitude,
        nose to the centre; a radius out of limits is ACCEPTED but not flown (it stays where
        it is, in ORBIT, as PX4's failsafe task)."""
        refused = c._not_flying("Orbit")
        if refused:
            return refused
        st = c.status
        lim = limits or OrbitLimits()
        prev = c.orbit_state if c.mode == Mode.ORBIT else None
        base = prev or start_orbit(st.pos_ned, st.yaw_rad, lim)
        new, ok = apply_orbit_command(base, radius_m, speed_mps, yaw_behaviour, centre_ne,
                                      centre_down_m, st.yaw_rad, prev is not None, lim)
        c.failsafes.takeover()       # a mode command ends a failsafe that could clear
        if not ok:
            c.orbit_state = None  # the next DO_ORBIT starts afresh
            c.mode = Mode.ORBIT
            c._hold_here()
            c._say("Orbit radius limit exceeded", mavlink.MAV_SEVERITY_CRITICAL)
            return CommandResult.ACCEPTED, ""
        c.orbit_state = new
        if prev is not None and self._orbit_speed_only(c, prev, new, st.t_s):
            return CommandResult.ACCEPTED, ""
        self._fly_orbit(c, new)
        c.mode = Mode.ORBIT
        c._say(f"Orbit: radius {new.radius_m:.1f} m at {abs(new.velocity_mps):.1f} m/s")
        return CommandResult.ACCEPTED, ""

    def _orbit_speed_only(self, c: Commander, prev: OrbitState, new: OrbitState,
                          t_s: float) -> bool:
        """A DO_ORBIT that changes only the speed of the circle being flown: ramp to it on
        the circle (True), rather than brake and start again."""
        src = c.source
        orbit = src.second if isinstance(src, ChainSource) else src
        if not isinstance(orbit, OrbitSource) or orbit.yaw_behaviour != new.yaw_behaviour \
                or np.any(prev.centre_ned != new.centre_ned) or prev.radius_m != new.radius_m \
                or prev.clockwise != new.clockwise or abs(new.velocity_mps) < MIN_ORBIT_MPS \
                or new.yaw_behaviour == YAW_HOLD_INITIAL_HEADING:
            return False
        if abs(new.velocity_mps) != abs(prev.velocity_mps):
            s = c._nav()
            at = max(t_s, src.t_switch_s) if isinstance(src, ChainSource) else t_s
            orbit.change_speed(at, abs(new.velocity_mps), s)
        return True

    def _fly_orbit(self, c: Commander, o: OrbitState) -> None:
        """Build the orbit's S_d source: brake, approach the nearest circle point (nose to the
        centre, at MPC_XY_CRUISE) if off it, then circle."""
        st = c.status
        s = c._nav()
        brake = c._brake_here()          # the orbit starts where the vehicle comes to rest
        here = st.pos_ned if brake is None else brake.end_position_ned
        yaw_here = st.yaw_rad if brake is None else brake.end_yaw_rad
        centre = o.centre_ned
        rel = here[:2] - centre[:2]
        bearing = math.atan2(rel[1], rel[0]) if np.hypot(*rel) > 0.5 else 0.0
        entry = np.array([centre[0] + o.radius_m * math.cos(bearing),
                          centre[1] + o.radius_m * math.sin(bearing), centre[2]])
        approach = np.linalg.norm(entry - here) > ORBIT_ON_CIRCLE_M
        to_centre = math.atan2(centre[1] - entry[1], centre[0] - entry[0])
        yaw_start = to_centre if approach else yaw_here
        # MAVLink ORBIT_YAW_BEHAVIOUR on the circle (PX4 _generate_circle_yaw_setpoints):
        # 0 nose to the centre; 1 the heading when the command came; 2 uncontrolled (the yaw
        # it has is kept); 3 nose along the circle; 4 RC controlled: no RC here, so the yaw
        # is held as for 2; any other value as 0 (PX4's default branch)
        b = o.yaw_behaviour
        yaw_mode = {YAW_HOLD_INITIAL_HEADING: "fixed", YAW_UNCONTROLLED: "fixed",
                    YAW_FRONT_TANGENT: "tangent", YAW_RC_CONTROLLED: "fixed"}.get(b, "centre")
        yaw_fixed = o.initial_heading_rad if b == YAW_HOLD_INITIAL_HEADING else yaw_start
        t0 = st.t_s
        lead = c._lead(brake, c._builder(here, yaw_start, s).line_to(
            tuple(entry), yaw_rad=yaw_start).build()) if approach else (
            trajectory.Trajectory([brake]) if brake is not None else None)
        t_entry = t0 + (lead.duration_s if lead is not None else 0.0)
        speed = abs(o.velocity_mps)
        if speed < MIN_ORBIT_MPS:           # a zero speed: wait on the circle
            ring = TrajectorySource(
                trajectory.Trajectory([trajectory.Hold(entry, 0.0, yaw_start)]), t_entry)
        else:
            ring = OrbitSource(centre[:2], o.radius_m, speed, 1 if o.clockwise else -1,
                               centre[2], bearing, t_entry, yaw_mode, s.ramp, s.t_alter_s,
                               yaw_fixed if yaw_mode == "fixed" else None)
            ring.yaw_behaviour = b
        c.source = ring if lead is None else ChainSource(TrajectorySource(lead, t0), ring,
                                                            t_entry)

    def on_disarm(self, c: Commander) -> Mode:
        return Mode.HOLD
