"""Benchmark: the paper's flights flown by the ground station against vehicle-sim, in mission
mode and in offboard mode, with figures beside the paper's own numbers.

* Section VII (simulations, calm air): the 100 m line (Fig. 6: 0.33 m mean position error,
  0.12 m/s mean speed error), the altitude change (Fig. 10: 0.17 m, 0.04 m/s) and the 25 m
  geocentric circle (Figs. 11-12: larger error than the line).
* Section VIII (outdoor experiments, here with 2.5 m/s wind and 0.8 m/s gusts): the 3D line
  between two points 150 m apart with 90 m altitude difference (Table 2: mean absolute error
  x 1.99 / y 0.6 / z 0.63 m, velocity 0.27 / 0.15 / 0.47 m/s) and the 30 m geocentric circle
  (Figs. 14-15).

Figures are the true position (ground truth) against the desired state S_d the vehicle reports,
from the recorded .tlog; prints a table, writes out/bench/gcs.json and the figures to the "gcs"
section of benchmarks/RESULTS.md. Exits 1 if a threshold is missed:

* every flight completes, in mission and in offboard mode;
* tracking error RMS <= 0.40 m and path deviation RMS <= 0.35 m on every flight;
* circles: mean heading error to the centre <= 2 deg;
* where the paper gives numbers, position errors at most the paper's: the calm line's mean
  position error <= 0.33 m (Fig. 6), the altitude change's mean altitude error <= 0.17 m
  (Fig. 10), the windy 3D line's per-axis position and velocity errors <= Table 2's.

The calm flights' speed and climb errors are not thresholds (the paper's section VII
simulation gives them for its own model and sensing); every figure worse than the paper's,
threshold or not, is named with both values in the summary line (``worse_than_paper``).

    .venv/bin/python benchmarks/bench_gcs.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from results_md import fmt, markdown_table, write_section

from gcs.analysis.flightlog import FlightLog
from vehicle_sim.harness import vehicle_process

ROOT = Path(__file__).resolve().parent.parent

SPEED = 20.0
CALM = [("line_100m", {"pos_mean_m": 0.33, "speed_mean_mps": 0.12}),
        ("altitude_change", {"alt_mean_m": 0.17, "vz_mean_mps": 0.04}),
        ("geocentric_circle_25m", {"note": "paper: larger than its line error"})]
WINDY = [("line_3d_150m_90m", {"x_m": 1.99, "y_m": 0.6, "z_m": 0.63, "vx_mps": 0.27,
                               "vy_mps": 0.15, "vz_mps": 0.47}),
         ("geocentric_circle_30m", {"note": "paper: Figs. 14-15, no numbers given"})]


def figures(tlog: Path) -> dict:
    """Per-axis mean absolute errors of truth against S_d while flying (above 1 m)."""
    log = FlightLog.read(str(tlog))
    t = log.true_t_s
    sd_p = np.column_stack([np.interp(t, log.sd_t_s, log.sd_pos_ned[:, i]) for i in range(3)])
    sd_v = np.column_stack([np.interp(t, log.sd_t_s, log.sd_vel_ned[:, i]) for i in range(3)])
    fly = (-log.true_pos_ned[:, 2] > 1.0) & (sd_p[:, 2] < -1.0)
    ep = np.abs(log.true_pos_ned[fly] - sd_p[fly])
    ev = np.abs(log.true_vel_ned[fly] - sd_v[fly])
    return {
        "pos_mean_m": float(np.linalg.norm(log.true_pos_ned[fly] - sd_p[fly], axis=1).mean()),
        "speed_mean_mps": float(np.linalg.norm(log.true_vel_ned[fly] - sd_v[fly],
                                               axis=1).mean()),
        "x_m": float(ep[:, 0].mean()), "y_m": float(ep[:, 1].mean()),
        "z_m": float(ep[:, 2].mean()), "alt_mean_m": float(ep[:, 2].mean()),
        "vx_mps": float(ev[:, 0].mean()), "vy_mps": float(ev[:, 1].mean()),
        "vz_mps": float(ev[:, 2].mean()), "vz_mean_mps": float(ev[:, 2].mean()),
    }


def fly(url: str, name: str, offboard: bool, work: Path) -> dict:
    tlog = work / f"{name}-{'offboard' if offboard else 'mission'}.tlog"
    summary = tlog.with_suffix(".json")
    cmd = [sys.executable, "-m", "gcs.cli", "fly", f"missions/{name}.toml", "--connect", url,
           "--tlog", str(tlog), "--summary-json", str(summary)]
    if offboard:
        cmd.append("--offboard")
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    result = {"completed": out.returncode == 0}
    if summary.exists():
        s = json.loads(summary.read_text())
        result.update({"tracking_rms_m": s["tracking_error_m"]["rms"],
                       "path_rms_m": s["path_deviation_m"]["rms"],
                       "heading_mean_deg": (s["heading_error_deg"] or {}).get("mean"),
                       "estimation_rms_m": (s["estimation_error_m"] or {}).get("rms"),
                       "duration_s": s["duration_s"]})
        result.update(figures(tlog))
    else:
        result["error"] = out.stderr[-500:]
    return result


def main() -> int:
    results: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for conditions, flights, extra in (("calm", CALM, ()),
                                           ("windy", WINDY, ("--wind", "2.5,0,0", "--gusts",
                                                             "0.8"))):
            with vehicle_process(*extra, speed=SPEED, seed=1) as (_, ports):
                url = f"udpin:127.0.0.1:{ports[0]}"
                for name, paper in flights:
                    for offboard in (False, True):
                        r = fly(url, name, offboard, work)
                        r["paper"], r["conditions"] = paper, conditions
                        results[f"{name}/{'offboard' if offboard else 'mission'}"] = r
    checks = gcs_checks(results)
    ok = all(c[3] for c in checks)
    print(f"{'flight':<34}{'done':<6}{'track rms':>10}{'path rms':>10}{'heading':>9}"
          "   figures (this simulator / paper)")
    for key, r in results.items():
        paper = r["paper"]
        figs = ", ".join(f"{k} {r.get(k, float('nan')):.2f}/{v:.2f}" for k, v in paper.items()
                         if isinstance(v, float))
        if "note" in paper:
            figs = f"pos mean {r.get('pos_mean_m', float('nan')):.2f} m ({paper['note']})"
        hd = r.get("heading_mean_deg")
        print(f"{key:<34}{'yes' if r['completed'] else 'NO':<6}"
              f"{r.get('tracking_rms_m', float('nan')):>10.3f}"
              f"{r.get('path_rms_m', float('nan')):>10.3f}"
              f"{(hd if hd is not None else float('nan')):>9.2f}   {figs}")
    print()
    for name, value, target, passed in checks:
        print(f"{'PASS' if passed else 'FAIL'}  {name:<58} {fmt(value):>8}  ({target})")
    print(summary_line(results, checks))
    os.makedirs(ROOT / "out" / "bench", exist_ok=True)
    worse = worse_than_paper(results)
    for key, r in results.items():           # each flight's checks beside its figures
        r["checks"] = [{"check": c[0].split(": ", 1)[1], "value": c[1], "target": c[2],
                        "pass": c[3]} for c in checks if c[0].startswith(key + ": ")]
        r["worse_than_paper"] = [{"figure": fig, "value": v, "paper": pv}
                                 for k, fig, v, pv in worse if k == key]
    (ROOT / "out" / "bench" / "gcs.json").write_text(json.dumps(results, indent=2))
    print("\nwrote out/bench/gcs.json")
    print(f"wrote {write_section('gcs', results_markdown(results, checks))}")
    return 0 if ok else 1


def gcs_checks(results: dict) -> list[tuple[str, float, str, bool]]:
    """(check, measured, target, passed) for every threshold of the module docstring."""
    nan = float("nan")
    checks = []
    for key, r in results.items():
        checks.append((f"{key}: completed", r["completed"], "yes", bool(r["completed"])))
        if not r["completed"]:
            continue
        tr, pr = r.get("tracking_rms_m", nan), r.get("path_rms_m", nan)
        checks.append((f"{key}: tracking RMS (m)", tr, "<= 0.40", tr <= 0.40))
        checks.append((f"{key}: path deviation RMS (m)", pr, "<= 0.35", pr <= 0.35))
        if "circle" in key:
            hd = r.get("heading_mean_deg")
            hd = nan if hd is None else hd
            checks.append((f"{key}: heading error to the centre (deg)", hd, "<= 2", hd <= 2.0))
        for fig, paper in r["paper"].items():
            if isinstance(paper, float) and (fig.endswith("_m") or r["conditions"] == "windy"):
                v = r.get(fig, nan)
                checks.append((f"{key}: {fig} (paper {paper})", v, f"<= {paper}", v <= paper))
    return checks


def worse_than_paper(results: dict) -> list[tuple[str, str, float, float]]:
    """(flight key, figure, measured, paper's) for every figure with a paper value that is
    worse (larger) here, thresholds or not."""
    out = []
    for key, r in results.items():
        for fig, paper in r["paper"].items():
            v = r.get(fig)
            if isinstance(paper, float) and isinstance(v, float) and v > paper:
                out.append((key, fig, v, paper))
    return out


def summary_line(results: dict, checks: list) -> str:
    """"Thresholds: N of M met" and, by name, the figures that are worse than the paper's."""
    met = sum(1 for c in checks if c[3])
    worse = worse_than_paper(results)
    if worse:
        named = "; ".join(f"{key} {LABELS.get(fig, fig)} {fmt(v)} against {fmt(pv)} "
                          f"({(v / pv - 1.0) * 100:+.0f} %)" for key, fig, v, pv in worse)
        tail = f"; {len(worse)} figures worse than the paper's: {named}"
    else:
        tail = "; no figure worse than the paper's"
    return f"Thresholds (see `bench_gcs.py`): {met} of {len(checks)} met{tail}."


LABELS = {"pos_mean_m": "position (m)", "speed_mean_mps": "speed (m/s)",
          "alt_mean_m": "altitude (m)", "vz_mean_mps": "climb (m/s)", "x_m": "x (m)",
          "y_m": "y (m)", "z_m": "z (m)", "vx_mps": "v_x (m/s)", "vy_mps": "v_y (m/s)",
          "vz_mps": "v_z (m/s)"}


def results_markdown(results: dict, checks: list) -> str:
    """The "gcs" section of RESULTS.md: one row per flight, then the thresholds missed."""
    rows = []
    for key, r in results.items():
        name, mode = key.split("/")
        paper = r["paper"]
        if "note" in paper:
            hd = r.get("heading_mean_deg")
            figs = f"heading to centre {fmt(hd)}°" if hd is not None else paper["note"]
        else:
            figs = ", ".join(f"{LABELS.get(k, k)} {fmt(r.get(k))} / {v}"
                             for k, v in paper.items())
        rows.append((f"{name} ({r['conditions']})", mode, "yes" if r["completed"] else "**NO**",
                     fmt(r.get("tracking_rms_m")), fmt(r.get("path_rms_m")), figs))
    missed = [c for c in checks if not c[3]]
    body = ("Ground station (`benchmarks/bench_gcs.py`, vehicle at `--speed 20`, feedforward "
            "controller, full sensing; section VIII flights with 2.5 m/s wind and 0.8 m/s "
            "gusts). Errors of the true position / velocity against S_d; figures here / the "
            "paper's:\n\n"
            + markdown_table(("flight", "mode", "completed", "tracking rms (m)",
                              "path rms (m)", "figures (here / paper)"), rows)
            + f"\n{summary_line(results, checks)}\n")
    if missed:
        body += "\n" + markdown_table(("missed", "measured", "target"),
                                      [(c[0], fmt(c[1]), c[2]) for c in missed])
    return body


if __name__ == "__main__":
    sys.exit(main())
