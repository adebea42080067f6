"""PX4 vocabulary both sides share: the custom flight modes carried in HEARTBEAT.custom_mode.

PX4 packs its mode into ``custom_mode``: main mode in bits 16-23, sub mode (the AUTO modes) in
bits 24-31 (PX4 src/modules/commander/px4_custom_mode.h). ``PX4_MODES`` maps the short names
a user types (and PX4's ``DO_SET_MODE`` main/sub pairs) to (main, sub); ``PX4_MODE_NAMES``
gives each pair PX4's full name (``AUTO.MISSION``), as QGroundControl and flight logs show it.
"""

from __future__ import annotations

__all__ = ["PX4_MODES", "PX4_MODE_NAMES", "pack_custom_mode", "unpack_custom_mode",
           "px4_mode_name"]

#: short name -> (main mode, sub mode). ``LOITER`` is an alias of ``HOLD`` (AUTO.LOITER).
PX4_MODES: dict[str, tuple[int, int]] = {
    "MANUAL": (1, 0), "ALTCTL": (2, 0), "POSCTL": (3, 0), "ORBIT": (3, 1),
    "READY": (4, 1), "TAKEOFF": (4, 2), "HOLD": (4, 3), "LOITER": (4, 3), "MISSION": (4, 4),
    "RTL": (4, 5), "LAND": (4, 6), "OFFBOARD": (6, 0), "STABILIZED": (7, 0),
}

#: (main mode, sub mode) -> PX4's full mode name.
PX4_MODE_NAMES: dict[tuple[int, int], str] = {
    (1, 0): "MANUAL", (2, 0): "ALTCTL", (3, 0): "POSCTL", (3, 1): "ORBIT",
    (4, 0): "AUTO", (4, 1): "AUTO.READY", (4, 2): "AUTO.TAKEOFF", (4, 3): "AUTO.LOITER",
    (4, 4): "AUTO.MISSION", (4, 5): "AUTO.RTL", (4, 6): "AUTO.LAND",
    (4, 7): "AUTO.FOLLOW_TARGET", (4, 8): "AUTO.PRECLAND", (5, 0): "ACRO", (6, 0): "OFFBOARD",
    (7, 0): "STABILIZED",
}


def pack_custom_mode(main: int, sub: int = 0) -> int:
    """HEARTBEAT.custom_mode of a PX4 (main, sub) mode."""
    return ((int(main) & 0xFF) << 16) | ((int(sub) & 0xFF) << 24)


def unpack_custom_mode(custom_mode: int) -> tuple[int, int]:
    """(main mode, sub mode) of a PX4 HEARTBEAT.custom_mode."""
    return (int(custom_mode) >> 16) & 0xFF, (int(custom_mode) >> 24) & 0xFF


def px4_mode_name(custom_mode: int) -> str:
    """PX4's full name of a custom mode (``AUTO.MISSION``); ``main/sub`` when unknown."""
    main, sub = unpack_custom_mode(custom_mode)
    return PX4_MODE_NAMES.get((main, sub), PX4_MODE_NAMES.get((main, 0), f"{main}/{sub}"))
