"""A scripted vehicle behind the part of ``VehicleLink`` the flight workflow uses (state
snapshots, waits, params, transfers, commands, the setpoint stream), and a TUI session on it:
the TUI's keys can then be checked against what reached the "vehicle" without a simulator.
Its clock runs ``speed`` vehicle seconds per wall second, as vehicle-sim's --speed."""

from __future__ import annotations

import threading
import time
from dataclasses import replace

from pymavlink.dialects.v20 import common as mavlink

from flightplan.px4 import PX4_MODES, pack_custom_mode
from gcs.link import CancelToken, LinkError, ParamError, VehicleState
from gcs.tui.session import Session

HOME = (47.397742, 8.545594, 488.0)
POLL_S = 0.002


class FakeVehicle:
    """``state`` is replaced (never changed) by ``set``; every command is recorded in
    ``calls``; ``arm_ack_delay_s``: the arm command's ACK comes that long (wall) after the
    vehicle armed, as through a lossy link."""

    def __init__(self, speed: float = 10.0, mode: str = "HOLD", **state) -> None:
        self.speed = speed
        self._t0 = time.monotonic()
        self.lock = threading.Lock()
        self.calls: list[tuple] = []
        self.uploads: dict[int, list] = {}
        self.params: dict[str, float] = {}
        self.meta = None
        self.arm_ack_delay_s = 0.0
        self.armed_at_s: float | None = None
        self.setpoints = 0
        self.target_sysid = 1
        self.mav = mavlink.MAVLink(None, 255, 190)
        base = dict(sysid=1, seq=1, last_heartbeat_wall=time.monotonic(),
                    last_frame_wall=time.monotonic(), heartbeats=1,
                    custom_mode=pack_custom_mode(*PX4_MODES[mode]), autopilot=12,
                    vehicle_type=2, home=HOME, home_local_ned=(0.0, 0.0, 0.0),
                    local_ned=(0.0, 0.0, 0.0), local_vel=(0.0, 0.0, 0.0), rel_alt_m=0.0,
                    landed_state=1, health_ok=True, prearm_ok=True, speed_factor=speed,
                    clock_known=True)
        base.update(state)
        self._state = VehicleState(**base)

    # ------------------------------------------------------------------ state
    @property
    def state(self) -> VehicleState:
        return self._state

    def set(self, **fields) -> None:
        """A new snapshot with ``fields`` changed (and the clocks moved on)."""
        with self.lock:
            now = time.monotonic()
            self._state = replace(self._state, seq=self._state.seq + 1,
                                  last_heartbeat_wall=now, last_frame_wall=now,
                                  vehicle_time_s=self.vehicle_now(), vehicle_time_wall=now,
                                  **fields)

    def vehicle_now(self) -> float:
        return (time.monotonic() - self._t0) * self.speed

    def vehicles(self) -> dict[int, VehicleState]:
        return {self._state.sysid: self._state}

    @property
    def clock_known(self) -> bool:
        return True

    def cancel_token(self, cancel: CancelToken | None = None) -> CancelToken:
        return CancelToken(cancel)

    def wait_until(self, pred, wall_s: float | None = None, vehicle_s: float | None = None,
                   what: str = "condition", cancel: CancelToken | None = None) -> None:
        w0, v0 = time.monotonic(), self.vehicle_now()
        while not pred(self.state):
            if cancel is not None:
                cancel.check(f"waiting for {what}")
            if wall_s is not None and time.monotonic() - w0 > wall_s:
                raise LinkError(f"timed out after {wall_s:.0f} s waiting for {what}")
            if vehicle_s is not None and self.vehicle_now() - v0 > vehicle_s:
                raise LinkError(f"timed out after {vehicle_s:.0f} s (vehicle time) "
                                f"waiting for {what}")
            time.sleep(POLL_S)

    def wait_home(self, timeout_s: float = 5.0, cancel: CancelToken | None = None):
        self.wait_until(lambda s: s.home is not None, wall_s=timeout_s, what="HOME_POSITION")
        return self.state.home

    # ------------------------------------------------------------------ params, transfers
    def param_get(self, name: str):
        if name not in self.params:
            raise ParamError(f"no param {name}")
        return self.params[name], 9

    def param_set(self, name: str, value: float, param_type: int | None = None) -> float:
        self.calls.append(("param", name, float(value)))
        self.params[name] = float(value)
        return float(value)

    def param_metadata(self):
        return self.meta

    def upload(self, items, mission_type: int = 0, progress=None, cancel=None) -> None:
        self.calls.append(("upload", mission_type, len(items)))
        self.uploads[mission_type] = list(items)

    def download(self, mission_type: int = 0, progress=None, cancel=None) -> list:
        return list(self.uploads.get(mission_type, []))

    # ------------------------------------------------------------------ commands
    def clear_reached(self) -> None:
        pass

    def set_current(self, seq: int) -> None:
        self.calls.append(("current", seq))

    def set_mode(self, name: str) -> None:
        self.calls.append(("mode", name))
        self.set(custom_mode=pack_custom_mode(*PX4_MODES[name]))

    def hold(self) -> None:
        self.set_mode("HOLD")

    def arm(self, force: bool = False) -> None:
        self.calls.append(("arm",))
        self.armed_at_s = self.vehicle_now()
        self.set(armed=True)
        time.sleep(self.arm_ack_delay_s)            # the ACK, late

    def land(self) -> None:
        self.set_mode("LAND")

    def rtl(self) -> None:
        self.set_mode("RTL")

    def send(self, msg) -> None:
        if msg.get_type() == "SET_POSITION_TARGET_LOCAL_NED":
            self.setpoints += 1

    def close(self) -> None:
        pass


class FakeSession(Session):
    """The TUI's session on a ``FakeVehicle``."""

    url = "fake"

    def __init__(self, vehicle: FakeVehicle) -> None:
        super().__init__()
        self.vehicle = vehicle

    @property
    def link(self) -> FakeVehicle:
        return self.vehicle

    @property
    def state(self) -> VehicleState:
        return self.vehicle.state

    def vehicles(self) -> dict[int, VehicleState]:
        return self.vehicle.vehicles()
