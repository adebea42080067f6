"""Offboard streaming: the ground station runs the same trajectory generator as the vehicle and
streams its desired state S_d (position, velocity, acceleration, yaw, yaw rate; NED metres
relative to home, sent in the vehicle's local frame) as SET_POSITION_TARGET_LOCAL_NED.

The trajectory is paced by the vehicle's clock (the time_boot_ms of its telemetry, extrapolated
with the measured speed factor), so a flight against a simulator running at --speed 10 is the
same flight ten times sooner. The rate is ``rate_hz`` per second of vehicle time (>= 50 Hz).

Starting it (both faces): ``open_stream`` (the vehicle armable, setpoints flowing), then
``engage`` (OFFBOARD, arm, the trajectory clock from the first snapshot that shows the vehicle
armed); ``start_offboard`` is the two; ``stop_offboard`` puts the vehicle in a safe mode while
the setpoints still flow, then ends the stream.
"""

from __future__ import annotations

import math
import threading

import numpy as np

from flightplan.trajectory import Trajectory

from ..link.cancel import CancelToken
from ..link.constants import AP_COMP, M
from ..link.vehicle import VehicleLink
from .cancel import cancel_flight
from .ready import READY_TIMEOUT_S, wait_ready

#: POSITION_TARGET_TYPEMASK with no field ignored: position, velocity, acceleration, yaw and
#: yaw rate all used
TYPE_MASK_ALL = 0
MAX_WALL_RATE_HZ = 1000.0
#: the least rate PX4 accepts for an offboard setpoint stream (Hz)
MIN_RATE_HZ = 50.0


class OffboardStreamer:
    """Streams ``trajectory`` to the vehicle from a background thread.

    Before ``begin()`` it repeats the trajectory's first state (PX4 needs setpoints flowing
    before it accepts OFFBOARD); after the end it repeats the last state.  The stream stops on
    ``stop()``, when ``cancel`` is cancelled or on the link's ``cancel_all()`` (or close).
    """

    def __init__(self, link: VehicleLink, trajectory: Trajectory, rate_hz: float = MIN_RATE_HZ,
                 home_local_ned: tuple[float, float, float] | None = None,
                 cancel: CancelToken | None = None) -> None:
        if not (math.isfinite(rate_hz) and rate_hz >= MIN_RATE_HZ):
            raise ValueError(f"rate_hz: must be >= {MIN_RATE_HZ:g} (got {rate_hz})")
        self.link = link
        self.trajectory = trajectory
        self.rate_hz = rate_hz
        # the trajectory is NED from home; SET_POSITION_TARGET_LOCAL_NED is in the vehicle's
        # local frame, where home sits at HOME_POSITION x/y/z
        self.home_local_ned = np.array(link.state.home_local_ned if home_local_ned is None
                                       else home_local_ned, dtype=float)
        self.t0_vehicle: float | None = None
        self._begin_when_armed = False
        self.sent = 0
        self.samples: list[tuple[float, float]] = []      # (vehicle time, trajectory time)
        self._token = link.cancel_token(cancel)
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
        """True once the trajectory clock has run past the trajectory's end."""
        return self.t0_vehicle is not None and self.elapsed_s >= self.trajectory.duration_s

    @property
    def streaming(self) -> bool:
        """True while the background thread sends setpoints."""
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> None:
        """Start sending setpoints from a background thread."""
        self._running = True
        self._thread = threading.Thread(target=self._loop, name="gcs-offboard", daemon=True)
        self._thread.start()

    def begin(self) -> None:
        """Start the trajectory clock now (vehicle time)."""
        self.t0_vehicle = self.link.vehicle_now()

    def begin_when_armed(self) -> None:
        """Start the trajectory clock at the first snapshot that shows the vehicle armed (seen
        by the stream's thread), whether or not the arm command's ACK has come: on a lossy
        link the ACK may take many resends, and a vehicle armed on the ground without a
        takeoff disarms again after COM_DISARM_PRFLT (PX4: 10 s; a second of wall time at
        --speed 10)."""
        self._begin_when_armed = True

    def stop(self) -> None:
        """Stop the stream and wait for its thread."""
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=2)

    def send_once(self) -> None:
        """Send the desired state at the trajectory time now (local NED, see the module)."""
        t = self.elapsed_s
        sd = self.trajectory.sample(np.array([t]))
        p, v, a = sd.pos_ned[0] + self.home_local_ned, sd.vel_ned[0], sd.acc_ned[0]
        vt = self.link.vehicle_now()
        self.link.send(self.link.mav.set_position_target_local_ned_encode(
            int(vt * 1000) & 0xFFFFFFFF, self.link.target_sysid, AP_COMP, M.MAV_FRAME_LOCAL_NED,
            TYPE_MASK_ALL, p[0], p[1], p[2], v[0], v[1], v[2], a[0], a[1], a[2],
            float(sd.yaw_rad[0]), float(sd.yaw_rate_radps[0])))
        self.sent += 1
        if self.t0_vehicle is not None:
            self.samples.append((vt, t))

    def _loop(self) -> None:
        while self._running and not self._token.cancelled:
            if self._begin_when_armed and self.t0_vehicle is None and self.link.state.armed:
                self.begin()
            self.send_once()
            wall_rate = min(MAX_WALL_RATE_HZ, self.rate_hz * max(self.link.state.speed_factor,
                                                                 1e-3))
            if self._token.wait(1.0 / wall_rate):
                break


