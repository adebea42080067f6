"""The vehicle state model: one immutable ``VehicleState`` snapshot per system id, replaced
(never changed) by the link's reader for each message of that vehicle, with a sequence number.

Readers (a UI, a flight loop) take ``link.state`` without any lock: the reference is replaced
atomically and a snapshot never changes after it was published.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, replace

from flightplan.px4 import unpack_custom_mode

from .constants import AP_COMP, HEADING_UNKNOWN, MODE_NAMES, M
from .liveness import FRAME_TIME_RESOLUTION_S, counts_as_life

NAN3 = (math.nan, math.nan, math.nan)
MAX_TEXTS = 200


@dataclass(frozen=True)
class VehicleState:
    """What the ground station knows of one vehicle at one instant (an immutable snapshot).

    ``seq`` increases by one with every update of this vehicle's state. Positions: WGS84 degrees,
    AMSL metres; ``local_ned``/``local_vel``/``sd_ned`` in the vehicle's local NED frame (m, m/s).
    """

    sysid: int = 0
    seq: int = 0
    last_heartbeat_wall: float = 0.0     # time.monotonic() of its last HEARTBEAT
    #: time.monotonic() of its last frame of any kind (``liveness``; moved at most every
    #: ``FRAME_TIME_RESOLUTION_S`` by frames that change nothing else)
    last_frame_wall: float = 0.0
    heartbeats: int = 0                  # its autopilot HEARTBEATs received so far
    armed: bool = False
    custom_mode: int = 0
    base_mode: int = 0
    system_status: int = 0
    autopilot: int = M.MAV_AUTOPILOT_INVALID
    vehicle_type: int = 0
    vehicle_time_s: float = 0.0          # from time_boot_ms / time_usec of its messages
    vehicle_time_wall: float = 0.0       # wall clock when vehicle_time_s arrived
    lat_deg: float = math.nan
    lon_deg: float = math.nan
    alt_amsl_m: float = math.nan
    rel_alt_m: float = math.nan
    local_ned: tuple[float, float, float] = NAN3
    local_vel: tuple[float, float, float] = NAN3
    heading_deg: float = math.nan
    sd_ned: tuple[float, float, float] = NAN3
    landed_state: int = 0
    health_ok: bool = False
    prearm_ok: bool = False
    battery_remaining: float = math.nan
    mission_seq: int = -1
    mission_total: int = 0
    mission_state: int = 0
    reached: frozenset[int] = frozenset()
    home: tuple[float, float, float] | None = None
    # home in the vehicle's local NED frame (HOME_POSITION x/y/z, m): the local origin stays
    # where the vehicle started while home moves (re-set at arming, DO_SET_HOME), as in PX4
    home_local_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    texts: tuple[str, ...] = ()          # its last STATUSTEXTs, oldest first
    speed_factor: float = 1.0            # vehicle seconds per wall second (measured)
    clock_known: bool = False            # True once speed_factor was measured

    @property
    def mode(self) -> str:
        """PX4 flight mode name (from custom_mode)."""
        main, sub = unpack_custom_mode(self.custom_mode)
        return MODE_NAMES.get((main, sub), f"{main}/{sub}")


def is_autopilot_heartbeat(msg) -> bool:
    """A HEARTBEAT of an autopilot (not of a GCS, camera, gimbal, ...)."""
    return msg.autopilot != M.MAV_AUTOPILOT_INVALID and msg.type != M.MAV_TYPE_GCS


class StateModel:
    """Builds the snapshots of one system id. ``apply`` is called by the link's reader only;
    ``forget_reached`` may come from any thread (both hold the model's write lock)."""

    def __init__(self, sysid: int) -> None:
        self.sysid = sysid
        self._lock = threading.Lock()
        self.snapshot = VehicleState(sysid=sysid)
        self._clock_ref: tuple[float, float] | None = None

    def _publish(self, changes: dict) -> None:
        s = self.snapshot
        if "reached" in changes:
            changes["reached"] = frozenset(changes["reached"])
        self.snapshot = replace(s, seq=s.seq + 1, **changes)

    def forget_reached(self) -> None:
        """Start the next snapshot with no reached items."""
        with self._lock:
            self._publish({"reached": ()})

    def _clock(self, seconds: float, now: float, ch: dict) -> None:
        s = self.snapshot
        if self._clock_ref is None:
            self._clock_ref = (seconds, now)
        else:
            v0, w0 = self._clock_ref
            if now - w0 > 0.5:
                measured = max(1e-3, (seconds - v0) / (now - w0))
                ch["speed_factor"] = measured if not s.clock_known \
                    else 0.7 * s.speed_factor + 0.3 * measured
                ch["clock_known"] = True
                self._clock_ref = (seconds, now)
        ch["vehicle_time_s"] = seconds
        ch["vehicle_time_wall"] = now

    def _alive(self, t: str, now: float) -> bool:
        """A frame that changes nothing else: ``last_frame_wall`` moved if it is older than
        the resolution; False if nothing was published."""
        if not counts_as_life(t) or \
                now - self.snapshot.last_frame_wall < FRAME_TIME_RESOLUTION_S:
            return False
        with self._lock:
            self._publish({"last_frame_wall": now})
        return True

    def apply(self, msg, t: str, now: float | None = None) -> bool:
        """Fold one message of this vehicle into a new snapshot; False if it changed nothing."""
        now = time.monotonic() if now is None else now
        ch: dict = {}
        if t == "HEARTBEAT":
            if msg.get_srcComponent() != AP_COMP and msg.autopilot == M.MAV_AUTOPILOT_INVALID:
                return self._alive(t, now)
            ch.update(last_heartbeat_wall=now, heartbeats=self.snapshot.heartbeats + 1,
                      armed=bool(msg.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED),
                      custom_mode=msg.custom_mode, base_mode=msg.base_mode,
                      system_status=msg.system_status, autopilot=msg.autopilot,
                      vehicle_type=msg.type)
        elif t == "GLOBAL_POSITION_INT":
            self._clock(msg.time_boot_ms / 1000.0, now, ch)
            ch.update(lat_deg=msg.lat / 1e7, lon_deg=msg.lon / 1e7, alt_amsl_m=msg.alt / 1000.0,
                      rel_alt_m=msg.relative_alt / 1000.0,
                      heading_deg=msg.hdg / 100.0 if msg.hdg != HEADING_UNKNOWN else math.nan)
        elif t == "LOCAL_POSITION_NED":
            self._clock(msg.time_boot_ms / 1000.0, now, ch)
            ch.update(local_ned=(msg.x, msg.y, msg.z), local_vel=(msg.vx, msg.vy, msg.vz))
        elif t == "ATTITUDE":
            self._clock(msg.time_boot_ms / 1000.0, now, ch)
        elif t == "POSITION_TARGET_LOCAL_NED":
            ch["sd_ned"] = (msg.x, msg.y, msg.z)
        elif t == "EXTENDED_SYS_STATE":
            ch["landed_state"] = msg.landed_state
        elif t == "SYS_STATUS":
            need = (M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
                    | M.MAV_SYS_STATUS_SENSOR_GPS)
            ch.update(health_ok=(msg.onboard_control_sensors_health & need) == need,
                      prearm_ok=bool(msg.onboard_control_sensors_health
                                     & M.MAV_SYS_STATUS_PREARM_CHECK),
                      battery_remaining=msg.battery_remaining / 100.0)
        elif t == "MISSION_CURRENT":
            ch.update(mission_seq=msg.seq, mission_total=msg.total,
                      mission_state=getattr(msg, "mission_state", 0))
        elif t == "MISSION_ITEM_REACHED":
            if msg.seq in self.snapshot.reached:
                return self._alive(t, now)
            ch["reached"] = self.snapshot.reached | {msg.seq}
        elif t == "HOME_POSITION":
            ch["home"] = (msg.latitude / 1e7, msg.longitude / 1e7, msg.altitude / 1000.0)
            if all(math.isfinite(v) for v in (msg.x, msg.y, msg.z)):
                ch["home_local_ned"] = (float(msg.x), float(msg.y), float(msg.z))
        elif t == "STATUSTEXT":
            ch["texts"] = self.snapshot.texts[-(MAX_TEXTS - 1):] + (msg.text,)
        if not ch:
            return self._alive(t, now)
        if counts_as_life(t):
            ch["last_frame_wall"] = now
        with self._lock:
            if "reached" in ch:                    # re-read under the lock (forget_reached)
                ch["reached"] = self.snapshot.reached | {msg.seq}
            self._publish(ch)
        return True
