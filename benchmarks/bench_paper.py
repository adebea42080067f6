"""Benchmark: the simulator core against the paper's findings and the project's targets.

Runs every experiment of `vehicle-sim reproduce` (both controller modes, ideal and full
sensing), checks the figures against issue 2's targets, and measures the real-time factor of
the full stack on one core. Prints a table; writes JSON to out/bench/paper.json and the figures
to the "paper" section of benchmarks/RESULTS.md; exits 1 if a target is missed.

    make bench          # or: .venv/bin/python benchmarks/bench_paper.py
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})   # one core

from results_md import fmt, markdown_table, write_section  # noqa: E402

from vehicle_sim.experiments.reproduce import PAPER_TABLE1_M, experiments, figures, run_all  # noqa: E402
from vehicle_sim.experiments.scenario import Scenario, run_scenario  # noqa: E402
from vehicle_sim.plant.params import DEFAULT_ESTIMATOR  # noqa: E402

CONTINUOUS = ("x", "x2", "-x2", "x3", "cos", "jerk")
EXTRA_SEEDS = (2, 3, 4)


def main() -> int:
    report, _ = run_all(seed=1)

    def fig(key, ctrl, sensing):
        return report[key]["figures"][ctrl][sensing]

    def mean_err(key, ctrl="paper", sensing="ideal"):
        return fig(key, ctrl, sensing)["position_error_m"]["mean"]

    checks = []

    def check(name, value, target, ok):
        checks.append({"check": name, "value": value, "target": target, "pass": bool(ok)})

    jump = mean_err("line_jump")
    cont = {r: mean_err(f"line_{r}") for r in CONTINUOUS}
    check("paper/ideal: jump error / worst continuous ramp error", jump / max(cont.values()),
          ">= 2", jump >= 2 * max(cont.values()))
    check("paper/ideal: continuous ramps max/min error", max(cont.values()) / min(cont.values()),
          "<= 1.15", max(cont.values()) <= 1.15 * min(cont.values()))
    check("paper/ideal: cos ramp mean position error (m)", cont["cos"], "<= 0.33",
          cont["cos"] <= 0.33)
    steps = {r: fig(f"line_{r}", "paper", "ideal")["theta_d_max_step_deg"]
             for r in ("jump", "x", "x2", "-x2", "x3", "cos")}
    smooth = max(steps["cos"], steps["x3"])
    rough = min(steps["jump"], steps["x"], steps["x2"], steps["-x2"])
    check("paper/ideal: theta_d step, worst of cos/x3 vs best of jump/x/x2/-x2 (deg)",
          [smooth, rough], "smooth < rough / 10", smooth < rough / 10)
    sweep = [mean_err(k) for k in report if k.startswith("talter_")]
    check("paper/ideal: error falls as t_alter grows 2..12 s (m)", sweep, "strictly falling",
          all(a > b for a, b in zip(sweep, sweep[1:], strict=False)))
    check("paper/ideal: circle error > line error (m)",
          [mean_err("geocentric_circle"), cont["cos"]], "circle > line",
          mean_err("geocentric_circle") > cont["cos"])
    ff_line = fig("line_cos", "feedforward", "ideal")["position_error_m"]["rms"]
    check("feedforward/ideal: 100 m line RMS (m)", ff_line, "<= 0.05", ff_line <= 0.05)
    circ = fig("geocentric_circle", "feedforward", "ideal")
    check("feedforward/ideal: 25 m geocentric circle RMS (m)", circ["position_error_m"]["rms"],
          "<= 0.10", circ["position_error_m"]["rms"] <= 0.10)
    check("feedforward/ideal: circle mean heading error to centre (deg)",
          circ["heading_error_deg"]["mean"], "<= 2", circ["heading_error_deg"]["mean"] <= 2.0)
    alt = fig("altitude_change", "feedforward", "ideal")["altitude_error_m"]["rms"]
    check("feedforward/ideal: altitude change RMS (m)", alt, "<= 0.05", alt <= 0.05)
    est = max(f["estimation_error_m"]["rms"] for k, e in report.items() if isinstance(e, dict)
              for by_s in e["figures"].values() for s, f in by_s.items() if s == "full")
    check("full sensing: worst estimator position RMS over all flights (m)", est, "<= 0.3",
          est <= 0.3)
    line_exp = next(e for e in experiments() if e.key == "line_cos")
    ff_full = [fig("line_cos", "feedforward", "full")["position_error_m"]["rms"]]
    for seed in EXTRA_SEEDS:
        res = run_scenario(Scenario(line_exp.trajectory(), controller="feedforward",
                                    sensing="full", seed=seed))
        ff_full.append(figures(line_exp, res)["position_error_m"]["rms"])
    check(f"full sensing: feedforward 100 m line RMS, seeds 1,{','.join(map(str, EXTRA_SEEDS))}"
          " (m)", ff_full, "each <= 0.3", max(ff_full) <= 0.3)
    est_rms = []
    for comp in (1.0, 0.0):
        # "shadow": both filters judged on the very same flight (controllers fly the truth)
        res = run_scenario(Scenario(line_exp.trajectory(), controller="feedforward",
                                    sensing="shadow", seed=1,
                                    estimator=DEFAULT_ESTIMATOR._replace(delay_compensation=comp)))
        m = res.during_trajectory(settle_s=0.0)
        est_rms.append(float(np.sqrt(np.mean(res.estimation_error()[m] ** 2))))
    check("delayed-GPS filter vs naive filter: estimator RMS on the 100 m line (m)", est_rms,
          "delayed < naive / 5", est_rms[0] < est_rms[1] / 5)
    rtf = report["real_time_factor"]
    check("full stack real-time factor on one core", rtf, ">= 200", rtf >= 200)

    width = max(len(c["check"]) for c in checks)
    for c in checks:
        v = c["value"]
        vs = ", ".join(f"{x:.3f}" for x in v) if isinstance(v, list) else f"{v:.3f}"
        print(f"{'PASS' if c['pass'] else 'FAIL'}  {c['check']:<{width}}  {vs}  ({c['target']})")
    print("\nPaper Table 1 (mean absolute position error, paper controller, ideal sensing):")
    print("  ramp   paper   this simulator")
    for r, paper in PAPER_TABLE1_M.items():
        print(f"  {r:<6} {paper:5.2f}   {mean_err('line_' + r):.3f}")
    os.makedirs("out/bench", exist_ok=True)
    with open("out/bench/paper.json", "w") as fh:
        json.dump({"checks": checks, "report": report}, fh, indent=2)
    print("\nwrote out/bench/paper.json")
    print(f"wrote {write_section('paper', results_markdown(checks, report))}")
    return 0 if all(c["pass"] for c in checks) else 1


def results_markdown(checks: list[dict], report: dict) -> str:
    """The "paper" section of RESULTS.md: every check, then Table 1 and Fig. 10 beside the
    paper's numbers."""
    alt = report["altitude_change"]["figures"]["paper"]["ideal"]
    cos_hover = report["line_cos"]["figures"]["paper"]["ideal"].get("hover_after", {})
    rows = [(c["check"], fmt(c["value"]), c["target"], "pass" if c["pass"] else "**FAIL**")
            for c in checks]
    table1 = [(r, f"{paper:.2f}",
               fmt(report[f"line_{r}"]["figures"]["paper"]["ideal"]["position_error_m"]["mean"]))
              for r, paper in PAPER_TABLE1_M.items()]
    out = ["Simulator core (`benchmarks/bench_paper.py`; figures over the flight, from the "
           "start of S_d to its end):\n\n",
           markdown_table(("check", "measured", "target", ""), rows),
           "\nTable 1 of the paper against this simulator (mean absolute position error, paper "
           "controller, ideal sensing):\n\n",
           markdown_table(("ramp", "paper (m)", "this simulator (m)"), table1),
           f"\nAltitude change (Fig. 10), paper controller, ideal sensing: altitude "
           f"{fmt(alt['altitude_error_m']['mean'])} m / paper 0.17 m, vertical speed "
           f"{fmt(alt['vertical_speed_error_mps']['mean'])} m/s / paper 0.04 m/s."]
    if cos_hover:
        out.append(f" In the {fmt(cos_hover['duration_s'])} s hover at the end point after the "
                   f"cos-ramp line (reported apart, not in the figures above) the mean position "
                   f"error is {fmt(cos_hover['position_error_m']['mean'])} m.")
    return "".join(out) + "\n"


if __name__ == "__main__":
    sys.exit(main())
