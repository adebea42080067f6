import math

import numpy as np
import pytest

from flightplan import geodesy
from vehicle_sim.autopilot import geo

HOME = (53.1467, 8.1811, 10.0)  # Oldenburg (OFFIS), deg, deg, m


def test_known_distance_one_degree_latitude_at_equator():
    bearing, dist = geodesy.bearing_distance(0.0, 0.0, 1.0, 0.0)
    assert dist == pytest.approx(110574.39, abs=0.05)
    assert bearing == pytest.approx(0.0, abs=1e-12)


def test_geodetic_ned_round_trip():
    n, e, d = 123.4, -567.8, -42.0
    lat, lon, alt = geodesy.ned_to_geodetic(n, e, d, *HOME)
    back = geodesy.geodetic_to_ned(lat, lon, alt, *HOME)
    assert np.allclose(back, (n, e, d), atol=1e-6)
    # the tangent plane rises above the ellipsoid by about dist^2 / (2 R)
    assert alt == pytest.approx(HOME[2] + 42.0 + (123.4**2 + 567.8**2) / (2 * 6.371e6), abs=2e-3)


@pytest.mark.parametrize("n,e,d", [(0.0, 0.0, 0.0), (100.0, 0.0, -30.0), (-400.0, 900.0, -90.0),
                                   (1500.0, -1200.0, -150.0)])
def test_fast_conversion_matches_pymap3d(n, e, d):
    lat0, lon0 = math.radians(HOME[0]), math.radians(HOME[1])
    lat, lon, alt = geo.ned_to_geodetic_fast(n, e, d, lat0, lon0, HOME[2])
    ref = geodesy.ned_to_geodetic(n, e, d, *HOME)
    # horizontal agreement in metres
    nb, eb, db = geodesy.geodetic_to_ned(math.degrees(lat), math.degrees(lon), alt, *HOME)
    assert math.hypot(nb - n, eb - e) < 1e-4 and abs(db - d) < 1e-4
    assert math.degrees(lat) == pytest.approx(ref[0], abs=1e-10)
    assert math.degrees(lon) == pytest.approx(ref[1], abs=1e-10)
    assert alt == pytest.approx(ref[2], abs=1e-4)
    back = geo.geodetic_to_ned_fast(lat, lon, alt, lat0, lon0, HOME[2])
    assert np.allclose(back, (n, e, d), atol=1e-9)


@pytest.mark.parametrize("n,e", [(5.0, 0.0), (0.0, -7.0), (25.0, 25.0), (-300.0, 120.0),
                                 (700.0, -650.0)])
def test_fast_bearing_distance_matches_geographiclib(n, e):
    lat1, lon1, _ = geodesy.ned_to_geodetic(3.0, -2.0, 0.0, *HOME)
    lat2, lon2, _ = geodesy.ned_to_geodetic(3.0 + n, -2.0 + e, 0.0, *HOME)
    b_ref, d_ref = geodesy.bearing_distance(lat1, lon1, lat2, lon2)
    b, d = geo.bearing_distance_fast(*(math.radians(v) for v in (lat1, lon1, lat2, lon2)))
    assert d == pytest.approx(d_ref, abs=1e-3)
    # 1e-4 rad is 0.1 mm per metre of distance
    assert math.remainder(b - b_ref, 2 * math.pi) == pytest.approx(0.0, abs=1e-4)
    assert d == pytest.approx(math.hypot(n, e), rel=1e-4)


def test_array_conversions_match_the_scalar_reference_and_the_fast_path():
    rng = np.random.default_rng(8)
    ned = rng.uniform([-1500.0, -1500.0, -200.0], [1500.0, 1500.0, 5.0], size=(50, 3))
    lla = geodesy.ned_array_to_geodetic(ned, *HOME)
    assert lla.shape == (50, 3)
    back = geodesy.geodetic_array_to_ned(lla, *HOME)
    assert np.allclose(back, ned, atol=1e-6)
    lat0, lon0 = math.radians(HOME[0]), math.radians(HOME[1])
    for k in (0, 17, 49):
        assert np.allclose(lla[k], geodesy.ned_to_geodetic(*ned[k], *HOME), atol=1e-9)
        fast = geo.geodetic_to_ned_fast(math.radians(lla[k, 0]), math.radians(lla[k, 1]),
                                        lla[k, 2], lat0, lon0, HOME[2])
        assert np.allclose(fast, back[k], atol=1e-6)
