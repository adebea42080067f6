"""Scheduler and headless API: closed-loop flights per controller mode, determinism, bad input."""

import math

import numpy as np
import pytest

from flightplan import trajectory
from vehicle_sim.autopilot.core import CONTROL_DT_S, FlightCore, sd_rows
from vehicle_sim.experiments.scenario import LOG_COLUMNS, Scenario, run_scenario
from vehicle_sim.params.store import ParamStore
from vehicle_sim.plant.params import DEFAULT_GAINS, DEFAULT_VEHICLE, GRAVITY_MPS2, WindParams


def short() -> trajectory.TrajectoryBuilder:
    return trajectory.TrajectoryBuilder((0, 0, -10), v_cr_mps=3, ramp="cos", t_alter_s=3)


@pytest.mark.parametrize("controller,bound_m", [("paper", 0.6), ("feedforward", 0.05)])
def test_short_closed_loop_flight_per_controller_mode(controller, bound_m):
    traj = short().line_by(20, 10, 5).build()
    res = run_scenario(Scenario(traj, controller=controller, sensing="ideal", t_post_s=6.0))
    err = res.position_error()[res.during_trajectory()]
    assert err.max() < bound_m * 3
    assert err.mean() < bound_m
    end = res.true_pos[-1]
    assert np.linalg.norm(end - np.array([20.0, 10.0, -15.0])) < 0.3   # arrived and holds
    assert np.all(np.abs(res.true_euler[:, 0:2]) <= DEFAULT_GAINS.alpha_max_rad + 0.05)


@pytest.mark.parametrize("controller", ["paper", "feedforward"])
def test_z_loss_recovers_altitude_before_the_horizontal_error(controller):
    """S_d moves off north at v_cr (jump ramp) while the vehicle starts 5 m below it: z_loss
    cuts the tilt, so the altitude error falls below e_z^err before the horizontal error has
    stopped growing (with the 30 deg tilt limit this was written for; PX4's 45 deg default
    lets the horizontal error peak sooner)."""
    traj = trajectory.TrajectoryBuilder((0, 0, -10), v_cr_mps=5, ramp="jump", t_alter_s=6).line_by(
        60, 0, 0).build()
    t = np.arange(int(6.0 / CONTROL_DT_S)) * CONTROL_DT_S
    s = traj.sample(t)
    core = FlightCore((0.0, 0.0, -5.0), 0.0, controller=controller, sensing="ideal", seed=1,
                      gains=DEFAULT_GAINS._replace(alpha_max_rad=math.radians(30.0)))
    log = core.advance(sd_rows(s.pos_ned, s.vel_ned, s.acc_ned, s.yaw_rad, s.yaw_rate_radps))
    e_z = np.abs(log[:, LOG_COLUMNS.index("true_d")] - s.pos_ned[:, 2])
    e_h = np.hypot(log[:, LOG_COLUMNS.index("true_n")] - s.pos_ned[:, 0],
                   log[:, LOG_COLUMNS.index("true_e")] - s.pos_ned[:, 1])
    z_loss = log[:, LOG_COLUMNS.index("z_loss")]
    assert z_loss[0] == pytest.approx(1.0 / (5.0 - (DEFAULT_GAINS.e_z_err_m - 1.0)), rel=0.02)
    t_alt = t[np.argmax(e_z < DEFAULT_GAINS.e_z_err_m)]
    t_hor = t[np.argmax(e_h)]                        # the horizontal error starts to shrink
    assert e_z[-1] < DEFAULT_GAINS.e_z_err_m
    assert t_alt < t_hor - 0.2, (t_alt, t_hor)


def test_geocentric_circle_keeps_the_nose_on_the_centre():
    traj = trajectory.TrajectoryBuilder((0, 0, -10), v_cr_mps=3, ramp="cos", t_alter_s=4).circle(
        (15.0, 0.0), turns=0.5, dir=1, geocentric=True).build()
    res = run_scenario(Scenario(traj, controller="feedforward", sensing="ideal"))
    m = res.during_trajectory()
    rel = np.array([15.0, 0.0]) - res.true_pos[m, 0:2]
    bearing = np.arctan2(rel[:, 1], rel[:, 0])
    err = np.degrees(np.abs(np.angle(np.exp(1j * (res.true_euler[m, 2] - bearing)))))
    assert err.mean() < 2.0
    assert np.abs(np.linalg.norm(rel, axis=1) - 15.0).max() < 0.2


