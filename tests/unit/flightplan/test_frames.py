"""flightplan.frames: one UDP datagram decoded on its own, every valid frame recovered after a
malformed one (pymavlink's stream parser trusts a bad frame's length and swallows what
follows)."""

import random

import pytest
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from flightplan.frames import decode_datagram, frame_length  # noqa: E402

M = mavlink


def _mav(sysid: int = 255) -> M.MAVLink:
    return M.MAVLink(None, srcSystem=sysid, srcComponent=190)


def _hb(mav: M.MAVLink, custom_mode: int = 0) -> bytes:
    return mav.heartbeat_encode(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, custom_mode,
                                M.MAV_STATE_ACTIVE).pack(mav)


def _cmd(mav: M.MAVLink) -> bytearray:
    return bytearray(mav.command_long_encode(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0,
                                             0, 0, 0).pack(mav))


def _broken(kind: str) -> bytes:
    f = _cmd(_mav())
    if kind == "long by one":
        f[1] += 1
    elif kind == "short by one":
        f[1] -= 1
    elif kind == "length 255":
        f[1] = 255
    elif kind == "length 0":
        f[1] = 0
    elif kind == "truncated":
        f = f[:15]
    elif kind == "bad crc":
        f[-1] ^= 0xFF
    elif kind == "incompat flags":
        f[2] = 0x04
    elif kind == "signed flag, no signature":
        f[2] = M.MAVLINK_IFLAG_SIGNED
    elif kind == "lone start byte":
        f = bytearray(b"\xfd")
    elif kind == "unknown id hiding a frame":
        f = bytearray(b"\xfd\x40\x00\x00\x00\x07\x01\x99\x99\x99")   # 64-byte payload claimed
    return bytes(f)


KINDS = ("long by one", "short by one", "length 255", "length 0", "truncated", "bad crc",
         "incompat flags", "signed flag, no signature", "lone start byte",
         "unknown id hiding a frame")


@pytest.mark.parametrize("kind", KINDS)
def test_valid_frames_after_a_malformed_one_in_the_same_datagram_are_kept(kind):
    mav = _mav()
    data = _broken(kind) + _hb(mav, 1) + bytes(_cmd(mav)) + _hb(mav, 2)
    got = decode_datagram(mav, data)
    assert [m.get_type() for m in got.messages] == ["HEARTBEAT", "COMMAND_LONG", "HEARTBEAT"]
    assert [m.custom_mode for m in got.messages[::2]] == [1, 2]
    assert got.bad == 1


def test_pymavlink_stream_parser_loses_the_frame_after_a_bad_length():
    """Why the decoder exists: pymavlink skips the declared length of a bad frame."""
    mav = _mav()
    parser = _mav()
    parser.robust_parsing = True
    msgs = parser.parse_buffer(_broken("long by one") + _hb(mav)) or []
    assert "HEARTBEAT" not in [m.get_type() for m in msgs]
    assert [m.get_type() for m in decode_datagram(mav, _broken("long by one") + _hb(mav))
            .messages] == ["HEARTBEAT"]


def test_nothing_carries_over_between_datagrams():
    mav = _mav()
    first = decode_datagram(mav, b"\xfd\x30\x00" + bytes(9))   # a frame cut short
    assert first.messages == [] and first.bad == 1
    second = decode_datagram(mav, _hb(mav, 7))
    assert [m.custom_mode for m in second.messages] == [7] and second.bad == 0


def test_mavlink1_signed_and_unknown_frames_pass_whole():
    mav = _mav()
    v1 = mav.heartbeat_encode(6, 8, 0, 3, 4).pack(mav, force_mavlink1=True)
    signer = _mav()
    signer.signing.secret_key = bytes(range(32))
    signer.signing.sign_outgoing = True
    signed = _hb(signer, 4)
    assert frame_length(signed, 0) == len(signed)
    unknown = bytearray(_hb(mav, 5))
    unknown[7:10] = b"\x99\x99\x99"
    got = decode_datagram(mav, v1 + signed + bytes(unknown) + _hb(mav, 6))
    assert [m.get_type() for m in got.messages] == ["HEARTBEAT", "HEARTBEAT", "UNKNOWN_10066329",
                                                    "HEARTBEAT"]
    assert got.messages[1].custom_mode == 4 and got.bad == 0


def test_empty_and_pure_garbage_datagrams():
    mav = _mav()
    assert decode_datagram(mav, b"").messages == []
    got = decode_datagram(mav, b"\x00\x01\x02" * 50)
    assert got.messages == [] and got.bad == 1


def test_seeded_garbage_between_frames_never_hides_one():
    """Random bytes (start bytes included) between valid frames: every frame comes back, in
    order, in 500 seeded datagrams."""
    rng = random.Random(10)
    mav = _mav()
    for _ in range(500):
        parts, want = [], []
        for _k in range(rng.randint(1, 4)):
            junk = bytearray(rng.randrange(256) for _ in range(rng.randint(0, 40)))
            if junk and rng.random() < 0.5:
                junk[rng.randrange(len(junk))] = rng.choice((0xFD, 0xFE))
            parts.append(bytes(junk))
            mode = rng.randrange(1 << 16)
            parts.append(_hb(mav, mode))
            want.append(mode)
        got = decode_datagram(mav, b"".join(parts))
        modes = [m.custom_mode for m in got.messages if m.get_type() == "HEARTBEAT"]
        assert modes == want
