"""Benchmark: tuning the feedforward controller (`vehicle-sim tune`).

``benchmarks/sweeps/tune_feedforward.toml``: the feedforward controller's position and
velocity gains, tuned (Powell, within bounds, from the defaults) for the least mean tracking
error over the paper's three flights (100 m line, 30 m climb, 25 m geocentric circle) with
full sensing on two sensor seeds, then judged on three held-out seeds. Target: better than
the defaults on the held-out seeds.

Prints a table, writes the "tune" section of benchmarks/RESULTS.md, exits 1 if a target is
missed.

    .venv/bin/python benchmarks/bench_tune.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
from results_md import fmt, markdown_table, write_section  # noqa: E402

from vehicle_sim.plant.params import DEFAULT_GAINS  # noqa: E402
from vehicle_sim.sweep.runner import default_workers  # noqa: E402
from vehicle_sim.sweep.tune import GAIN_PARAMS, load_tune_spec, tune, write_result  # noqa: E402

SPEC = ROOT / "benchmarks" / "sweeps" / "tune_feedforward.toml"


def main() -> int:
    spec = load_tune_spec(SPEC)
    r = tune(spec, workers=default_workers(), log=lambda m: print(m, flush=True))
    with tempfile.TemporaryDirectory() as tmp:
        write_result(r, Path(tmp))
    check = r.check_improvement_pct
    rows = [(k, fmt(r.before[k]), fmt(r.after[k]),
             fmt(r.check_before[k]) if r.check_before else "-",
             fmt(r.check_after[k]) if r.check_after else "-") for k in spec.flights]
    rows.append(("**mean**", fmt(r.mean_before), fmt(r.mean_after),
                 fmt(sum(r.check_before.values()) / len(r.check_before)) if r.check_before
                 else "-",
                 fmt(sum(r.check_after.values()) / len(r.check_after)) if r.check_after
                 else "-"))
    gains = [(GAIN_PARAMS[g].name, f"`{g}`", fmt(spec.bounds[g][0]) + " - "
              + fmt(spec.bounds[g][1]), fmt(GAIN_PARAMS[g].from_sim(getattr(DEFAULT_GAINS, g))),
              fmt(GAIN_PARAMS[g].from_sim(v))) for g, v in r.gains.items()]
    ok = check is not None and check > 0
    body = (f"Tuning (`benchmarks/bench_tune.py`, `vehicle-sim tune "
            f"benchmarks/sweeps/tune_feedforward.toml`): the {spec.controller} controller's "
            f"gains for the least mean tracking error (m) over the paper's flights, "
            f"{spec.sensing} sensing, tuned on seeds {list(spec.seeds)} ({r.evals} "
            f"evaluations, {r.wall_s:.0f} s), judged on held-out seeds "
            f"{list(spec.check_seeds)}: **{r.improvement_pct:.1f} % better** than the "
            f"defaults on the tuning seeds, **{fmt(check)} % better** on the held-out ones "
            f"(target: better, {'ok' if ok else 'MISSED'}).\n\n"
            + markdown_table(("flight", "defaults", "tuned", "held-out: defaults",
                              "held-out: tuned"), rows)
            + "\n" + markdown_table(("param", "gain", "bounds", "default", "tuned"), gains))
    print(body)
    print(f"wrote {write_section('tune', body)}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
