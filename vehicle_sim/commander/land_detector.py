"""The land detector and auto-disarm: from the vehicle's ground contact and height it decides
the landed state and whether to disarm (PX4's ``COM_DISARM_LAND`` after a landing,
``COM_DISARM_PRFLT`` when no takeoff follows arming). It returns what it found; the commander
applies it."""

from __future__ import annotations

from dataclasses import dataclass

from vehicle_sim.commander.types import LandedState

__all__ = ["LANDED_CONFIRM_S", "AIRBORNE_HEIGHT_M", "LandDetection", "detect_landing"]

LANDED_CONFIRM_S = 0.3     # on the ground this long after flying: landed
AIRBORNE_HEIGHT_M = 0.5    # above the local origin by more than this: flying (a takeoff)


@dataclass(frozen=True)
class LandDetection:
    """The detector's verdict for one block."""

    landed_state: LandedState
    ground_since_s: float | None     # since when the vehicle rests on the ground (s)
    took_off: bool                   # a takeoff happened since arming
    texts: tuple[str, ...] = ()      # to announce ("Landing detected", "Takeoff detected")
    landed_now: bool = False         # a landing was detected in this block
    disarm: str = ""                 # auto-disarm, announced with this text ("": none)


def detect_landing(t_s: float, on_ground: bool, height_m: float, landed_state: LandedState,
                   ground_since_s: float | None, took_off: bool, armed_since_s: float | None,
                   in_takeoff_mode: bool, disarm_land_s: float,
                   disarm_preflight_s: float) -> LandDetection:
    """One step of the detector for an armed vehicle at time ``t_s`` (s); ``height_m`` is the
    height above the local origin (m, up). ``disarm_*_s`` <= 0 turn the auto-disarms off."""
    texts: list[str] = []
    if on_ground:
        if ground_since_s is None:
            ground_since_s = t_s
        landed_now = False
        airborne_before = landed_state in (LandedState.IN_AIR, LandedState.LANDING)
        if airborne_before and t_s - ground_since_s > LANDED_CONFIRM_S:
            texts.append("Landing detected")
            landed_state = LandedState.ON_GROUND
            landed_now = True
        # COM_DISARM_LAND in every mode, once a takeoff happened since arming;
        # COM_DISARM_PRFLT otherwise (also after a takeoff aborted on the ground)
        disarm = ""
        if took_off and landed_state == LandedState.ON_GROUND and disarm_land_s > 0 and \
                t_s - ground_since_s > disarm_land_s:
            disarm = "Disarmed after landing"
        elif not took_off and landed_state != LandedState.TAKEOFF and \
                armed_since_s is not None and disarm_preflight_s > 0 and \
                t_s - max(armed_since_s, ground_since_s) > disarm_preflight_s:
            disarm = "Disarmed: no takeoff"
        return LandDetection(landed_state, ground_since_s, took_off, tuple(texts), landed_now,
                             disarm)
    airborne = height_m > AIRBORNE_HEIGHT_M
    if airborne:
        took_off = True
        if landed_state in (LandedState.ON_GROUND, LandedState.TAKEOFF):
            if landed_state == LandedState.ON_GROUND or not in_takeoff_mode:
                landed_state = LandedState.IN_AIR
            if not in_takeoff_mode:
                texts.append("Takeoff detected")
    return LandDetection(landed_state, None, took_off, tuple(texts))
