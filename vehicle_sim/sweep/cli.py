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


def add_tune_parser(sub) -> None:
    tp = sub.add_parser("tune", help="optimise controller gains on a set of flights "
                                     "(a spec file); writes a param file")
    tp.add_argument("spec", metavar="SPEC.toml", help="the tune spec")
    tp.add_argument("--out", metavar="DIR", default=None,
                    help="where <name>.params and <name>.json go (default out/tune)")
    tp.add_argument("--workers", type=int, default=None, metavar="N",
                    help="worker processes flying the flights of one evaluation "
                         "(default: all cores)")
    tp.add_argument("--json", action="store_true", help="print the report as JSON")
    tp.add_argument("--quiet", action="store_true", help="no line per improvement")


def tune_main(args) -> int:
    from vehicle_sim.sweep.runner import default_workers
    from vehicle_sim.sweep.tune import load_tune_spec, tune, write_result

    try:
        spec = load_tune_spec(args.spec)
        if args.workers is not None and args.workers < 1:
            raise SpecError(f"--workers: must be >= 1 (got {args.workers})")
    except SpecError as exc:
        print(f"vehicle-sim tune: error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path("out") / "tune"
    workers = default_workers() if args.workers is None else args.workers
    log = (lambda _msg: None) if args.quiet or args.json else \
        (lambda msg: print(msg, file=sys.stderr, flush=True))
    try:
        result = tune(spec, workers=min(workers, len(spec.flights) * len(spec.seeds)), log=log)
        files = write_result(result, out)
    except KeyboardInterrupt:
        print("tune interrupted: nothing written", file=sys.stderr)
        return 130
    except OSError as exc:
        print(f"vehicle-sim tune: error: --out: cannot write {out}: {exc.strerror}",
              file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result.report(), indent=2))
        return 0
    print(f"tune {spec.name}: {spec.figure} of the {spec.controller} controller, mean over "
          f"{len(spec.flights)} flight(s) x {len(spec.seeds)} seed(s), {result.evals} "
          f"evaluations in {result.wall_s:.0f} s")
    for k in spec.flights:
        print(f"  {k:<20} {result.before[k]:.4f} -> {result.after[k]:.4f}")
    print(f"  {'mean':<20} {result.mean_before:.4f} -> {result.mean_after:.4f} "
          f"({result.improvement_pct:.1f} % better than the defaults)")
    if result.check_improvement_pct is not None:
        print(f"  on the held-out seeds {list(spec.check_seeds)}: "
              f"{result.check_improvement_pct:.1f} % better than the defaults")
    for p in result.params():
        print(f"  {p.name} = {p.value:g}")
    print(f"param file: {files[0]} (vehicle-sim --param-file, gcs param load)")
    print(f"report: {files[1]}")
    return 0
