"""Tuning controller gains: the spec, the search, and its param file."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flightplan.param_file import read_param_file
from vehicle_sim.params.store import ParamStore
from vehicle_sim.plant.params import DEFAULT_GAINS
from vehicle_sim.sweep.spec import SpecError
from vehicle_sim.sweep.tune import parse_tune_spec, tune, write_result

SMALL = {"tune": {"name": "t", "controller": "paper", "sensing": "ideal",
                  "flights": ["line_jump"], "seeds": [1], "figure": "tracking_err_mean_m",
                  "method": "Powell", "max_evals": 6,
                  "gains": {"k_p_xy": [0.05, 0.6], "alpha_max_rad": [0.3, 0.8]}}}


@pytest.mark.parametrize("change, words", [
    ({"flights": ["line_zig"]}, "unknown flight 'line_zig'"),
    ({"figure": "duration_s"}, "not a figure to minimise"),
    ({"method": "genetic"}, "tune.method: 'genetic' is not one of"),
    ({"gains": {"k_p": [0, 1]}}, "tune.gains.k_p: not a gain that a param sets"),
    ({"gains": {"k_p_xy": [1, 0]}}, "must be [low, high] with low < high"),
    ({"gains": {"k_p_xy": [0.5, 0.9]}}, "must hold the default 0.198"),
    ({"seeds": []}, "tune.seeds: must be a non-empty list"),
    ({"check_seeds": [1]}, "must not repeat the seeds tuned on"),
    ({"max_evals": 0}, "tune.max_evals: must be an integer >= 1"),
    ({"speed": 2}, "tune: unknown key(s) speed"),
])
def test_a_bad_tune_spec_names_what_is_wrong(change, words):
    with pytest.raises(SpecError) as err:
        parse_tune_spec({"tune": {**SMALL["tune"], **change}})
    assert words in str(err.value)
    with pytest.raises(SpecError, match=r"needs a \[tune\] table"):
        parse_tune_spec({"sweep": {}})


def test_tuning_never_ends_worse_than_the_defaults_and_writes_loadable_params(tmp_path):
    result = tune(parse_tune_spec(SMALL), workers=1, log=lambda _m: None)
    assert result.evals >= 5
    assert result.mean_after <= result.mean_before
    assert set(result.gains) == {"k_p_xy", "alpha_max_rad"}
    assert 0.05 <= result.gains["k_p_xy"] <= 0.6
    params, report = write_result(result, tmp_path)
    entries = {e.name: e.value for e in read_param_file(params)}
    assert set(entries) == {"TRJ_KP_XY", "MPC_TILTMAX_AIR"}
    # in the param's unit: MPC_TILTMAX_AIR is degrees
    assert entries["MPC_TILTMAX_AIR"] == pytest.approx(math.degrees(
        result.gains["alpha_max_rad"]), rel=1e-6)
    store = ParamStore(None)
    for name, value in entries.items():
        store.set(name, value)
    gains = store.controller_gains()
    assert gains.k_p_xy == pytest.approx(result.gains["k_p_xy"], rel=1e-6)
    assert gains.k_v == DEFAULT_GAINS.k_v                 # untouched gains keep defaults
    assert '"improvement_pct"' in report.read_text()
    assert np.isfinite(result.improvement_pct)
