"""MAV_CMD_DO_ORBIT's parameters as PX4's multicopter orbit task keeps them (pure: no modes, no
MAVLink). PX4 ``src/modules/flight_mode_manager/tasks/Orbit/FlightTaskOrbit.cpp``
(applyCommandParameters, _sanitizeParams, activate) and ``FlightModeManager.cpp``
(tryApplyCommandIfAny); px4-semantics.md §4:

* An orbit that starts (from another mode, or after a refused one) begins with radius 1 m,
  1 m/s clockwise, the centre where the vehicle is, the yaw behaviour ``MC_ORBIT_YAW_MOD``.
* Each DO_ORBIT then changes what it gives; NaN keeps the value: p1 radius (sign: + clockwise),
  p2 speed (its magnitude; a negative p2 reverses the direction p1 gives), p3 yaw behaviour
  (5 "unchanged" keeps it, or takes ``MC_ORBIT_YAW_MOD`` when not orbiting yet, as v1.16),
  p5/p6 centre (both finite), p7 centre altitude AMSL. p4 (the angle to orbit) is ignored:
  PX4 orbits until the mode changes.
* A radius outside [1 m, ``MC_ORBIT_RAD_MAX``] is refused ("Orbit radius limit exceeded",
  the ACK already ACCEPTED): PX4 then runs its failsafe flight task, which stays where the
  vehicle is, still in ORBIT mode; the next DO_ORBIT starts afresh.
* The speed is clamped to ``MPC_XY_VEL_MAX`` and to the centripetal limit
  v^2 < 2 m/s^2 * r (about 4.5 m/s at 10 m): the radius wins over the speed.
* The heading for "hold initial heading" is the vehicle's yaw when each DO_ORBIT arrives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

ORBIT_RADIUS_MIN_M = 1.0         # PX4 FlightTaskOrbit _radius_min
ORBIT_ACC_MAX_MPS2 = 2.0         # PX4 FlightTaskOrbit _acceleration_max (centripetal)
ORBIT_START_SPEED_MPS = 1.0      # PX4 FlightTaskOrbit::activate: 1 m/s clockwise
YAW_FRONT_TO_CENTRE = 0          # MAVLink ORBIT_YAW_BEHAVIOUR
YAW_HOLD_INITIAL_HEADING = 1
YAW_UNCONTROLLED = 2
YAW_FRONT_TANGENT = 3
YAW_RC_CONTROLLED = 4
YAW_UNCHANGED = 5


@dataclass(frozen=True)
class OrbitLimits:
    """The params the orbit obeys: MC_ORBIT_RAD_MAX (m), MPC_XY_VEL_MAX (m/s) and
    MC_ORBIT_YAW_MOD (the yaw behaviour an orbit starts with)."""

    radius_max_m: float = 1000.0
    speed_max_mps: float = 12.0
    yaw_behaviour: int = YAW_FRONT_TO_CENTRE


@dataclass(frozen=True)
class OrbitState:
    """One orbit: centre (NED m, local frame; its down is the orbit's), radius (m), signed
    speed (m/s, + clockwise seen from above), yaw behaviour and the heading held by
    behaviour 1 (compass rad)."""

    centre_ned: np.ndarray
    radius_m: float
    velocity_mps: float
    yaw_behaviour: int
    initial_heading_rad: float

    @property
    def clockwise(self) -> bool:
        return self.velocity_mps > 0


def sanitize(radius_m: float, velocity_mps: float, limits: OrbitLimits) -> tuple[float, float]:
    """PX4's _sanitizeParams: the radius into [1 m, max], the speed within MPC_XY_VEL_MAX and
    below sqrt(2 m/s^2 * r) (the speed gives way, not the radius)."""
    r = min(max(radius_m, ORBIT_RADIUS_MIN_M), limits.radius_max_m)
    vmax = abs(limits.speed_max_mps)
    v = min(max(velocity_mps, -vmax), vmax)
    if v * v >= ORBIT_ACC_MAX_MPS2 * r:
        v = math.copysign(math.sqrt(ORBIT_ACC_MAX_MPS2 * r), v)
    return r, v


def start_orbit(pos_ned: np.ndarray, yaw_rad: float, limits: OrbitLimits) -> OrbitState:
    """The orbit a mode switch to ORBIT starts with (PX4 FlightTaskOrbit::activate)."""
    r, v = sanitize(ORBIT_RADIUS_MIN_M, ORBIT_START_SPEED_MPS, limits)
    return OrbitState(np.array(pos_ned, dtype=float).copy(), r, v, int(limits.yaw_behaviour),
                      float(yaw_rad))


def _finite(v: float) -> bool:
    return isinstance(v, int | float) and math.isfinite(v)


def apply_orbit_command(state: OrbitState, radius_m: float, speed_mps: float,
                        yaw_behaviour: float, centre_ne: np.ndarray | None,
                        centre_down_m: float | None, yaw_rad: float, orbiting: bool,
                        limits: OrbitLimits) -> tuple[OrbitState, bool]:
    """A DO_ORBIT applied to ``state`` (NaN / None = keep): the new state, and False when the
    radius is out of limits (PX4: "Orbit radius limit exceeded", the orbit task dropped).
    ``yaw_rad``: the vehicle's heading now; ``orbiting``: an orbit was already flown."""
    clockwise = state.velocity_mps > 0
    radius = state.radius_m
    speed = abs(state.velocity_mps)
    if _finite(radius_m):
        clockwise = radius_m > 0
        radius = abs(radius_m)
    if _finite(speed_mps):
        speed = float(speed_mps)              # a negative speed reverses the direction
    velocity = speed if clockwise else -speed
    ok = ORBIT_RADIUS_MIN_M <= radius <= limits.radius_max_m
    new = state
    if ok:
        radius, velocity = sanitize(radius, velocity, limits)
        new = replace(new, radius_m=radius, velocity_mps=velocity)
    behaviour = new.yaw_behaviour
    if _finite(yaw_behaviour):
        b = int(round(yaw_behaviour))
        if b == YAW_UNCHANGED:
            behaviour = behaviour if orbiting else int(limits.yaw_behaviour)
        else:
            behaviour = b
    centre = new.centre_ned.copy()
    if centre_ne is not None:
        centre[:2] = centre_ne[:2]
    if centre_down_m is not None and math.isfinite(centre_down_m):
        centre[2] = centre_down_m
    new = replace(new, yaw_behaviour=behaviour, initial_heading_rad=float(yaw_rad),
                  centre_ned=centre)
    return new, ok
