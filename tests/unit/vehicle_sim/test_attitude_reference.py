"""What the attitude filter holds the accelerometer against (``autopilot/estimation.py``): gravity
at rest, with the gyro reading its own bias; the GPS kinematic acceleration taken at the
receiver's own time; in flight without GPS, the airframe's thrust-and-drag model. And the
GPS-loss Descend that makes level (issue 16): a coast against drag, not a braking tilt."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from flightplan.mission import LAND_BELOW_GROUND_M
from flightplan.trajectory import TrajectoryBuilder
from vehicle_sim.autopilot import estimation as est_mod
from vehicle_sim.autopilot.core import CONTROL_DT_S, PHYSICS_RATE_HZ, FlightCore, sd_rows
from vehicle_sim.commander.sources import DescendSource
from vehicle_sim.commander.types import VehicleStatus
from vehicle_sim.experiments.scenario import Scenario, run_scenario
from vehicle_sim.plant.params import DEFAULT_SENSORS, DEFAULT_VEHICLE, GRAVITY_MPS2

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import bench_failsafes  # noqa: E402  (the descent band, worked out from the airframe)

SEEDS = (1, 2, 3, 4, 5)
CRUISE_MPS = 5.0
ALT_M = 10.0


def _rows(st) -> np.ndarray:
    return sd_rows(st.pos_ned, st.vel_ned, st.acc_ned, st.yaw_rad, st.yaw_rate_radps)


def _status(core: FlightCore) -> VehicleStatus:
    return VehicleStatus(core.t_s, core.position_ned(), core.velocity_ned(),
                         float(core.euler()[2]), core.on_ground(), True)


def test_gyro_bias_is_read_at_rest():
    """Disarmed on the ground the gyro reads its own bias (PX4 ekf2 ZeroGyroUpdate). After 3 s
    (1 s to count as at rest, then 2 s of samples) the estimate is the mean of 1000 samples:
    within 3 sigma of their noise plus the bias's random walk over the 3 s."""
    sp = DEFAULT_SENSORS
    n = (3.0 - est_mod.REST_HOLD_S) * PHYSICS_RATE_HZ
    tol = 3.0 * (sp.gyro_noise_radps / math.sqrt(n)
                 + sp.gyro_bias_walk_radps_sqrt_s * math.sqrt(3.0))
    still = TrajectoryBuilder((0.0, 0.0, 0.0)).hold(3.0).build()
    for seed in SEEDS:
        core = FlightCore((0.0, 0.0, 0.0), 0.0, seed=seed)
        core.advance(_rows(still.sample(np.arange(300) * CONTROL_DT_S)), armed=False)
        err = core.est[est_mod.GBIAS:est_mod.GBIAS + 3] - core.sens[0:3]
        assert np.all(np.abs(err) < tol), f"seed {seed}: gyro bias off by {err} rad/s"


def test_acceleration_is_not_read_as_tilt():
    """The cos ramp to 5 m/s in 4 s peaks at pi/2 * 5/4 = 2 m/s^2, an 11 deg tilt. Held
    against a GPS acceleration t_p (0.5 s) and a low-pass old, the present specific force read
    the ramp as some 2.5 deg of pitch error; compared at the receiver's own time the pitch
    error moves by less than a tenth of the ramp's tilt. (15 s of hover first: the gyro bias
    is learned, so only the reference is judged.)"""
    t_alter_s = 4.0
    ramp_tilt_deg = math.degrees(math.atan(0.5 * math.pi * CRUISE_MPS / t_alter_s / GRAVITY_MPS2))
    traj = TrajectoryBuilder((0, 0, -ALT_M), v_cr_mps=CRUISE_MPS, ramp="cos",
                             t_alter_s=t_alter_s).line_by(120, 0, 0).build()
    for seed in SEEDS:
        res = run_scenario(Scenario(traj, controller="feedforward", sensing="shadow", seed=seed,
                                    t_pre_s=15.0))
        t = res.t_s - res.t_traj0_s
        pitch_err = np.degrees(res.est_euler[:, 1] - res.true_euler[:, 1])
        before = pitch_err[(t > -2.0) & (t < 0.0)].mean()
        moved = np.abs(pitch_err[(t >= 0.0) & (t <= t_alter_s + 2.0)] - before).max()
        assert moved < 0.1 * ramp_tilt_deg, f"seed {seed}: the ramp moved the pitch error " \
            f"{moved:.2f} deg"


