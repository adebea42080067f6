"""Gimbal protocol v2 messages in: GIMBAL_MANAGER_SET_ATTITUDE (282) and
GIMBAL_MANAGER_SET_PITCHYAW (287) to the simulated gimbal (``vehicle_sim.payload.gimbal``),
whose manager is the autopilot component. The commands (DO_GIMBAL_MANAGER_PITCHYAW,
_CONFIGURE) go through ``command_handler``; discovery (GIMBAL_MANAGER_INFORMATION,
GIMBAL_DEVICE_INFORMATION on REQUEST_MESSAGE) and status through ``streams``. Part of
``MavlinkEndpoint``; no control math."""

from __future__ import annotations

import math

from vehicle_sim.mavlink.fields import all_finite
from vehicle_sim.mavlink.link import Link, Peer
from vehicle_sim.mavlink.streams import GIMBAL_DEVICE_ID


class GimbalInput:
    """The gimbal manager's message handlers (mixin of ``MavlinkEndpoint``)."""

    def _gimbal_for(self, device_id: int):
        """The simulated gimbal if ``device_id`` addresses it (0: all gimbals), else None."""
        g = getattr(self, "gimbal", None)
        return g if g is not None and device_id in (0, GIMBAL_DEVICE_ID) else None

    def _on_gimbal_manager_set_attitude(self, link: Link, msg, peer: Peer) -> None:
        """An attitude quaternion, or (quaternion NaN) angular rates in rad/s; NaN = not
        set, as gimbal protocol v2 defines it."""
        g = self._gimbal_for(msg.gimbal_device_id)
        if g is None:
            return
        q = tuple(float(v) for v in msg.q)
        n = math.sqrt(sum(v * v for v in q)) if all_finite(*q) else 0.0
        rates = [float(v) if all_finite(v) else None
                 for v in (msg.angular_velocity_y, msg.angular_velocity_z)]
        g.set_attitude(int(msg.flags), tuple(v / n for v in q) if n > 1e-6 else None, *rates)

    def _on_gimbal_manager_set_pitchyaw(self, link: Link, msg, peer: Peer) -> None:
        """Pitch and yaw (rad), or (both NaN) pitch and yaw rates (rad/s)."""
        g = self._gimbal_for(msg.gimbal_device_id)
        if g is None:
            return
        pitch, yaw = (float(v) if all_finite(v) else None for v in (msg.pitch, msg.yaw))
        if pitch is None and yaw is None:
            rates = [float(v) if all_finite(v) else None
                     for v in (msg.pitch_rate, msg.yaw_rate)]
            if any(r is not None for r in rates):
                g.set_attitude(int(msg.flags), None, *rates)
            return
        g.set_angles(int(msg.flags), pitch, yaw)
