"""MAVLink 2 signing's shared core (``flightplan.signing``) with crafted frames: every kind of
bad frame is rejected for its own reason, valid ones accepted, and the forged-future-timestamp
lock-out that pymavlink's own check falls for does not work."""

from __future__ import annotations

import hashlib
import struct

import pytest
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from flightplan.signing import (  # noqa: E402
    KeyFileError,
    Verifier,
    key_from_passphrase,
    load_key_file,
    signature,
    timestamp_now,
)

M = mavlink
KEY = hashlib.sha256(b"test key").digest()
OTHER = hashlib.sha256(b"other key").digest()
T0 = timestamp_now(1.7e9)


def packer(key: bytes | None, ts: int = T0, link_id: int = 0, sysid: int = 255,
           compid: int = 190) -> mavlink.MAVLink:
    mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    if key is not None:
        mav.signing.secret_key, mav.signing.sign_outgoing = key, True
        mav.signing.timestamp, mav.signing.link_id = ts, link_id
    return mav


def command(mav: mavlink.MAVLink, **kw) -> bytes:
    return mav.command_long_encode(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0,
                                   0).pack(mav, **kw)


def heartbeat(mav: mavlink.MAVLink) -> bytes:
    return mav.heartbeat_encode(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0).pack(mav)


def unknown_id_frame(key: bytes, ts: int = T0, msgid: int = 60000) -> bytes:
    """A well-formed signed frame of a message id the dialect does not know."""
    payload = b"\x01\x02\x03"
    head = struct.pack("<BBBBBBBHB", M.PROTOCOL_MARKER_V2, len(payload),
                       M.MAVLINK_IFLAG_SIGNED, 0, 0, 255, 190, msgid & 0xFFFF, msgid >> 16)
    body = head + payload + b"\x00\x00" + struct.pack("<BQ", 0, ts)[:7]
    return body + signature(key, body)


def test_valid_frames_are_accepted_and_stream_timestamps_advance():
    v = Verifier(KEY, T0)
    mav = packer(KEY)
    for _ in range(5):
        assert v.check(command(mav)) is None
    assert v.accepted == 5 and v.rejected_total == 0
    assert v.streams[(0, 255, 190)] == T0 + 4 and v.timestamp == T0 + 4


@pytest.mark.parametrize("kind, frame, reason", [
    ("unsigned", command(packer(None)), "unsigned"),
    ("wrong key", command(packer(OTHER)), "bad-signature"),
    ("mavlink 1", command(packer(None), force_mavlink1=True), "mavlink1"),
    ("mavlink 1 heartbeat", packer(None).heartbeat_encode(6, 8, 0, 0, 0).pack(
        packer(None), force_mavlink1=True), "mavlink1"),
    ("unknown id", unknown_id_frame(KEY), "unknown-id"),
    ("cut short", command(packer(KEY))[:-1], "malformed"),
    ("bad magic", b"\x55" + command(packer(KEY))[1:], "malformed"),
    ("empty", b"", "malformed"),
])
def test_bad_frames_are_rejected(kind, frame, reason):
    v = Verifier(KEY, T0)
    assert v.check(frame) == reason, kind
    assert v.rejected[reason] == 1 and v.accepted == 0


def test_every_flipped_bit_is_rejected():
    """Any single bit flipped anywhere in header, payload, CRC, link id, timestamp or
    signature: the signature no longer matches (or the frame no longer parses)."""
    good = command(packer(KEY))
    for i in range(len(good)):
        for bit in range(8):
            bad = bytearray(good)
            bad[i] ^= 1 << bit
            assert Verifier(KEY, T0).check(bad) is not None, (i, bit)


