"""Path error: distance of flown points to the desired path's polyline."""

from __future__ import annotations

import numpy as np
import pytest

from flightplan.path_error import distance_to_path, distance_to_path_near


def test_distance_to_path():
    path = np.array([[0.0, 0, 0], [10, 0, 0], [10, 0, 0], [10, 10, 0]])
    pts = np.array([[5.0, 1, 0], [12, 5, 0], [-3, 0, 4], [np.nan, 0, 0]])
    d = distance_to_path(pts, path)
    np.testing.assert_allclose(d[:3], [1.0, 2.0, 5.0])
    assert np.isnan(d[3])
    assert np.isnan(distance_to_path(pts, np.zeros((0, 3)))).all()


def _circle(n: int, turns: float, r: float = 10.0) -> np.ndarray:
    a = np.linspace(0.0, 2 * np.pi * turns, n)
    return np.column_stack([r * np.cos(a), r * np.sin(a), np.zeros(n)])


def test_near_equals_the_whole_path_when_the_vehicle_keeps_up():
    rng = np.random.default_rng(3)
    path = _circle(400, 0.9)
    pts = path + rng.normal(0.0, 0.2, path.shape)
    np.testing.assert_allclose(distance_to_path_near(pts, path, 20),
                               distance_to_path(pts, path), rtol=0, atol=1e-12)


def test_near_is_at_most_the_distance_to_the_setpoint_itself():
    rng = np.random.default_rng(4)
    path = _circle(300, 1.0)
    pts = path + rng.normal(0.0, 3.0, path.shape)
    d = distance_to_path_near(pts, path, 5)
    assert np.all(d <= np.linalg.norm(pts - path, axis=1) + 1e-12)
    assert np.all(d >= distance_to_path(pts, path) - 1e-12)


def test_near_does_not_match_another_part_of_a_path_that_comes_back():
    out = np.column_stack([np.linspace(0, 10, 101), np.zeros(101), np.zeros(101)])
    back = np.column_stack([np.linspace(10, 0, 101), np.full(101, 2.0), np.zeros(101)])
    path = np.vstack([out, back])
    drifted = path.copy()
    drifted[:101, 1] = 2.0            # on the way out, 2 m aside: on the return lane
    assert distance_to_path(drifted[20:80], path).max() < 1e-9
    np.testing.assert_allclose(distance_to_path_near(drifted, path, 10)[20:80], 2.0)


def test_near_checks_its_input():
    with pytest.raises(ValueError, match="same shape"):
        distance_to_path_near(np.zeros((3, 3)), np.zeros((4, 3)), 2)
    with pytest.raises(ValueError, match="window"):
        distance_to_path_near(np.zeros((3, 3)), np.zeros((3, 3)), -1)
    assert distance_to_path_near(np.zeros((0, 3)), np.zeros((0, 3)), 2).size == 0
