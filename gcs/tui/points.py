"""The plan forms' text syntax for points and optional numbers.

A point is ``north, east, up`` (m from home), ``north, east, up, previous`` (from the previous
segment's end) or ``@lat, lon, alt`` (WGS84 deg, m above home)."""

from __future__ import annotations

from gcs.plan import GeoPoint, Offset


def format_point(p: GeoPoint | Offset | None) -> str:
    if p is None:
        return ""
    if isinstance(p, GeoPoint):
        return f"@{p.lat_deg:.7g}, {p.lon_deg:.7g}, {p.alt_m:g}"
    tail = ", previous" if p.ref == "previous" else ""
    return f"{p.north_m:g}, {p.east_m:g}, {p.up_m:g}{tail}"


def parse_point(name: str, text: str) -> GeoPoint | Offset | None:
    """A point from its text (None for empty); ValueError naming ``name``."""
    t = text.strip()
    if not t:
        return None
    geo = t.startswith("@")
    parts = [x.strip() for x in t.lstrip("@").split(",")]
    ref = "home"
    if not geo and len(parts) == 4:
        ref = parts.pop().lower()
        if ref.startswith("prev"):
            ref = "previous"
        if ref not in ("home", "previous"):
            raise ValueError(f"{name}: the 4th value must be 'home' or 'previous' (got {ref!r})")
    if len(parts) != 3:
        raise ValueError(f"{name}: give north, east, up (m) or @lat, lon, alt (got {text!r})")
    try:
        a, b, c = (float(x) for x in parts)
    except ValueError:
        raise ValueError(f"{name}: not numbers: {text!r}") from None
    return GeoPoint(a, b, c).check() if geo else Offset(a, b, c, ref).check()


def format_value(v: object) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def parse_number(name: str, text: str, integer: bool = False) -> float | int | None:
    t = text.strip()
    if not t:
        return None
    try:
        return int(t) if integer else float(t)
    except ValueError:
        raise ValueError(f"{name}: not a{'n integer' if integer else ' number'}: "
                         f"{text!r}") from None
