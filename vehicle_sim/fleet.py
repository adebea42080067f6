"""`vehicle-sim --count N`: N vehicles, one process each, as PX4's sitl_multiple_run.sh starts
N PX4 instances.

Vehicle i (0-based) is instance i: system id 1 + i (or --sysid + i), its API/offboard link
to 127.0.0.1:14540 + i from local port 14580 + i, and its ground-station link to
127.0.0.1:14550 from local port 18570 + i, so one ground station listening on 14550 sees
them all (PX4's ports). With --udp-out every vehicle sends to the given ports. Vehicles
start ``spacing_m`` apart, in a row to the east of --home (each vehicle's home and the
origin of its local frame), and keep their params and missions in DIR/instance_i of
--state-dir.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import signal
import sys
from pathlib import Path

from flightplan.geodesy import ned_to_geodetic
from vehicle_sim.process import ProcessConfig

__all__ = ["MAX_COUNT", "DEFAULT_SPACING_M", "fleet_configs", "run_fleet"]

MAX_COUNT = 100               # ports 14540 + i and instance numbers stay PX4's
DEFAULT_SPACING_M = 5.0


def fleet_configs(cfg: ProcessConfig, count: int,
                  spacing_m: float = DEFAULT_SPACING_M) -> list[ProcessConfig]:
    """The configuration of each of ``count`` vehicles (instances cfg.instance + i)."""
    if not 1 <= count <= MAX_COUNT:
        raise ValueError(f"--count: must be in 1..{MAX_COUNT} (got {count})")
    if not 0.0 <= spacing_m <= 10_000.0:
        raise ValueError(f"--spacing: must be in 0..10000 m (got {spacing_m})")
    if cfg.instance + count > MAX_COUNT:
        raise ValueError(f"--instance {cfg.instance} + --count {count}: more than "
                         f"{MAX_COUNT} instances")
    out = []
    lat0, lon0, alt0 = cfg.home
    for i in range(count):
        lat, lon, alt = ned_to_geodetic(0.0, i * spacing_m, 0.0, lat0, lon0, alt0)
        out.append(dataclasses.replace(
            cfg, instance=cfg.instance + i, home=(float(lat), float(lon), float(alt)),
            seed=cfg.seed + i,
            state_dir=str(Path(cfg.state_dir) / f"instance_{cfg.instance + i}")
            if cfg.state_dir else None,
            log_dir=str(Path(cfg.log_dir) / f"instance_{cfg.instance + i}")
            if cfg.log_dir else None))
    return out


def _child(cfg: ProcessConfig) -> None:
    from vehicle_sim.process import main_process

    sys.exit(main_process(cfg))


def run_fleet(configs: list[ProcessConfig]) -> int:
    """Start one process per vehicle and wait for all; SIGINT/SIGTERM stop them all. The
    exit code is the worst of theirs."""
    ctx = multiprocessing.get_context("fork")
    procs = [ctx.Process(target=_child, args=(c,), name=f"vehicle-{c.instance}")
             for c in configs]
    stopping = False

    def stop(signum, _frame) -> None:
        nonlocal stopping
        stopping = True
        for p in procs:
            if p.is_alive() and p.pid is not None:
                p.terminate()

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, stop)
    for p in procs:
        p.start()
    codes = []
    for p in procs:
        p.join()
        codes.append(p.exitcode or 0)
    if stopping:
        return 0
    worst = 0
    for c in codes:            # a negative code is a child killed by a signal: a failure
        if c:
            worst = max(worst, c if c > 0 else 1)
    return worst
