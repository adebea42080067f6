"""WGS84 geodesy: geodetic (latitude, longitude, altitude) <-> local NED, bearing and distance.

The reference functions, on well-kept libraries: pymap3d for the local tangent plane (the
exact ECEF tangent-plane transformation) and GeographicLib for the geodesic inverse problem.
The scalar functions take and return floats, the ``*_array`` ones (N, 3) numpy arrays
(vectorised through pymap3d, for whole flight logs). Angles in degrees, as the libraries take
them; bearings are compass bearings in radians: 0 = north, positive clockwise (towards east).

``vehicle_sim.autopilot.geo`` holds numba-compiled versions of the same transformations for the
simulator's control loop; ``tests/unit/vehicle_sim/test_geo.py`` checks that the two agree.
"""

from __future__ import annotations

import math

import numpy as np
import pymap3d
from geographiclib.geodesic import Geodesic

WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)

#: the home of plans and headless scenarios: lat deg, lon deg, alt m AMSL (Oldenburg, the
#: paper's OFFIS); the vehicle process starts at ``PX4_SITL_HOME`` unless told ``--home``
DEFAULT_HOME: tuple[float, float, float] = (53.1467, 8.1811, 10.0)
#: PX4 SITL's default home (Zurich): lat deg, lon deg, alt m AMSL
PX4_SITL_HOME: tuple[float, float, float] = (47.397742, 8.545594, 488.0)


def geodetic_to_ned(
    lat_deg: float, lon_deg: float, alt_m: float, lat0_deg: float, lon0_deg: float, alt0_m: float
) -> tuple[float, float, float]:
    """WGS84 point -> NED metres relative to the reference point (pymap3d)."""
    n, e, d = pymap3d.geodetic2ned(lat_deg, lon_deg, alt_m, lat0_deg, lon0_deg, alt0_m)
    return float(n), float(e), float(d)


def ned_to_geodetic(
    n_m: float, e_m: float, d_m: float, lat0_deg: float, lon0_deg: float, alt0_m: float
) -> tuple[float, float, float]:
    """NED metres relative to the reference point -> WGS84 (deg, deg, m) (pymap3d)."""
    lat, lon, alt = pymap3d.ned2geodetic(n_m, e_m, d_m, lat0_deg, lon0_deg, alt0_m)
    return float(lat), float(lon), float(alt)


def bearing_distance(
    lat1_deg: float, lon1_deg: float, lat2_deg: float, lon2_deg: float
) -> tuple[float, float]:
    """Initial bearing (rad, compass) and geodesic distance (m) from point 1 to point 2."""
    g = Geodesic.WGS84.Inverse(lat1_deg, lon1_deg, lat2_deg, lon2_deg)
    return math.radians(g["azi1"]), float(g["s12"])


def ned_array_to_geodetic(
    ned_m: np.ndarray, lat0_deg: float, lon0_deg: float, alt0_m: float
) -> np.ndarray:
    """(N, 3) NED metres -> (N, 3) array of latitude deg, longitude deg, altitude m (pymap3d)."""
    ned = np.asarray(ned_m, dtype=float).reshape(-1, 3)
    lat, lon, alt = pymap3d.ned2geodetic(
        ned[:, 0], ned[:, 1], ned[:, 2], lat0_deg, lon0_deg, alt0_m
    )
    return np.column_stack([lat, lon, alt])


def geodetic_array_to_ned(
    lla: np.ndarray, lat0_deg: float, lon0_deg: float, alt0_m: float
) -> np.ndarray:
    """(N, 3) latitude deg, longitude deg, altitude m -> (N, 3) NED metres (pymap3d)."""
    a = np.asarray(lla, dtype=float).reshape(-1, 3)
    n, e, d = pymap3d.geodetic2ned(a[:, 0], a[:, 1], a[:, 2], lat0_deg, lon0_deg, alt0_m)
    return np.column_stack([n, e, d])
