"""Benchmark: mission transfers over a hostile link (issue 10), vehicle-sim behind the lossy
proxy (``gcs.netem``) at 30 % loss each way with 5 % duplicates and 5 % reordering.

* 500-item missions, 20 seeds (a fresh proxy seed and mission per seed): upload, then
  download; completions, byte-identical round trips (every MISSION_ITEM_INT field, bit for bit),
  median / max time and retries per transfer, the loss the proxy really applied.
* 100 transfers aborted at a random item, half cancelled by the ground station (MISSION_ACK
  OPERATION_CANCELLED), half refused by the vehicle (an item with latitude 95 deg: MISSION_ACK
  INVALID_PARAM5_X): after each, the download must be the previous mission, byte-identical.

The vehicle runs at 1x (the telemetry rates of a real one; the mission protocol runs on wall
time). Prints a table, writes out/bench/links.json and the "reliability-links" section of
benchmarks/RESULTS.md. Exits 1 if a target is missed: 20 of 20 completed and byte-identical,
100 of 100 aborts leave the previous mission.

    .venv/bin/python benchmarks/bench_links.py [--seeds 20] [--items 500] [--aborts 100]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

from results_md import fmt, markdown_table, write_section

from gcs.link.cancel import CancelToken
from gcs.link.errors import Cancelled, MissionError
from gcs.link.vehicle import VehicleLink
from gcs.netem import LossyProxy
from gcs.netem.campaign import HOSTILE, random_mission, wire_bytes
from vehicle_sim.harness import free_udp_port

ROOT = Path(__file__).resolve().parent.parent
SPEED = 1.0
OLD_ITEMS, NEW_ITEMS = 20, 40


class Bench:
    """One vehicle-sim sending to a proxy in front of the ground station's udpin port. Each
    seed gets a fresh proxy and a fresh link: pymavlink's udpin connection adds every new
    sender to a set that its send iterates, unlocked, so a proxy coming up on a new port
    while the link sends can end the send with "Set changed size during iteration"."""

    def __init__(self) -> None:
        self.gcs_port, self.proxy_port = free_udp_port(), free_udp_port()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "vehicle_sim.cli", "--speed", str(SPEED), "--quiet",
             "--udp-out", f"127.0.0.1:{self.proxy_port}"], cwd=ROOT)
        self.proxy: LossyProxy | None = None
        self.link: VehicleLink | None = None

    def reseed(self, seed: int) -> LossyProxy:
        """A new proxy with ``seed`` and a new link through it."""
        if self.link is not None:
            self.link.close()
        if self.proxy is not None:
            self.proxy.close()
        self.proxy = LossyProxy(self.proxy_port, ("127.0.0.1", self.gcs_port), up=HOSTILE,
                                down=HOSTILE, seed=seed).start()
        self.link = VehicleLink(f"udpin:127.0.0.1:{self.gcs_port}", target_sysid=1)
        self.link.connect(60)
        return self.proxy

    def close(self) -> None:
        if self.link is not None:
            self.link.close()
        if self.proxy is not None:
            self.proxy.close()
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def round_trip(b: Bench, seed: int, n: int) -> dict:
    """Upload and download one seeded mission through a proxy with that seed."""
    proxy = b.reseed(1000 + seed)
    items = random_mission(n, seed)
    r: dict = {"seed": seed, "items": n, "completed": False, "identical": False}
    try:
        b.link.upload(items)
        r["upload"] = vars(b.link.last_transfer).copy()
        back = b.link.download()
        r["download"] = vars(b.link.last_transfer).copy()
        r["completed"] = True
        r["identical"] = wire_bytes(back) == wire_bytes(items)
    except Exception as exc:  # noqa: BLE001 - a failed run is counted, the campaign goes on
        r["error"] = f"{type(exc).__name__}: {exc}"
        r.setdefault("upload", vars(b.link.last_transfer).copy())
    st = proxy.stats()
    r["loss_gcs_to_vehicle"] = st.down.dropped / max(1, st.down.received)
    r["loss_vehicle_to_gcs"] = st.up.dropped / max(1, st.up.received)
    r["duplicated"] = st.up.duplicated + st.down.duplicated
    r["reordered"] = st.up.reordered + st.down.reordered
    return r


def abort(b: Bench, i: int, old_wire: bytes, rng: random.Random) -> dict:
    """Upload a new mission that is cancelled (even i) or refused (odd i) at a random item,
    then download: the old mission must come back."""
    new = random_mission(NEW_ITEMS, 5000 + i)
    k = rng.randrange(1, NEW_ITEMS - 1)
    kind = "cancelled" if i % 2 == 0 else "refused"
    r = {"trial": i, "kind": kind, "at": k, "aborted": False, "kept": False}
    try:
        if kind == "cancelled":
            token = CancelToken()

            def progress(seq: int, n: int) -> None:
                if seq >= k:
                    token.cancel()

            try:
                b.link.upload(new, progress=progress, cancel=token)
            except Cancelled:
                r["aborted"] = True
        else:
            new[k] = new[k].__class__(**{**new[k].__dict__, "lat_deg": 95.0})
            try:
                b.link.upload(new)
            except MissionError as exc:
                r["aborted"] = "INVALID_PARAM5_X" in str(exc)
                r["error"] = str(exc)
        r["kept"] = wire_bytes(b.link.download()) == old_wire
    except Exception as exc:  # noqa: BLE001 - a failed trial is counted, the campaign goes on
        r["error"] = f"{type(exc).__name__}: {exc}"
    return r


def stats(values: list[float]) -> tuple[float, float]:
    return (statistics.median(values), max(values)) if values else (float("nan"),) * 2


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--items", type=int, default=500)
    ap.add_argument("--aborts", type=int, default=100)
    args = ap.parse_args()
    t0 = time.monotonic()
    b = Bench()
    try:
        trips = []
        for seed in range(1, args.seeds + 1):
            r = round_trip(b, seed, args.items)
            trips.append(r)
            up, down = r.get("upload", {}), r.get("download", {})
            print(f"seed {seed:>2}: {'ok ' if r['completed'] else 'FAILED'} identical "
                  f"{r['identical']}  up {up.get('duration_s', float('nan')):6.1f} s "
                  f"({up.get('retries', '-')} retries)  down "
                  f"{down.get('duration_s', float('nan')):6.1f} s "
                  f"({down.get('retries', '-')} retries)  loss "
                  f"{r['loss_gcs_to_vehicle']:.3f}/{r['loss_vehicle_to_gcs']:.3f}"
                  + (f"  {r['error']}" if "error" in r else ""), flush=True)
        b.reseed(99)
        rng = random.Random(99)
        old = random_mission(OLD_ITEMS, 4242)
        b.link.upload(old)
        old_wire = wire_bytes(old)
        aborts = []
        for i in range(args.aborts):
            a = abort(b, i, old_wire, rng)
            aborts.append(a)
            if not (a["aborted"] and a["kept"]):
                print(f"abort {i}: {a}", flush=True)
        print(f"aborts: {sum(a['aborted'] and a['kept'] for a in aborts)} of {len(aborts)} "
              "kept the previous mission", flush=True)
    finally:
        b.close()
    summary = summarize(trips, aborts, args, time.monotonic() - t0)
    checks = [
        ("round trips completed", summary["completed"], f"{args.seeds} of {args.seeds}",
         summary["completed"] == args.seeds),
        ("round trips byte-identical", summary["identical"], f"{args.seeds} of {args.seeds}",
         summary["identical"] == args.seeds),
        ("aborts that kept the previous mission", summary["aborts_kept"],
         f"{args.aborts} of {args.aborts}", summary["aborts_kept"] == args.aborts),
    ]
    for name, value, target, passed in checks:
        print(f"{'PASS' if passed else 'FAIL'}  {name:<40} {value:>8}  ({target})")
    os.makedirs(ROOT / "out" / "bench", exist_ok=True)
    (ROOT / "out" / "bench" / "links.json").write_text(json.dumps(
        {"summary": summary, "round_trips": trips, "aborts": aborts}, indent=2, default=str))
    print("\nwrote out/bench/links.json")
    print(f"wrote {write_section('reliability-links', markdown(summary, checks))}")
    return 0 if all(c[3] for c in checks) else 1


def summarize(trips: list[dict], aborts: list[dict], args, wall_s: float) -> dict:
    ups = [t["upload"] for t in trips if t["completed"]]
    downs = [t["download"] for t in trips if t["completed"]]
    s = {"seeds": args.seeds, "items": args.items, "completed": sum(t["completed"] for t in trips),
         "identical": sum(t["identical"] for t in trips),
         "aborts": len(aborts), "aborts_kept": sum(bool(a["aborted"] and a["kept"])
                                                   for a in aborts),
         "aborts_cancelled": sum(a["kind"] == "cancelled" for a in aborts),
         "aborts_refused": sum(a["kind"] == "refused" for a in aborts), "wall_s": wall_s}
    for name, rows in (("upload", ups), ("download", downs)):
        s[f"{name}_median_s"], s[f"{name}_max_s"] = stats([r["duration_s"] for r in rows])
        s[f"{name}_retries_median"], s[f"{name}_retries_max"] = stats(
            [r["retries"] for r in rows])
    s["loss_measured"] = stats([t["loss_gcs_to_vehicle"] for t in trips]
                               + [t["loss_vehicle_to_gcs"] for t in trips])
    return s


def markdown(s: dict, checks: list) -> str:
    """The "reliability-links" section of RESULTS.md."""
    rows = [(f"{s['items']}-item upload", f"{s['completed']} / {s['seeds']}", "",
             fmt(s["upload_median_s"]), fmt(s["upload_max_s"]),
             fmt(float(s["upload_retries_median"])), fmt(s["upload_retries_max"])),
            (f"{s['items']}-item download", f"{s['completed']} / {s['seeds']}",
             f"{s['identical']} / {s['seeds']}", fmt(s["download_median_s"]),
             fmt(s["download_max_s"]), fmt(float(s["download_retries_median"])),
             fmt(s["download_retries_max"]))]
    missed = [c for c in checks if not c[3]]
    body = ("Mission transfers over a hostile link (`benchmarks/bench_links.py`): vehicle-sim at "
            f"{SPEED:g}x behind `gcs.netem`'s proxy, 30 % loss each way, 5 % duplicates, 5 % "
            f"reordering (measured loss per direction and seed: median {fmt(s['loss_measured'][0])}"
            f", max {fmt(s['loss_measured'][1])}); one proxy seed and mission per run.\n\n"
            + markdown_table(("transfer", "completed", "byte-identical", "median (s)",
                              "max (s)", "retries median", "retries max"), rows)
            + f"\nAborted at a random item ({s['aborts_cancelled']} cancelled by the ground "
            f"station, {s['aborts_refused']} refused by the vehicle): {s['aborts_kept']} of "
            f"{s['aborts']} left the previous mission in place, byte-identical.\n"
            f"\nTargets: {len(checks) - len(missed)} of {len(checks)} met.\n")
    if missed:
        body += "\n" + markdown_table(("missed", "measured", "target"),
                                      [(c[0], c[1], c[2]) for c in missed])
    return body


if __name__ == "__main__":
    sys.exit(main())
