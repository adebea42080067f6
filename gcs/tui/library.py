"""The one door from the TUI to the ground station's plan, file and flight library.

Everything the TUI uses from ``gcs.model``, ``gcs.formats``, ``gcs.feasibility``,
``gcs.flight`` and ``gcs.offboard`` is re-exported here, so that when those modules move
(``gcs.plan``, ``gcs.formats.*``, ``gcs.fly``) only this file changes. ``gcs.link`` is stable
and imported directly.
"""

from __future__ import annotations

from gcs.feasibility import Limits, Report
from gcs.feasibility import check as check_feasibility
from gcs.flight import apply_params, first_waypoint_limit, place_plan, vehicle_home
from gcs.formats import EXTENSIONS, MissionFileError, load, save
from gcs.model import (
    DEFAULT_HOME,
    OVERRIDE_FIELDS,
    SEGMENT_TYPES,
    Arc,
    Circle,
    FenceCircle,
    FencePolygon,
    GeocentricCircle,
    GeoPoint,
    Items,
    Land,
    Line,
    Loiter,
    Mission,
    MissionSettings,
    Offset,
    PlannedPath,
    ReturnToLaunch,
    Segment,
    Takeoff,
)
from gcs.offboard import OffboardStreamer

__all__ = [
    "DEFAULT_HOME", "EXTENSIONS", "OVERRIDE_FIELDS", "SEGMENT_TYPES", "Arc", "Circle",
    "FenceCircle", "FencePolygon", "GeoPoint", "GeocentricCircle", "Items", "Land", "Limits",
    "Line", "Loiter", "Mission", "MissionFileError", "MissionSettings", "Offset",
    "OffboardStreamer", "PlannedPath", "Report", "ReturnToLaunch", "Segment", "Takeoff",
    "apply_params", "check_feasibility", "first_waypoint_limit", "load", "place_plan", "save",
    "vehicle_home",
]
