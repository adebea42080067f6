"""Benchmark: the position failsafes over many seeds, the vehicle process stepped in-process
(no sockets read, no wall clock: as fast as the CPU runs it, deterministic per seed).

Each flight: take off to 10 m, a mission due north at 5 m/s, and 10 s into the leg a fault
injected with MAV_CMD_INJECT_FAILURE's own handler (SYS_FAILURE_EN = 1):

* GPS off: the estimate dead-reckons for EKF2_NOAID_TOUT, then Descend, landed, disarmed.
  Figures: time from the loss to Descend and to disarm, the estimate's horizontal error at
  the Descend (dead-reckoning drift), the true horizontal distance flown from the Descend to
  touchdown.
* GPS wrong (every fix 50 m north, QT_GPS_JUMP): the innovation gate rejects the positions.
  Figures over 30 s after the jump: the largest horizontal error of the estimate and the
  largest distance of the true position from the mission's line, and whether the mode
  stayed MISSION.

Writes the "reliability-failsafes" section of benchmarks/RESULTS.md; exits 1 if a threshold
is missed: GPS off: Descend 4-7 s after the loss, disarmed within 30 s, drift at the Descend <= 5 m,
distance flown while descending <= 55 m (Descend has no horizontal control, as PX4's: a level
coast from 5 m/s against this airframe's drag, m/c_d ln(1 + c_d v0 T / m), covers 50 m in
the 17 s of the descent); GPS wrong: estimate error <= 2 m, off the line
<= 2 m, still MISSION; on every seed.

    .venv/bin/python benchmarks/bench_failsafes.py [--seeds N]
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from pymavlink.dialects.v20 import common as mavlink
from results_md import fmt, markdown_table, write_section

from flightplan.geodesy import ned_to_geodetic
from flightplan.mission import MissionItem
from vehicle_sim.commander.types import Mode
from vehicle_sim.harness import free_udp_port
from vehicle_sim.process import ProcessConfig, VehicleProcess

M = mavlink
HOME = (53.1467, 8.1811, 10.0)
BLOCK = 10                 # controller cycles per step (0.1 s), as vehicle-sim at --speed 10
REL = M.MAV_FRAME_GLOBAL_RELATIVE_ALT
DESCEND_COAST_MAX_M = 55.0  # a level coast from 5 m/s for the 17 s of a descent (module doc)


def item(seq: int, cmd: int, north_m: float, alt_m: float) -> MissionItem:
    lat, lon, _ = ned_to_geodetic(north_m, 0.0, 0.0, *HOME)
    return MissionItem(seq, cmd, REL, 0, 0, 0, math.nan, lat, lon, alt_m)


def vehicle(seed: int) -> VehicleProcess:
    cfg = ProcessConfig(udp_out=[("127.0.0.1", free_udp_port())], home=HOME, seed=seed,
                        quiet=True)
    p = VehicleProcess(cfg)
    p.params.set("SYS_FAILURE_EN", 1)
    p._store_mission(0, [item(0, M.MAV_CMD_NAV_TAKEOFF, 0.0, 10.0),
                         item(1, M.MAV_CMD_NAV_WAYPOINT, 600.0, 10.0)])
    return p


def step(p: VehicleProcess, seconds: float, until=None) -> bool:
    end = p.core.t_s + seconds
    while p.core.t_s < end:
        p.step_block(BLOCK)
        if until is not None and until():
            return True
    return until is None


def airborne_on_the_leg(p: VehicleProcess) -> None:
    c = p.commander
    assert step(p, 60.0, lambda: c.prearm_failure() == ""), "never armable"
    assert c.set_mode(Mode.MISSION)[0].value == "accepted"
    assert c.arm()[0].value == "accepted"
    assert step(p, 60.0, lambda: p.core.position_ned()[0] > 30.0), "mission did not go"
    step(p, 10.0)


def gps_off(seed: int) -> dict:
    p = vehicle(seed)
    try:
        airborne_on_the_leg(p)
        c, core = p.commander, p.core
        t0 = core.t_s
        assert p._inject_failure(M.FAILURE_UNIT_SENSOR_GPS, M.FAILURE_TYPE_OFF, 0) == \
            M.MAV_RESULT_ACCEPTED
        step(p, 15.0, lambda: c.mode == Mode.LAND)
        t_fs = core.t_s
        drift = float(np.linalg.norm(core.position_ned()[:2] - core.true_position_ned()[:2]))
        at = core.true_position_ned()
        far = 0.0

        def landed() -> bool:
            nonlocal far
            far = max(far, float(np.linalg.norm(core.true_position_ned()[:2] - at[:2])))
            return not c.armed

        step(p, 60.0, landed)
        return {"descend_s": t_fs - t0, "disarm_s": core.t_s - t0, "drift_m": drift,
                "descent_travel_m": far, "disarmed": not c.armed}
    finally:
        p.endpoint.close()


def gps_wrong(seed: int) -> dict:
    p = vehicle(seed)
    try:
        p.params.set("QT_GPS_JUMP", 50.0)
        airborne_on_the_leg(p)
        c, core = p.commander, p.core
        assert p._inject_failure(M.FAILURE_UNIT_SENSOR_GPS, M.FAILURE_TYPE_WRONG, 0) == \
            M.MAV_RESULT_ACCEPTED
        err = side = 0.0
        modes = set()

        def watch() -> bool:
            nonlocal err, side
            err = max(err, float(np.linalg.norm(core.position_ned()[:2]
                                                 - core.true_position_ned()[:2])))
            side = max(side, abs(float(core.true_position_ned()[1])))
            modes.add(c.mode)
            return False

        step(p, 30.0, watch)
        return {"est_err_m": err, "off_line_m": side, "stayed_mission": modes == {Mode.MISSION},
                "rejected": core.kf.rejected}
    finally:
        p.endpoint.close()


def checks(off: list[dict], wrong: list[dict]) -> list[tuple[str, float, str, bool]]:
    out = [("GPS off: Descend after the loss (s), max", max(r["descend_s"] for r in off),
            "4..7", all(4.0 <= r["descend_s"] <= 7.0 for r in off)),
           ("GPS off: disarmed after the loss (s), max", max(r["disarm_s"] for r in off),
            "<= 30", all(r["disarmed"] and r["disarm_s"] <= 30.0 for r in off)),
           ("GPS off: dead-reckoning drift at the Descend (m), max",
            max(r["drift_m"] for r in off), "<= 5", all(r["drift_m"] <= 5.0 for r in off)),
           ("GPS off: distance flown while descending (m), max",
            max(r["descent_travel_m"] for r in off), "<= 55",
            all(r["descent_travel_m"] <= DESCEND_COAST_MAX_M for r in off)),
           ("GPS wrong: estimate error (m), max", max(r["est_err_m"] for r in wrong), "<= 2",
            all(r["est_err_m"] <= 2.0 for r in wrong)),
           ("GPS wrong: off the mission line (m), max", max(r["off_line_m"] for r in wrong),
            "<= 2", all(r["off_line_m"] <= 2.0 for r in wrong)),
           ("GPS wrong: stayed in MISSION (seeds)", sum(r["stayed_mission"] for r in wrong),
            f"{len(wrong)}", all(r["stayed_mission"] for r in wrong))]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    n = ap.parse_args(argv).seeds
    off = [gps_off(s) for s in range(1, n + 1)]
    wrong = [gps_wrong(s) for s in range(1, n + 1)]
    cs = checks(off, wrong)
    for name, value, target, passed in cs:
        print(f"{'PASS' if passed else 'FAIL'}  {name:<56} {fmt(value):>8}  ({target})")

    def span(rows: list[dict], key: str) -> str:
        v = [r[key] for r in rows]
        return f"{fmt(min(v))} .. {fmt(max(v))} (mean {fmt(sum(v) / len(v))})"

    body = (f"Position failsafes (`benchmarks/bench_failsafes.py`, {n} seeds, the vehicle process "
            "stepped in-process; a mission due north at 5 m/s, the fault injected with "
            "MAV_CMD_INJECT_FAILURE 10 s into the leg):\n\n"
            + markdown_table(("fault", "figure", "over the seeds"), [
                ("GPS off", "Descend after the loss (s)", span(off, "descend_s")),
                ("GPS off", "disarmed after the loss (s)", span(off, "disarm_s")),
                ("GPS off", "dead-reckoning drift at the Descend (m)", span(off, "drift_m")),
                ("GPS off", "distance flown while descending (m)",
                 span(off, "descent_travel_m")),
                ("GPS 50 m jump", "estimate error, 30 s (m)", span(wrong, "est_err_m")),
                ("GPS 50 m jump", "true position off the line, 30 s (m)",
                 span(wrong, "off_line_m")),
                ("GPS 50 m jump", "fixes rejected by the gate", span(wrong, "rejected"))])
            + f"\nThresholds (see `bench_failsafes.py`): {sum(c[3] for c in cs)} of {len(cs)} "
            "met.\n")
    print(f"wrote {write_section('reliability-failsafes', body)}")
    return 0 if all(c[3] for c in cs) else 1


if __name__ == "__main__":
    sys.exit(main())
