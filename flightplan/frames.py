"""MAVLink frames of one UDP datagram, decoded on their own (both receiving sides use it).

pymavlink's stream parser carries bytes over from one read to the next, and a frame whose
header is bad (a length off by one, a truncated tail, a wrong CRC) makes it skip the whole
declared length: one malformed datagram can swallow the valid frames that follow it, in the
same datagram and in the next. A datagram is a unit on its own, so ``decode_datagram`` starts
from nothing for each one and, after a malformed stretch, resynchronises on the next start
byte instead of trusting the bad frame's length. Nothing carries over to the next datagram.

Only the given ``mavlink.MAVLink`` object's ``decode`` is used (CRC, CRC_EXTRA, signing when
its ``signing`` holds a key); its byte buffer is never touched.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink

__all__ = ["DecodedDatagram", "decode_datagram", "frame_length"]

M = mavlink
MAGIC_V1 = M.PROTOCOL_MARKER_V1            # 0xFE
MAGIC_V2 = M.PROTOCOL_MARKER_V2            # 0xFD
HEADER_LEN_V1 = M.HEADER_LEN_V1            # magic .. msgid, 6 bytes
HEADER_LEN_V2 = M.HEADER_LEN_V2            # 10 bytes
CRC_LEN = 2
SIGNATURE_LEN = M.MAVLINK_SIGNATURE_BLOCK_LEN
IFLAG_SIGNED = M.MAVLINK_IFLAG_SIGNED
#: the id pymavlink gives a message whose id it does not know (``MAVLink_unknown``)
MSG_ID_UNKNOWN = M.MAVLINK_MSG_ID_UNKNOWN


@dataclass
class DecodedDatagram:
    """The frames of one datagram in order, and how many malformed stretches (runs of bytes
    that are no valid frame) lay between, before or after them."""

    messages: list = field(default_factory=list)
    bad: int = 0


def frame_length(buf: bytes | bytearray, i: int) -> int | None:
    """The length (bytes) of the frame whose start byte is at ``buf[i]``, from its header; None
    when the header is incomplete or not a MAVLink 1/2 header (unknown incompat flags)."""
    n = len(buf) - i
    if n < 3:
        return None
    magic, payload_len = buf[i], buf[i + 1]
    if magic == MAGIC_V2:
        flags = buf[i + 2]
        if flags & ~IFLAG_SIGNED:
            return None
        return HEADER_LEN_V2 + payload_len + CRC_LEN + (SIGNATURE_LEN if flags else 0)
    if magic == MAGIC_V1:
        return HEADER_LEN_V1 + payload_len + CRC_LEN
    return None


def _decode_at(mav: mavlink.MAVLink, buf: bytearray, i: int):
    """(message, length) of a valid frame starting at ``i``, else None. A frame of an unknown
    message id cannot have its CRC checked: it comes back as pymavlink's ``UNKNOWN_<id>``."""
    length = frame_length(buf, i)
    if length is None or i + length > len(buf):
        return None
    try:
        return mav.decode(buf[i:i + length]), length
    except Exception:  # noqa: BLE001 - pymavlink raises many kinds on a malformed frame
        return None


def _next_start(buf: bytearray, i: int) -> int:
    """Index of the next MAVLink start byte at or after ``i``, or -1."""
    a, b = buf.find(MAGIC_V2, i), buf.find(MAGIC_V1, i)
    if a < 0:
        return b
    return a if b < 0 or a < b else b


def _checked_inside(mav: mavlink.MAVLink, buf: bytearray, start: int, end: int) -> int:
    """Index of the first CRC-checked (known id) frame starting in (start, end), or -1."""
    j = _next_start(buf, start + 1)
    while 0 <= j < end:
        hit = _decode_at(mav, buf, j)
        if hit is not None and hit[0].get_msgId() != MSG_ID_UNKNOWN:
            return j
        j = _next_start(buf, j + 1)
    return -1


def decode_datagram(mav: mavlink.MAVLink, data: bytes | bytearray) -> DecodedDatagram:
    """Every valid MAVLink 1/2 frame in ``data`` (one UDP datagram), resynchronising on the next
    start byte after anything malformed. An unknown-id frame (no CRC to check) is kept only if
    no CRC-checked frame starts inside it: random bytes must not hide a valid frame."""
    buf = bytearray(data)
    out = DecodedDatagram()
    covered = 0                      # end of the last accepted frame
    i = _next_start(buf, 0)
    while i >= 0:
        hit = _decode_at(mav, buf, i)
        if hit is None:
            i = _next_start(buf, i + 1)
            continue
        msg, length = hit
        if msg.get_msgId() == MSG_ID_UNKNOWN:
            inner = _checked_inside(mav, buf, i, i + length)
            if inner >= 0:
                i = inner
                continue
        if i > covered:
            out.bad += 1
        out.messages.append(msg)
        covered = i + length
        i = _next_start(buf, covered)
    if covered < len(buf):
        out.bad += 1
    return out
