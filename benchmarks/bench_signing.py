"""Benchmark: MAVLink 2 signing's receive checks at the issue's size (issue 10, "Message
signing"): 10^4 frames of each bad kind against both receiving sides, with a key set.

* vehicle: each frame as one datagram through the endpoint's receive path
  (``MavlinkEndpoint._datagram``: a fresh pymavlink parser, then the signing check); a frame
  counts as accepted when it reaches the message handlers;
* ground station: each frame decoded as the reader decodes it, then ``LinkSigning.accept``.

Kinds: unsigned, wrong key, one bit flipped (anywhere), replayed, stale (a new stream more than
a minute behind), MAVLink 1, unknown message id (validly signed), and the lock-out attack (a
forged frame with a far-future timestamp on the genuine stream, each followed by the genuine
next frame, which must still pass). Valid frames: 10^4, all must pass. Also the frames/s of the
verification alone and of the vehicle's whole receive path with signing off and on.

Prints a table and writes the "reliability-signing" section of benchmarks/RESULTS.md. Exits 1
if a bad frame gets through or a valid one is dropped.

    .venv/bin/python benchmarks/bench_signing.py
"""

from __future__ import annotations

import hashlib
import random
import struct
import sys
import time
from types import SimpleNamespace

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402
from results_md import fmt, markdown_table, write_section  # noqa: E402

from flightplan.signing import Verifier, signature, timestamp_now  # noqa: E402
from gcs.link.signing import LinkSigning  # noqa: E402
from vehicle_sim.mavlink.endpoint import MavlinkEndpoint  # noqa: E402
from vehicle_sim.mavlink.signing import VehicleSigning  # noqa: E402

M = mavlink
N = 10_000
SEED = 10
KEY = hashlib.sha256(b"bench key").digest()
WRONG = hashlib.sha256(b"not the key").digest()
MINUTE = 60 * 100_000


def packer(key: bytes | None, ts: int, link_id: int = 0, sysid: int = 255, compid: int = 190):
    mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    if key is not None:
        mav.signing.secret_key, mav.signing.sign_outgoing = key, True
        mav.signing.timestamp, mav.signing.link_id = ts, link_id
    return mav


def some_message(mav, rng: random.Random, target: int):
    """One of the messages a ground station sends, with random content."""
    k = rng.randrange(5)
    if k == 0:
        return mav.command_long_encode(target, 1, rng.choice((400, 176, 22, 21, 20, 512)), 0,
                                       *(rng.uniform(-10, 10) for _ in range(7)))
    if k == 1:
        return mav.param_set_encode(target, 1, b"MPC_XY_CRUISE", rng.uniform(1, 10), 9)
    if k == 2:
        return mav.set_position_target_local_ned_encode(
            0, target, 1, 1, 0x0DF8, *(rng.uniform(-50, 50) for _ in range(9)), 0, 0)
    if k == 3:
        return mav.mission_count_encode(target, 1, rng.randrange(1, 500), 0)
    return mav.param_request_list_encode(target, 1)


