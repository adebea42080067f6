"""Desired-state trajectory generation (Puls & Hein, IROS 2010, sections VI.C and VII).

The controller of the paper tracks a desired state

    S_d = {x_d, y_d, z_d, x_d', y_d', z_d', x_d'', y_d'', z_d''}

which this package generates, together with a desired yaw angle psi_d and yaw rate, at
arbitrary sample times (the simulator samples at 100 Hz).

Conventions
-----------
* Positions are local NED metres relative to a home point: x north, y east, z down.
  Altitude up is ``-z``.  Velocities are m/s and accelerations m/s^2 in the same frame.
* Angles (yaw, bearings, course ``omega``) are compass style: radians, 0 = north, positive
  clockwise (towards east).  Output yaw is wrapped to (-pi, pi].
* Times are seconds.

Speed along every path is shaped by one of the velocity ramp functions of the paper's
Fig. 5 (``RAMP_TYPES``).  Everything is evaluated analytically (closed-form position,
velocity and acceleration), so there is no numerical integration drift: a segment ends
exactly at its end point, with zero speed unless it was given an end speed (``v_end_mps``,
used to chain a Line -> Arc -> Line fly-through corner at constant speed: ``corner_blend``,
``plan_corner``, ``corner_leg_segments``, ``TrajectoryBuilder.path``).

Piecewise-defined quantities are right-continuous: at a phase boundary (ramp start, ramp
end, segment boundary) the value of the phase that *starts* there is returned; at and after
the final end of a speed profile the state is (L, 0, 0).

Modules, one concern each: ``ramps`` (the ramp shapes of Fig. 5), ``profile``
(``SpeedProfile``, s(t) along a path), ``state`` (``DesiredState`` and the helpers all
segments share), ``segments`` (``Segment``, ``Line``, ``Hold``), ``arcs`` (``Arc``,
``Circle``, ``GeocentricCircle``), ``corners`` (fly-through corner blends and their speed),
``builder`` (``Trajectory``, ``TrajectoryBuilder``).  The public names are re-exported here
(``from flightplan import trajectory; trajectory.Line``).
"""

from __future__ import annotations

from .arcs import YAW_MODES, Arc, Circle, GeocentricCircle
from .builder import Trajectory, TrajectoryBuilder
from .corners import (
    CORNER_LAT_ACC_MPS2,
    CORNER_MAX_LEG_FRACTION,
    CORNER_MAX_TURN_RAD,
    CORNER_MIN_TURN_RAD,
    CornerArc,
    CornerPlan,
    SpeedLimits,
    corner_blend,
    corner_leg_segments,
    corner_speed_mps,
    horizontal_speed_limit_mps,
    plan_corner,
)
from .profile import SpeedProfile
from .ramps import DEFAULT_RAMP, DEFAULT_T_ALTER_S, RAMP_TYPES, Ramp, get_ramp
from .segments import (
    DEFAULT_CLIMB_RATE_MPS,
    DEFAULT_SINK_RATE_MPS,
    DEFAULT_V_CR_MPS,
    Hold,
    Line,
    Segment,
)
from .state import DesiredState, bearing_rad

__all__ = [
    "RAMP_TYPES",
    "YAW_MODES",
    "Ramp",
    "get_ramp",
    "SpeedProfile",
    "DesiredState",
    "Segment",
    "Line",
    "Arc",
    "Circle",
    "GeocentricCircle",
    "Hold",
    "Trajectory",
    "TrajectoryBuilder",
    "bearing_rad",
    "CornerArc",
    "CornerPlan",
    "SpeedLimits",
    "corner_blend",
    "corner_speed_mps",
    "horizontal_speed_limit_mps",
    "plan_corner",
    "corner_leg_segments",
    "CORNER_LAT_ACC_MPS2",
    "CORNER_MAX_LEG_FRACTION",
    "CORNER_MAX_TURN_RAD",
    "CORNER_MIN_TURN_RAD",
    "DEFAULT_RAMP",
    "DEFAULT_T_ALTER_S",
    "DEFAULT_V_CR_MPS",
    "DEFAULT_CLIMB_RATE_MPS",
    "DEFAULT_SINK_RATE_MPS",
]
