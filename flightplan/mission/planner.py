"""MAVLink missions flown "the fixed-wing way": mission items -> trajectory segments.

Mission items (``MissionItem``, already decoded from MISSION_ITEM_INT by
``flightplan.wire``; the MAV_CMD / MAV_FRAME numbers are pymavlink's) are turned into legs of
``flightplan.trajectory`` segments (Puls & Hein, IROS 2010, section VI.C: lines, arcs and
(geocentric) circles flown with a velocity ramp).  One leg builder (``LegBuilder``, whose
``legs`` generates ``Leg`` s) is shared by

* ``vehicle_sim.commander.navigator.MissionNavigator``: executes a mission online; the vehicle calls
  ``sample`` at 100 Hz in blocks of increasing times, legs are built lazily when the previous
  one ends, starting from the previous leg's end point;
* ``legs_preview``: the whole mission's nominal trajectory offline (ground-station display).

For the same start both produce the same desired state S_d (when the vehicle follows well
enough that no acceptance gate has to wait, see below).

Conventions: local NED metres relative to home (x north, y east, z down), compass radians
(0 = north, clockwise positive), times in seconds of the simulator clock.  Item positions and
altitudes come from ``flightplan.mission.geometry`` (``item_ned``, ``alt_above_home_m``).

Frames: 0 GLOBAL / 5 GLOBAL_INT (alt AMSL), 3 GLOBAL_RELATIVE_ALT / 6 ..._INT (alt above
home), 2 MISSION (no position; DO_*/CONDITION_* and NAV items without position), 1 LOCAL_NED:
then the position fields hold NED metres relative to home: ``lat_deg`` = x north,
``lon_deg`` = y east, ``alt_m`` = z DOWN (MAVLink convention for LOCAL_NED).
Lat/lon 0/0 (global frames) or NaN where accepted on a NAV item means "the current position"
(the end of the previous leg), a NaN altitude "the current altitude", as PX4 treats them
(``geometry.latlon_given``); in LOCAL_NED x/y 0/0 is home.  Frame MISSION has no altitude: a
NAV_TAKEOFF in it climbs to takeoff_alt_m.

Behaviour per command (decisions where MAVLink leaves room):

* NAV_WAYPOINT: line from the previous end point (3D, v_cr horizontally, climb/sink rate
  vertically).  If p3 > 0, p1 == 0 and the next NAV item is also a NAV_WAYPOINT the corner
  is flown through (``trajectory.plan_corner``, radius p3, corner speed
  min(v_cr, sqrt(corner_lat_acc * r))); otherwise the waypoint stops, waits until the
  vehicle is within the acceptance radius (p2, or the setting if p2 <= 0; 3D distance), then
  holds p1 s.  p4 (deg, NaN = keep) sets the yaw for the leg to the waypoint and after.
* "reached" is reported when the item is complete (PX4 semantics: after the hold time; a
  fly-through waypoint at the end of its corner arc; a loiter after its turns).
* NAV_LOITER_TURNS: line to the circle's entry point (nearest point on the circle; north of
  the centre when the vehicle is at the centre), then |p1| turns of radius |p3|, clockwise
  if p3 > 0; lat/lon 0 (or NaN) = around the current position, alt NaN = current altitude.
  Circle speed min(v_cr, sqrt(corner_lat_acc * r)).  With a ROI within 1 m of the centre the
  circle is geocentric (nose at the centre), with a ROI elsewhere the nose points at the
  ROI, else the yaw is kept.
* NAV_LOITER_TIME: like LOITER_TURNS but for p1 s (circle turns chosen so the circle lasts
  about p1 s); p3 == 0: go to the point and hold p1 s.
* NAV_LOITER_UNLIM: go to the point and hold forever (online); 0 s hold in the preview.
* NAV_TAKEOFF: vertical climb at the climb rate to the item altitude (takeoff_alt_m if 0 or
  NaN) if below it, else complete at once.  Starting on the ground with no NAV_TAKEOFF as
  first NAV item inserts a takeoff to takeoff_alt_m (no events of its own).
* NAV_LAND: line to the land point at the current altitude (skipped within the acceptance
  radius or without a position), then a vertical descent at land_speed_mps to
  ``LAND_BELOW_GROUND_M`` (2 m) below the ground (home altitude).  ``wants_land`` is True
  during the whole land leg, ``landing`` from the start of the descent.  The vehicle
  detects touchdown and calls ``notify_landed``; then "reached" (land item) and "finished"
  are reported (by the next ``sample``).  NAV_RETURN_TO_LAUNCH: climb vertically to
  rtl_return_alt_m if lower, line to above home, then land as NAV_LAND.
* NAV_ARC_WAYPOINT: arc from the previous end point to the item position sweeping p1 deg
  (> 0 clockwise), flown as a (helical) ``Arc`` that stops at the end.
* NAV_DELAY: hold p1 s.
* DO_* / CONDITION_*: take effect when reached (reported "current" and "reached" at the
  start time of the following leg).  DO_JUMP: jump to seq p1 p2 times (p2 = -1: forever,
  capped at ``DO_JUMP_FOREVER_CAP`` jumps so the preview is finite).  DO_CHANGE_SPEED: p1 0/1
  ground speed -> v_cr, 2 climb rate, 3 sink rate; p2 m/s, -1 no change, -2 back to the
  setting.  CONDITION_YAW: sets the yaw for the following legs (absolute p1 deg, or relative
  if p4 == 1 with direction p3 -1 ccw / else cw); yaw steps at the next leg start.
  DO_SET_ROI_LOCATION / DO_SET_ROI (p1 == 3 or a position given; p1 == 0 without position
  clears) / DO_SET_ROI_NONE: while a ROI is set the nose points at it from the desired
  position on lines, arcs, circles and holds (overrides waypoint and CONDITION_YAW yaw).
* NAV_LOITER_TO_ALT: flown as a stopping waypoint (the radius is for fixed wings).
* Camera / gimbal / servo / gripper / winch / marker items (``PAYLOAD_COMMANDS``, every DO
  item PX4 accepts for a multicopter): DO items for the navigator; the vehicle drives its
  simulated camera and gimbal with them (``vehicle_sim.payload.camera``,
  ``vehicle_sim.payload.gimbal``).
  Their params are not checked (PX4 stores them as they come); the components ignore values
  they cannot use.  VTOL items are refused (UNSUPPORTED): this vehicle is no VTOL.
* End of the mission without land / RTL: hold at the last position, ``finished``.

Acceptance gates (online only): stopping waypoints and takeoffs complete when the
trajectory has ended *and* the vehicle is within the acceptance radius.  If the vehicle is
inside when the trajectory ends, the next leg starts exactly at the end time (so the online
S_d equals the preview); otherwise the desired state holds at the point and the next leg
starts at the first sample time at which the vehicle is inside.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from .. import trajectory
from ..angles import wrap_angle
from ..settings import NavigatorSettings
from .geometry import (
    LAND_BELOW_GROUND_M,
    item_ned,
    latlon_given,
    roi_kind,
    takeoff_alt_above_home_m,
)
from .items import (
    MAV_CMD_CONDITION_YAW,
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_DO_JUMP,
    MAV_CMD_DO_SET_ROI,
    MAV_CMD_DO_SET_ROI_LOCATION,
    MAV_CMD_DO_SET_ROI_NONE,
    MAV_CMD_NAV_ARC_WAYPOINT,
    MAV_CMD_NAV_DELAY,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_LOITER_TIME,
    MAV_CMD_NAV_LOITER_TO_ALT,
    MAV_CMD_NAV_LOITER_TURNS,
    MAV_CMD_NAV_LOITER_UNLIM,
    MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF,
    MAV_CMD_NAV_WAYPOINT,
    NAV_COMMANDS,
    YAW_DIRECTION_CCW,
    YAW_RELATIVE,
    MissionItem,
)
from .validation import SPEED_DEFAULT

__all__ = ["DO_JUMP_FOREVER_CAP", "ROI_CENTRE_TOLERANCE_M", "Leg", "LegBuilder"]

#: DO_JUMP with repeat count -1 ("forever") jumps at most this many times.
DO_JUMP_FOREVER_CAP = 100
#: a ROI this close (horizontally, m) to a loiter centre makes the circle geocentric.
ROI_CENTRE_TOLERANCE_M = 1.0
_MAX_DO_ITEMS_PER_ADVANCE = 100_000
# closer than this (m) a point is on the ROI (no bearing to it), an arc's end on its start
_SAME_POINT_M = 1e-6
# closer than this (m) to a loiter centre the circle is entered north of it
_CENTRE_M = 1e-9
# fewer turns than this leave no loiter circle
_MIN_TURNS = 1e-9
# DO_CHANGE_SPEED speed type -> the cursor field it sets
_SPEED_FIELD = {
    mavlink.SPEED_TYPE_AIRSPEED: "v_cr",
    mavlink.SPEED_TYPE_GROUNDSPEED: "v_cr",
    mavlink.SPEED_TYPE_CLIMB_SPEED: "climb",
    mavlink.SPEED_TYPE_DESCENT_SPEED: "sink",
}


@dataclass
class Leg:
    """One piece of the mission timeline: ``segments`` (``flightplan.trajectory`` segments,
    NED m relative to home) flown one after the other from the leg's start time.

    ``seq``: the mission item the leg flies (for an inserted takeoff, the item the mission
    started at).  ``pre_events`` / ``post_events``: (kind, seq) pairs, kind "current",
    "reached" or "finished" (``MissionEvent`` without the time), reported at the leg's start
    / end.  ``gate``: (point NED m, radius m) or None; flown online, the leg ends only once
    the vehicle is within the radius (3D) of the point.  ``forever``: online the leg never
    ends by itself (its desired state holds the end).  ``land``: a NAV_LAND / RTL leg, its
    descent to ``LAND_BELOW_GROUND_M`` below home being ``segments[descent_index]``.
    ``exit_speed_mps``: horizontal speed at the end (> 0 after a fly-through corner arc).
    ``auto_takeoff``: the takeoff inserted before a mission started on the ground."""

    seq: int
    segments: list[trajectory.Segment]
    pre_events: list[tuple[str, int]] = field(default_factory=list)
    post_events: list[tuple[str, int]] = field(default_factory=list)
    gate: tuple[np.ndarray, float] | None = None
    forever: bool = False
    land: bool = False
    descent_index: int | None = None
    exit_speed_mps: float = 0.0
    auto_takeoff: bool = False


@dataclass
class _Cursor:
    """Mission execution state that DO_* items change (copied for look-ahead)."""

    idx: int
    v_cr: float
    climb: float
    sink: float
    yaw: float
    roi_ned: np.ndarray | None = None
    jumps: dict[int, int] = field(default_factory=dict)


class LegBuilder:
    """Builds a mission's legs (``Leg``) lazily, each from the end point of the previous one.

    ``items``: a mission that passes ``validate_mission`` (not checked here); ``home`` =
    (lat deg, lon deg, alt m AMSL), the origin of the NED frame; ``settings``: the
    navigator's speeds, ramp, radii and altitudes.  ``legs`` generates the legs from an item
    and a start state; ``set_cruise_speed`` changes the cruise speed of the legs not built
    yet.  The vehicle's ``MissionNavigator`` flies the legs online, ``legs_preview`` joins
    them into one trajectory offline."""

    def __init__(
        self,
        items: Sequence[MissionItem],
        home: tuple[float, float, float],
        settings: NavigatorSettings,
    ) -> None:
        self.items = list(items)
        self.home = (float(home[0]), float(home[1]), float(home[2]))
        self.s = settings
        self._cursor: _Cursor | None = None

    def set_cruise_speed(self, v_cr_mps: float) -> None:
        """Legs built from now on cruise at ``v_cr_mps`` (m/s, horizontal) until the next
        DO_CHANGE_SPEED item (a commanded MAV_CMD_DO_CHANGE_SPEED); no effect before
        ``legs`` has started."""
        if self._cursor is not None:
            self._cursor.v_cr = float(v_cr_mps)

    # ---------------------------------------------------------------- geometry helpers
    def _to_ned(self, it: MissionItem, cur: np.ndarray) -> np.ndarray:
        """Item position in NED m, from ``cur`` where the item gives none (``item_ned``)."""
        return item_ned(it, self.home, cur)

    def _limits(self, cur: _Cursor) -> trajectory.SpeedLimits:
        return trajectory.SpeedLimits(cur.v_cr, cur.climb, cur.sink)

    def _kw(self) -> dict:
        t = self.s.t_alter_s
        return dict(ramp=self.s.ramp, t_alter_up_s=t, t_alter_down_s=t)

    def _roi_ne(self, cur: _Cursor) -> np.ndarray | None:
        return None if cur.roi_ned is None else cur.roi_ned[:2].copy()

    def _hold_yaw(self, cur: _Cursor, pos: np.ndarray) -> float:
        roi = self._roi_ne(cur)
        if roi is not None and float(np.hypot(*(roi - pos[:2]))) > _SAME_POINT_M:
            return trajectory.bearing_rad(pos[:2], roi)
        return cur.yaw

    def _line(self, cur: _Cursor, a: np.ndarray, b: np.ndarray, v_cr: float | None = None,
              climb: float | None = None, sink: float | None = None) -> trajectory.Line:
        return trajectory.Line(
            a,
            b,
            v_cr_mps=cur.v_cr if v_cr is None else v_cr,
            climb_rate_mps=cur.climb if climb is None else climb,
            sink_rate_mps=cur.sink if sink is None else sink,
            **self._kw(),
            yaw_rad=cur.yaw,
            yaw_target_ne=self._roi_ne(cur),
        )

    def _leg(self, cur: _Cursor, a: np.ndarray, b: np.ndarray, plan: trajectory.CornerPlan | None,
             v_in: float) -> list[trajectory.Segment]:
        """The segments from ``a`` towards ``b`` entered at horizontal speed ``v_in`` (m/s):
        through the corner of ``plan`` when it has an arc, else stopping at ``b``."""
        t = self.s.t_alter_s
        return trajectory.corner_leg_segments(a, b, plan, v_in, self._limits(cur), self.s.ramp, t,
                                              t,
                                      cur.yaw, self._roi_ne(cur))

    def _hold(self, cur: _Cursor, pos: np.ndarray, duration: float) -> trajectory.Hold:
        return trajectory.Hold(pos, duration, self._hold_yaw(cur, pos))

    # ---------------------------------------------------------------- DO items
    def _advance(self, cur: _Cursor) -> tuple[int | None, list[tuple[str, int]]]:
        """Execute DO_* / CONDITION_* items from ``cur.idx`` on; return the index of the next
        NAV item (None at the end of the mission) and the events of the executed items."""
        events: list[tuple[str, int]] = []
        for _ in range(_MAX_DO_ITEMS_PER_ADVANCE):
            if cur.idx >= len(self.items):
                return None, events
            it = self.items[cur.idx]
            if it.command in NAV_COMMANDS:
                return cur.idx, events
            events += [("current", it.seq), ("reached", it.seq)]
            nxt = cur.idx + 1
            if it.command == MAV_CMD_DO_JUMP:
                repeat = int(it.param2)
                if repeat < 0:
                    repeat = DO_JUMP_FOREVER_CAP
                done = cur.jumps.get(cur.idx, 0)
                if done < repeat:
                    cur.jumps[cur.idx] = done + 1
                    nxt = int(it.param1)
            elif it.command == MAV_CMD_DO_CHANGE_SPEED:
                v = it.param2
                kind = int(it.param1)
                name = _SPEED_FIELD[kind]
                default = {"v_cr": self.s.v_cr_mps, "climb": self.s.climb_rate_mps,
                           "sink": self.s.sink_rate_mps}[name]
                if v > 0.0:
                    setattr(cur, name, float(v))
                elif v == SPEED_DEFAULT:
                    setattr(cur, name, default)
            elif it.command == MAV_CMD_CONDITION_YAW:
                ang = math.radians(it.param1)
                if it.param4 == YAW_RELATIVE:
                    sign = -1.0 if it.param3 == YAW_DIRECTION_CCW else 1.0
                    cur.yaw = float(wrap_angle(cur.yaw + sign * ang))
                else:
                    cur.yaw = float(wrap_angle(ang))
            elif it.command in (
                MAV_CMD_DO_SET_ROI_LOCATION,
                MAV_CMD_DO_SET_ROI_NONE,
                MAV_CMD_DO_SET_ROI,
            ):
                if roi_kind(it) == "location":
                    cur.roi_ned = self._to_ned(it, np.zeros(3))
                else:
                    cur.roi_ned = None
            cur.idx = nxt
        return None, events  # runaway DO loop: end of mission

    def _next_waypoint(self, cur: _Cursor) -> tuple[MissionItem | None, _Cursor]:
        """Look-ahead: the next NAV item after the current one and the cursor state then."""
        c = copy.deepcopy(cur)
        c.idx += 1
        idx, _ = self._advance(c)
        return (None if idx is None else self.items[idx]), c

    # ---------------------------------------------------------------- steps
    def legs(
        self, seq: int, pos_ned: Sequence[float], yaw_rad: float, on_ground: bool
    ) -> Iterator[Leg]:
        """Generate the mission's legs from item ``seq`` on, the vehicle at ``pos_ned`` (NED m)
        with yaw ``yaw_rad`` (compass rad); ``on_ground``: landed, so a takeoff to
        ``takeoff_alt_m`` is inserted unless the first NAV item is a NAV_TAKEOFF.  The
        last leg is a land leg or a ``forever`` hold with the "finished" event; DO_JUMP
        repeats are unrolled as they come (forever at most ``DO_JUMP_FOREVER_CAP`` times)."""
        s = self.s
        pos = np.asarray(pos_ned, dtype=float).reshape(3).copy()
        cur = _Cursor(seq, s.v_cr_mps, s.climb_rate_mps, s.sink_rate_mps, float(yaw_rad))
        self._cursor = cur
        v_in = 0.0  # horizontal speed at the end of the previous step (fly-through corners)
        first = True
        last_seq = seq
        while True:
            idx, events = self._advance(cur)
            if first and on_ground and idx is not None and (
                self.items[idx].command != MAV_CMD_NAV_TAKEOFF
            ):
                target = pos.copy()
                target[2] = -s.takeoff_alt_m
                if pos[2] > target[2]:
                    step = Leg(seq, [self._line(cur, pos, target)], events,
                                 gate=(target, self._acc()), auto_takeoff=True)
                else:
                    step = Leg(seq, [], events, auto_takeoff=True)
                yield self._finish_step(step, cur, pos)
                pos = np.asarray(step.segments[-1].end_position_ned, dtype=float).copy()
                cur.yaw = float(step.segments[-1].end_yaw_rad)
                events = []
            first = False
            if idx is None:
                yield self._finish_step(
                    Leg(last_seq, [], events + [("finished", last_seq)], forever=True), cur, pos
                )
                return
            it = self.items[idx]
            last_seq = it.seq
            events.append(("current", it.seq))
            built = self._nav_steps(it, cur, pos, v_in)
            built[0].pre_events = events + built[0].pre_events
            for st in built:
                st = self._finish_step(st, cur, pos)
                yield st
                pos = np.asarray(st.segments[-1].end_position_ned, dtype=float).copy()
                # continue with the yaw the last segment ended with (no unasked yaw steps)
                cur.yaw = float(st.segments[-1].end_yaw_rad)
                if st.land:
                    return
            v_in = built[-1].exit_speed_mps
            cur.idx = idx + 1

    def _acc(self, p2: float = 0.0) -> float:
        return float(p2) if p2 > 0.0 else self.s.acceptance_radius_m

    def _finish_step(self, st: Leg, cur: _Cursor, pos: np.ndarray) -> Leg:
        """Give a step without motion a 0 s hold at ``pos`` (each step has >= 1 segment)."""
        if not st.segments:
            st.segments = [self._hold(cur, pos, 0.0)]
        return st

    def _apply_item_yaw(self, it: MissionItem, cur: _Cursor) -> None:
        if not math.isnan(it.param4):
            cur.yaw = float(wrap_angle(math.radians(it.param4)))

    def _nav_steps(
        self, it: MissionItem, cur: _Cursor, pos: np.ndarray, v_in: float
    ) -> list[Leg]:
        s = self.s
        cmd = it.command
        seq = it.seq
        reached = [("reached", seq)]
        if cmd == MAV_CMD_NAV_WAYPOINT:
            self._apply_item_yaw(it, cur)
            target = self._to_ned(it, pos)
            nxt, ncur = (None, None)
            if it.param3 > 0.0 and it.param1 == 0.0:
                nxt, ncur = self._next_waypoint(cur)
            if nxt is not None and nxt.command == MAV_CMD_NAV_WAYPOINT:
                c_pt = self._to_ned(nxt, target)
                plan = trajectory.plan_corner(
                    pos, target, c_pt, it.param3, self._limits(cur), self._limits(ncur),
                    s.corner_lat_acc_mps2,
                )
                if plan.arc is not None:
                    segs = self._leg(cur, pos, target, plan, v_in)
                    return [Leg(seq, segs, post_events=reached, exit_speed_mps=plan.speed_mps)]
            segs = self._leg(cur, pos, target, None, v_in)
            gate = (target, self._acc(it.param2))
            if it.param1 > 0.0:
                return [
                    Leg(seq, segs, gate=gate),
                    Leg(seq, [self._hold(cur, target, it.param1)], post_events=reached),
                ]
            return [Leg(seq, segs, post_events=reached, gate=gate)]

        if cmd == MAV_CMD_NAV_LOITER_TO_ALT:
            # a multicopter flies it as a stopping waypoint (the loiter radius is for
            # fixed wings); PX4's p4 here is the exit cross-track flag, not a yaw
            target = self._to_ned(it, pos)
            segs = self._leg(cur, pos, target, None, v_in)
            return [Leg(seq, segs, post_events=reached, gate=(target, self._acc()))]

        if cmd == MAV_CMD_NAV_TAKEOFF:
            self._apply_item_yaw(it, cur)
            alt = takeoff_alt_above_home_m(it, self.home[2], s.takeoff_alt_m)
            target = pos.copy()
            target[2] = -alt
            if pos[2] > target[2]:  # below the takeoff altitude: climb
                return [Leg(seq, [self._line(cur, pos, target)], post_events=reached,
                              gate=(target, self._acc()))]
            return [Leg(seq, [], post_events=reached)]

        if cmd in (MAV_CMD_NAV_LOITER_UNLIM, MAV_CMD_NAV_LOITER_TIME, MAV_CMD_NAV_LOITER_TURNS):
            self._apply_item_yaw(it, cur)
            centre = self._to_ned(it, pos)
            radius = abs(it.param3) if cmd != MAV_CMD_NAV_LOITER_UNLIM else 0.0
            if radius <= 0.0:
                line = self._line(cur, pos, centre)
                gate = (centre, self._acc())
                if cmd == MAV_CMD_NAV_LOITER_UNLIM:
                    return [Leg(seq, [line], gate=gate),
                            Leg(seq, [self._hold(cur, centre, 0.0)], forever=True)]
                return [Leg(seq, [line], gate=gate),
                        Leg(seq, [self._hold(cur, centre, it.param1)], post_events=reached)]
            dir_ = 1 if it.param3 > 0 else -1
            rel = pos[:2] - centre[:2]
            b = trajectory.bearing_rad(centre[:2],
                                       pos[:2]) if float(np.hypot(*rel)) > _CENTRE_M else 0.0
            entry = np.array(
                [centre[0] + radius * math.cos(b), centre[1] + radius * math.sin(b), centre[2]]
            )
            line = self._line(cur, pos, entry)
            v_circ = trajectory.corner_speed_mps(radius, cur.v_cr, s.corner_lat_acc_mps2)
            if cmd == MAV_CMD_NAV_LOITER_TURNS:
                turns = abs(it.param1)
            else:
                r1 = trajectory.get_ramp(s.ramp).integral_1
                t_ramps = 0.0 if trajectory.get_ramp(s.ramp).is_step else 2.0 * s.t_alter_s
                length = v_circ * max(it.param1 - (1.0 - r1) * t_ramps, 0.0)
                turns = length / (2.0 * math.pi * radius)
            steps = [Leg(seq, [line])]
            if turns > _MIN_TURNS:
                roi = self._roi_ne(cur)
                kw = dict(v_cr_mps=v_circ, **self._kw(), yaw_rad=cur.yaw)
                if roi is not None and float(np.hypot(*(roi - centre[:2]))) <= (
                    ROI_CENTRE_TOLERANCE_M
                ):
                    circ = trajectory.GeocentricCircle(centre[:2], radius, turns, dir_, b,
                                                       centre[2], **kw)
                elif roi is not None:
                    circ = trajectory.Circle(centre[:2], radius, turns, dir_, b, centre[2], **kw,
                                     yaw_mode="target", target_ne=roi)
                else:
                    circ = trajectory.Circle(centre[:2], radius, turns, dir_, b, centre[2], **kw)
                steps.append(Leg(seq, [circ]))
            steps[-1].post_events = reached
            return steps

        if cmd == MAV_CMD_NAV_DELAY:
            return [Leg(seq, [self._hold(cur, pos, it.param1)], post_events=reached)]

        if cmd == MAV_CMD_NAV_ARC_WAYPOINT:
            end = self._to_ned(it, pos)
            ang = math.radians(abs(it.param1))
            dir_ = 1 if it.param1 > 0 else -1
            chord = end[:2] - pos[:2]
            c_len = float(np.hypot(*chord))
            if c_len < _SAME_POINT_M:
                return [Leg(seq, [self._line(cur, pos, end)], post_events=reached)]
            r = c_len / (2.0 * math.sin(0.5 * ang))
            u = chord / c_len
            right = np.array([-u[1], u[0]])
            centre = 0.5 * (pos[:2] + end[:2]) + dir_ * r * math.cos(0.5 * ang) * right
            roi = self._roi_ne(cur)
            arc = trajectory.Arc(
                pos, centre, ang, dir_,
                v_cr_mps=trajectory.corner_speed_mps(r, cur.v_cr, s.corner_lat_acc_mps2),
                **self._kw(), end_down_m=float(end[2]), climb_rate_mps=cur.climb,
                sink_rate_mps=cur.sink, yaw_mode="fixed" if roi is None else "target",
                target_ne=roi, yaw_rad=cur.yaw,
            )
            return [Leg(seq, [arc], post_events=reached, gate=(end, self._acc()))]

        if cmd in (MAV_CMD_NAV_LAND, MAV_CMD_NAV_RETURN_TO_LAUNCH):
            segs: list[trajectory.Segment] = []
            p = pos.copy()
            if cmd == MAV_CMD_NAV_LAND:
                self._apply_item_yaw(it, cur)
                if latlon_given(it):
                    tgt = self._to_ned(it, p)
                    tgt[2] = p[2]
                    if float(np.hypot(*(tgt[:2] - p[:2]))) > s.acceptance_radius_m:
                        segs.append(self._line(cur, p, tgt))
                        p = tgt
            else:
                if -p[2] < s.rtl_return_alt_m:
                    up = p.copy()
                    up[2] = -s.rtl_return_alt_m
                    segs.append(self._line(cur, p, up))
                    p = up
                home = np.array([0.0, 0.0, p[2]])
                if float(np.hypot(*p[:2])) > s.acceptance_radius_m:
                    segs.append(self._line(cur, p, home))
                    p = home
            ground = p.copy()
            ground[2] = LAND_BELOW_GROUND_M
            descent = self._line(cur, p, ground, sink=s.land_speed_mps, climb=s.land_speed_mps)
            segs.append(descent)
            return [Leg(seq, segs, land=True, forever=True, descent_index=len(segs) - 1)]

        raise ValueError(f"command {cmd}: unsupported")  # pragma: no cover - validated
