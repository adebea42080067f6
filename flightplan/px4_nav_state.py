"""PX4's ``vehicle_status.nav_state`` (the mode as PX4 logs it in its ULog files) and the
HEARTBEAT custom mode PX4 reports for each: PX4 msg/versioned/VehicleStatus.msg
(NAVIGATION_STATE_*) and ``get_px4_custom_mode()`` in src/modules/commander/px4_custom_mode.h.
"""

from __future__ import annotations

from . import px4

__all__ = ["NAV_STATE_MAIN_SUB", "ARMING_STATE_DISARMED", "ARMING_STATE_ARMED",
           "custom_mode_of_nav_state", "nav_state_of_main_sub"]

# vehicle_status.arming_state
ARMING_STATE_DISARMED = 1
ARMING_STATE_ARMED = 2

SUB_POSCTL_SLOW = 2            # PX4_CUSTOM_SUB_MODE_POSCTL_SLOW
SUB_AUTO_VTOL_TAKEOFF = 10     # PX4_CUSTOM_SUB_MODE_AUTO_VTOL_TAKEOFF

#: nav_state -> the (main, sub) mode of PX4's HEARTBEAT (get_px4_custom_mode)
NAV_STATE_MAIN_SUB: dict[int, tuple[int, int]] = {
    0: (px4.MAIN_MANUAL, px4.SUB_NONE),                    # MANUAL
    1: (px4.MAIN_ALTCTL, px4.SUB_NONE),                    # ALTCTL
    2: (px4.MAIN_POSCTL, px4.SUB_NONE),                    # POSCTL
    3: (px4.MAIN_AUTO, px4.SUB_AUTO_MISSION),              # AUTO_MISSION
    4: (px4.MAIN_AUTO, px4.SUB_AUTO_LOITER),               # AUTO_LOITER
    5: (px4.MAIN_AUTO, px4.SUB_AUTO_RTL),                  # AUTO_RTL
    6: (px4.MAIN_POSCTL, SUB_POSCTL_SLOW),                 # POSITION_SLOW
    10: (px4.MAIN_ACRO, px4.SUB_NONE),                     # ACRO
    12: (px4.MAIN_AUTO, px4.SUB_AUTO_LAND),                # DESCEND
    13: (px4.MAIN_MANUAL, px4.SUB_NONE),                   # TERMINATION
    14: (px4.MAIN_OFFBOARD, px4.SUB_NONE),                 # OFFBOARD
    15: (px4.MAIN_STABILIZED, px4.SUB_NONE),               # STAB
    17: (px4.MAIN_AUTO, px4.SUB_AUTO_TAKEOFF),             # AUTO_TAKEOFF
    18: (px4.MAIN_AUTO, px4.SUB_AUTO_LAND),                # AUTO_LAND
    19: (px4.MAIN_AUTO, px4.SUB_AUTO_FOLLOW_TARGET),       # AUTO_FOLLOW_TARGET
    20: (px4.MAIN_AUTO, px4.SUB_AUTO_PRECLAND),            # AUTO_PRECLAND
    21: (px4.MAIN_POSCTL, px4.SUB_POSCTL_ORBIT),           # ORBIT
    22: (px4.MAIN_AUTO, SUB_AUTO_VTOL_TAKEOFF),            # AUTO_VTOL_TAKEOFF
}

# (main, sub) -> nav_state: the first nav_state of each mode (DESCEND and TERMINATION share
# theirs with AUTO_LAND and MANUAL)
_NAV_STATE_OF: dict[tuple[int, int], int] = {}
for _ns, _ms in sorted(NAV_STATE_MAIN_SUB.items(), key=lambda kv: (kv[0] in (12, 13), kv[0])):
    _NAV_STATE_OF.setdefault(_ms, _ns)


def custom_mode_of_nav_state(nav_state: int) -> int:
    """HEARTBEAT.custom_mode PX4 reports in ``nav_state`` (0 for a nav_state it has none for,
    as get_px4_custom_mode leaves it)."""
    ms = NAV_STATE_MAIN_SUB.get(int(nav_state))
    return px4.pack_custom_mode(*ms) if ms is not None else 0


def nav_state_of_main_sub(main: int, sub: int) -> int:
    """The nav_state of a PX4 (main, sub) mode (AUTO_LOITER for one PX4 has no state for)."""
    return _NAV_STATE_OF.get((int(main), int(sub)), _NAV_STATE_OF[(px4.MAIN_AUTO,
                                                                   px4.SUB_AUTO_LOITER)])