def test_replayed_and_stale_frames_are_rejected():
    v = Verifier(KEY, T0)
    mav = packer(KEY)
    first = command(mav)
    assert v.check(first) is None
    assert v.check(first) == "replay"                    # the same frame again
    mav.signing.timestamp = T0 - 10                       # an older timestamp, same stream
    assert v.check(command(mav)) == "replay"
    # a new stream more than a minute behind our own timestamp
    old = packer(KEY, ts=T0 - 61 * 100_000, link_id=7)
    assert v.check(command(old)) == "stale"
    recent = packer(KEY, ts=T0 - 59 * 100_000, link_id=8)
    assert v.check(command(recent)) is None


def test_heartbeat_and_radio_status_pass_unsigned_only():
    v = Verifier(KEY, T0)
    mav = packer(None)
    assert v.check(heartbeat(mav)) is None
    assert v.check(mav.radio_status_encode(200, 180, 90, 80, 70, 0, 0).pack(mav)) is None
    assert v.check(mav.param_request_list_encode(1, 1).pack(mav)) == "unsigned"
    assert v.accepted_unsigned == 2


def test_signing_off_accepts_everything():
    v = Verifier(None)
    for frame in (command(packer(None)), command(packer(OTHER)), unknown_id_frame(OTHER)):
        assert v.check(frame) is None


def forged_future_frame(genuine: bytes, years: float = 10.0) -> bytes:
    """The genuine frame's stream (link id, sysid, compid) with a far-future timestamp and a
    garbage signature: what an attacker without the key can send."""
    future = T0 + int(years * 365 * 86400 * 100_000)
    f = bytearray(genuine)
    f[-12:-6] = future.to_bytes(6, "little")
    f[-6:] = b"\xde\xad\xbe\xef\x00\x01"
    return bytes(f)


def test_a_forged_future_timestamp_cannot_lock_the_real_peer_out():
    mav = packer(KEY)
    first, second = command(mav), command(mav)
    v = Verifier(KEY, T0)
    assert v.check(first) is None
    assert v.check(forged_future_frame(first)) == "bad-signature"
    assert v.check(second) is None              # the real ground station still gets through
    assert v.timestamp < T0 + 100


def test_pymavlink_alone_falls_for_the_lock_out():
    """Why the verification is our own: pymavlink stores the forged timestamp first."""
    mav = packer(KEY)
    first, second = command(mav), command(mav)
    rx = mavlink.MAVLink(None)
    rx.signing.secret_key, rx.signing.timestamp = KEY, T0
    assert rx.decode(bytearray(first)).get_signed()
    with pytest.raises(mavlink.MAVError):
        rx.decode(bytearray(forged_future_frame(first)))
    with pytest.raises(mavlink.MAVError):          # the genuine next frame: "old timestamp"
        rx.decode(bytearray(second))


def test_prepare_send_signs_with_a_timestamp_never_behind_the_clock():
    v = Verifier(KEY, 0)
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    v.prepare_send(mav)
    frame = heartbeat(mav)
    assert frame[2] & M.MAVLINK_IFLAG_SIGNED
    assert int.from_bytes(frame[-12:-6], "little") >= timestamp_now() - 100_000
    assert Verifier(KEY, 0).check(frame) is None
    Verifier(None).prepare_send(mav)
    assert not heartbeat(mav)[2] & M.MAVLINK_IFLAG_SIGNED


def test_key_files(tmp_path):
    raw = tmp_path / "raw.key"
    raw.write_bytes(KEY)
    assert load_key_file(raw) == KEY
    phrase = tmp_path / "phrase.txt"
    phrase.write_text("correct horse battery staple\n")
    assert load_key_file(phrase) == hashlib.sha256(b"correct horse battery staple").digest()
    assert key_from_passphrase("correct horse battery staple") == load_key_file(phrase)
    for bad, needle in ((b"", "empty"), (b"\n", "empty"), (bytes(32), "all-zero"),
                        (b"\xff\xfe\x00", "neither")):
        p = tmp_path / "bad.key"
        p.write_bytes(bad)
        with pytest.raises(KeyFileError, match=needle):
            load_key_file(p)
    with pytest.raises(KeyFileError, match="cannot read"):
        load_key_file(tmp_path / "missing.key")
