"""POSCTL and ALTCTL, the stick modes: MANUAL_CONTROL sticks become S_d (``ManualSource``,
``vehicle_sim.commander.manual``, PX4's flight tasks). Positions NED m in the local frame."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from vehicle_sim.commander.manual import SD_NEAR_M, SD_NEAR_MPS, ManualSource
from vehicle_sim.commander.modes.base import FlightMode
from vehicle_sim.commander.sources import OffboardSource
from vehicle_sim.commander.types import CommandResult, Mode

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander


class ManualMode(FlightMode):
    """Position (``altitude=False``) or Altitude mode (``altitude=True``). As PX4
    (modeCheck.cpp, UserModeIntention): always selectable disarmed (arming is then refused
    until sticks arrive), armed only with stick input; without sticks (a failsafe fallback)
    Position mode holds position until they come."""

    def __init__(self, mode: Mode, altitude: bool) -> None:
        self.mode = mode
        self.altitude = altitude

    def activate(self, c: Commander) -> tuple[CommandResult, str]:
        """Switch to POSCTL or ALTCTL. As PX4 (modeCheck.cpp, UserModeIntention): always while
        disarmed (arming is then refused until sticks arrive), armed only with stick input."""
        if c.armed and not c.manual_control_ok():
            name = "Position" if self.mode == Mode.POSCTL else "Altitude"
            return CommandResult.TEMPORARILY_REJECTED, f"{name} mode: no manual control input"
        c.mode = self.mode
        if c.armed:
            self.start(c)
        return CommandResult.ACCEPTED, ""

    def on_arm(self, c: Commander) -> None:
        if c.manual_control_ok():
            self.start(c)
        elif self.mode == Mode.POSCTL:
            c._hold_here()

    def start(self, c: Commander) -> None:
        """The stick source of the current mode, from the current S_d where it is close to
        the vehicle (no jump, no swing back), else from the estimate."""
        st = c.status
        if st is None:
            return
        pos, vel, acc = st.pos_ned.copy(), st.vel_ned.copy(), np.zeros(3)
        yaw, rate = st.yaw_rad, 0.0
        src = c.source
        if src is not None and c.armed and not st.on_ground and \
                not isinstance(src, OffboardSource):
            sd = src.sample(np.array([st.t_s]), st)
            drain = getattr(src, "drain_events", None)
            if drain is not None:
                for ev in drain():
                    c._mission_event(ev)
            p, v, a = sd.pos_ned[0], sd.vel_ned[0], sd.acc_ned[0]
            if np.linalg.norm(p - st.pos_ned) < SD_NEAR_M and \
                    np.linalg.norm(v - st.vel_ned) < SD_NEAR_MPS and np.all(np.isfinite(a)) \
                    and math.isfinite(sd.yaw_rad[0]) and math.isfinite(sd.yaw_rate_radps[0]):
                pos, vel, acc = p.copy(), v.copy(), a.copy()
                yaw, rate = float(sd.yaw_rad[0]), float(sd.yaw_rate_radps[0])
        if st.on_ground:
            pos[2], vel[:], acc[:] = 0.0, 0.0, 0.0
        c.source = ManualSource(st, c._manual_settings, self.altitude,
                                   (pos, vel, acc, yaw, rate))
        c.source.sticks = c.manual if c.manual_control_ok() else None
