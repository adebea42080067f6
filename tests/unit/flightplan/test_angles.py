"""flightplan.angles (numpy reference) against the simulator's numba fast paths."""

import math

import numpy as np
import pytest

from flightplan import angles
from flightplan.extras import missing_extra

if missing_extra("sim"):        # `make test-gcs`: gcs installed without the simulator
    pytest.skip(missing_extra("sim"), allow_module_level=True)

from vehicle_sim.autopilot.control import wrap_pi  # noqa: E402
from vehicle_sim.autopilot.estimation import euler_to_quat as euler_to_quat_fast  # noqa: E402


def test_wrap_angle_agrees_with_the_numba_wrap_and_keeps_pi():
    a = np.random.default_rng(8).uniform(-20.0, 20.0, 200)
    ref = angles.wrap_angle(a)
    assert np.all((ref > -math.pi) & (ref <= math.pi))
    assert np.allclose(ref, [wrap_pi(float(x)) for x in a], atol=1e-12)
    assert float(angles.wrap_angle(math.pi)) == math.pi
    assert float(angles.wrap_angle(-math.pi)) == math.pi


def test_euler_quaternion_round_trip_and_fast_path_agreement():
    rng = np.random.default_rng(8)
    e = np.column_stack([rng.uniform(-1.2, 1.2, 100), rng.uniform(-1.4, 1.4, 100),
                         rng.uniform(-math.pi, math.pi, 100)])
    q = angles.euler_to_quat(e)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert np.allclose(angles.quat_to_euler(q), e, atol=1e-9)
    for k in (0, 42, 99):
        assert np.allclose(euler_to_quat_fast(*e[k]), q[k], atol=1e-12)
