"""Numba-compiled WGS84 geodesy for the simulator's loops: geodetic <-> NED, bearing, distance.

The reference functions (``geodetic_to_ned``, ``ned_to_geodetic``, ``bearing_distance``) live
in ``flightplan.geodesy`` (pymap3d, GeographicLib). The ``*_fast`` functions here are
numba-compiled versions used inside the 100 Hz control loop and the 5 Hz GPS fusion. The NED
conversions are the exact ECEF tangent-plane transformation (the frame pymap3d uses); the
bearing/distance uses the WGS84 meridian and prime-vertical radii of curvature at the mid
latitude, which is what the paper's controller needs: bearing and distance over a few hundred
metres computed "directly from longitudes and latitudes" ([14] of the paper).
``tests/unit/vehicle_sim/test_geo.py`` shows they agree with the reference functions to
millimetres over the flight areas of this project (< 2 km).

Angles in the ``*_fast`` functions are radians; the reference functions take degrees, as the
libraries do. Bearings are compass bearings: 0 = north, positive clockwise (towards east).
"""

from __future__ import annotations

import math

from numba import njit

from flightplan.geodesy import WGS84_A_M, WGS84_E2


@njit(cache=True)
def radii_of_curvature(lat_rad: float) -> tuple[float, float]:
    """WGS84 meridian radius M and prime-vertical radius N (m) at a latitude."""
    s = math.sin(lat_rad)
    w2 = 1.0 - WGS84_E2 * s * s
    n = WGS84_A_M / math.sqrt(w2)
    m = WGS84_A_M * (1.0 - WGS84_E2) / (w2 * math.sqrt(w2))
    return m, n


@njit(cache=True)
def geodetic_to_ecef_fast(
    lat_rad: float, lon_rad: float, alt_m: float
) -> tuple[float, float, float]:
    """WGS84 geodetic -> ECEF (m)."""
    s, c = math.sin(lat_rad), math.cos(lat_rad)
    n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * s * s)
    return ((n + alt_m) * c * math.cos(lon_rad), (n + alt_m) * c * math.sin(lon_rad),
            (n * (1.0 - WGS84_E2) + alt_m) * s)


@njit(cache=True)
def ecef_to_geodetic_fast(x: float, y: float, z: float) -> tuple[float, float, float]:
    """ECEF (m) -> WGS84 geodetic (rad, rad, m), fixed-point iteration to < 1e-12 rad."""
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1.0 - WGS84_E2))
    alt = 0.0
    for _ in range(6):
        s = math.sin(lat)
        n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * s * s)
        alt = p / math.cos(lat) - n
        lat = math.atan2(z, p * (1.0 - WGS84_E2 * n / (n + alt)))
    return lat, lon, alt


@njit(cache=True)
def ned_to_geodetic_fast(
    n_m: float, e_m: float, d_m: float, lat0_rad: float, lon0_rad: float, alt0_m: float
) -> tuple[float, float, float]:
    """Local tangent-plane NED (m) -> (lat rad, lon rad, alt m); same frame as pymap3d."""
    x0, y0, z0 = geodetic_to_ecef_fast(lat0_rad, lon0_rad, alt0_m)
    sl, cl = math.sin(lat0_rad), math.cos(lat0_rad)
    so, co = math.sin(lon0_rad), math.cos(lon0_rad)
    up = -d_m
    x = x0 - so * e_m - sl * co * n_m + cl * co * up
    y = y0 + co * e_m - sl * so * n_m + cl * so * up
    z = z0 + cl * n_m + sl * up
    return ecef_to_geodetic_fast(x, y, z)


@njit(cache=True)
def geodetic_to_ned_fast(
    lat_rad: float, lon_rad: float, alt_m: float, lat0_rad: float, lon0_rad: float, alt0_m: float
) -> tuple[float, float, float]:
    """(lat rad, lon rad, alt m) -> local tangent-plane NED (m); inverse of the above."""
    x0, y0, z0 = geodetic_to_ecef_fast(lat0_rad, lon0_rad, alt0_m)
    x, y, z = geodetic_to_ecef_fast(lat_rad, lon_rad, alt_m)
    dx, dy, dz = x - x0, y - y0, z - z0
    sl, cl = math.sin(lat0_rad), math.cos(lat0_rad)
    so, co = math.sin(lon0_rad), math.cos(lon0_rad)
    e = -so * dx + co * dy
    n = -sl * co * dx - sl * so * dy + cl * dz
    u = cl * co * dx + cl * so * dy + sl * dz
    return n, e, -u


@njit(cache=True)
def bearing_distance_fast(
    lat1_rad: float, lon1_rad: float, lat2_rad: float, lon2_rad: float
) -> tuple[float, float]:
    """Bearing (rad, compass, in (-pi, pi]) and horizontal distance (m) from point 1 to point 2.

    Ellipsoidal plane approximation at the mid latitude, exact to < 1 mm over 1 km.
    """
    lat_m = 0.5 * (lat1_rad + lat2_rad)
    m, n = radii_of_curvature(lat_m)
    dn = (lat2_rad - lat1_rad) * m
    de = (lon2_rad - lon1_rad) * n * math.cos(lat_m)
    return math.atan2(de, dn), math.sqrt(dn * dn + de * de)
