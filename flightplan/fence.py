"""Geofence and rally-point items: the MAVLink mission-protocol encoding both sides share.

A fence travels as mission_type FENCE items (MAVLink "Geofence protocol", as PX4 reads it):
``MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION`` / ``_EXCLUSION`` (param1 radius m, one item a circle)
and ``MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION`` / ``_EXCLUSION`` (param1 vertex count, one
item per vertex, in order), frame GLOBAL, altitudes unused. Rally points travel as mission_type
RALLY items ``MAV_CMD_NAV_RALLY_POINT``, frame GLOBAL_RELATIVE_ALT (alt m above home).
Positions are WGS84 degrees.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from pymavlink.dialects.v20 import common as mavlink

from .mission import MissionItem

__all__ = ["GeoCircle", "GeoPolygon", "fence_to_items", "fence_from_items", "rally_to_items",
           "rally_from_items"]

_CIRCLE = {True: mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
           False: mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION}
_POLYGON = {True: mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
            False: mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION}


class GeoCircle(NamedTuple):
    """Circular fence: centre ``lat_deg``, ``lon_deg`` (WGS84), ``radius_m``; ``inclusion``
    True: stay inside, False: stay outside."""

    lat_deg: float
    lon_deg: float
    radius_m: float
    inclusion: bool = True


class GeoPolygon(NamedTuple):
    """Polygon fence: >= 3 ``vertices`` (lat deg, lon deg); ``inclusion`` as for circles."""

    vertices: tuple[tuple[float, float], ...]
    inclusion: bool = True


def fence_to_items(shapes: Sequence[GeoCircle | GeoPolygon]) -> list[MissionItem]:
    """The fence items of ``shapes``, numbered from 0."""
    out: list[MissionItem] = []
    for f in shapes:
        if isinstance(f, GeoCircle):
            out.append(MissionItem(len(out), _CIRCLE[bool(f.inclusion)], mavlink.MAV_FRAME_GLOBAL,
                                   float(f.radius_m), 0.0, 0.0, 0.0, float(f.lat_deg),
                                   float(f.lon_deg), 0.0))
        else:
            n = len(f.vertices)
            for lat, lon in f.vertices:
                out.append(MissionItem(len(out), _POLYGON[bool(f.inclusion)],
                                       mavlink.MAV_FRAME_GLOBAL, float(n), 0.0, 0.0, 0.0,
                                       float(lat), float(lon), 0.0))
    return out


def fence_from_items(
    items: Sequence[MissionItem], strict: bool = True
) -> list[GeoCircle | GeoPolygon]:
    """The inverse of ``fence_to_items``. A polygon takes the next ``max(3, param1)`` items.
    An item of another command raises ValueError naming it (``strict``) or is skipped."""
    out: list[GeoCircle | GeoPolygon] = []
    i = 0
    while i < len(items):
        it = items[i]
        if it.command in _CIRCLE.values():
            out.append(GeoCircle(it.lat_deg, it.lon_deg, float(it.param1),
                                 it.command == _CIRCLE[True]))
            i += 1
        elif it.command in _POLYGON.values():
            n = max(3, int(it.param1))
            out.append(GeoPolygon(tuple((v.lat_deg, v.lon_deg) for v in items[i:i + n]),
                                  it.command == _POLYGON[True]))
            i += n
        elif strict:
            raise ValueError(f"fence item {it.seq}: unsupported command {it.command}")
        else:
            i += 1
    return out


def rally_to_items(points: Sequence[tuple[float, float, float]]) -> list[MissionItem]:
    """Rally items of (lat deg, lon deg, alt m above home) points, numbered from 0."""
    return [MissionItem(k, mavlink.MAV_CMD_NAV_RALLY_POINT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                        0.0, 0.0, 0.0, 0.0, float(lat), float(lon), float(alt))
            for k, (lat, lon, alt) in enumerate(points)]


def rally_from_items(items: Sequence[MissionItem]) -> list[tuple[float, float, float]]:
    """The inverse of ``rally_to_items``: (lat deg, lon deg, alt m above home) points."""
    return [(it.lat_deg, it.lon_deg, it.alt_m) for it in items]
