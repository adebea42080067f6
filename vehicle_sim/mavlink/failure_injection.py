"""MAV_CMD_INJECT_FAILURE (420) as PX4 SITL answers it, turned into plain fault flags.

PX4 (mavlink_receiver.cpp, GpsFailureInjector, failure_injection): the command is DENIED
unless ``SYS_FAILURE_EN`` is 1; param1 is the FAILURE_UNIT, param2 the FAILURE_TYPE, param3
the instance (0 all, else 1-based); a unit or type the simulation does not model is
UNSUPPORTED; FAILURE_TYPE_OK clears the unit's failures. Modelled here, one instance each:

* SENSOR_GPS: OFF (the receiver measures nothing), WRONG (every fix offset north by
  ``QT_GPS_JUMP`` m; PX4's older injector shifted by 1 degree, its newest reports a wrong fix
  type instead), OK.
* SYSTEM_BATTERY: WRONG (the pack reports the warning level ``QT_FAIL_BAT_LVL`` with the
  remaining charge 0.01 below that level's threshold, as PX4's ``process_battery``), OFF (the
  pack reads disconnected: no BATTERY_STATUS, SYS_STATUS battery unknown and unhealthy, a
  warning, no battery failsafe; PX4 ``battery_unhealthy`` only warns in flight), OK.

The vehicle process hands the flags to the plant (GPS receiver, battery reading) as data;
nothing below this module knows MAVLink.
"""

from __future__ import annotations

from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink

__all__ = ["InjectedFailures", "BATTERY_TRIGGER_MARGIN", "inject_failure",
           "battery_reading"]

M = mavlink
BATTERY_TRIGGER_MARGIN = 0.01   # an injected level reads this far below its threshold (PX4)


@dataclass
class InjectedFailures:
    """The faults in force (plain flags)."""

    gps_off: bool = False
    gps_wrong: bool = False
    battery_off: bool = False
    battery_wrong: bool = False

    def any(self) -> bool:
        return self.gps_off or self.gps_wrong or self.battery_off or self.battery_wrong


#: the fault flag each modelled FAILURE_TYPE sets, per FAILURE_UNIT (OK clears the unit's)
_FLAGS = {M.FAILURE_UNIT_SENSOR_GPS: {M.FAILURE_TYPE_OFF: "gps_off",
                                      M.FAILURE_TYPE_WRONG: "gps_wrong"},
          M.FAILURE_UNIT_SYSTEM_BATTERY: {M.FAILURE_TYPE_OFF: "battery_off",
                                          M.FAILURE_TYPE_WRONG: "battery_wrong"}}


def inject_failure(state: InjectedFailures, unit: int, failure_type: int, instance: int,
                   enabled: bool) -> int:
    """Apply one MAV_CMD_INJECT_FAILURE to ``state``; returns the MAV_RESULT to ACK."""
    if not enabled:
        return M.MAV_RESULT_DENIED
    flags = _FLAGS.get(unit)
    if flags is None or instance not in (0, 1):        # one receiver, one pack
        return M.MAV_RESULT_UNSUPPORTED
    if failure_type == M.FAILURE_TYPE_OK:
        for name in flags.values():
            setattr(state, name, False)
    elif failure_type in flags:
        setattr(state, flags[failure_type], True)
    else:
        return M.MAV_RESULT_UNSUPPORTED
    return M.MAV_RESULT_ACCEPTED


def battery_reading(remaining: float, state: InjectedFailures, level: int, low_thr: float,
                    crit_thr: float, emergen_thr: float) -> float:
    """The remaining charge (0..1) the pack reports: ``remaining``, or with a battery WRONG
    injected the threshold of warning ``level`` (1 low, 2 critical, 3 emergency, as
    battery_status WARNING_*; anything else is critical) minus ``BATTERY_TRIGGER_MARGIN``,
    whichever is lower."""
    if not state.battery_wrong:
        return remaining
    thr = {1: low_thr, 3: emergen_thr}.get(int(level), crit_thr)
    return max(0.0, min(remaining, thr - BATTERY_TRIGGER_MARGIN))
