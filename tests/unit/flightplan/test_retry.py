"""``flightplan.retry.RetryTimer``: the spec's timeout until a round trip is measured, then the
estimate within [floor, ceiling], backed off from a step's third try, slower links learnt from
ambiguous replies."""

import math

import pytest

from flightplan.retry import MAX_BACKOFF, RetryTimer


def test_the_ceiling_until_a_sample_then_the_estimate_within_the_bounds():
    t = RetryTimer(0.01, 0.25)
    assert t.timeout_s() == 0.25 and t.timeout_s(1.5) == 1.5
    for _ in range(20):
        t.sample(0.001)
    assert t.timeout_s() == pytest.approx(0.01)               # the floor
    for _ in range(50):
        t.sample(0.4)
    assert t.timeout_s() == 0.25                               # never past the ceiling


def test_backoff_starts_at_the_third_try_and_is_capped():
    t = RetryTimer(0.01, 10.0)
    for _ in range(30):
        t.sample(0.05)
    base = t.timeout_s()
    assert base == pytest.approx(0.05, rel=0.05)
    assert [t.timeout_s(tries=k) / base for k in (1, 2, 3, 4, 5, 9)] == \
        pytest.approx([1, 1, 2, 4, MAX_BACKOFF, MAX_BACKOFF])


def test_a_slower_link_is_learnt_from_lower_bounds_only_upwards():
    t = RetryTimer(0.01, 1.0)
    for _ in range(10):
        t.sample(0.01)
    before = t.srtt_s
    t.lower_bound(0.001)                                       # shorter: says nothing
    assert t.srtt_s == before
    for _ in range(30):
        t.lower_bound(0.2)
    assert t.srtt_s > 0.15


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_bad_samples_are_ignored(bad):
    t = RetryTimer(0.01, 0.25)
    t.sample(bad)
    assert t.srtt_s is None