#: how long (wall s) the stream's first setpoints, and the arming after OFFBOARD, may take
STREAM_START_WALL_S = 5.0
ARM_WALL_S = 10.0


def open_stream(link: VehicleLink, trajectory: Trajectory, rate_hz: float = MIN_RATE_HZ,
                home_local_ned: tuple[float, float, float] | None = None,
                takeover: bool = False, ready_timeout_s: float = READY_TIMEOUT_S,
                cancel: CancelToken | None = None,
                stream_stops_on_cancel: bool = True) -> OffboardStreamer:
    """Once the vehicle is armable (``wait_ready``; ``takeover``: it may be armed already) and
    its clock rate known, a started ``OffboardStreamer`` of ``trajectory`` (its first state
    repeated until ``engage``). ``cancel`` ends the waits, and the stream itself unless
    ``stream_stops_on_cancel`` is False (then ``stop()`` or the link's ``cancel_all()`` ends
    it)."""
    if not (takeover and link.state.armed):
        wait_ready(link, ready_timeout_s, cancel)
    link.wait_until(lambda s: s.clock_known, wall_s=5.0, what="the vehicle's clock rate",
                    cancel=cancel)
    streamer = OffboardStreamer(link, trajectory, rate_hz, home_local_ned,
                                cancel=cancel if stream_stops_on_cancel else None)
    streamer.start()
    return streamer


def engage(link: VehicleLink, streamer: OffboardStreamer,
           cancel: CancelToken | None = None) -> float:
    """With the setpoints flowing: OFFBOARD, arm unless armed; the trajectory clock starts at
    the first snapshot that shows the vehicle armed (the HEARTBEAT's flag, not the arm's ACK:
    through a lossy link the ACK may take many resends, and a vehicle armed on the ground
    without a takeoff disarms again after COM_DISARM_PRFLT). Returns that vehicle time (s)."""
    link.wait_until(lambda s: streamer.sent >= 5, wall_s=STREAM_START_WALL_S,
                    what="the setpoint stream", cancel=cancel)
    link.set_mode("OFFBOARD")
    streamer.begin_when_armed()          # not after the ACK: it may come late
    if not link.state.armed:
        link.arm()
    link.wait_until(lambda s: streamer.t0_vehicle is not None, wall_s=ARM_WALL_S,
                    what="the vehicle to arm", cancel=cancel)
    return float(streamer.t0_vehicle)


def stop_offboard(link: VehicleLink, streamer: OffboardStreamer, then: str = "hold") -> str:
    """Put an armed vehicle in ``then`` (``cancel_flight``: HOLD by default) while the
    setpoints still flow (no offboard loss), then end the stream; returns what was done."""
    try:
        return cancel_flight(link, then)
    finally:
        streamer.stop()


def start_offboard(link: VehicleLink, trajectory: Trajectory, rate_hz: float = MIN_RATE_HZ,
                   home_local_ned: tuple[float, float, float] | None = None,
                   takeover: bool = False, ready_timeout_s: float = READY_TIMEOUT_S,
                   cancel: CancelToken | None = None) -> OffboardStreamer:
    """``open_stream`` and ``engage``: the streaming streamer, its ``t0_vehicle`` set. On any
    failure (or ``cancel``) an armed vehicle is put in HOLD while the setpoints still flow
    (``stop_offboard``), and the error raised."""
    streamer = open_stream(link, trajectory, rate_hz, home_local_ned, takeover,
                           ready_timeout_s, cancel, stream_stops_on_cancel=False)
    try:
        engage(link, streamer, cancel)
    except BaseException:
        stop_offboard(link, streamer)
        raise
    return streamer
