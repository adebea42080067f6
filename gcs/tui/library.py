"""The one door from the TUI to the ground station's plan, file and flight library.

Everything the TUI uses from ``gcs.plan``, ``gcs.formats`` and ``gcs.fly`` is re-exported
here, so the screens and widgets name one module; ``gcs.link`` is imported directly.
"""

from __future__ import annotations

from gcs.fly.flight import apply_params
from gcs.fly.offboard import OffboardStreamer
from gcs.fly.placement import first_waypoint_limit, place_plan, vehicle_home
from gcs.formats import MissionFileError, load, save
from gcs.plan import (
    DEFAULT_HOME,
    OVERRIDE_FIELDS,
    SEGMENT_TYPES,
    FenceCircle,
    GeoPoint,
    Land,
    Mission,
    NavigatorSettings,
    Offset,
    PlannedPath,
    Segment,
    Takeoff,
)
from gcs.plan.feasibility import check as check_feasibility
from gcs.plan.settings import PLAN_KEYS

__all__ = [
    "DEFAULT_HOME", "OVERRIDE_FIELDS", "SEGMENT_TYPES",
    "FenceCircle", "GeoPoint", "Land",
    "Mission", "MissionFileError", "NavigatorSettings", "Offset",
    "OffboardStreamer", "PLAN_KEYS", "PlannedPath", "Segment",
    "Takeoff",
    "apply_params", "check_feasibility", "first_waypoint_limit", "load", "place_plan", "save",
    "vehicle_home",
]
