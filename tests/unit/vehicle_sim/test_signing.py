"""The vehicle's signing (``vehicle_sim.mavlink.signing``) through the endpoint's receive hook,
with crafted datagrams: what is dropped, what is dispatched, SETUP_SIGNING's rules, the signed
output, and the key and timestamp kept in the state directory."""

from __future__ import annotations

import hashlib
from types import SimpleNamespace

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from flightplan.signing import Verifier, timestamp_now  # noqa: E402
from tests.unit.flightplan.test_signing import (  # noqa: E402
    command,
    forged_future_frame,
    heartbeat,
    packer,
    unknown_id_frame,
)
from vehicle_sim.mavlink.endpoint import MavlinkEndpoint  # noqa: E402
from vehicle_sim.mavlink.signing import RESERVE_UNITS, SIGNING_FILE, VehicleSigning  # noqa: E402

M = mavlink
KEY = hashlib.sha256(b"vehicle key").digest()
NEW = hashlib.sha256(b"new key").digest()
ADDR = ("127.0.0.1", 40000)


class FakeLink:
    def __init__(self) -> None:
        self.sent: list[bytes] = []
        self.remote = ("127.0.0.1", 14550)
        self.last_rx_wall = None
        self.tx_seq = 0                  # the link's next MAVLink sequence number

    def send(self, data: bytes) -> None:
        self.sent.append(data)


def endpoint(signing: VehicleSigning, armed: bool = False):
    ep = MavlinkEndpoint([FakeLink()], 1, SimpleNamespace(armed=armed), None,
                         lambda: SimpleNamespace(time_s=0.0), lambda *a: None, {},
                         log=lambda text: None, signing=signing)
    seen: list[str] = []
    real = ep._dispatch

    def dispatch(link, msg, peer, addr):
        seen.append(msg.get_type())
        if msg.get_type() == "SETUP_SIGNING":
            real(link, msg, peer, addr)

    ep._dispatch = dispatch
    return ep, ep.links[0], seen


def setup_frame(mav, key: bytes | None, ts: int | None = None) -> bytes:
    secret = list(key) if key is not None else [0] * 32
    stamp = (timestamp_now() if ts is None else ts) if key is not None else 0
    return mav.setup_signing_encode(1, 1, secret, stamp).pack(mav)


def test_with_a_key_only_valid_frames_reach_the_handlers():
    ep, link, seen = endpoint(VehicleSigning(KEY))
    good = packer(KEY, ts=timestamp_now())
    genuine = command(good)
    for frame in (command(packer(None)), command(packer(NEW)), unknown_id_frame(KEY),
                  command(packer(None), force_mavlink1=True), forged_future_frame(genuine)):
        ep._datagram(link, frame, ADDR)
    # the unknown id never reaches the signature check: the decoder drops every frame of an
    # unknown id (no CRC extra to check it by), signing or not
    assert seen == [] and ep.signing.rejected == 4 and ep.rx_unknown == 1
    assert link.remote != ADDR                  # a rejected frame never redirects the replies
    ep._datagram(link, genuine, ADDR)
    ep._datagram(link, genuine, ADDR)           # replayed
    ep._datagram(link, command(good), ADDR)     # after the forged future timestamp
    ep._datagram(link, heartbeat(packer(None)), ("127.0.0.1", 40001))   # unsigned heartbeat
    assert seen == ["COMMAND_LONG", "COMMAND_LONG", "HEARTBEAT"]
    assert link.remote == ADDR                  # steered by signed frames only
    assert ep.signing.rejected == 5


def test_everything_sent_is_signed_with_the_key():
    ep, link, _ = endpoint(VehicleSigning(KEY))
    ep.statustext("hello")
    ep.broadcast(ep.mav.heartbeat_encode(2, 12, 0, 0, 3))
    check = Verifier(KEY, 0)
    assert len(link.sent) == 2 and all(check.check(f) is None for f in link.sent)


def test_no_key_first_setup_signing_is_trusted_then_only_signed_ones():
    ep, link, _ = endpoint(VehicleSigning())
    anyone = packer(None, sysid=200)
    ep._datagram(link, setup_frame(anyone, KEY), ADDR)
    assert ep.signing.enabled and ep.signing.verifier.key == KEY
    assert Verifier(KEY, 0).check(link.sent[-1]) is None     # the STATUSTEXT is signed
    # an unsigned (or wrong-key) SETUP_SIGNING no longer changes it
    ep._datagram(link, setup_frame(anyone, NEW), ADDR)
    ep._datagram(link, setup_frame(packer(NEW, ts=timestamp_now()), NEW), ADDR)
    assert ep.signing.verifier.key == KEY
    # one signed with the current key does
    ep._datagram(link, setup_frame(packer(KEY, ts=timestamp_now()), NEW), ADDR)
    assert ep.signing.verifier.key == NEW
    # and an all-zero key turns signing off (MAVProxy's "signing remove")
    ep._datagram(link, setup_frame(packer(NEW, ts=timestamp_now() + 10), None), ADDR)
    assert not ep.signing.enabled
    assert not link.sent[-1][2] & M.MAVLINK_IFLAG_SIGNED


