"""Splitting a ``.tlog`` into its records: each an 8-byte big-endian Unix timestamp in
microseconds followed by one raw MAVLink v1 or v2 frame (the layout ``gcs.link.tlog`` writes).
A file cut mid-record is read up to its last complete record; corrupt records are skipped by
resynchronising on the next plausible record start."""

from __future__ import annotations

from pymavlink.dialects.v20 import common as mavlink

__all__ = ["split_records"]

_V1, _V2 = mavlink.PROTOCOL_MARKER_V1, mavlink.PROTOCOL_MARKER_V2
_STAMP_LEN = 8               # bytes of a record's timestamp
_CRC_LEN = 2                 # bytes of a frame's checksum
_MAX_CLOCK_JUMP_S = 86400.0  # a "timestamp" further than this from its neighbour is garbage


def _frame_len(data: bytes, i: int) -> int | None:
    """Length of the MAVLink frame starting at ``data[i]`` (its magic byte), or None if the
    header itself is cut off."""
    magic = data[i]
    if i + 2 > len(data):
        return None
    plen = data[i + 1]
    if magic == _V1:
        return mavlink.HEADER_LEN_V1 + plen + _CRC_LEN
    if i + 3 > len(data):
        return None
    signed = data[i + 2] & mavlink.MAVLINK_IFLAG_SIGNED
    return (mavlink.HEADER_LEN_V2 + plen + _CRC_LEN
            + (mavlink.MAVLINK_SIGNATURE_BLOCK_LEN if signed else 0))


def split_records(data: bytes) -> tuple[list[tuple[float, bytes]], bool, int]:
    """Split a tlog into (Unix time s, frame bytes); returns (records, truncated, skipped).

    A record whose magic byte is wrong (corruption) makes the reader resynchronise on the
    next position that looks like a record start with a plausible timestamp."""
    out: list[tuple[float, bytes]] = []
    n = len(data)
    i = 0
    truncated = False
    bad = 0
    last_ts: float | None = None
    while i < n:
        if i + 9 > n:
            truncated = True
            break
        ts = int.from_bytes(data[i:i + _STAMP_LEN], "big") * 1e-6
        j = i + _STAMP_LEN
        plausible = last_ts is None or abs(ts - last_ts) < _MAX_CLOCK_JUMP_S
        if data[j] in (_V1, _V2) and plausible:
            flen = _frame_len(data, j)
            if flen is None or j + flen > n:
                truncated = True
                break
            out.append((ts, data[j:j + flen]))
            last_ts = ts
            i = j + flen
            continue
        # resynchronise: next magic byte with 8 bytes of timestamp before it
        bad += 1
        k = i + 1
        while k + 8 < n:
            if data[k + 8] in (_V1, _V2):
                ts2 = int.from_bytes(data[k:k + 8], "big") * 1e-6
                if last_ts is None or abs(ts2 - last_ts) < _MAX_CLOCK_JUMP_S:
                    break
            k += 1
        if k + 8 >= n:
            break
        i = k
    return out, truncated, bad
