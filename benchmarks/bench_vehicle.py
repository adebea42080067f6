"""Benchmark: the vehicle process's cost and timing (issue 3).

* CPU at --speed 1 while flying (armed, holding at 10 m), streaming to two links: <= 10 % of
  one core; the same with the onboard ULog written (``--log-dir``).
* At --speed 20 the simulated clock (time_boot_ms seen by a client) keeps within 5 % of
  20x wall time while streaming to two links, with the ULog written too.
* A 500-item mission uploads through MAVSDK (Mission Raw plugin) in under 2 s.

Prints the checks, writes JSON to out/bench/vehicle.json and the figures to the "vehicle"
section of benchmarks/RESULTS.md; exits 1 if a target is missed.

    .venv/bin/python benchmarks/bench_vehicle.py
"""

from __future__ import annotations

import asyncio
import json
import os
import sys
import tempfile
import time

import flightplan  # noqa: F401  (sets MAVLINK20 before pymavlink's mavutil loads)

# isort: split
from pymavlink import mavutil
from results_md import fmt, markdown_table, write_section

from vehicle_sim.harness import Gcs, vehicle_process

M = mavutil.mavlink
NAN = float("nan")


def cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def take_off(gcs: Gcs, alt_m: float) -> None:
    assert gcs.wait("SYS_STATUS", 60, cond=lambda m: m.onboard_control_sensors_health
                    & M.MAV_SYS_STATUS_PREARM_CHECK), "not armable"
    home = gcs.wait("HOME_POSITION", 30)
    assert home is not None, "no HOME_POSITION"
    assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    alt_amsl_m = home.altitude / 1000.0 + alt_m
    assert gcs.command(M.MAV_CMD_NAV_TAKEOFF, NAN, NAN, NAN, NAN, NAN, NAN,
                       alt_amsl_m).result == 0
    assert gcs.wait("GLOBAL_POSITION_INT", 120, cond=lambda m: m.relative_alt > alt_m * 950)


def bench_cpu_speed1(*extra: str) -> dict:
    with vehicle_process(*extra, speed=1.0, ports=2) as (proc, ports):
        gcs = Gcs(ports[0])
        other = Gcs(ports[1])
        take_off(gcs, 5.0)
        window = 20.0
        c0, w0 = cpu_seconds(proc.pid), time.monotonic()
        end = w0 + window
        while time.monotonic() < end:
            gcs.wait("HEARTBEAT", 1.0)
            other.conn.recv_match(blocking=False)
        cpu = (cpu_seconds(proc.pid) - c0) / (time.monotonic() - w0)
        gcs.close()
        other.close()
    return {"cpu_fraction_of_one_core": cpu, "window_s": window}


def bench_speed20(*extra: str) -> dict:
    with vehicle_process(*extra, speed=20.0, ports=2) as (proc, ports):
        gcs = Gcs(ports[0])
        other = Gcs(ports[1])
        take_off(gcs, 5.0)
        first = gcs.wait("ATTITUDE", 5)
        w0 = time.monotonic()
        end = w0 + 10.0
        last = first
        n_other = 0
        while time.monotonic() < end:
            m = gcs.wait("ATTITUDE", 1.0)
            if m is not None:
                last, w1 = m, time.monotonic()
            while other.conn.recv_match(blocking=False) is not None:
                n_other += 1
        ratio = (last.time_boot_ms - first.time_boot_ms) / 1000.0 / (w1 - w0)
        gcs.close()
        other.close()
    return {"sim_per_wall": ratio, "target": 20.0, "error": abs(ratio - 20.0) / 20.0,
            "messages_on_second_link": n_other}


async def _mavsdk_upload(port: int, n: int) -> float:
    from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
    from mavsdk.asyncio.plugins.mission_raw import MissionItem, MissionRawAsync

    config = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
    async with Mavsdk(config) as mavsdk:
        await mavsdk.add_any_connection(f"udpin://0.0.0.0:{port}")
        system = await mavsdk.first_autopilot(20.0)
        mission = MissionRawAsync(system)
        items = []
        for i in range(n):
            items.append(MissionItem(seq=i, frame=6, command=16, current=1 if i == 0 else 0,
                                     autocontinue=1, param1=0, param2=0.5, param3=0,
                                     param4=float("nan"), x=int((53.1467 + 1e-5 * i) * 1e7),
                                     y=int(8.1811 * 1e7), z=10.0, mission_type=0))
        t0 = time.perf_counter()
        await mission.upload_mission(items)
        seconds = time.perf_counter() - t0
        back = await mission.download_mission()
        if len(back) != n:
            raise RuntimeError(f"uploaded {n} items, downloaded {len(back)}")
        return seconds


def bench_upload500() -> dict:
    with vehicle_process(speed=1.0, ports=1) as (proc, ports):
        seconds = asyncio.run(_mavsdk_upload(ports[0], 500))
    return {"upload_500_items_s": seconds}


def main() -> int:
    with tempfile.TemporaryDirectory() as log_dir:
        ulog = ("--log-dir", log_dir)
        results = {"speed1_cpu": bench_cpu_speed1(), "speed20": bench_speed20(),
                   "speed1_cpu_ulog": bench_cpu_speed1(*ulog),
                   "speed20_ulog": bench_speed20(*ulog), "upload500": bench_upload500()}
    checks = [
        ("CPU at --speed 1, flying, two links (fraction of one core)",
         results["speed1_cpu"]["cpu_fraction_of_one_core"], "<= 0.10",
         results["speed1_cpu"]["cpu_fraction_of_one_core"] <= 0.10),
        ("the same, writing the onboard ULog (--log-dir)",
         results["speed1_cpu_ulog"]["cpu_fraction_of_one_core"], "<= 0.10",
         results["speed1_cpu_ulog"]["cpu_fraction_of_one_core"] <= 0.10),
        ("--speed 20: simulated / wall time", results["speed20"]["sim_per_wall"],
         "20 +- 5 %", results["speed20"]["error"] <= 0.05),
        ("--speed 20 writing the onboard ULog: simulated / wall time",
         results["speed20_ulog"]["sim_per_wall"], "20 +- 5 %",
         results["speed20_ulog"]["error"] <= 0.05),
        ("500-item mission upload through MAVSDK (s)",
         results["upload500"]["upload_500_items_s"], "< 2", results["upload500"][
             "upload_500_items_s"] < 2.0),
    ]
    for name, value, target, ok in checks:
        print(f"{'PASS' if ok else 'FAIL'}  {name:<62} {value:8.3f}  ({target})")
    os.makedirs("out/bench", exist_ok=True)
    with open("out/bench/vehicle.json", "w") as fh:
        json.dump(results, fh, indent=2)
    rows = [(name, fmt(value), target, "pass" if ok else "**FAIL**")
            for name, value, target, ok in checks]
    body = ("Vehicle process (`benchmarks/bench_vehicle.py`):\n\n"
            + markdown_table(("check", "measured", "target", ""), rows))
    print(f"wrote {write_section('vehicle', body)}")
    return 0 if all(c[3] for c in checks) else 1


if __name__ == "__main__":
    sys.exit(main())
