"""The commander's modes as PX4 custom modes (main, sub), from ``flightplan.px4``."""

from __future__ import annotations

from flightplan import px4
from vehicle_sim.commander.types import Mode

#: PX4's AUTO main mode (its sub modes are the navigator's: READY, TAKEOFF, LOITER, ...)
PX4_AUTO_MAIN = px4.PX4_MODES["HOLD"][0]

#: Mode -> PX4 (main, sub) as HEARTBEAT reports it
PX4_MODES: dict[Mode, tuple[int, int]] = {m: px4.PX4_MODES[m.name] for m in Mode}

#: PX4 (main, sub) -> Mode for DO_SET_MODE; AUTO.READY and bare AUTO (sub 0) hold, as PX4
MODE_OF_PX4: dict[tuple[int, int], Mode] = {v: k for k, v in PX4_MODES.items()}
MODE_OF_PX4[px4.PX4_MODES["READY"]] = Mode.HOLD
MODE_OF_PX4[(PX4_AUTO_MAIN, 0)] = Mode.HOLD