def test_same_seed_same_flight_other_seed_other_flight():
    traj = short().line_by(10, 0, 0).build()
    a = run_scenario(Scenario(traj, sensing="full", seed=7, t_post_s=0.5))
    b = run_scenario(Scenario(traj, sensing="full", seed=7, t_post_s=0.5))
    c = run_scenario(Scenario(traj, sensing="full", seed=8, t_post_s=0.5))
    assert np.array_equal(a.log, b.log)
    assert not np.array_equal(a.log, c.log)
    assert a.log.shape[1] == len(LOG_COLUMNS)


def test_wind_pushes_and_the_integral_brings_it_back():
    traj = trajectory.Trajectory([trajectory.Hold((0.0, 0.0, -10.0), 40.0)])
    wind = WindParams(steady_e_mps=4.0, gust_sigma_mps=0.5)
    res = run_scenario(Scenario(traj, controller="paper", sensing="ideal", wind=wind, seed=2))
    t = res.t_s - res.t_traj0_s
    late = t > 30
    assert np.abs(res.true_pos[late, 1]).mean() < 0.5
    assert np.all(np.isfinite(res.log))


def test_take_off_from_the_ground():
    traj = trajectory.TrajectoryBuilder((0, 0, 0), climb_rate_mps=1.5, ramp="cos",
                                t_alter_s=2).line_by(0, 0, 5).build()
    res = run_scenario(Scenario(traj, controller="feedforward", sensing="ideal", t_pre_s=1.0))
    assert res.true_pos[0, 2] == 0.0
    assert res.true_pos[-1, 2] == pytest.approx(-5.0, abs=0.1)


@pytest.mark.parametrize("build,field", [
    (lambda: short().line_by(10, 0, 0, v_cr_mps=-1.0), "v_cr_mps"),
    (lambda: trajectory.Circle((0, 0), 0.0, 1, 1, 0.0, -10.0), "radius_m"),
    (lambda: short().line_to((float("nan"), 0.0, -10.0)), "end_ned"),
    (lambda: short().line_by(10, 0, 0, ramp="sigmoid"), "ramp"),
])
def test_invalid_trajectory_input_names_the_field(build, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        build()


@pytest.mark.parametrize("kwargs,field", [
    ({"controller": "pid"}, "controller"),
    ({"sensing": "perfect"}, "sensing"),
    ({"seed": 1.5}, "seed"),
    ({"t_pre_s": -1.0}, "t_pre_s"),
    ({"home": (95.0, 0.0, 0.0)}, "home"),
    ({"gains": DEFAULT_GAINS._replace(k_p_xy=math.nan)}, "gains.k_p_xy"),
])
def test_invalid_scenario_names_the_field(kwargs, field):
    traj = short().line_by(10, 0, 0).build()
    with pytest.raises(ValueError, match=f"^{field}"):
        run_scenario(Scenario(traj, **kwargs))


def test_mc_rollrate_d_damps_the_roll_rate_loop():
    """MC_ROLLRATE_D set in the param table slows the closed rate loop, (I + S k_d) p_dot =
    S k_p (p_c - p) with S the torque of one unit of normalized torque: a roll step of 0.3 rad
    takes longer to reach 63 % with PX4's largest D (0.01) than without D."""
    def rise_s(gains):
        core = FlightCore((0.0, 0.0, -50.0), 0.0, sensing="ideal", gains=gains, seed=1)
        sd = np.zeros((60, 11))
        sd[:, 2] = -50.0
        thr = DEFAULT_VEHICLE.mass_kg * GRAVITY_MPS2 / math.cos(0.3)
        log = core.advance(sd, attitude_sp=np.array([0.3, 0.0, 0.0, thr]))
        phi = log[:, LOG_COLUMNS.index("true_phi")]
        return log[np.argmax(phi > 0.63 * 0.3), 0] - log[0, 0], phi

    params = ParamStore()
    assert params.get("MC_ROLLRATE_D") == 0.003                # PX4's default
    params.set("MC_ROLLRATE_D", 0.0)
    base_s, base_phi = rise_s(params.controller_gains())
    params.set("MC_ROLLRATE_D", 0.01)
    damped_s, damped_phi = rise_s(params.controller_gains())
    assert damped_s >= base_s + 0.02
    assert np.abs(damped_phi - base_phi).max() > 0.01
