"""The ground station's signing (``gcs.link.signing``) with crafted frames, as the reader sees
them: what passes, the forged-timestamp lock-out, the state string the TUI shows, and the
switch to a new key once the vehicle uses it."""

from __future__ import annotations

import hashlib

import pytest
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from flightplan.signing import Verifier, timestamp_now  # noqa: E402
from gcs.link.signing import LinkSigning, setup_signing_message  # noqa: E402
from tests.unit.flightplan.test_signing import forged_future_frame, packer  # noqa: E402
from tests.unit.gcs.test_cli import one_line_error, run_main  # noqa: E402
from vehicle_sim.harness import free_udp_port  # noqa: E402

M = mavlink
KEY = hashlib.sha256(b"gcs key").digest()
NEW = hashlib.sha256(b"new gcs key").digest()


def decoded(frame: bytes):
    """The message the reader gets for ``frame`` (a parser without the key, as per datagram)."""
    msgs = mavlink.MAVLink(None).parse_buffer(frame)
    assert msgs and len(msgs) == 1
    return msgs[0]


def attitude(mav) -> bytes:
    return mav.attitude_encode(1000, 0.1, 0.2, 0.3, 0, 0, 0).pack(mav)


def vehicle(key: bytes | None):
    return packer(key, ts=timestamp_now(), sysid=1, compid=1)


def test_with_a_key_the_reader_drops_what_the_vehicle_did_not_sign():
    s = LinkSigning(KEY)
    assert s.state() == "on"
    v = vehicle(KEY)
    assert s.accept(decoded(attitude(v)))
    assert not s.accept(decoded(attitude(vehicle(None))))
    assert not s.accept(decoded(attitude(vehicle(NEW))))
    assert s.accept(decoded(vehicle(None).heartbeat_encode(2, 12, 0, 0, 3).pack(vehicle(None))))
    assert s.state() == "on, 2 rejected"


def test_a_forged_future_timestamp_does_not_lock_the_vehicle_out():
    s = LinkSigning(KEY)
    v = vehicle(KEY)
    first, second = attitude(v), attitude(v)
    assert s.accept(decoded(first))
    assert not s.accept(decoded(forged_future_frame(first)))
    assert s.accept(decoded(second))


def test_without_a_key_everything_passes_and_a_signing_vehicle_is_noted():
    s = LinkSigning()
    assert s.state() == "off"
    assert s.accept(decoded(attitude(vehicle(None))))
    assert s.accept(decoded(attitude(vehicle(KEY))))
    assert s.state() == "off (the vehicle signs)"


def test_outgoing_frames_are_signed_with_the_key():
    s = LinkSigning(KEY)
    mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    s.before_send(mav)
    frame = mav.heartbeat_encode(6, 8, 0, 0, 4).pack(mav)
    assert Verifier(KEY, 0).check(frame) is None


def test_expect_key_switches_when_the_vehicle_signs_with_it():
    s = LinkSigning()
    s.expect_key(KEY)
    assert s.accept(decoded(attitude(vehicle(None)))) and not s.switched.is_set()
    assert s.accept(decoded(attitude(vehicle(KEY))))
    assert s.switched.is_set() and s.key == KEY
    s.expect_key(None)                       # off: the first unsigned telemetry frame
    hb = vehicle(None)
    assert s.accept(decoded(hb.heartbeat_encode(2, 12, 0, 0, 3).pack(hb)))
    assert not s.switched.is_set()           # unsigned heartbeats say nothing: always allowed
    assert s.accept(decoded(attitude(vehicle(None))))
    assert s.switched.is_set() and not s.enabled


def test_setup_signing_message():
    mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)
    on = decoded(setup_signing_message(mav, 3, KEY, 12345).pack(mav))
    assert (on.target_system, on.target_component, bytes(on.secret_key), on.initial_timestamp
            ) == (3, 1, KEY, 12345)
    off = decoded(setup_signing_message(mav, 3, None, 12345).pack(mav))
    assert bytes(off.secret_key) == bytes(32) and off.initial_timestamp == 0


@pytest.mark.parametrize("args, needle", [
    (["signing", "setup"], "--key-file PATH is required"),
    (["signing", "setup", "--key-file", "/nonexistent/new.key"], "cannot read"),
    (["signing", "off", "--key-file", "/nonexistent/new.key"], "takes no --key-file"),
    (["param", "get", "MAV_SYS_ID", "--signing-key-file", "/nonexistent/k"], "cannot read"),
    (["command", "arm", "--signing-key-file", "/nonexistent/k"], "cannot read"),
])
def test_bad_signing_arguments_are_exit_2_before_any_vehicle(args, needle, capsys):
    out = run_main(capsys, *args, "--connect", f"udpin:127.0.0.1:{free_udp_port()}",
                   "--timeout", "1")
    one_line_error(out, 2, needle)
