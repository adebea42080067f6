"""The simulated camera: a pure state machine fed by time and the vehicle's pose.

It sends no MAVLink (its command numbers come from pymavlink's definitions): ``command``
takes a camera command's number and its seven params (as a mission item or a COMMAND_LONG
carries them), ``update`` takes the vehicle's estimated
position (NED m relative to home) and attitude quaternion (w, x, y, z; NED -> body FRD) at
the end of each simulation block and returns the shots taken since the previous call.  The
vehicle process converts each ``Shot`` to CAMERA_TRIGGER and CAMERA_IMAGE_CAPTURED.

Triggering, as PX4's camera_trigger driver does it:

* distance (DO_SET_CAM_TRIGG_DIST p1 m > 0, OBLIQUE_SURVEY p1): a shot whenever the
  horizontal distance from the previous shot reaches p1; p3 = 1 also shoots at once.  The
  crossing point is found between two pose samples (linear interpolation), so the shots lie
  p1 apart along a straight leg whatever the block length.  p1 = 0 stops it.
* time (IMAGE_START_CAPTURE p2 s > 0 with p3 images, 0 = until IMAGE_STOP_CAPTURE;
  DO_SET_CAM_TRIGG_INTERVAL p1 ms): the first shot at once, then every interval.
* single shots: IMAGE_START_CAPTURE with p3 = 1, DO_DIGICAM_CONTROL p5 = 1.
* DO_TRIGGER_CONTROL: p1 1 / 0 enables / disables automatic (distance, time) triggering,
  p2 = 1 restarts the image index at 0, p3 1 / 0 pauses / resumes it (-1: unchanged).
* VIDEO_START_CAPTURE / VIDEO_STOP_CAPTURE only switch ``recording``.

Values that make no sense (NaN, negative distances or intervals) leave the state unchanged.
Image indices count from 0 without gaps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from vehicle_sim.payload.command import command_params

MAV_CMD_DO_DIGICAM_CONTROL = mavlink.MAV_CMD_DO_DIGICAM_CONTROL
MAV_CMD_DO_SET_CAM_TRIGG_DIST = mavlink.MAV_CMD_DO_SET_CAM_TRIGG_DIST
MAV_CMD_DO_SET_CAM_TRIGG_INTERVAL = mavlink.MAV_CMD_DO_SET_CAM_TRIGG_INTERVAL
MAV_CMD_OBLIQUE_SURVEY = mavlink.MAV_CMD_OBLIQUE_SURVEY
MAV_CMD_IMAGE_START_CAPTURE = mavlink.MAV_CMD_IMAGE_START_CAPTURE
MAV_CMD_IMAGE_STOP_CAPTURE = mavlink.MAV_CMD_IMAGE_STOP_CAPTURE
MAV_CMD_DO_TRIGGER_CONTROL = mavlink.MAV_CMD_DO_TRIGGER_CONTROL
MAV_CMD_VIDEO_START_CAPTURE = mavlink.MAV_CMD_VIDEO_START_CAPTURE
MAV_CMD_VIDEO_STOP_CAPTURE = mavlink.MAV_CMD_VIDEO_STOP_CAPTURE

CAMERA_COMMANDS = frozenset({
    MAV_CMD_DO_DIGICAM_CONTROL, MAV_CMD_DO_SET_CAM_TRIGG_DIST, MAV_CMD_DO_SET_CAM_TRIGG_INTERVAL,
    MAV_CMD_OBLIQUE_SURVEY, MAV_CMD_IMAGE_START_CAPTURE, MAV_CMD_IMAGE_STOP_CAPTURE,
    MAV_CMD_DO_TRIGGER_CONTROL, MAV_CMD_VIDEO_START_CAPTURE, MAV_CMD_VIDEO_STOP_CAPTURE,
})
#: at most this many automatic shots per ``update`` (a runaway interval cannot flood a link)
MAX_SHOTS_PER_UPDATE = 100


@dataclass(frozen=True)
class Shot:
    """One image: ``index`` (0, 1, ...), simulated time ``t_s`` (s), the vehicle's estimated
    position ``pos_ned`` (NED m relative to home) and attitude ``q`` (w, x, y, z) then."""

    index: int
    t_s: float
    pos_ned: np.ndarray
    q: tuple[float, float, float, float]


class Camera:
    """Camera state: what triggers are armed, the image counter, the last pose sample."""

    def __init__(self) -> None:
        self.image_index = 0
        self.enabled = True             # DO_TRIGGER_CONTROL p1
        self.paused = False             # DO_TRIGGER_CONTROL p3
        self.recording = False
        self.distance_m = 0.0           # > 0: distance triggering
        self.interval_s = 0.0           # > 0: time triggering
        self.remaining: int | None = None   # time triggering: images still to take (None: all)
        self._next_t: float | None = None
        self._last_shot_ne: np.ndarray | None = None
        self._singles = 0
        self._shoot_now = False
        self._prev: tuple[float, np.ndarray, tuple] | None = None

    # ------------------------------------------------------------------ commands
    def command(self, cmd: int, params: tuple[float, ...], t_s: float) -> bool:
        """Apply a camera command (``params`` = param1..param7) at time ``t_s`` (s).
        Returns False if ``cmd`` is not a camera command."""
        p = command_params(params)
        if cmd == MAV_CMD_DO_SET_CAM_TRIGG_DIST or cmd == MAV_CMD_OBLIQUE_SURVEY:
            d = p[0]
            if d is not None and d >= 0.0:
                self.distance_m = d
                self._last_shot_ne = None           # measured from the next pose sample
                if d > 0.0 and cmd == MAV_CMD_DO_SET_CAM_TRIGG_DIST and p[2] == 1.0:
                    self._shoot_now = True
        elif cmd == MAV_CMD_IMAGE_START_CAPTURE:
            interval, count = p[1], p[2]
            if count is not None and count >= 1.0 and int(count) == 1:
                self._singles += 1
            elif interval is not None and interval > 0.0 and (count is None or count >= 0.0):
                self.interval_s = interval
                self.remaining = int(count) if count else None
                self._next_t = float(t_s)
        elif cmd == MAV_CMD_IMAGE_STOP_CAPTURE:
            self.interval_s, self.remaining, self._next_t = 0.0, None, None
        elif cmd == MAV_CMD_DO_SET_CAM_TRIGG_INTERVAL:
            ms = p[0]
            if ms is not None and ms > 0.0:
                self.interval_s, self.remaining, self._next_t = ms / 1000.0, None, float(t_s)
            elif ms == 0.0:
                self.interval_s, self.remaining, self._next_t = 0.0, None, None
        elif cmd == MAV_CMD_DO_DIGICAM_CONTROL:
            if p[4] == 1.0:
                self._singles += 1
        elif cmd == MAV_CMD_DO_TRIGGER_CONTROL:
            if p[0] in (0.0, 1.0):
                self.enabled = p[0] == 1.0
            if p[1] == 1.0:
                self.image_index = 0
            if p[2] in (0.0, 1.0):
                self.paused = p[2] == 1.0
        elif cmd == MAV_CMD_VIDEO_START_CAPTURE:
            self.recording = True
        elif cmd == MAV_CMD_VIDEO_STOP_CAPTURE:
            self.recording = False
        else:
            return False
        return True

    # ------------------------------------------------------------------ time and pose
    def update(self, t_s: float, pos_ned: np.ndarray, q: tuple[float, float, float, float]
               ) -> list[Shot]:
        """Advance to time ``t_s`` (s) with the vehicle at ``pos_ned`` (NED m), attitude ``q``;
        return the shots since the previous call, in time order."""
        t = float(t_s)
        pos = np.asarray(pos_ned, dtype=float).reshape(3).copy()
        qt = tuple(float(v) for v in q)
        prev = self._prev if self._prev is not None else (t, pos, qt)
        self._prev = (t, pos, qt)
        shots: list[tuple[float, np.ndarray]] = []
        for _ in range(self._singles):
            shots.append((t, pos))
        self._singles = 0
        auto = self.enabled and not self.paused
        if auto and self.distance_m > 0.0:
            shots += self._distance_shots(prev[1], pos, prev[0], t)
        elif self.distance_m > 0.0:
            self._last_shot_ne = pos[:2].copy()     # disabled: restart from where it resumes
        if auto and self.interval_s > 0.0 and self._next_t is not None:
            shots += self._interval_shots(prev[1], pos, prev[0], t)
        shots.sort(key=lambda s: s[0])
        out = []
        for ts, ps in shots:
            out.append(Shot(self.image_index, ts, ps, qt))
            self.image_index += 1
        return out

    def _distance_shots(self, a: np.ndarray, b: np.ndarray, ta: float, tb: float
                        ) -> list[tuple[float, np.ndarray]]:
        out: list[tuple[float, np.ndarray]] = []
        if self._last_shot_ne is None:
            self._last_shot_ne = a[:2].copy()
            if self._shoot_now:
                out.append((ta, a.copy()))
        self._shoot_now = False
        d = self.distance_m
        s0 = 0.0                              # fraction of the segment a -> b already used
        for _ in range(MAX_SHOTS_PER_UPDATE):
            # first s in (s0, 1] with |a + s (b - a) - last|_xy = d
            u = a[:2] + s0 * (b[:2] - a[:2]) - self._last_shot_ne
            v = (1.0 - s0) * (b[:2] - a[:2])
            vv = float(v @ v)
            if vv < 1e-12:
                break
            uv, uu = float(u @ v), float(u @ u)
            if uu >= d * d:                       # already d or farther away: shoot here
                p = a + s0 * (b - a)
                out.append((ta + s0 * (tb - ta), p))
                self._last_shot_ne = p[:2].copy()
                continue
            disc = uv * uv - vv * (uu - d * d)
            if disc < 0.0:
                break
            r = (-uv + math.sqrt(disc)) / vv      # the exit of the circle of radius d
            if r <= 1e-12 or r > 1.0:
                break
            s0 = s0 + r * (1.0 - s0)
            p = a + s0 * (b - a)
            out.append((ta + s0 * (tb - ta), p))
            self._last_shot_ne = p[:2].copy()
        return out

    def _interval_shots(self, a: np.ndarray, b: np.ndarray, ta: float, tb: float
                        ) -> list[tuple[float, np.ndarray]]:
        out: list[tuple[float, np.ndarray]] = []
        assert self._next_t is not None
        for _ in range(MAX_SHOTS_PER_UPDATE):
            ts = self._next_t
            if ts > tb + 1e-9 or (self.remaining is not None and self.remaining <= 0):
                break
            s = 1.0 if tb - ta <= 1e-12 else min(max((ts - ta) / (tb - ta), 0.0), 1.0)
            out.append((max(ts, ta), a + s * (b - a)))
            self._next_t = ts + self.interval_s
            if self.remaining is not None:
                self.remaining -= 1
        if self.remaining is not None and self.remaining <= 0:
            self.interval_s, self.remaining, self._next_t = 0.0, None, None
        return out
