"""Scripted offboard flights: `gcs fly --offboard` streams every mission in missions/ to
vehicle-sim over loopback (one vehicle per module, so only one simulator runs at a time)."""

import pytest

from vehicle_sim.harness import vehicle_process

from .test_fly import MISSIONS, OFFBOARD_SPEED, fly_and_check


@pytest.fixture(scope="module")
def offboard_vehicle():
    with vehicle_process(speed=OFFBOARD_SPEED, seed=3) as (proc, ports):
        yield proc, f"udpin:127.0.0.1:{ports[0]}"


@pytest.mark.parametrize("path", MISSIONS, ids=[m.stem for m in MISSIONS])
def test_fly_every_mission_in_offboard_mode(offboard_vehicle, tmp_path, path):
    fly_and_check(offboard_vehicle[1], tmp_path, path, "offboard")
