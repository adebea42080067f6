"""Benchmark: 1000 commands through 30 % loss each way (issue 10, "Hostile links"): each one
executed exactly once against vehicle-sim, >= 99 % acknowledged within three retries.

Exactly once holds against vehicle-sim only: it answers a resend or a duplicated frame of an
ACCEPTED command with its first ACK (``vehicle_sim.mavlink.commands.Retransmissions``). PX4 runs
every COMMAND_LONG it receives, so there each resend after a lost ACK, and each extra copy, is
one more photo; the gcs sends one copy by default.

The ground station (``gcs.client.VehicleLink``) talks to ``vehicle-sim --speed 1`` through the
seeded proxy (``gcs.netem.LossyProxy``, 30 % loss in each direction). Each command is a single
camera shot (MAV_CMD_DO_DIGICAM_CONTROL, param 5 = 1, param 6 = its own "command identity"),
whose every execution is one image with the next index; a second, direct link of the vehicle
(no proxy) sees every CAMERA_IMAGE_CAPTURED. The gcs resends after 0.3 s with confirmation
counting up (as MAVSDK), and keeps resending past three retries until the ACK, so that every
command is eventually answered: an answered command ran at least once, so N answered commands
and N images mean each ran exactly once.

Two runs: ``copies 1`` sends each transmission once (as MAVSDK; with independent 30 % loss a
transmission and its ACK both get through 49 % of the time, so at most 1 - 0.51^4 = 93.2 % can
be answered within three retries), ``copies 2`` sends each transmission twice as the same frame,
which this vehicle recognises as a duplicate (1 - 0.26^4 = 99.5 % expected). The target applies
to ``copies 2``; exactly-once to both. Writes the "reliability-commands" section of
benchmarks/RESULTS.md and out/bench/commands.json; exits 1 on a missed target.

    .venv/bin/python benchmarks/bench_commands.py [--commands N] [--seed S]
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402
from results_md import fmt, markdown_table, write_section

from gcs.client import VehicleLink  # noqa: E402
from gcs.link.errors import CommandError  # noqa: E402
from gcs.netem.proxy import Impairment, LossyProxy  # noqa: E402
from vehicle_sim.harness import Gcs, free_udp_port, vehicle_process  # noqa: E402

M = mavlink
ROOT = Path(__file__).resolve().parent.parent
COMMANDS = 1000
LOSS = 0.30
TIMEOUT_S = 0.3
MAX_RETRIES = 12            # past the three that count, so that every command gets its ACK
TARGET_ACKED = 0.99


class ImageCounter(threading.Thread):
    """Every CAMERA_IMAGE_CAPTURED index on the vehicle's direct link."""

    def __init__(self, gcs: Gcs) -> None:
        super().__init__(name="images", daemon=True)
        self.gcs, self.indices, self.running = gcs, [], True

    def run(self) -> None:
        while self.running:
            m = self.gcs.conn.recv_match(type="CAMERA_IMAGE_CAPTURED", blocking=True,
                                         timeout=0.1)
            if m is not None:
                self.indices.append(m.image_index)

    def wait_for(self, n: int, timeout_s: float = 5.0) -> None:
        deadline = time.monotonic() + timeout_s
        while len(self.indices) < n and time.monotonic() < deadline:
            time.sleep(0.05)