def frames_of_kind(kind: str, rng: random.Random, t0: int) -> tuple[list[bytes], list[bytes]]:
    """(warm-up frames the receiver sees first, the N frames of ``kind``)."""
    if kind == "valid":
        mav = packer(KEY, t0)
        return [], [some_message(mav, rng, 1).pack(mav) for _ in range(N)]
    if kind == "unsigned":
        mav = packer(None, t0)
        return [], [some_message(mav, rng, 1).pack(mav) for _ in range(N)]
    if kind == "wrong key":
        mav = packer(WRONG, t0)
        return [], [some_message(mav, rng, 1).pack(mav) for _ in range(N)]
    if kind == "bit flipped":
        mav = packer(KEY, t0)
        out = []
        for _ in range(N):
            f = bytearray(some_message(mav, rng, 1).pack(mav))
            f[rng.randrange(len(f))] ^= 1 << rng.randrange(8)
            out.append(bytes(f))
        return [], out
    if kind == "replayed":
        mav = packer(KEY, t0)
        seen = [some_message(mav, rng, 1).pack(mav) for _ in range(N)]
        return seen, [seen[rng.randrange(N)] for _ in range(N)]
    if kind == "stale":
        out = []
        for i in range(N):                       # every frame a new stream
            mav = packer(KEY, t0 - MINUTE - rng.randrange(1, 10 * MINUTE), link_id=i % 256,
                         sysid=1 + (i // 256) % 250, compid=190)
            out.append(some_message(mav, rng, 1).pack(mav))
        return [], out
    if kind == "MAVLink 1":
        mav = packer(None, t0)
        return [], [some_message(mav, rng, 1).pack(mav, force_mavlink1=True) for _ in range(N)]
    if kind == "unknown id":
        out = []
        for i in range(N):
            msgid = rng.choice((9000, 42000, 60000, 0xFFFFFF))
            payload = rng.randbytes(rng.randrange(1, 40))
            head = struct.pack("<BBBBBBBHB", M.PROTOCOL_MARKER_V2, len(payload),
                               M.MAVLINK_IFLAG_SIGNED, 0, i & 0xFF, 255, 190, msgid & 0xFFFF,
                               msgid >> 16)
            body = head + payload + rng.randbytes(2) + struct.pack("<BQ", 0, t0 + i)[:7]
            out.append(body + signature(KEY, body))
        return [], out
    raise ValueError(kind)


BAD_KINDS = ("unsigned", "wrong key", "bit flipped", "replayed", "stale", "MAVLink 1",
             "unknown id")


class _Link:
    remote = ("127.0.0.1", 14550)
    last_rx_wall = None

    def send(self, data: bytes) -> None:
        pass


def vehicle_receiver(t0: int):
    """The endpoint with a key; returns (feed(frame) -> accepted?, endpoint)."""
    sig = VehicleSigning(KEY, clock=lambda: t0)
    ep = MavlinkEndpoint([_Link()], 1, SimpleNamespace(armed=False), None,
                         lambda: SimpleNamespace(time_s=0.0), lambda *a: None, {},
                         log=lambda text: None, signing=sig)
    hits = [0]

    def dispatch(link, msg, peer, addr):
        hits[0] += 1

    ep._dispatch = dispatch
    link = ep.links[0]

    def feed(frame: bytes) -> bool:
        before = hits[0]
        ep._datagram(link, frame, ("127.0.0.1", 40000))
        return hits[0] > before

    return feed, ep


def gcs_receiver(t0: int):
    s = LinkSigning(KEY)
    s.verifier.timestamp = t0

    def feed(frame: bytes) -> bool:
        parser = mavlink.MAVLink(None)
        parser.robust_parsing = True
        try:
            msgs = parser.parse_buffer(frame) or []
        except Exception:  # noqa: BLE001 - a frame pymavlink cannot parse is dropped
            return False
        return any(m.get_type() != "BAD_DATA" and s.accept(m) for m in msgs)

    return feed


def run_kind(kind: str, t0: int) -> dict:
    rng = random.Random(f"{SEED}:{kind}")
    warm, frames = frames_of_kind(kind, rng, t0)
    out = {}
    for side, make in (("vehicle", lambda: vehicle_receiver(t0)[0]),
                       ("gcs", lambda: gcs_receiver(t0))):
        feed = make()
        for f in warm:
            assert feed(f), f"{side}: a warm-up frame of {kind!r} was refused"
        out[side] = sum(feed(f) for f in frames)
    return out


def lock_out_attack(t0: int) -> dict:
    """N forged far-future frames on the genuine stream, each followed by the genuine next
    frame: how many forged got through, how many genuine were locked out."""
    rng = random.Random(f"{SEED}:lock-out")
    mav = packer(KEY, t0)
    out = {}
    genuine = [some_message(mav, rng, 1).pack(mav) for _ in range(N + 1)]
    for side, feed in (("vehicle", vehicle_receiver(t0)[0]), ("gcs", gcs_receiver(t0))):
        assert feed(genuine[0])
        forged_in = locked_out = 0
        for i in range(N):
            f = bytearray(genuine[i])
            f[-12:-6] = rng.randrange(t0 + MINUTE, 1 << 48).to_bytes(6, "little")
            f[-6:] = rng.randbytes(6)
            forged_in += feed(bytes(f))
            locked_out += not feed(genuine[i + 1])
        out[side] = (forged_in, locked_out)
    return out


def rates(t0: int) -> dict:
    """Frames/s: Verifier.check alone; the vehicle's receive path with signing off and on."""
    rng = random.Random(f"{SEED}:rates")
    mav = packer(KEY, t0)
    signed = [some_message(mav, rng, 1).pack(mav) for _ in range(N)]
    plain_mav = packer(None, t0)
    plain = [some_message(plain_mav, rng, 1).pack(plain_mav) for _ in range(N)]
    v = Verifier(KEY, t0)
    t = time.perf_counter()
    assert all(v.check(f) is None for f in signed)
    verify = N / (time.perf_counter() - t)
    feed_on = vehicle_receiver(t0)[0]
    t = time.perf_counter()
    assert all(feed_on(f) for f in signed)
    path_on = N / (time.perf_counter() - t)
    feed_off, ep = vehicle_receiver(t0)
    ep.signing.set_key(None)
    t = time.perf_counter()
    assert all(feed_off(f) for f in plain)
    path_off = N / (time.perf_counter() - t)
    return {"verify_fps": verify, "path_on_fps": path_on, "path_off_fps": path_off}


def main() -> int:
    t0 = timestamp_now()
    results = {kind: run_kind(kind, t0) for kind in ("valid", *BAD_KINDS)}
    attack = lock_out_attack(t0)
    speed = rates(t0)
    rows, missed = [], []
    for kind, acc in results.items():
        if kind == "valid":
            ok = all(n == N for n in acc.values())
            cells = [f"{100 * n / N:.2f} % accepted" for n in acc.values()]
            target = "100 % accepted"
        else:
            ok = all(n == 0 for n in acc.values())
            cells = [f"{100 * (N - n) / N:.2f} % rejected" for n in acc.values()]
            target = "100 % rejected"
        rows.append((kind, N, *cells, target))
        if not ok:
            missed.append(kind)
    cells = []
    for side in ("vehicle", "gcs"):
        forged_in, locked = attack[side]
        cells.append(f"{100 * (N - forged_in) / N:.2f} % rejected, {locked} genuine locked out")
        if forged_in or locked:
            missed.append(f"lock-out ({side})")
    rows.append(("forged future timestamp (lock-out)", N, *cells,
                 "100 % rejected, 0 locked out"))
    table = markdown_table(("frames", "n", "vehicle", "ground station", "target"), rows)
    print(table)
    print(f"verification {speed['verify_fps']:.0f} frames/s; vehicle receive path "
          f"{speed['path_on_fps']:.0f} frames/s signed, {speed['path_off_fps']:.0f} unsigned")
    body = ("Message signing (`benchmarks/bench_signing.py`): 10^4 frames of each kind, each "
            "as one datagram through the vehicle's receive path (fresh parser, signing check, "
            "handlers) and through the ground station's (decode, `LinkSigning.accept`), key "
            f"set on both, seed {SEED}.\n\n" + table
            + f"\nSpeed: signature verification {fmt(speed['verify_fps'])} frames/s; the "
            f"vehicle's whole receive path {fmt(speed['path_on_fps'])} frames/s signed against "
            f"{fmt(speed['path_off_fps'])} frames/s with signing off.\n"
            + (f"\nMissed: {', '.join(missed)}.\n" if missed else "\nAll targets met.\n"))
    print(f"wrote {write_section('reliability-signing', body)}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
