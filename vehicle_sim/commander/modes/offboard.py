"""OFFBOARD: the setpoints a companion computer streams become S_d (``OffboardSource``), or an
attitude (SET_ATTITUDE_TARGET, body rates integrated). NED m, m/s, rad."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from flightplan.angles import wrap_angle
from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.sources import OffboardSource
from vehicle_sim.commander.types import CommandResult, Mode

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander

RATE_TARGET_TILT_MAX_RAD = math.radians(45.0)  # body-rate offboard: roll/pitch target limit


class OffboardMode(FlightMode):
    """Offboard setpoints; refused while none arrive (COM_OF_LOSS_T)."""

    mode = Mode.OFFBOARD

    def __init__(self) -> None:
        self.rate_target: list[float] | None = None   # roll, pitch, yaw rad, t s (body rates)

    def activate(self, c: Commander) -> tuple[CommandResult, str]:
        if not c._offboard_fresh():
            return CommandResult.TEMPORARILY_REJECTED, "Offboard: no setpoints arriving"
        c.mode = Mode.OFFBOARD
        self.on_arm(c)
        c._say("Switched to offboard")
        return CommandResult.ACCEPTED, ""

    def on_arm(self, c: Commander) -> None:
        """Fly the setpoints (also when armed again in OFFBOARD, e.g. after an auto-disarm)."""
        if c.status is not None:
            c.source = OffboardSource(c.status)
            c.source.sp = c.offboard

    def attitude(self, c: Commander) -> tuple[float, float, float, float] | None:
        """The offboard attitude setpoint (roll, pitch, yaw rad, thrust 0..1), body-rate
        setpoints integrated into an attitude target (small-angle: body rates taken as Euler
        rates), roll and pitch kept within 45 deg; None without one."""
        sp = c.offboard
        if sp.attitude is not None:
            self.rate_target = None
            return sp.attitude
        if sp.attitude_rates is not None and c.status is not None:
            t = c.status.t_s
            if self.rate_target is None:
                self.rate_target = [0.0, 0.0, c.status.yaw_rad, t]
            roll, pitch, yaw, t_last = self.rate_target
            dt = max(0.0, t - t_last)
            lim = RATE_TARGET_TILT_MAX_RAD
            roll = max(-lim, min(lim, roll + sp.attitude_rates[0] * dt))
            pitch = max(-lim, min(lim, pitch + sp.attitude_rates[1] * dt))
            yaw = float(wrap_angle(yaw + sp.attitude_rates[2] * dt))
            self.rate_target = [roll, pitch, yaw, t]
            return roll, pitch, yaw, sp.attitude_rates[3]
        return None
