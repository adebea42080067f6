"""Offboard streaming: the ground station runs the same trajectory generator as the vehicle and
streams its desired state S_d (position, velocity, acceleration, yaw, yaw rate; NED metres
relative to home, sent in the vehicle's local frame) as SET_POSITION_TARGET_LOCAL_NED.

The trajectory is paced by the vehicle's clock (the time_boot_ms of its telemetry, extrapolated
with the measured speed factor), so a flight against a simulator running at --speed 10 is the
same flight ten times sooner. The rate is ``rate_hz`` per second of vehicle time (>= 50 Hz).
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np

from flightplan.trajectory import Trajectory

from ..client import M, VehicleLink

TYPE_MASK_ALL = 0            # position, velocity, acceleration, yaw and yaw rate all used
MAX_WALL_RATE_HZ = 1000.0


class OffboardStreamer:
    """Streams ``trajectory`` to the vehicle from a background thread.

    Before ``begin()`` it repeats the trajectory's first state (PX4 needs setpoints flowing
    before it accepts OFFBOARD); after the end it repeats the last state.
    """

    def __init__(self, link: VehicleLink, trajectory: Trajectory, rate_hz: float = 50.0,
                 home_local_ned: tuple[float, float, float] | None = None) -> None:
        if not (math.isfinite(rate_hz) and rate_hz >= 50.0):
            raise ValueError(f"rate_hz: must be >= 50 (got {rate_hz})")
        self.link = link
        self.trajectory = trajectory
        self.rate_hz = rate_hz
        # the trajectory is NED from home; SET_POSITION_TARGET_LOCAL_NED is in the vehicle's
        # local frame, where home sits at HOME_POSITION x/y/z
        self.home_local_ned = np.array(link.state.home_local_ned if home_local_ned is None
                                       else home_local_ned, dtype=float)
        self.t0_vehicle: float | None = None
        self.sent = 0
        self.samples: list[tuple[float, float]] = []      # (vehicle time, trajectory time)
        self._running = False
        self._thread: threading.Thread | None = None

    @property
    def elapsed_s(self) -> float:
        """Trajectory time now (s); 0 before ``begin``."""
        if self.t0_vehicle is None:
            return 0.0
        return max(0.0, self.link.vehicle_now() - self.t0_vehicle)

    @property
    def finished(self) -> bool:
        return self.t0_vehicle is not None and self.elapsed_s >= self.trajectory.duration_s

    def start(self) -> None:
        self._running = True
        self._thread = threading.Thread(target=self._loop, name="gcs-offboard", daemon=True)
        self._thread.start()

    def begin(self) -> None:
        """Start the trajectory clock now (vehicle time)."""
        self.t0_vehicle = self.link.vehicle_now()

    def stop(self) -> None:
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2)

    def send_once(self) -> None:
        t = self.elapsed_s
        sd = self.trajectory.sample(np.array([t]))
        p, v, a = sd.pos_ned[0] + self.home_local_ned, sd.vel_ned[0], sd.acc_ned[0]
        vt = self.link.vehicle_now()
        self.link.send(self.link.mav.set_position_target_local_ned_encode(
            int(vt * 1000) & 0xFFFFFFFF, self.link.target_sysid, 1, M.MAV_FRAME_LOCAL_NED,
            TYPE_MASK_ALL, p[0], p[1], p[2], v[0], v[1], v[2], a[0], a[1], a[2],
            float(sd.yaw_rad[0]), float(sd.yaw_rate_radps[0])))
        self.sent += 1
        if self.t0_vehicle is not None:
            self.samples.append((vt, t))

    def _loop(self) -> None:
        while self._running:
            self.send_once()
            wall_rate = min(MAX_WALL_RATE_HZ, self.rate_hz * max(self.link.state.speed_factor,
                                                                 1e-3))
            time.sleep(1.0 / wall_rate)
