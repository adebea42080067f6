"""The commanded manoeuvres of the commander: takeoff, land, return (to home or the closest
rally point), reposition, orbit, speed changes and the region of interest. Each builds the
trajectory (or setpoint source) of its mode from where the vehicle comes to rest; positions NED
m in the local frame, yaw compass rad. Part of ``Commander``, which holds the state."""

from __future__ import annotations

import math

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan import trajectory, transition
from flightplan.mission import LAND_BELOW_GROUND_M, latlon_given
from flightplan.speed_change import change_trajectory_speed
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
from vehicle_sim.commander.rtl import rtl_destination_ne
from vehicle_sim.commander.sources import ChainSource, OrbitSource, TrajectorySource
from vehicle_sim.commander.types import (
    CommandResult,
    LandedState,
    Mode,
    VehicleStatus,
)

LAND_LOOKAHEAD_S = 0.3       # without a brake, a landing starts this far ahead along the velocity
ORBIT_ON_CIRCLE_M = 1.0      # farther than this from the circle's nearest point: fly there first
MIN_ORBIT_MPS = 0.05         # an orbit slower than this waits on the circle


class Manoeuvres:
    """The manoeuvre commands (mixin of ``Commander``)."""

    def _no_position(self, what: str) -> tuple[CommandResult, str] | None:
        """PX4 refuses a mode that cannot run: while the horizontal position estimate is
        lost in flight only Descend can (TEMPORARILY_REJECTED with the reason); else None."""
        if self.armed and self.position_monitor.lost:
            return CommandResult.TEMPORARILY_REJECTED, f"{what}: no position estimate"
        return None

    def takeoff(self, alt_above_home_m: float | None) -> tuple[CommandResult, str]:
        refused = self._no_position("Takeoff")
        if refused:
            return refused
        self._fs_resume = None       # a mode command ends a failsafe that could clear
        st = self.status
        if not self.armed or st is None:
            return CommandResult.TEMPORARILY_REJECTED, "Takeoff: not armed"
        s = self._nav()
        alt = s.takeoff_alt_m if (alt_above_home_m is None or not math.isfinite(
            alt_above_home_m) or alt_above_home_m <= 0) else alt_above_home_m
        brake, start, yaw = self._lead_in(st.pos_ned)
        if st.on_ground:
            start[2] = 0.0
        target = np.array([start[0], start[1], self.home_point()[2] - alt])   # above home
        traj = self._builder(start, yaw, s).line_to(tuple(target)).build()
        self.source = TrajectorySource(self._lead(brake, traj), st.t_s)
        self.mode = Mode.TAKEOFF
        self.landed_state = LandedState.TAKEOFF
        self._say(f"Takeoff to {alt:.1f} m")
        return CommandResult.ACCEPTED, ""

    def _enter(self, mode: Mode) -> VehicleStatus | None:
        """Start of a LAND or RTL command: it ends a failsafe that could clear and switches to
        ``mode``; the status, or None (and no switch) while there is none."""
        self._fs_resume = None
        st = self.status
        if st is not None:
            self.mode = mode
        return st

    def land(self) -> tuple[CommandResult, str]:
        if self.armed and self.position_monitor.lost:
            if self.mode != Mode.LAND:     # without a position a landing is a Descend
                self._descend()
            return CommandResult.ACCEPTED, ""
        st = self._enter(Mode.LAND)
        if st is None:
            return CommandResult.TEMPORARILY_REJECTED, "Land: no position"
        if self.armed:
            s = self._nav()
            brake, start, yaw = self._lead_in(st.pos_ned + st.vel_ned * LAND_LOOKAHEAD_S)
            target = np.array([start[0], start[1], LAND_BELOW_GROUND_M])
            traj = self._builder(start, yaw, s, sink=s.land_speed_mps).line_to(
                tuple(target)).build()
            self.source = TrajectorySource(self._lead(brake, traj), st.t_s)
            self.landed_state = LandedState.LANDING
            self._say("Landing at current position")
        return CommandResult.ACCEPTED, ""

    def rtl(self) -> tuple[CommandResult, str]:
        refused = self._no_position("RTL")
        if refused:
            return refused
        st = self._enter(Mode.RTL)
        if st is None:
            return CommandResult.TEMPORARILY_REJECTED, "RTL: no position"
        if not self.armed:
            return CommandResult.ACCEPTED, ""
        if st.on_ground:
            self._hold_here()
            return CommandResult.ACCEPTED, ""
        s = self._nav()
        brake, start, yaw = self._lead_in(st.pos_ned)
        hn, he, hd = self.home_point()
        b = self._builder(start, yaw, s)
        alt = max(hd - start[2], s.rtl_return_alt_m)          # above home
        if alt > hd - start[2] + 0.5:
            b.line_to((start[0], start[1], hd - alt))
        # RTL_TYPE 0 as PX4: the closest of home and the rally points
        dest = rtl_destination_ne(start[:2], self._rally_ne(), home_ne=(hn, he))
        rel = dest - start[:2]
        yaw_home = math.atan2(rel[1], rel[0]) if math.hypot(rel[0], rel[1]) > 2 \
            else st.yaw_rad
        if math.hypot(rel[0], rel[1]) > s.acceptance_radius_m:
            b.line_to((dest[0], dest[1], hd - alt), yaw_rad=yaw_home)
        b.line_to((dest[0], dest[1], LAND_BELOW_GROUND_M), sink_rate_mps=max(
            s.land_speed_mps, min(s.sink_rate_mps, 0.5 * alt)))
        self.source = TrajectorySource(self._lead(brake, b.build()), st.t_s)
        where = "home" if math.hypot(dest[0] - hn, dest[1] - he) < 1e-6 else "rally point"
        self._say(f"RTL: return to {where} at {alt:.0f} m above home")
        return CommandResult.ACCEPTED, ""

    def _rally_ne(self) -> list[np.ndarray]:
        """North, east (m, local frame) of the stored rally points with a position."""
        out = []
        for it in self.rally_points:
            if latlon_given(it):
                out.append(self.ned_of(it.lat_deg, it.lon_deg, self.home[2])[:2])
        return out

    def reposition(self, pos_ned: np.ndarray, yaw_rad: float | None) -> tuple[CommandResult, str]:
        st = self.status
        if not self.armed or st is None or st.on_ground:
            return CommandResult.TEMPORARILY_REJECTED, "Reposition: not flying"
        refused = self._no_position("Reposition")
        if refused:
            return refused
        if not np.all(np.isfinite(pos_ned)):
            return CommandResult.DENIED, "Reposition: invalid position"
        s = self._nav()
        brake = self._brake_here()
        start = self._current_sd_position(st) if brake is None else brake.end_position_ned
        yaw = st.yaw_rad if yaw_rad is None or not math.isfinite(yaw_rad) else yaw_rad
        yaw = self._roi_yaw(pos_ned, yaw)
        traj = self._builder(start, yaw, s).line_to(tuple(pos_ned), yaw_rad=yaw).build()
        # straight on along the flight: blend into the new line at speed instead of braking
        blend = None if brake is None else transition.blend_line(
            brake, pos_ned, s.v_cr_mps, s.climb_rate_mps, s.sink_rate_mps, s.ramp, s.t_alter_s, yaw)
        traj = trajectory.Trajectory([blend]) if blend is not None else self._lead(brake, traj)
        self.source = TrajectorySource(traj, st.t_s)
        self.mode = Mode.HOLD
        return CommandResult.ACCEPTED, ""

    def orbit(self, radius_m: float, speed_mps: float, yaw_behaviour: float,
              centre_ne: np.ndarray | None, centre_down_m: float | None,
              limits: OrbitLimits | None = None) -> tuple[CommandResult, str]:
        """DO_ORBIT as PX4's multicopter orbit (``vehicle_sim.commander.orbit``): p1 radius
        (+ clockwise), p2 speed, p3 yaw behaviour, the centre (NE m; None: keep, or where the
        vehicle is when the orbit starts) and its down (m; None: keep); NaN keeps a value.
        Off the circle the vehicle first flies to its nearest point at the centre's altitude,
        nose to the centre; a radius out of limits is ACCEPTED but not flown (it stays where
        it is, in ORBIT, as PX4's failsafe task)."""
        st = self.status
        if not self.armed or st is None or st.on_ground:
            return CommandResult.TEMPORARILY_REJECTED, "Orbit: not flying"
        refused = self._no_position("Orbit")
        if refused:
            return refused
        lim = limits or OrbitLimits()
        prev = self.orbit_state if self.mode == Mode.ORBIT else None
        base = prev or start_orbit(st.pos_ned, st.yaw_rad, lim)
        new, ok = apply_orbit_command(base, radius_m, speed_mps, yaw_behaviour, centre_ne,
                                      centre_down_m, st.yaw_rad, prev is not None, lim)
        self._fs_resume = None       # a mode command ends a failsafe that could clear
        if not ok:
            self.orbit_state = None  # the next DO_ORBIT starts afresh
            self.mode = Mode.ORBIT
            self._hold_here()
            self._say("Orbit radius limit exceeded", mavlink.MAV_SEVERITY_CRITICAL)
            return CommandResult.ACCEPTED, ""
        self.orbit_state = new
        if prev is not None and self._orbit_speed_only(prev, new, st.t_s):
            return CommandResult.ACCEPTED, ""
        self._fly_orbit(new)
        self.mode = Mode.ORBIT
        self._say(f"Orbit: radius {new.radius_m:.1f} m at {abs(new.velocity_mps):.1f} m/s")
        return CommandResult.ACCEPTED, ""

    def _orbit_speed_only(self, prev: OrbitState, new: OrbitState, t_s: float) -> bool:
        """A DO_ORBIT that changes only the speed of the circle being flown: ramp to it on
        the circle (True), rather than brake and start again."""
        src = self.source
        orbit = src.second if isinstance(src, ChainSource) else src
        if not isinstance(orbit, OrbitSource) or orbit.yaw_behaviour != new.yaw_behaviour \
                or np.any(prev.centre_ned != new.centre_ned) or prev.radius_m != new.radius_m \
                or prev.clockwise != new.clockwise or abs(new.velocity_mps) < MIN_ORBIT_MPS \
                or new.yaw_behaviour == YAW_HOLD_INITIAL_HEADING:
            return False
        if abs(new.velocity_mps) != abs(prev.velocity_mps):
            s = self._nav()
            at = max(t_s, src.t_switch_s) if isinstance(src, ChainSource) else t_s
            orbit.change_speed(at, abs(new.velocity_mps), s)
        return True

    def _fly_orbit(self, o: OrbitState) -> None:
        """Build the orbit's S_d source: brake, approach the nearest circle point (nose to the
        centre, at MPC_XY_CRUISE) if off it, then circle."""
        st = self.status
        s = self._nav()
        brake = self._brake_here()          # the orbit starts where the vehicle comes to rest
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
        lead = self._lead(brake, self._builder(here, yaw_start, s).line_to(
            tuple(entry), yaw_rad=yaw_start).build()) if approach else (
            trajectory.Trajectory([brake]) if brake is not None else None)
        t_entry = t0 + (lead.duration_s if lead is not None else 0.0)
        speed = abs(o.velocity_mps)
        if speed < MIN_ORBIT_MPS:           # a zero speed: wait on the circle
            ring = TrajectorySource(trajectory.Trajectory([trajectory.Hold(entry, 0.0,
                                                                           yaw_start)]), t_entry)
        else:
            ring = OrbitSource(centre[:2], o.radius_m, speed, 1 if o.clockwise else -1,
                               centre[2], bearing, t_entry, yaw_mode, s.ramp, s.t_alter_s,
                               yaw_fixed if yaw_mode == "fixed" else None)
            ring.yaw_behaviour = b
        self.source = ring if lead is None else ChainSource(TrajectorySource(lead, t0), ring,
                                                            t_entry)

    def change_speed(self, speed_type: float, value_mps: float) -> tuple[CommandResult, str]:
        """MAV_CMD_DO_CHANGE_SPEED as a command, as PX4 (px4-semantics.md §3): always
        ACCEPTED. PX4's navigator ignores p1 (``speed_type``) for storing: ``value_mps`` > 0
        becomes the horizontal cruise speed of the current mode, <= 0 or NaN (the spec's -1
        "no change" and -2 "default" alike) goes back to MPC_XY_CRUISE
        (``navigator_main.cpp``). It acts at once only with p1 = 1 (ground speed) and a speed
        > 0 (``FlightModeManager.cpp`` handleCommand): the leg under way in MISSION, the goto
        under way in HOLD, ramped over t_alter; otherwise from the next leg or goto on.
        ORBIT ignores it (PX4's orbit speed comes from DO_ORBIT p2 only). The speed lasts
        while the mode stays, as PX4's navigator resets it on every mode's activation."""
        value = value_mps if math.isfinite(value_mps) and value_mps > 0 else None
        self._nav()                    # drops a speed left from another mode
        self.speed_override_mps = value
        self.speed_mode = self.mode if value is not None else None
        st = self.status
        immediate = value is not None and math.isfinite(speed_type) and \
            round(speed_type) == mavlink.SPEED_TYPE_GROUNDSPEED
        s = self._nav()
        if self.mode == Mode.MISSION and self.navigator is not None and \
                hasattr(self.navigator, "change_speed"):
            self.navigator.change_speed(s, st.t_s if st is not None else 0.0,
                                        immediate and self.armed)
        elif immediate and self.armed and st is not None and \
                self.mode in (Mode.HOLD, Mode.POSCTL) and \
                isinstance(self.source, TrajectorySource):
            src = self.source
            new = change_trajectory_speed(src.traj, st.t_s - src.t0_s, s.v_cr_mps,
                                          s.climb_rate_mps, s.sink_rate_mps, s.ramp,
                                          s.t_alter_s)
            if new is not None:
                src.traj = new
        return CommandResult.ACCEPTED, ""

    def set_roi(self, roi_ned: np.ndarray | None) -> tuple[CommandResult, str]:
        self.roi_ne = None if roi_ned is None else np.array(roi_ned[:2], dtype=float)
        if self.armed and self.mode in (Mode.HOLD, Mode.POSCTL) and self.status is not None \
                and not self.status.on_ground:
            self._hold_at_current_sd()
        return CommandResult.ACCEPTED, ""

    def _hold_at_current_sd(self) -> None:
        st = self.status
        brake = self._brake_here()
        pos = self._current_sd_position(st) if brake is None else brake.end_position_ned
        yaw = st.yaw_rad if brake is None else brake.end_yaw_rad
        self.source = TrajectorySource(
            self._lead(brake, trajectory.Trajectory(
                [trajectory.Hold(pos, 0.0, self._roi_yaw(pos, yaw))])), st.t_s)

    def _current_sd_position(self, st: VehicleStatus) -> np.ndarray:
        if self.source is not None:
            return self.source.sample(np.array([st.t_s]), st).pos_ned[0].copy()
        return st.pos_ned.copy()
