"""Ramp terms that tests/unit/flightplan/test_trajectory.py leaves open
(``benchmarks/bench_mutation.py`` deletes each term of ramps.py in turn)."""

import numpy as np
import pytest

from flightplan.trajectory import SpeedProfile


def test_a_jump_ramp_has_no_ramp_time_even_on_a_short_line():
    """The jump is a step (Fig. 5): a 20 m line at 5 m/s is flown at 5 m/s from the first
    instant and takes 4 s, though two 6 s ramps at 5 m/s would need 60 m."""
    prof = SpeedProfile(20.0, 5.0, "jump", 6.0, 6.0)
    assert prof.v_peak_mps == 5.0
    assert prof.duration_s == pytest.approx(4.0)
    s, sd, _ = prof.eval(np.array([0.0, 1.0, 3.999]))
    np.testing.assert_allclose(sd, [5.0, 5.0, 5.0])
    np.testing.assert_allclose(s, [0.0, 5.0, 19.995])
