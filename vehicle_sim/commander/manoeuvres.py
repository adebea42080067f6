"""The commanded manoeuvres of the commander: takeoff, land, return (to home or the closest
rally point), reposition, orbit, speed changes and the region of interest. Each builds the
trajectory (or setpoint source) of its mode from where the vehicle comes to rest; positions NED
m in the local frame, yaw compass rad. Part of ``Commander``, which holds the state."""

from __future__ import annotations

import math

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan import trajectory as tj
from flightplan import transition as tr
from flightplan.speed_change import change_trajectory_speed
from vehicle_sim.commander.rtl import rtl_destination_ne
from vehicle_sim.commander.sources import ChainSource, OrbitSource, TrajectorySource
from vehicle_sim.commander.types import (
    HORIZONTAL_SPEED_TYPES,
    CommandResult,
    LandedState,
    Mode,
    VehicleStatus,
)

LAND_BELOW_GROUND_M = 2.0    # S_d of a landing descends this far below the ground: it presses on
LAND_LOOKAHEAD_S = 0.3       # without a brake, a landing starts this far ahead along the velocity
ORBIT_MIN_RADIUS_M = 5.0     # an orbit without a radius circles where the vehicle is, at least this
ORBIT_DEFAULT_SPEED_MPS = 3.0  # an orbit without a speed flies at most this fast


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
            lat, lon = getattr(it, "lat_deg", math.nan), getattr(it, "lon_deg", math.nan)
            if math.isfinite(lat) and math.isfinite(lon) and not (lat == 0 and lon == 0):
                out.append(self.ned_of(lat, lon, self.home[2])[:2])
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
        blend = None if brake is None else tr.blend_line(
            brake, pos_ned, s.v_cr_mps, s.climb_rate_mps, s.sink_rate_mps, s.ramp, s.t_alter_s, yaw)
        traj = tj.Trajectory([blend]) if blend is not None else self._lead(brake, traj)
        self.source = TrajectorySource(traj, st.t_s)
        self.mode = Mode.HOLD
        return CommandResult.ACCEPTED, ""

    def orbit(self, centre_ned: np.ndarray, radius_m: float, speed_mps: float,
              yaw_behaviour: int) -> tuple[CommandResult, str]:
        st = self.status
        if not self.armed or st is None or st.on_ground:
            return CommandResult.TEMPORARILY_REJECTED, "Orbit: not flying"
        refused = self._no_position("Orbit")
        if refused:
            return refused
        s = self._nav()
        brake = self._brake_here()          # the orbit starts where the vehicle comes to rest
        here = st.pos_ned if brake is None else brake.end_position_ned
        if not math.isfinite(radius_m) or radius_m == 0:
            radius_m = max(ORBIT_MIN_RADIUS_M, float(np.hypot(*(here[:2] - centre_ned[:2]))))
        dir_ = 1 if radius_m > 0 else -1
        radius = abs(radius_m)
        if not math.isfinite(speed_mps) or speed_mps <= 0:
            speed_mps = min(s.v_cr_mps, ORBIT_DEFAULT_SPEED_MPS)
        # MAVLink ORBIT_YAW_BEHAVIOUR: 0 front to centre, 1 hold initial heading (the yaw
        # when the command arrives), 2 uncontrolled (no yaw setpoint change: the yaw it has
        # is kept), 3 front tangent to circle, 4 RC controlled: there is no RC here, so the
        # current heading is held as for 1. Others (5 unchanged) as 0, as PX4 v1.14/1.15.
        yaw_mode = {0: "centre", 1: "fixed", 2: "fixed", 3: "tangent",
                    4: "fixed"}.get(int(yaw_behaviour), "centre")
        # the heading held is the vehicle's own when the command arrives (as PX4 captures it),
        # not the desired yaw it may still be turning to
        yaw_fixed = st.yaw_rad if yaw_mode == "fixed" else None
        rel = here[:2] - centre_ned[:2]
        bearing = math.atan2(rel[1], rel[0]) if np.hypot(*rel) > 0.5 else 0.0
        entry = np.array([centre_ned[0] + radius * math.cos(bearing),
                          centre_ned[1] + radius * math.sin(bearing), centre_ned[2]])
        if np.linalg.norm(entry - here) > 1.0:
            # fly to the circle first, then orbit
            yaw = math.atan2(centre_ned[1] - entry[1], centre_ned[0] - entry[0]) \
                if yaw_mode == "centre" else yaw_fixed if yaw_fixed is not None \
                else (st.yaw_rad if brake is None else brake.end_yaw_rad)
            traj = self._lead(brake, self._builder(here, yaw, s).line_to(
                tuple(entry), yaw_rad=yaw).build())
            t_entry = st.t_s + traj.duration_s
            self.source = ChainSource(TrajectorySource(traj, st.t_s), OrbitSource(
                centre_ned[:2], radius, speed_mps, dir_, centre_ned[2], bearing, t_entry,
                yaw_mode, s.ramp, s.t_alter_s, yaw_fixed), t_entry)
        elif brake is not None:
            t_entry = st.t_s + brake.duration_s
            self.source = ChainSource(TrajectorySource(tj.Trajectory([brake]), st.t_s),
                                       OrbitSource(centre_ned[:2], radius, speed_mps, dir_,
                                                    entry[2], bearing, t_entry, yaw_mode, s.ramp,
                                                    s.t_alter_s, yaw_fixed), t_entry)
        else:
            self.source = OrbitSource(centre_ned[:2], radius, speed_mps, dir_, entry[2], bearing,
                                       st.t_s, yaw_mode, s.ramp, s.t_alter_s, yaw_fixed)
        self.mode = Mode.ORBIT
        self._say(f"Orbit: radius {radius:.1f} m at {speed_mps:.1f} m/s")
        return CommandResult.ACCEPTED, ""

    def change_speed(self, speed_type: int, value_mps: float) -> tuple[CommandResult, str]:
        """MAV_CMD_DO_CHANGE_SPEED as a command: p1 0/1 horizontal (ground) speed, 2 climb,
        3 descent rate; ``value_mps`` > 0 sets it, <= 0 (-1, -2) or NaN goes back to the
        param's value, as PX4's navigator does (the spec's -1 "no change" is not PX4's).
        The horizontal speed changes at once, ramped over t_alter, in MISSION (rest of the
        leg and later legs until the next speed item), HOLD (a goto under way and later ones)
        and ORBIT. PX4's ORBIT ignores DO_CHANGE_SPEED; issue 7 asks for it, so ORBIT ramps
        to the new tangential speed. The speed lasts while the mode stays (as PX4)."""
        if speed_type not in (HORIZONTAL_SPEED_TYPES + (mavlink.SPEED_TYPE_CLIMB_SPEED,
                                                        mavlink.SPEED_TYPE_DESCENT_SPEED)):
            return CommandResult.DENIED, "Unknown speed type"
        if math.isfinite(value_mps) and value_mps > 20:
            return CommandResult.DENIED, "Speed out of range (0, 20] m/s"
        value = value_mps if math.isfinite(value_mps) and value_mps > 0 else None
        self._nav()                    # drops a speed left from another mode
        if speed_type in HORIZONTAL_SPEED_TYPES:
            self.speed_override_mps = value
        elif speed_type == mavlink.SPEED_TYPE_CLIMB_SPEED:
            self.climb_override_mps = value
        else:
            self.sink_override_mps = value
        self.speed_mode = self.mode
        s = self._nav()
        st = self.status
        if st is None or not self.armed:
            return CommandResult.ACCEPTED, ""
        if self.mode == Mode.MISSION and self.navigator is not None and \
                hasattr(self.navigator, "change_speed"):
            self.navigator.change_speed(speed_type, s, st.t_s)
        elif speed_type in HORIZONTAL_SPEED_TYPES:
            src = self.source
            if isinstance(src, ChainSource) and isinstance(src.second, OrbitSource):
                src = src.second if st.t_s >= src.t_switch_s else src
                if src is self.source:       # still flying to the circle: orbit at it then
                    src.second.change_speed(src.t_switch_s, s.v_cr_mps, s)
            if isinstance(src, OrbitSource):
                src.change_speed(st.t_s, s.v_cr_mps, s)
            elif isinstance(src, TrajectorySource) and self.mode in (Mode.HOLD, Mode.POSCTL):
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
            self._lead(brake, tj.Trajectory([tj.Hold(pos, 0.0, self._roi_yaw(pos, yaw))])), st.t_s)

    def _current_sd_position(self, st: VehicleStatus) -> np.ndarray:
        if self.source is not None:
            return self.source.sample(np.array([st.t_s]), st).pos_ned[0].copy()
        return st.pos_ned.copy()