def campaign(n: int, copies: int, seed: int, loss: float = LOSS) -> dict:
    """``n`` camera-shot commands through the lossy proxy; the figures as a dict."""
    gcs_port = free_udp_port()
    imp = Impairment(loss=loss)
    # the vehicle is the proxy's client (it sends to the listen port), the gcs its target:
    # "up" is vehicle -> gcs here
    with LossyProxy(0, ("127.0.0.1", gcs_port), up=imp, down=imp, seed=seed) as proxy, \
            vehicle_process("--udp-out", f"127.0.0.1:{proxy.port}", speed=1.0,
                            ports=1) as (proc, ports):
        direct = Gcs(ports[0])
        counter = ImageCounter(direct)
        counter.start()
        link = VehicleLink(f"udpin:127.0.0.1:{gcs_port}")
        tries, unanswered = [], 0
        t0 = time.monotonic()
        try:
            link.connect(timeout_s=30)
            for i in range(n):
                try:
                    link.command(M.MAV_CMD_DO_DIGICAM_CONTROL, 0, 0, 0, 0, 1, i + 1, 0,
                                 retries=MAX_RETRIES, timeout_s=TIMEOUT_S, copies=copies)
                    tries.append(link.last_command_tries)
                except CommandError:
                    unanswered += 1
                if (i + 1) % 50 == 0:
                    print(f"  copies {copies}: {i + 1} commands, "
                          f"{time.monotonic() - t0:.0f} s", flush=True)
            duration = time.monotonic() - t0
            counter.wait_for(n)
            time.sleep(0.5)                       # any late (double) shot shows up too
        finally:
            link.close()
            counter.running = False
            counter.join(timeout=2)
            direct.close()
        stats = proxy.stats()
    images = counter.indices
    acked_in_3 = sum(1 for t in tries if t <= 4)
    exactly_once = (unanswered == 0 and len(images) == n
                    and sorted(images) == list(range(n)))
    return {
        "commands": n, "copies": copies, "loss": loss, "seed": seed,
        "answered": len(tries), "unanswered": unanswered, "images": len(images),
        "distinct_images": len(set(images)), "exactly_once": exactly_once,
        "acked_within_3_retries": acked_in_3, "acked_fraction": acked_in_3 / n,
        "mean_tries": sum(tries) / max(1, len(tries)), "max_tries": max(tries, default=0),
        "duration_s": duration,
        "proxy_up": {"received": stats.up.received, "dropped": stats.up.dropped},
        "proxy_down": {"received": stats.down.received, "dropped": stats.down.dropped},
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--commands", type=int, default=COMMANDS)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    runs = [campaign(args.commands, copies, args.seed) for copies in (1, 2)]
    rows, checks = [], []
    for r in runs:
        up, down = r["proxy_up"], r["proxy_down"]
        rows.append((r["copies"], r["commands"], r["images"], "yes" if r["exactly_once"]
                     else "**NO**", f"{100 * r['acked_fraction']:.1f} %",
                     f"{r['mean_tries']:.2f} / {r['max_tries']}", f"{r['duration_s']:.0f}",
                     f"{100 * up['dropped'] / max(1, up['received']):.0f} / "
                     f"{100 * down['dropped'] / max(1, down['received']):.0f} %"))
        checks.append((f"copies {r['copies']}: exactly once against vehicle-sim",
                       r["exactly_once"], "yes", r["exactly_once"]))
    best = runs[-1]
    checks.append(("copies 2 (vehicle-sim only): ACKed within three retries",
                   best["acked_fraction"],
                   f">= {TARGET_ACKED}", best["acked_fraction"] >= TARGET_ACKED))
    for name, value, target, ok in checks:
        print(f"{'PASS' if ok else 'FAIL'}  {name:<48} {fmt(value):>8}  ({target})")
    out = ROOT / "out" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    (out / "commands.json").write_text(json.dumps(runs, indent=2))
    missed = [c for c in checks if not c[3]]
    body = (f"Commands through {100 * LOSS:.0f} % loss each way (`benchmarks/bench_commands.py`"
            ", `gcs.netem.LossyProxy` seed "
            f"{args.seed}, `vehicle-sim --speed 1`): camera shots (DO_DIGICAM_CONTROL, each "
            "with its own command identity), counted as images on a direct link; resend after "
            f"{TIMEOUT_S} s, confirmation counting up. `copies 1` is MAVSDK's way (at most "
            "93.2 % can be answered within three retries at this loss); `copies 2` sends each "
            "transmission twice as the same frame, recognised by vehicle-sim as a duplicate. "
            "Exactly once is vehicle-sim's (beyond PX4): PX4 runs every copy and every resend "
            "it receives, so against PX4 a lost ACK means a second photo and `copies 2` "
            "doubles them; `gcs` sends one copy by default."
            "\n\n" + markdown_table(
                ("copies", "commands", "images", "exactly once (vehicle-sim)",
                 "ACKed within 3 retries",
                 "tries mean / max", "time (s)", "lost vehicle→gcs / gcs→vehicle"), rows)
            + f"\nTargets: {len(checks) - len(missed)} of {len(checks)} met.\n")
    print(f"wrote {write_section('reliability-commands', body)}")
    return 0 if not missed else 1


if __name__ == "__main__":
    sys.exit(main())
