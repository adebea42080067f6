"""The paper's section VII findings in ``vehicle_sim.experiments.reproduce``.

The findings are checked on the reproduction's own experiments (paper controller, ideal
sensing, as the paper's simulations), flown through the library: a few seconds in all. The
`vehicle-sim reproduce` command (its table, JSON and plots) is in
``tests/loopback/vehicle_sim/test_reproduce.py``.
"""

import math

import numpy as np
import pytest

from vehicle_sim.experiments.reproduce import PAPER_TABLE1_M, experiments, figures
from vehicle_sim.experiments.scenario import Scenario, run_scenario
from vehicle_sim.plant.params import DEFAULT_ESTIMATOR, DEFAULT_SENSORS

CONTINUOUS = ("x", "x2", "-x2", "x3", "cos", "jerk")


@pytest.fixture(scope="module")
def paper_ideal():
    """Figures of every experiment, paper controller, ideal sensing (key -> figures)."""
    out = {}
    for exp in experiments():
        res = run_scenario(Scenario(exp.trajectory(), controller="paper", sensing="ideal",
                                    seed=1))
        out[exp.key] = figures(exp, res)
    return out


def mean_err(figs, key):
    return figs[key]["position_error_m"]["mean"]


def test_jump_error_is_at_least_twice_that_of_every_continuous_ramp(paper_ideal):
    """Table 1: the jump ramp's error is far above the others', which barely differ."""
    cont = [mean_err(paper_ideal, f"line_{r}") for r in CONTINUOUS]
    assert mean_err(paper_ideal, "line_jump") >= 2.0 * max(cont), cont
    assert max(cont) <= 1.15 * min(cont), cont


def test_continuous_ramp_errors_are_near_table_1(paper_ideal):
    """Table 1: the continuous ramps' mean position errors are about 0.32-0.33 m."""
    got = {r: mean_err(paper_ideal, f"line_{r}") for r in PAPER_TABLE1_M if r != "jump"}
    for r, err in got.items():
        assert err == pytest.approx(PAPER_TABLE1_M[r], rel=0.2), got


def test_theta_d_steps_for_x_and_x2_but_is_smooth_for_x3_and_cos(paper_ideal):
    """Fig. 8: the discontinuous ramps jump, x, x^2, -x^2 make theta_d jump; x^3 and cos not."""
    step = {r: paper_ideal[f"line_{r}"]["theta_d_max_step_deg"]
            for r in ("jump", "x", "x2", "-x2", "x3", "cos")}
    rough = min(step[r] for r in ("jump", "x", "x2", "-x2"))
    smooth = max(step["x3"], step["cos"])
    assert rough > 1.0, step                       # degrees within one 10 ms cycle
    assert smooth < rough / 10.0, step


def test_error_falls_as_t_alter_grows(paper_ideal):
    """Fig. 9: a longer alternation time of the cos ramp gives a lower average error."""
    sweep = [mean_err(paper_ideal, k) for k in paper_ideal if k.startswith("talter_")]
    assert len(sweep) == 6
    assert all(a > b for a, b in zip(sweep, sweep[1:], strict=False)), sweep


def test_circle_error_is_greater_than_the_line_error(paper_ideal):
    """Fig. 12: the geocentric circle's position error exceeds the linear flight's."""
    assert mean_err(paper_ideal, "geocentric_circle") > mean_err(paper_ideal, "line_cos")


def test_delayed_gps_filter_beats_the_naive_one():
    """Section V: fusing each fix against the buffered state of its own time, not the present."""
    line = next(e for e in experiments() if e.key == "line_cos")
    rms, lag = [], []
    for comp in (1.0, 0.0):
        res = run_scenario(Scenario(line.trajectory(), controller="feedforward",
                                    sensing="shadow", seed=1,
                                    estimator=DEFAULT_ESTIMATOR._replace(
                                        delay_compensation=comp)))
        m = res.during_trajectory(settle_s=0.0)
        rms.append(math.sqrt(np.mean(res.estimation_error()[m] ** 2)))
        t = res.t_s - res.t_traj0_s
        cruise = (t > 8.0) & (t < 16.0)                 # 5 m/s between the ramps
        lag.append(float(np.mean((res.true_pos - res.est_pos)[cruise, 0])))
    assert rms[0] < 0.3 and rms[0] < rms[1] / 5.0, rms
    # the naive filter's estimate trails by v t_p
    assert lag[1] == pytest.approx(5.0 * DEFAULT_SENSORS.gps_latency_s, rel=0.25), lag


def test_figures_cover_the_flight_and_report_the_hover_after_it_apart():
    exp = next(e for e in experiments() if e.key == "line_x")
    res = run_scenario(Scenario(exp.trajectory(), controller="paper", sensing="full", seed=1))
    f = figures(exp, res)
    t = res.t_s - res.t_traj0_s
    d = exp.trajectory().duration_s
    err = res.position_error()
    flight, hover = (t >= 0) & (t <= d), t > d
    assert f["position_error_m"]["mean"] == pytest.approx(err[flight].mean(), rel=1e-12)
    assert f["speed_error_mps"]["mean"] == pytest.approx(res.speed_error()[flight].mean())
    assert f["estimation_error_m"]["max"] == pytest.approx(
        res.estimation_error()[flight].max())
    h = f["hover_after"]
    assert h["duration_s"] == pytest.approx(res.scenario.t_post_s, abs=0.011)
    assert h["position_error_m"]["mean"] == pytest.approx(err[hover].mean(), rel=1e-12)
    assert "estimation_error_m" in h and "speed_error_mps" in h