def _gps_loss_descend(seed: int) -> dict:
    """Take off from rest, fly north at 5 m/s at 10 m, GPS off 12 s into the leg; on the
    dead-reckoned estimate until the position counts as lost (EKF2_NOAID_TOUT), then PX4's
    Descend (level, the sink rate on the estimate) to the ground, as the commander flies it."""
    core = FlightCore((0.0, 0.0, 0.0), 0.0, controller="feedforward", sensing="full", seed=seed)
    still = TrajectoryBuilder((0.0, 0.0, 0.0)).hold(3.0).build()
    core.advance(_rows(still.sample(np.arange(300) * CONTROL_DT_S)), armed=False)
    traj = TrajectoryBuilder((0, 0, 0), v_cr_mps=CRUISE_MPS, ramp="cos", t_alter_s=4).line_by(
        0, 0, ALT_M).line_by(400, 0, 0).build()
    t0 = core.t_s

    def fly(until, limit_s: float) -> bool:
        end = core.t_s + limit_s
        while core.t_s < end:
            core.advance(_rows(traj.sample(core.t_s - t0 + np.arange(10) * CONTROL_DT_S)))
            if until():
                return True
        return False

    assert fly(lambda: core.true_position_ned()[0] > 30.0, 60.0), "the leg did not start"
    fly(lambda: False, 12.0)
    core.gps.off = True
    assert fly(lambda: not core.position_valid(), 15.0), "the position never counted as lost"
    src = DescendSource(_status(core), 0.7, LAND_BELOW_GROUND_M)
    at = core.true_position_ned()
    full_thrust_n = 2.0 * core.vehicle.mass_kg * GRAVITY_MPS2
    far = tilt = 0.0
    while not core.on_ground() and core.t_s - src.t0_s < 40.0:
        st = _status(core)
        roll, pitch, yaw, thrust = src.attitude(st)
        core.advance(_rows(src.sample(core.t_s + np.arange(10) * CONTROL_DT_S, st)),
                     attitude_sp=np.array([roll, pitch, yaw, thrust * full_thrust_n]))
        far = max(far, float(np.linalg.norm(core.true_position_ned()[:2] - at[:2])))
        if core.t_s - src.t0_s > 1.0 and -core.true_position_ned()[2] > 0.3:
            phi, theta, _ = core.true_euler()      # after the first second's levelling
            tilt = max(tilt, math.degrees(math.hypot(phi, theta)))
    assert core.on_ground(), "the Descend did not reach the ground"
    return {"far_m": far, "tilt_deg": tilt, "accel_bias_n": float(core.sens[3])}


@pytest.mark.parametrize("seed", SEEDS)
def test_gps_loss_descend_coasts_level_against_drag(seed):
    """Taking the coast's drag deceleration for gravity tilted the vehicle back towards the
    drag tilt atan(c_d v^2 / (m g)) (2.9 deg at 5 m/s) and braked it to 16-43 m; held level it
    coasts against drag alone: the true tilt stays below half the drag tilt, and the distance
    flown is bench_failsafes' band for a level coast (5 +- 0.5 m/s from 10 +- 0.5 m), widened by
    the one thing no estimator can know here: the accelerometer's bias along the track
    (unobservable in a straight flight) tilts the level hold by b / g and moves the vehicle
    b T^2 / 2 over the descent's T."""
    r = _gps_loss_descend(seed)
    vp = DEFAULT_VEHICLE
    drag_tilt_deg = math.degrees(math.atan(vp.c_d1 * CRUISE_MPS**2 / (vp.mass_kg * GRAVITY_MPS2)))
    assert r["tilt_deg"] < 0.5 * drag_tilt_deg, f"true tilt {r['tilt_deg']:.2f} deg"
    bias_m = bench_failsafes.bias_allow_m(r["accel_bias_n"], ALT_M)
    lo = bench_failsafes.DESCEND_COAST_MIN_M - bias_m
    hi = bench_failsafes.DESCEND_COAST_MAX_M + bias_m
    assert lo <= r["far_m"] <= hi, f"flew {r['far_m']:.1f} m descending (level coast {lo:.1f}-" \
        f"{hi:.1f} m)"
