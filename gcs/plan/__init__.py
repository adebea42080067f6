"""The ground station's flight plan: points, segments, settings, items both ways, fence,
the planned path and the feasibility check.

``Mission`` (``gcs.plan.mission``) is a home, mission-wide ``NavigatorSettings``
(``flightplan.settings``) and segments (``gcs.plan.segments``); ``to_items`` /
``Mission.from_items`` (``gcs.plan.to_items`` / ``gcs.plan.from_items``) turn it into the
MAVLink mission items the vehicle flies and back; ``gcs.plan.feasibility`` checks it against
the vehicle's physical limits.
"""

from flightplan.geodesy import DEFAULT_HOME
from flightplan.settings import NavigatorSettings

from .fence import FenceCircle, FencePolygon
from .items import (
    ItemSource,
    describe_item,
    diff_items,
    item_has_position,
    items_same,
    previewable_items,
)
from .mission import Mission
from .path import PlannedPath
from .points import GeoPoint, Offset, Point
from .segments import (
    OVERRIDE_FIELDS,
    SEGMENT_TYPES,
    Arc,
    Circle,
    GeocentricCircle,
    Items,
    Land,
    Line,
    Loiter,
    ReturnToLaunch,
    Segment,
    Takeoff,
)

__all__ = [
    "DEFAULT_HOME", "OVERRIDE_FIELDS", "SEGMENT_TYPES", "GeoPoint", "Offset", "Point",
    "NavigatorSettings", "Segment", "Takeoff", "Line", "Arc", "Circle", "GeocentricCircle",
    "Loiter", "Land", "ReturnToLaunch", "Items", "ItemSource", "FenceCircle", "FencePolygon",
    "PlannedPath", "Mission", "describe_item", "diff_items",
    "item_has_position", "items_same", "previewable_items",
]
