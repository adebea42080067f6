"""Plan points: absolute ``GeoPoint`` or ``Offset`` in metres from home or the previous point.

Altitudes (``alt_m``, ``up_m``) are metres above home, as the items' GLOBAL_RELATIVE_ALT
frame; offsets are north / east / up metres (the local NED frame at home, altitude up = -z).
A point lies at most ``MAX_OFFSET_M`` (1000 km) north / east and ``MAX_ALT_M`` (100 km) up or
down from its reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from flightplan import checks
from flightplan.checks import fmt_number as fmt

__all__ = ["MAX_ALT_M", "MAX_OFFSET_M", "GeoPoint", "Offset", "Point", "check_home",
           "check_point"]

#: the largest offset (m) north / east a plan point may have: 1000 km (a file's 1e12 m is a
#: mistake, and the geometry of 1e300 m overflows)
MAX_OFFSET_M = 1e6
#: the largest altitude (m) above or below home a plan point may have: 100 km
MAX_ALT_M = 1e5


def _bounded(name: str, v: float, limit: float) -> float:
    if abs(v) > limit:
        raise ValueError(f"{name}: must be within ±{limit:g} m (got {fmt(v)})")
    return v


@dataclass(frozen=True)
class GeoPoint:
    """Absolute point: WGS84 ``lat_deg``, ``lon_deg`` (deg) and ``alt_m`` (m above home)."""

    lat_deg: float
    lon_deg: float
    alt_m: float = 0.0

    def check(self) -> GeoPoint:
        """Validated copy with float fields; raises ValueError naming the field."""
        lat = checks.finite("lat_deg", self.lat_deg, strict=True)
        lon = checks.finite("lon_deg", self.lon_deg, strict=True)
        if abs(lat) > 90.0:
            raise ValueError(f"lat_deg: must be in [-90, 90] (got {fmt(lat)})")
        if abs(lon) > 180.0:
            raise ValueError(f"lon_deg: must be in [-180, 180] (got {fmt(lon)})")
        alt = _bounded("alt_m", checks.finite("alt_m", self.alt_m, strict=True), MAX_ALT_M)
        return GeoPoint(lat, lon, alt)


@dataclass(frozen=True)
class Offset:
    """Point given as an offset (m) north / east / up from ``ref``: "home" (home on the
    ground, so ``up_m`` is the altitude above home) or "previous" (the previous segment's end
    point)."""

    north_m: float = 0.0
    east_m: float = 0.0
    up_m: float = 0.0
    ref: str = "home"

    def check(self) -> Offset:
        """Validated copy with float fields; raises ValueError naming the field."""
        if self.ref not in ("home", "previous"):
            raise ValueError(f"from: must be 'home' or 'previous' (got {self.ref!r})")
        return Offset(
            _bounded("north_m", checks.finite("north_m", self.north_m, strict=True),
                     MAX_OFFSET_M),
            _bounded("east_m", checks.finite("east_m", self.east_m, strict=True), MAX_OFFSET_M),
            _bounded("up_m", checks.finite("up_m", self.up_m, strict=True), MAX_ALT_M),
            self.ref)


Point = GeoPoint | Offset


def check_point(name: str, p: Any, allow_previous: bool = True) -> Point:
    """The checked copy of point ``p``; errors are prefixed with ``name``; ``allow_previous``
    False refuses offsets from the previous point (fence, rally: from home only)."""
    if not isinstance(p, (GeoPoint, Offset)):
        raise ValueError(f"{name}: must be a GeoPoint or an Offset (got {p!r})")
    try:
        q = p.check()
    except ValueError as e:
        raise ValueError(f"{name}: {e}") from None
    if isinstance(q, Offset) and q.ref == "previous" and not allow_previous:
        raise ValueError(f"{name}: from: only 'home' is allowed here (got 'previous')")
    return q




def check_home(home: Any) -> tuple[float, float, float]:
    """A home position (lat deg, lon deg, alt m AMSL) as floats; raises ValueError
    "home: lat: must be in [-90, 90] (got 95)" and the like."""
    try:
        h = tuple(home)
    except TypeError:
        raise ValueError(f"home: must be (lat, lon, alt) (got {home!r})") from None
    if len(h) != 3:
        raise ValueError(f"home: must be (lat, lon, alt) (got {home!r})")
    try:
        g = GeoPoint(*h).check()
    except ValueError as e:
        msg = str(e)
        for a, b in (("lat_deg", "lat"), ("lon_deg", "lon"), ("alt_m", "alt")):
            msg = msg.replace(a, b)
        raise ValueError(f"home: {msg}") from None
    return (g.lat_deg, g.lon_deg, g.alt_m)
