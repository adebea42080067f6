"""PX4 vocabulary both sides share: the custom flight modes carried in HEARTBEAT.custom_mode.

PX4 packs its mode into ``custom_mode``: main mode in bits 16-23, sub mode (the AUTO modes) in
bits 24-31 (PX4 src/modules/commander/px4_custom_mode.h). ``PX4_MODES`` maps the short names
a user types (and PX4's ``DO_SET_MODE`` main/sub pairs) to (main, sub); ``PX4_MODE_NAMES``
gives each pair PX4's full name (``AUTO.MISSION``), as QGroundControl and flight logs show it.
"""

from __future__ import annotations

__all__ = ["PX4_MODES", "PX4_MODE_NAMES", "pack_custom_mode", "unpack_custom_mode",
           "px4_mode_name"]

# main modes (PX4_CUSTOM_MAIN_MODE_*, px4_custom_mode.h)
MAIN_MANUAL = 1
MAIN_ALTCTL = 2
MAIN_POSCTL = 3
MAIN_AUTO = 4
MAIN_ACRO = 5
MAIN_OFFBOARD = 6
MAIN_STABILIZED = 7
# sub modes of POSCTL and AUTO (PX4_CUSTOM_SUB_MODE_*)
SUB_NONE = 0
SUB_POSCTL_ORBIT = 1
SUB_AUTO_READY = 1
SUB_AUTO_TAKEOFF = 2
SUB_AUTO_LOITER = 3
SUB_AUTO_MISSION = 4
SUB_AUTO_RTL = 5
SUB_AUTO_LAND = 6
SUB_AUTO_FOLLOW_TARGET = 7
SUB_AUTO_PRECLAND = 8

_MAIN_SHIFT = 16  # bits 16-23 of custom_mode
_SUB_SHIFT = 24   # bits 24-31
_BYTE = 0xFF

#: (main mode, sub mode) -> PX4's full mode name.
PX4_MODE_NAMES: dict[tuple[int, int], str] = {
    (MAIN_MANUAL, SUB_NONE): "MANUAL",
    (MAIN_ALTCTL, SUB_NONE): "ALTCTL",
    (MAIN_POSCTL, SUB_NONE): "POSCTL",
    (MAIN_POSCTL, SUB_POSCTL_ORBIT): "ORBIT",
    (MAIN_AUTO, SUB_NONE): "AUTO",
    (MAIN_AUTO, SUB_AUTO_READY): "AUTO.READY",
    (MAIN_AUTO, SUB_AUTO_TAKEOFF): "AUTO.TAKEOFF",
    (MAIN_AUTO, SUB_AUTO_LOITER): "AUTO.LOITER",
    (MAIN_AUTO, SUB_AUTO_MISSION): "AUTO.MISSION",
    (MAIN_AUTO, SUB_AUTO_RTL): "AUTO.RTL",
    (MAIN_AUTO, SUB_AUTO_LAND): "AUTO.LAND",
    (MAIN_AUTO, SUB_AUTO_FOLLOW_TARGET): "AUTO.FOLLOW_TARGET",
    (MAIN_AUTO, SUB_AUTO_PRECLAND): "AUTO.PRECLAND",
    (MAIN_ACRO, SUB_NONE): "ACRO",
    (MAIN_OFFBOARD, SUB_NONE): "OFFBOARD",
    (MAIN_STABILIZED, SUB_NONE): "STABILIZED",
}

#: short name -> (main mode, sub mode). ``LOITER`` is an alias of ``HOLD`` (AUTO.LOITER).
PX4_MODES: dict[str, tuple[int, int]] = {
    "MANUAL": (MAIN_MANUAL, SUB_NONE),
    "ALTCTL": (MAIN_ALTCTL, SUB_NONE),
    "POSCTL": (MAIN_POSCTL, SUB_NONE),
    "ORBIT": (MAIN_POSCTL, SUB_POSCTL_ORBIT),
    "READY": (MAIN_AUTO, SUB_AUTO_READY),
    "TAKEOFF": (MAIN_AUTO, SUB_AUTO_TAKEOFF),
    "HOLD": (MAIN_AUTO, SUB_AUTO_LOITER),
    "LOITER": (MAIN_AUTO, SUB_AUTO_LOITER),
    "MISSION": (MAIN_AUTO, SUB_AUTO_MISSION),
    "RTL": (MAIN_AUTO, SUB_AUTO_RTL),
    "LAND": (MAIN_AUTO, SUB_AUTO_LAND),
    "OFFBOARD": (MAIN_OFFBOARD, SUB_NONE),
    "STABILIZED": (MAIN_STABILIZED, SUB_NONE),
}


def pack_custom_mode(main: int, sub: int = SUB_NONE) -> int:
    """HEARTBEAT.custom_mode of a PX4 (main, sub) mode."""
    return ((int(main) & _BYTE) << _MAIN_SHIFT) | ((int(sub) & _BYTE) << _SUB_SHIFT)


def unpack_custom_mode(custom_mode: int) -> tuple[int, int]:
    """(main mode, sub mode) of a PX4 HEARTBEAT.custom_mode."""
    return (int(custom_mode) >> _MAIN_SHIFT) & _BYTE, (int(custom_mode) >> _SUB_SHIFT) & _BYTE


def px4_mode_name(custom_mode: int) -> str:
    """PX4's full name of a custom mode (``AUTO.MISSION``); ``main/sub`` when unknown."""
    main, sub = unpack_custom_mode(custom_mode)
    return PX4_MODE_NAMES.get((main, sub), PX4_MODE_NAMES.get((main, SUB_NONE), f"{main}/{sub}"))
