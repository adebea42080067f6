"""Benchmark: the position failsafes over many seeds, the vehicle process stepped in-process
(no sockets read, no wall clock: as fast as the CPU runs it, deterministic per seed).

Each flight: take off to 10 m, a mission due north at 5 m/s, and 10 s into the leg a fault
injected with MAV_CMD_INJECT_FAILURE's own handler (SYS_FAILURE_EN = 1):

* GPS off: the estimate dead-reckons for EKF2_NOAID_TOUT, then Descend, landed, disarmed.
  Figures: time from the loss to Descend and to disarm, the estimate's horizontal error at
  the Descend (dead-reckoning drift), the true horizontal distance flown from the Descend to
  touchdown, and (no thresholds) the largest true tilt in the Descend and the horizontal
  speed 0.3 m above the ground: a level Descend coasts, slowed by drag alone.
* GPS wrong (every fix 50 m north, QT_GPS_JUMP): the innovation gate rejects the positions.
  Figures over 30 s after the jump: the largest horizontal error of the estimate and the
  largest distance of the true position from the mission's line, and whether the mode
  stayed MISSION.

Writes the "reliability-failsafes" section of benchmarks/RESULTS.md; exits 1 if a threshold
is missed: GPS off: Descend 4-7 s after the loss, disarmed within 30 s, drift at the Descend <= 5 m,
distance flown from the Descend to touchdown within the drag-limited level coast
(``descend_coast_m``: 41-50 m, worked out below from the airframe and the params, not from a
measurement); GPS wrong: estimate error <= 2 m, off the line <= 2 m, still MISSION; on every
seed.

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
from flightplan.settings import NavigatorSettings
from vehicle_sim.commander.sources import DESCEND_KV_PER_S
from vehicle_sim.commander.types import Mode
from vehicle_sim.harness import free_udp_port
from vehicle_sim.plant.params import DEFAULT_VEHICLE, SensorParams, VehicleParams
from vehicle_sim.process import ProcessConfig, VehicleProcess

M = mavlink
HOME = (53.1467, 8.1811, 10.0)
BLOCK = 10                 # controller cycles per step (0.1 s), as vehicle-sim at --speed 10
REL = M.MAV_FRAME_GLOBAL_RELATIVE_ALT
ALT_M = 10.0               # the mission's altitude above home (the ground)
TOUCH_HEIGHT_M = 0.3       # true height (m) of the "touchdown" speed: > a 0.1 s step of sink


NAV = NavigatorSettings()  # the navigation params' defaults (cruise speed, MPC_LAND_SPEED)


def descend_coast_m(v0_mps: float, height_m: float, vp: VehicleParams = DEFAULT_VEHICLE,
                    nav: NavigatorSettings = NAV) -> float:
    """Horizontal distance (m) a Descend covers from ``v0_mps`` at ``height_m`` to touchdown.

    Descend has no horizontal control (PX4's neither: src/modules/flight_mode_manager/tasks/
    Descend/FlightTaskDescend.cpp sets a zero horizontal acceleration, "stay level", and only
    the sink rate MPC_LAND_SPEED), so the vehicle coasts level against its quadratic drag alone:
    m dv/dt = -c_d1 v^2 gives x(T) = m/c_d1 ln(1 + c_d1 v0 T / m). It sinks at MPC_LAND_SPEED,
    reached with the first-order lag 1/DESCEND_KV_PER_S, so touchdown comes after
    T = height / MPC_LAND_SPEED + 1/DESCEND_KV_PER_S; on the ground static friction stops it.
    This bench has no wind; a steady wind w would add about w T of drift to the coast.
    """
    t_s = height_m / nav.land_speed_mps + 1.0 / DESCEND_KV_PER_S
    k = vp.c_d1 / vp.mass_kg
    return math.log1p(k * v0_mps * t_s) / k


# The band for the distance flown while descending, fixed before measuring. At the Descend the
# vehicle flies the mission's cruise speed on the dead-reckoned estimate, 5 m/s, at 10 m: the
# nominal coast is descend_coast_m(5, 10) = 45.4 m. Allowances: the true speed differs from the
# estimate's by its dead-reckoning velocity error after EKF2_NOAID_TOUT (5 s x (0.03 m/s^2
# accelerometer bias + 0.03 m/s^2 from a 3 mrad tilt error) = 0.3 m/s) plus the cruise tracking
# error (0.2 m/s): +-0.5 m/s; the height +-0.5 m (altitude tracking, baro). Band: 40.9-49.8 m.
# (Before, the bound was 40 m, below the nominal coast: wrong; then 55 m from a 17 s descent,
# which counts the time on the ground before the disarm, when the vehicle no longer moves.)
SPEED_ALLOW_MPS = 0.5
HEIGHT_ALLOW_M = 0.5
DESCEND_COAST_MIN_M = descend_coast_m(NAV.v_cr_mps - SPEED_ALLOW_MPS, ALT_M - HEIGHT_ALLOW_M)
DESCEND_COAST_MAX_M = descend_coast_m(NAV.v_cr_mps + SPEED_ALLOW_MPS, ALT_M + HEIGHT_ALLOW_M)
# That band missed one physical term (found when the level Descend first flew, 2026-12-23):
# the accelerometer's horizontal bias b is unobservable in a straight flight, for any filter,
# so the attitude held "level" leans by b / g for the whole descent, and the vehicle moves by
# up to b T^2 / 2 more or less (seed 2: b = 0.074 m/s^2 north, 2.5 sigma, flew 35.8 m; the same
# flight with the bias zeroed flew 41.9 m). Each seed is judged on the band widened by its own
# bias (the simulator knows it; drag makes the true shift smaller, so this is an upper bound).


def bias_allow_m(accel_bias_h_mps2: float, height_m: float = ALT_M,
                 nav: NavigatorSettings = NAV) -> float:
    """The most a horizontal accelerometer bias (m/s^2) moves a level Descend from
    ``height_m``: b T^2 / 2 over its time to touchdown T."""
    t_s = height_m / nav.land_speed_mps + 1.0 / DESCEND_KV_PER_S
    return 0.5 * abs(accel_bias_h_mps2) * t_s**2


#: for a vehicle whose bias is not read: the allowance of a 3-sigma turn-on bias along the track
BIAS_3SIGMA_ALLOW_M = bias_allow_m(3.0 * SensorParams().accel_bias_init_mps2)


def item(seq: int, cmd: int, north_m: float, alt_m: float) -> MissionItem:
    lat, lon, _ = ned_to_geodetic(north_m, 0.0, 0.0, *HOME)
    return MissionItem(seq, cmd, REL, 0, 0, 0, math.nan, lat, lon, alt_m)


def vehicle(seed: int) -> VehicleProcess:
    cfg = ProcessConfig(udp_out=[("127.0.0.1", free_udp_port())], home=HOME, seed=seed,
                        quiet=True)
    p = VehicleProcess(cfg)
    p.params.set("SYS_FAILURE_EN", 1)
    p._store_mission(0, [item(0, M.MAV_CMD_NAV_TAKEOFF, 0.0, ALT_M),
                         item(1, M.MAV_CMD_NAV_WAYPOINT, 600.0, ALT_M)])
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
        bias_h = float(np.hypot(core.sens[3], core.sens[4]))   # accelerometer, body x/y
        drift = float(np.linalg.norm(core.position_ned()[:2] - core.true_position_ned()[:2]))
        at = core.true_position_ned()
        far = tilt = 0.0
        v_touch = math.nan

        def landed() -> bool:
            nonlocal far, tilt, v_touch
            far = max(far, float(np.linalg.norm(core.true_position_ned()[:2] - at[:2])))
            if math.isnan(v_touch):
                # down to TOUCH_HEIGHT_M: the true tilt (PX4's Descend holds the
                # attitude level), then the horizontal speed there, just before touchdown
                phi, theta, _ = core.true_euler()
                tilt = max(tilt, math.degrees(math.hypot(phi, theta)))
                if core.true_position_ned()[2] > -TOUCH_HEIGHT_M:
                    v_touch = float(np.linalg.norm(core.true_velocity_ned()[:2]))
            return not c.armed

        step(p, 60.0, landed)
        return {"descend_s": t_fs - t0, "disarm_s": core.t_s - t0, "drift_m": drift,
                "descent_travel_m": far, "disarmed": not c.armed, "descend_tilt_deg": tilt,
                "touchdown_speed_mps": v_touch, "bias_allow_m": bias_allow_m(bias_h)}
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
           ("GPS off: distance flown while descending (m), min..max",
            f"{fmt(min(r['descent_travel_m'] for r in off))}.."
            f"{fmt(max(r['descent_travel_m'] for r in off))}",
            f"{fmt(DESCEND_COAST_MIN_M)}..{fmt(DESCEND_COAST_MAX_M)} +- bT^2/2 (<= "
            f"{fmt(max(r['bias_allow_m'] for r in off))})",
            all(DESCEND_COAST_MIN_M - r["bias_allow_m"] <= r["descent_travel_m"]
                <= DESCEND_COAST_MAX_M + r["bias_allow_m"] for r in off)),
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
                ("GPS off", "true tilt in the Descend, max (deg)", span(off, "descend_tilt_deg")),
                ("GPS off", "horizontal speed 0.3 m above the ground (m/s)",
                 span(off, "touchdown_speed_mps")),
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
