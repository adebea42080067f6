"""Sweep specs, their runs, the output folder and a small sweep flown in this process."""

from __future__ import annotations

import json
import math

import pyarrow.parquet as pq
import pytest

from vehicle_sim.sweep.flight import FIGURES, run_one, scenario_for
from vehicle_sim.sweep.runner import run_sweep
from vehicle_sim.sweep.spec import SpecError, load_spec, parse_spec
from vehicle_sim.sweep.store import SweepStore

DOC = {"sweep": {"name": "t", "seed": 5, "samples": 2},
       "scenario": {"flight": "line", "sensing": "ideal", "length_m": 20.0},
       "grid": {"ramp": ["jump", "cos"]},
       "random": {"wind": {"steady_n_mps": {"uniform": [-1.0, 1.0]}},
                  "seed": {"integers": [0, 100]}}}


def test_grid_times_samples_in_row_major_order_with_draws_per_index():
    spec = parse_spec(DOC)
    assert spec.n_runs == 4 and spec.varied == ["ramp", "wind.steady_n_mps", "seed"]
    runs = [spec.run_params(i) for i in range(4)]
    assert [r["ramp"] for r in runs] == ["jump", "jump", "cos", "cos"]
    assert all(-1.0 <= r["wind.steady_n_mps"] <= 1.0 and 0 <= r["seed"] <= 100 for r in runs)
    assert len({r["wind.steady_n_mps"] for r in runs}) == 4
    assert runs[0]["length_m"] == 20.0 and runs[0]["v_cr_mps"] == 5.0   # base + defaults
    again = parse_spec(json.loads(json.dumps(DOC)))
    assert [again.run_params(i) for i in range(4)] == runs               # a pure function
    other = parse_spec({**DOC, "sweep": {**DOC["sweep"], "seed": 6}})
    assert other.run_params(0)["seed"] != runs[0]["seed"] or \
        other.run_params(0)["wind.steady_n_mps"] != runs[0]["wind.steady_n_mps"]
    assert other.digest() != spec.digest()
    with pytest.raises(IndexError):
        spec.run_params(4)


def test_two_grids_multiply_and_the_last_key_changes_fastest():
    spec = parse_spec({"grid": {"ramp": ["x", "x2"], "t_alter_s": [2, 4, 6]}})
    assert spec.n_runs == 6
    assert [(p["ramp"], p["t_alter_s"]) for p in map(spec.run_params, range(6))] == \
        [("x", 2.0), ("x", 4.0), ("x", 6.0), ("x2", 2.0), ("x2", 4.0), ("x2", 6.0)]


@pytest.mark.parametrize("doc, words", [
    ({"grid": {"rampp": ["x"]}}, "unknown parameter 'rampp'"),
    ({"grid": {"ramp": ["zigzag"]}}, "grid.ramp: 'zigzag' is not one of"),
    ({"grid": {"ramp": []}}, "grid.ramp: must be a non-empty list"),
    ({"grid": {"t_alter_s": [2, 2]}}, "repeated values"),
    ({"scenario": {"v_cr_mps": "fast"}}, "scenario.v_cr_mps: must be a number"),
    ({"scenario": {"v_cr_mps": math.nan}}, "must be finite"),
    ({"scenario": {"flight": "loop"}}, "scenario.flight: 'loop' is not one of"),
    ({"scenario": {"radius_m": 5.0}}, "radius_m: not a parameter of the line flight"),
    ({"random": {"seed": {"uniform": [0, 5]}}}, "integers = [lo, hi]"),
    ({"random": {"t_alter_s": {"uniform": [5, 1]}}}, "high must be >= low"),
    ({"random": {"t_alter_s": {"gauss": [5, 1]}}}, "must be one of"),
    ({"random": {"ramp": {"uniform": [0, 1]}}}, "ramp takes a choice"),
    ({"grid": {"ramp": ["x"]}, "random": {"ramp": {"choice": ["x"]}}}, "is in both"),
    ({"sweep": {"samples": 0}}, "sweep.samples: must be an integer >= 1"),
    ({"sweep": {"workers": 3}}, "sweep: unknown key(s) workers"),
    ({"plot": {}}, "unknown table(s) plot"),
    ({"grid": {"gains": {"k_p_xyz": [1.0]}}}, "unknown parameter 'gains.k_p_xyz'"),
])
def test_a_bad_spec_is_refused_naming_what_is_wrong(doc, words):
    with pytest.raises(SpecError) as err:
        parse_spec(doc)
    assert words in str(err.value)


