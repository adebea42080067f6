"""`vehicle-sim sweep SPEC.toml`: run a sweep and print where its table went."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from vehicle_sim.sweep.spec import SpecError, load_spec

DEFAULT_OUT = Path("out") / "sweeps"


def add_parser(sub) -> None:
    sp = sub.add_parser("sweep", help="fly a grid or random sample of scenarios (a spec file) "
                                      "into one table")
    sp.add_argument("spec", metavar="SPEC.toml", help="the sweep spec")
    sp.add_argument("--out", metavar="DIR", default=None,
                    help=f"output folder (default {DEFAULT_OUT}/<name>); a rerun resumes there")
    sp.add_argument("--workers", type=int, default=None, metavar="N",
                    help="local worker processes (default: all cores)")
    sp.add_argument("--dask", metavar="SCHEDULER_ADDRESS", default=None,
                    help="run on a Dask distributed cluster (e.g. tcp://10.0.0.5:8786)")
    sp.add_argument("--restart", action="store_true",
                    help="discard the results held in the output folder")
    sp.add_argument("--no-progress", action="store_true", help="no progress bar")
    sp.add_argument("--no-plots", action="store_true", help="no plots")
    sp.add_argument("--json", action="store_true", help="print the outcome as JSON")


def main(args) -> int:
    from vehicle_sim.sweep.runner import run_sweep

    try:
        spec = load_spec(args.spec)
        if args.workers is not None and args.workers < 1:
            raise SpecError(f"--workers: must be >= 1 (got {args.workers})")
        if args.workers is not None and args.dask:
            raise SpecError("--workers and --dask: give one (a Dask cluster has its own)")
        out = Path(args.out) if args.out else DEFAULT_OUT / spec.name
        outcome = run_sweep(spec, out, workers=args.workers, dask_address=args.dask,
                            restart=args.restart, progress=not args.no_progress,
                            plots=not args.no_plots)
    except SpecError as exc:
        print(f"vehicle-sim sweep: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(outcome.summary(), indent=2))
    elif outcome.interrupted:
        print(f"sweep interrupted: {outcome.done_before + outcome.ran} of {outcome.n_runs} "
              f"runs done and kept in {out}; run the same command again to resume")
    else:
        print(f"sweep {spec.name}: {outcome.n_runs} runs ({outcome.done_before} done before, "
              f"{outcome.ran} now on {outcome.workers} {outcome.backend} worker(s), "
              f"{outcome.runs_per_s:.1f} runs/s, {outcome.wall_s:.1f} s); "
              f"{outcome.errors} failed")
        for p in outcome.files[:2]:
            print(f"  {p}")
        if len(outcome.files) > 2:
            print(f"  plots: {len(outcome.files) - 2} PNGs in {out / 'plots'}")
    return 130 if outcome.interrupted else 0
