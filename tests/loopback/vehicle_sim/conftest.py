"""Fixtures the vehicle process's loopback tests share. A module that needs the vehicle started
otherwise (another home, speed or state directory) defines its own ``vehicle``."""

from __future__ import annotations

from collections.abc import Iterator
from subprocess import Popen

import pytest

from vehicle_sim.harness import Gcs, vehicle_process


@pytest.fixture
def vehicle() -> Iterator[tuple[Popen, Gcs]]:
    """A fresh vehicle-sim at 10x speed (its default home) and a pymavlink ground station that
    has heard its heartbeat."""
    with vehicle_process(speed=10.0) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None, "no heartbeat from vehicle-sim"
        yield proc, gcs
        gcs.close()
