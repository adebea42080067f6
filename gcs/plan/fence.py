"""The plan's geofence and rally points: shapes on plan points, their checks, and their
MAVLink items (through ``flightplan.fence``, whose shapes are in WGS84 degrees).

Fence and rally points are given from home only (``GeoPoint`` or an ``Offset`` from "home");
fence altitudes are ignored, rally altitudes are metres above home.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from flightplan import checks
from flightplan import fence as fp_fence
from flightplan.mission import MissionItem

from .points import GeoPoint, Point, check_point
from .to_items import point_position

__all__ = ["FenceCircle", "FencePolygon", "checked_fence", "checked_rally", "fence_items",
           "fence_from_items", "rally_items", "rally_from_items"]


@dataclass
class FenceCircle:
    """Circular geofence around ``centre`` (altitude ignored) of ``radius_m`` (m);
    ``inclusion`` True: stay inside, False: stay outside."""

    centre: Point
    radius_m: float
    inclusion: bool = True


@dataclass
class FencePolygon:
    """Polygon geofence (>= 3 ``vertices``, altitudes ignored); ``inclusion`` as above."""

    vertices: list[Point]
    inclusion: bool = True


def checked_fence(fence: Sequence[FenceCircle | FencePolygon]
                  ) -> list[FenceCircle | FencePolygon]:
    """The shapes checked in place, circles first, then polygons (the order every file
    format stores them in); raises ValueError naming the shape ("fence 1 (polygon): ...")."""
    out = [f for f in fence if isinstance(f, FenceCircle)] + [
        f for f in fence if not isinstance(f, FenceCircle)]
    for i, f in enumerate(out):
        where = f"fence {i}"
        try:
            if isinstance(f, FenceCircle):
                where = f"fence {i} (circle)"
                f.centre = check_point("centre", f.centre, allow_previous=False)
                f.radius_m = checks.positive("radius_m", f.radius_m, strict=True)
            elif isinstance(f, FencePolygon):
                where = f"fence {i} (polygon)"
                f.vertices = [check_point(f"vertices[{k}]", p, allow_previous=False)
                              for k, p in enumerate(f.vertices)]
                if len(f.vertices) < 3:
                    raise ValueError(f"vertices: needs at least 3 (got {len(f.vertices)})")
            else:
                raise ValueError(f"not a FenceCircle / FencePolygon (got {f!r})")
            if not isinstance(f.inclusion, bool):
                raise ValueError(f"inclusion: must be true or false (got {f.inclusion!r})")
        except ValueError as e:
            raise ValueError(f"{where}: {e}") from None
    return out


def checked_rally(rally: Sequence[Point]) -> list[Point]:
    """The rally points checked ("rally 2: ..." on error)."""
    return [check_point(f"rally {k}", p, allow_previous=False) for k, p in enumerate(rally)]


def fence_items(home: Sequence[float], fence: Sequence[FenceCircle | FencePolygon]
                ) -> list[MissionItem]:
    """The geofence as MAVLink fence items (mission_type FENCE) for ``home`` (lat deg, lon
    deg, alt m AMSL)."""
    shapes: list[fp_fence.GeoCircle | fp_fence.GeoPolygon] = []
    for f in fence:
        if isinstance(f, FenceCircle):
            lat, lon, _ = point_position(home, f.centre)
            shapes.append(fp_fence.GeoCircle(lat, lon, float(f.radius_m), f.inclusion))
        else:
            verts = tuple(point_position(home, v)[:2] for v in f.vertices)
            shapes.append(fp_fence.GeoPolygon(verts, f.inclusion))
    return fp_fence.fence_to_items(shapes)


def rally_items(home: Sequence[float], rally: Sequence[Point]) -> list[MissionItem]:
    """Rally points as MAVLink RALLY_POINT items (frame GLOBAL_RELATIVE_ALT)."""
    return fp_fence.rally_to_items([point_position(home, p) for p in rally])


def fence_from_items(items: Sequence[MissionItem]) -> list[FenceCircle | FencePolygon]:
    """The inverse of ``fence_items``."""
    out: list[FenceCircle | FencePolygon] = []
    for f in fp_fence.fence_from_items(items):
        if isinstance(f, fp_fence.GeoCircle):
            out.append(FenceCircle(GeoPoint(f.lat_deg, f.lon_deg, 0.0), f.radius_m,
                                   f.inclusion))
        else:
            out.append(FencePolygon([GeoPoint(lat, lon, 0.0) for lat, lon in f.vertices],
                                    f.inclusion))
    return out


def rally_from_items(items: Sequence[MissionItem]) -> list[GeoPoint]:
    """The inverse of ``rally_items`` (altitudes above home)."""
    return [GeoPoint(*p) for p in fp_fence.rally_from_items(items)]
