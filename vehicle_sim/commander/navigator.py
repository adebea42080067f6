"""The mission navigator the vehicle runs: a validated mission flown online at 100 Hz.

``MissionNavigator`` executes the legs that ``flightplan.mission``'s leg builder (``LegBuilder``)
builds, lazily, each from the end point of the previous one; the ground station previews the
same legs with ``flightplan.mission.legs_preview``, so for the same start both produce the same
desired state S_d (Puls & Hein, IROS 2010, section VI.C). Conventions as in
``flightplan.mission``: local NED metres relative to home, compass radians, simulator seconds.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from flightplan import trajectory
from flightplan.mission import (
    Leg,
    LegBuilder,
    MissionEvent,
    MissionItem,
    NavigatorSettings,
    validate_mission,
)
from flightplan.speed_change import change_trajectory_speed

__all__ = ["MissionNavigator"]


class MissionNavigator:
    """Executes a mission online.

    ``items`` must pass ``validate_mission`` (else ValueError).  Home = (lat deg, lon deg,
    alt m AMSL); NED frame relative to home.  Call ``start`` once (again to restart at
    another seq), then ``sample`` with consecutive blocks of increasing times.

    Attributes: ``current_seq`` (item being executed), ``finished`` (mission over:
    touchdown after land / RTL, or end of the item list), ``wants_land`` (a NAV_LAND /
    RTL leg is active: the vehicle should arm its touchdown detector), ``landing`` (the
    vertical land descent has started; the vehicle then calls ``notify_landed`` on
    touchdown).
    """

    def __init__(
        self,
        items: Sequence[MissionItem],
        home_lat_deg: float,
        home_lon_deg: float,
        home_alt_m: float,
        settings: NavigatorSettings | None = None,
    ) -> None:
        issues = validate_mission(items)
        if issues:
            raise ValueError(f"items: invalid mission: {issues}")
        self.items = list(items)
        self.settings = NavigatorSettings() if settings is None else settings
        self._builder = LegBuilder(
            self.items, (home_lat_deg, home_lon_deg, home_alt_m), self.settings
        )
        self._gen: Iterator[Leg] | None = None
        self._step: Leg | None = None
        self._traj: trajectory.Trajectory | None = None
        self._t0 = 0.0
        self._seg_offset = 0
        self._waiting = False
        self._queued: list[MissionEvent] = []
        self.current_seq = 0
        self.finished = False
        self.wants_land = False
        self.landing = False

    def start(
        self, seq: int, pos_ned: np.ndarray, yaw_rad: float, t_s: float, on_ground: bool,
        lead_in: Sequence[trajectory.Segment] = (),
    ) -> None:
        """Start (or restart) the mission at item ``seq`` at time ``t_s`` (s) with the vehicle
        at ``pos_ned`` (NED m), yaw ``yaw_rad`` (compass rad), ``on_ground`` True if landed
        (a takeoff is inserted if the first NAV item is not NAV_TAKEOFF).  ``lead_in``:
        segments flown first, from ``t_s`` (the brake of a start at speed,
        ``transition.Brake``); they must end at ``pos_ned``, where the first leg starts."""
        if not 0 <= seq <= len(self.items):
            raise ValueError(f"seq: must be in 0..{len(self.items)} (got {seq})")
        self._gen = self._builder.legs(seq, pos_ned, yaw_rad, on_ground)
        self._queued = []
        self.current_seq = int(seq)
        self.finished = self.wants_land = self.landing = False
        self._seg_offset = 0
        self._step = None
        first = next(self._gen)
        if lead_in:
            n = len(lead_in)
            first = dataclasses.replace(
                first, segments=list(lead_in) + list(first.segments),
                descent_index=None if first.descent_index is None else first.descent_index + n)
        self._enter(first, float(t_s))

    def _enter(self, step: Leg, t0: float) -> None:
        if self._step is not None:
            self._seg_offset += len(self._step.segments)
        self._step = step
        self._traj = trajectory.Trajectory(step.segments)
        self._t0 = t0
        self._waiting = False
        self.wants_land = step.land
        self._emit(step.pre_events, t0)

    def _emit(self, evs: list[tuple[str, int]], t: float) -> None:
        for kind, seq in evs:
            if kind == "current":
                self.current_seq = seq
            elif kind == "finished":
                self.finished = True
            self._queued.append(MissionEvent(kind, seq, float(t)))

    def _gate_ok(self, pos: np.ndarray) -> bool:
        assert self._step is not None
        if self._step.gate is None:
            return True
        pt, r = self._step.gate
        return float(np.linalg.norm(pos - pt)) <= r

    def sample(
        self, t_s: np.ndarray, pos_ned: np.ndarray
    ) -> tuple[trajectory.DesiredState, list[MissionEvent]]:
        """Desired state at the (increasing) times ``t_s`` (s) and the events that happened
        up to the last of them.  ``pos_ned``: the vehicle's current estimated position (NED
        m), used for the acceptance gates."""
        if self._step is None:
            raise RuntimeError("sample: call start() first")
        t = np.atleast_1d(np.asarray(t_s, dtype=float)).reshape(-1)
        pos = np.asarray(pos_ned, dtype=float).reshape(3)
        n = t.size
        out = trajectory.DesiredState.empty(n)
        out.t_s = t.copy()
        i = 0
        while i < n:
            assert self._step is not None and self._traj is not None
            step = self._step
            end = math.inf if step.forever else self._t0 + self._traj.duration_s
            j = i + int(np.searchsorted(t[i:], end, side="left"))
            if j > i or step.forever:
                jj = n if step.forever else j
                self._fill(out, slice(i, jj), t[i:jj])
                i = jj
            if step.land and step.descent_index is not None and not self.landing and i > 0:
                t_desc = self._t0 + float(self._traj.start_times_s[step.descent_index])
                if t[i - 1] >= t_desc:
                    self.landing = True
            if i >= n:
                break
            # the step ended at `end` <= t[i]
            if not self._gate_ok(pos):
                self._waiting = True
                self._fill(out, slice(i, n), t[i:])
                break
            t_next = t[i] if self._waiting else end
            self._emit(step.post_events, t_next)
            assert self._gen is not None
            self._enter(next(self._gen), t_next)
        events, self._queued = self._queued, []
        return out, events

    def _fill(self, out: trajectory.DesiredState, sl: slice, t: np.ndarray) -> None:
        assert self._traj is not None
        st = self._traj.sample(t - self._t0)
        out.pos_ned[sl] = st.pos_ned
        out.vel_ned[sl] = st.vel_ned
        out.acc_ned[sl] = st.acc_ned
        out.yaw_rad[sl] = st.yaw_rad
        out.yaw_rate_radps[sl] = st.yaw_rate_radps
        out.segment[sl] = st.segment + self._seg_offset

    def change_speed(self, speeds: Any, t_s: float, immediate: bool = True) -> None:
        """MAV_CMD_DO_CHANGE_SPEED as a command at ``t_s`` (s): ``speeds`` (with ``v_cr_mps``,
        ``climb_rate_mps``, ``sink_rate_mps``, ``ramp``, ``t_alter_s``) are the speeds to fly
        now. Legs not built yet cruise at ``v_cr_mps`` until the next DO_CHANGE_SPEED item;
        ``immediate``: the leg under way ramps to it at once too (``speed_change``)."""
        self._builder.set_cruise_speed(float(speeds.v_cr_mps))
        if not immediate or self._traj is None or self._step is None or self._step.forever:
            return
        new = change_trajectory_speed(self._traj, float(t_s) - self._t0,
                                      float(speeds.v_cr_mps), float(speeds.climb_rate_mps),
                                      float(speeds.sink_rate_mps), speeds.ramp,
                                      float(speeds.t_alter_s))
        if new is not None:
            self._traj = new
            self._step.segments = list(new.segments)

    def notify_landed(self, t_s: float) -> bool:
        """The vehicle reports touchdown at ``t_s`` (s).  If the land descent has started, the
        land (or RTL) item is "reached" and the mission "finished": ``finished`` is True at
        once, the two events are delivered by the next ``sample`` (the single event channel).
        Returns True then, False (ignored) otherwise."""
        step = self._step
        if step is None or not step.land or not self.landing or self.finished:
            return False
        self._emit([("reached", step.seq), ("finished", step.seq)], t_s)
        return True
