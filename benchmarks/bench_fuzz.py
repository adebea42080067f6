"""Benchmark: the fuzz campaign of issue 10 ("Bad input") at full size against a vehicle process.

10^6 seeded hostile frames (``vehicle_sim.fuzz``: random bytes, bad magic, CRC and incompat
flags, lengths 0, 255 and off by one, unknown message ids with a valid CRC, NaN, ±Inf and
±FLT_MAX in used fields, |lat| > 90, absurd altitudes, unknown frames and commands, mission
counts 0 and 65535, sequence gaps, many system ids) sent on the ground station's link to
``vehicle-sim --speed 1``, as fast as the vehicle reads them
(``vehicle_sim.experiments.fuzz_campaign``). Writes the "reliability-fuzz" section of
benchmarks/RESULTS.md and out/bench/fuzz.json; exits 1 unless:

* the vehicle never crashes (no exit, no traceback);
* no NaN or infinity in anything it sends (but the fields PX4 sends as NaN for "unknown");
* no gap over 1.5 s between two of its heartbeats;
* a mission upload right after is accepted.

    .venv/bin/python benchmarks/bench_fuzz.py [--frames N] [--seed S]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

from results_md import fmt, markdown_table, write_section

from vehicle_sim.experiments.fuzz_campaign import run_campaign

ROOT = Path(__file__).resolve().parent.parent
FRAMES = 1_000_000
MAX_GAP_S = 1.5


def checks(r) -> list[tuple[str, object, str, bool]]:
    return [
        ("no crash", "none" if not (r.crashed or r.traceback) else "CRASH", "none",
         not (r.crashed or r.traceback)),
        ("no NaN/Inf sent", sum(r.nan_fields.values()), "0", not r.nan_fields),
        ("max heartbeat gap (s)", r.max_heartbeat_gap_s, f"<= {MAX_GAP_S}",
         r.max_heartbeat_gap_s <= MAX_GAP_S),
        ("mission upload after", r.upload_after, "ACCEPTED", r.upload_after == "ACCEPTED"),
        ("frames sent", r.frames, f">= {FRAMES}", r.frames >= FRAMES),
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=FRAMES)
    ap.add_argument("--seed", type=int, default=10)
    args = ap.parse_args(argv)
    t0 = time.monotonic()

    shown = [0]

    def progress(n: int) -> None:
        if n - shown[0] >= 100_000:
            shown[0] = n
            print(f"  {n:>8} frames, {time.monotonic() - t0:6.1f} s", flush=True)

    r = run_campaign(args.frames, seed=args.seed, speed=1.0, progress=progress)
    cs = checks(r)
    if args.frames != FRAMES:
        cs = cs[:-1] + [("frames sent", r.frames, f">= {args.frames} (reduced run)",
                         r.frames >= args.frames)]
    for name, value, target, ok in cs:
        print(f"{'PASS' if ok else 'FAIL'}  {name:<28} {fmt(value):>10}  ({target})")
    print(f"{r.frames} frames in {r.datagrams} datagrams, {r.duration_s:.1f} s, "
          f"{r.frames_per_s:.0f} frames/s, {r.heartbeats} heartbeats, "
          f"{r.probe_timeouts} probe timeouts, {r.rx_drops} datagrams dropped by the "
          "ground station's sockets")
    if r.traceback_text:
        print(r.traceback_text)
    out = ROOT / "out" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    (out / "fuzz.json").write_text(json.dumps(dataclasses.asdict(r), indent=2))
    rows = [("frames", f"{r.frames} in {r.datagrams} datagrams (seed {args.seed})"),
            ("throughput", f"{r.frames_per_s:.0f} frames/s ({r.duration_s:.0f} s)"),
            ("crashes", "0" if not (r.crashed or r.traceback) else "**1**"),
            ("NaN/Inf fields sent", str(sum(r.nan_fields.values())) + (
                f" ({', '.join(sorted(r.nan_fields))})" if r.nan_fields else "")),
            ("max heartbeat gap", f"{fmt(r.max_heartbeat_gap_s)} s (target ≤ {MAX_GAP_S} s)"),
            ("mission upload after", r.upload_after)]
    missed = [c for c in cs if not c[3]]
    body = ("Fuzz campaign (`benchmarks/bench_fuzz.py`): seeded hostile frames "
            "(`vehicle_sim/fuzz.py`) on one link of `vehicle-sim --speed 1`, in bursts of 64 "
            "datagrams each followed by a TIMESYNC probe, so the rate is the vehicle's own; "
            "heartbeats and every float sent watched on its second link.\n\n"
            + markdown_table(("figure", "measured"), rows)
            + f"\nTargets: {len(cs) - len(missed)} of {len(cs)} met.\n")
    print(f"wrote {write_section('reliability-fuzz', body)}")
    return 0 if not missed else 1


if __name__ == "__main__":
    sys.exit(main())