def test_load_spec_names_the_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[grid\nramp = 1")
    with pytest.raises(SpecError, match="bad.toml: not valid TOML"):
        load_spec(p)
    with pytest.raises(SpecError, match="no such file"):
        load_spec(tmp_path / "none.toml")
    p.write_text('[grid]\nramp = ["x"]\n')
    assert load_spec(p).name == "bad"


def test_group_parameters_reach_the_scenario():
    spec = parse_spec({"scenario": {"gains": {"k_p_xy": 0.3}, "wind": {"steady_e_mps": 1.5},
                                    "flight": "circle", "radius_m": 10.0}})
    sc = scenario_for(spec.run_params(0))
    assert sc.gains.k_p_xy == 0.3 and sc.wind.steady_e_mps == 1.5
    assert sc.trajectory.duration_s > 10.0


def test_a_run_that_cannot_be_built_is_a_row_with_its_error():
    spec = parse_spec({"scenario": {"sensing": "ideal", "v_cr_mps": 0.0}})
    row = run_one(spec.run_params(0))
    assert row["error"] and all(math.isnan(row[k]) for k in FIGURES)


def test_the_store_resumes_and_ignores_a_torn_line(tmp_path):
    spec = parse_spec(DOC)
    store = SweepStore(tmp_path, spec)
    store.append([{"run": 0, "x": 1.0}, {"run": 2, "x": math.nan}])
    with open(store.runs_path, "ab") as f:
        f.write(b'{"run": 3, "x"')                  # killed mid-line
    assert sorted(SweepStore(tmp_path, spec).finished()) == [0, 2]
    store.append([{"run": 3, "x": 2.0}])            # starts on a fresh line
    assert sorted(SweepStore(tmp_path, spec).finished()) == [0, 2, 3]
    other = parse_spec({**DOC, "sweep": {**DOC["sweep"], "seed": 9}})
    with pytest.raises(SpecError, match="holds the results of another sweep"):
        SweepStore(tmp_path, other)
    assert SweepStore(tmp_path, other, restart=True).finished() == {}


def test_a_small_sweep_writes_its_table_and_a_rerun_flies_nothing(tmp_path):
    spec = parse_spec(DOC)
    first = run_sweep(spec, tmp_path, workers=1, progress=False, plots=False, indices=[0, 3])
    assert first.ran == 2 and not first.files            # not complete: no table yet
    done = run_sweep(spec, tmp_path, workers=1, progress=False, plots=True)
    assert done.done_before == 2 and done.ran == 2 and done.errors == 0
    table = pq.read_table(tmp_path / "results.parquet").to_pylist()
    assert [r["run"] for r in table] == [0, 1, 2, 3]
    assert [r["ramp"] for r in table] == ["jump", "jump", "cos", "cos"]
    jump = [r["tracking_err_mean_m"] for r in table[:2]]
    cos = [r["tracking_err_mean_m"] for r in table[2:]]
    assert min(jump) > max(cos) > 0.0                # the paper's finding, on 20 m
    assert all(math.isnan(r["est_err_mean_m"]) for r in table)   # ideal sensing
    assert all(r["path_err_mean_m"] <= r["tracking_err_mean_m"] for r in table)
    assert (tmp_path / "results.csv").read_text().count("\n") == 5
    assert (tmp_path / "plots" / "ramp.png").exists()
    again = run_sweep(spec, tmp_path, workers=1, progress=False, plots=False)
    assert again.ran == 0 and again.done_before == 4
    assert json.dumps(pq.read_table(tmp_path / "results.parquet").to_pylist()) == \
        json.dumps(table)                            # NaN-aware: the same table


def test_progress_off_a_terminal_is_a_line_every_ten_percent(capsys):
    from vehicle_sim.sweep.runner import Progress

    bar = Progress(total=40, done=4, enabled=True)       # 4 done before: resumed
    for _ in range(36):
        bar.advance(1)
    bar.close()
    lines = capsys.readouterr().err.splitlines()
    assert 8 <= len(lines) <= 10
    assert lines[-1].startswith("sweep: 40/40 runs, ") and "runs/s, ETA 0 s" in lines[-1]
    assert lines[0].startswith("sweep: 4/40 runs") or lines[0].startswith("sweep: 5/40 runs")
    quiet = Progress(total=10, done=0, enabled=False)
    quiet.advance(10)
    assert capsys.readouterr().err == ""
