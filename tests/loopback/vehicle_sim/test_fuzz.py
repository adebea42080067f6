"""A fuzz campaign at a real vehicle process (``vehicle_sim.experiments.fuzz_campaign``):
3·10^4 seeded hostile frames on the ground station's link at ``--speed 1``; the vehicle does not
crash, sends no NaN, keeps its heartbeat (no gap over 1.5 s) and accepts a mission upload right
after. The full 10^6 frames: ``benchmarks/bench_fuzz.py``."""

import pytest

from vehicle_sim.experiments.fuzz_campaign import run_campaign


@pytest.mark.parametrize("seed", [3])
def test_fuzz_campaign_at_a_vehicle_process(seed):
    r = run_campaign(30_000, seed=seed, speed=1.0)
    assert r.frames >= 30_000 and r.probe_timeouts == 0
    assert not r.crashed and not r.traceback, r.traceback_text
    assert r.nan_fields == {}
    assert r.heartbeats >= 3
    assert r.max_heartbeat_gap_s <= 1.5
    assert r.upload_after == "ACCEPTED"