def test_key_change_refused_while_armed():
    ep, link, _ = endpoint(VehicleSigning(), armed=True)
    ep._datagram(link, setup_frame(packer(None), KEY), ADDR)
    assert not ep.signing.enabled
    assert b"refused while armed" in link.sent[-1]


def test_key_and_timestamp_persist_and_the_timestamp_never_goes_back(tmp_path):
    clock = [timestamp_now()]
    s = VehicleSigning(state_dir=tmp_path, clock=lambda: clock[0])
    assert not (tmp_path / SIGNING_FILE).exists()           # nothing to keep without a key
    s.set_key(KEY, clock[0])
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    for _ in range(3):
        s.before_send(mav)
        last = heartbeat(mav)
    sent_ts = int.from_bytes(last[-12:-6], "little")
    assert (tmp_path / SIGNING_FILE).stat().st_mode & 0o777 == 0o600
    # restart with the clock an hour behind (no RTC): the key is back, the timestamp ahead
    clock[0] -= 3600 * 100_000
    again = VehicleSigning(state_dir=tmp_path, clock=lambda: clock[0])
    assert again.verifier.key == KEY and again.source == "state dir"
    mav2 = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    again.before_send(mav2)
    assert int.from_bytes(heartbeat(mav2)[-12:-6], "little") > sent_ts
    # the reservation is renewed before the timestamp in use reaches it
    clock[0] = sent_ts + RESERVE_UNITS
    again.before_send(mav2)
    heartbeat(mav2)
    assert VehicleSigning(state_dir=tmp_path, clock=lambda: 0).verifier.timestamp > clock[0]


def test_key_file_wins_over_the_stored_key(tmp_path):
    VehicleSigning(state_dir=tmp_path).set_key(KEY)
    s = VehicleSigning(NEW, state_dir=tmp_path)
    assert s.verifier.key == NEW and s.source == "key file"


def test_a_corrupt_signing_file_falls_back_to_the_previous_one(tmp_path):
    s = VehicleSigning(state_dir=tmp_path)
    s.set_key(KEY)
    s.set_key(NEW)                               # signing.bin.prev holds KEY
    (tmp_path / SIGNING_FILE).write_bytes(b"\x00" * 7)
    logs: list[str] = []
    again = VehicleSigning(state_dir=tmp_path, log=logs.append)
    assert again.verifier.key == KEY
    assert any("corrupt" in t for t in logs) and any("previous good" in t for t in logs)


def test_vehicle_sim_refuses_an_unusable_key_file(tmp_path, capsys):
    from vehicle_sim.cli import main

    empty = tmp_path / "empty.key"
    empty.write_bytes(b"")
    for path, needle in ((tmp_path / "missing.key", "cannot read"), (empty, "empty")):
        assert main(["--signing-key-file", str(path)]) == 2
        err = capsys.readouterr().err
        assert needle in err and "Traceback" not in err and len(err.splitlines()) == 1


def test_a_restart_at_any_moment_never_reuses_a_timestamp(tmp_path):
    """Sends over a quarter of an hour of clock, reservations renewed on the way, a "kill -9"
    after any of them, and a restart whose clock went back an hour: its first timestamp is
    above every one sent, and at most half a reservation ahead of the last."""
    import random

    rng = random.Random(5)
    clock = [timestamp_now()]
    s = VehicleSigning(KEY, state_dir=tmp_path, clock=lambda: clock[0])
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    sent = 0
    for step in range(120):
        clock[0] += rng.randrange(0, 15 * 100_000)             # up to 15 s between sends
        for _ in range(rng.randrange(1, 30)):
            s.before_send(mav)
            sent = max(sent, int.from_bytes(heartbeat(mav)[-12:-6], "little"))
        if step % 12 == 0:
            back = clock[0] - 3600 * 100_000
            again = VehicleSigning(state_dir=tmp_path, clock=lambda b=back: b)
            m2 = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
            again.before_send(m2)
            first = int.from_bytes(heartbeat(m2)[-12:-6], "little")
            assert sent < first <= sent + RESERVE_UNITS // 2 + 100, step
