"""MANUAL_CONTROL (69) in: joystick sticks (MAVSDK's ``manual_control``, QGroundControl's
virtual joystick or a gamepad) scaled as PX4's receiver scales them
(src/modules/mavlink/mavlink_receiver.cpp ``handle_message_manual_control``) into the
commander's ``ManualInput``. Part of ``MavlinkEndpoint``; no control math.

* Addressed to this vehicle: ``target`` 0 or our system id, else ignored.
* x -> pitch, y -> roll, r -> yaw, each /1000; z (0..1000, "for backwards compatibility" the
  throttle stick's travel with 500 at the centre) -> throttle z/500 - 1. An axis outside its
  range (INT16_MAX = "invalid axis" in the spec) stays at 0, centred, as PX4 leaves it.
* ``buttons`` are kept; the extension axes (s, t, aux1-6) are not used.
* The link it came by names the source: PX4 keeps to the first MAVLink channel with sticks.
"""

from __future__ import annotations

import time

from vehicle_sim.commander.types import ManualInput
from vehicle_sim.mavlink.link import Link, Peer

__all__ = ["AXIS_FULL", "ManualControlHandling", "decode_sticks"]

AXIS_FULL = 1000              # MANUAL_CONTROL x, y, r: -1000..1000; z: 0..1000


def _axis(v: int, lo: int, hi: int) -> float | None:
    """The raw axis value if within [lo, hi], else None (PX4 math::isInRange)."""
    return float(v) if lo <= v <= hi else None


def decode_sticks(x: int, y: int, z: int, r: int) -> tuple[float, float, float, float]:
    """(roll, pitch, yaw, throttle), each -1..1, of MANUAL_CONTROL's x, y, z, r."""
    pitch = _axis(x, -AXIS_FULL, AXIS_FULL)
    roll = _axis(y, -AXIS_FULL, AXIS_FULL)
    thr = _axis(z, 0, AXIS_FULL)
    yaw = _axis(r, -AXIS_FULL, AXIS_FULL)
    return (0.0 if roll is None else roll / AXIS_FULL,
            0.0 if pitch is None else pitch / AXIS_FULL,
            0.0 if yaw is None else yaw / AXIS_FULL,
            0.0 if thr is None else thr / (AXIS_FULL / 2) - 1.0)


class ManualControlHandling:
    """The MANUAL_CONTROL handler (mixin of ``MavlinkEndpoint``)."""

    def _on_manual_control(self, link: Link, msg, peer: Peer) -> None:
        if msg.target not in (0, self.sysid):
            return
        roll, pitch, yaw, throttle = decode_sticks(msg.x, msg.y, msg.z, msg.r)
        self.manual_control_count += 1
        self.commander.manual_control_input(ManualInput(
            roll=roll, pitch=pitch, yaw=yaw, throttle=throttle, buttons=int(msg.buttons),
            source=link.name, t_s=self.telemetry().time_s, wall_s=time.monotonic()))
