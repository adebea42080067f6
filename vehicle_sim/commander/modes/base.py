"""The shape of a flight mode: PX4's NavigatorMode (on_activation, on_active, on_inactive),
one subclass per mode in ``vehicle_sim.commander.modes``. A mode builds the S_d source of its
mode on the commander it is given (``Commander.source``); it reads the commander's state and
helpers (status, settings, the brake lead-in) as PX4's modes read their navigator's."""

from __future__ import annotations

from typing import TYPE_CHECKING

from vehicle_sim.commander.types import CommandResult, Mode, VehicleStatus

if TYPE_CHECKING:
    from vehicle_sim.commander.commander import Commander


class FlightMode:
    """One mode. ``needs_position``: refused while the horizontal position estimate is lost
    in flight (PX4's modeCanRun); ``resumable``: a failsafe that clears may go back to it."""

    mode: Mode
    needs_position: bool = True
    resumable: bool = True

    def activate(self, c: Commander) -> tuple[CommandResult, str]:
        """A switch to this mode from another one (``Commander.set_mode``): checks, then the
        mode and, armed, its S_d source."""
        c.mode = self.mode
        if c.armed:
            c._hold_here()
        return CommandResult.ACCEPTED, ""

    def on_arm(self, c: Commander) -> None:
        """Armed in this mode: what it flies from the start."""

    def on_active(self, c: Commander, status: VehicleStatus) -> None:
        """Each block while the mode is active and the vehicle armed: completions, the
        landed state."""

    def on_disarm(self, c: Commander) -> Mode:
        """The mode the vehicle is in after a disarm in this one."""
        return self.mode
