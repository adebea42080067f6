"""MAVLink 2 message signing, the part both sides share: keys and key files, the 48-bit signing
timestamp, and the verification of one frame's 13-byte signature block.

A signed frame ends in link id (1 byte), timestamp (6 bytes, little-endian, 10 µs units since
2015-01-01 00:00 UTC) and signature (6 bytes): the first 48 bits of SHA-256(key + header +
payload + CRC + link id + timestamp). ``Verifier.check`` verifies the signature *before* it
looks at or stores the stream's timestamp: pymavlink stores it first, so one forged frame with
a future timestamp would make every later genuine frame of that stream look replayed (the
real peer locked out). Frames of message ids the dialect does not know are dropped while
signing is on (pymavlink returns them without any signature check).

Key files (``--signing-key-file``): a file of exactly 32 bytes is the raw key; any other file is
a passphrase (UTF-8, trailing newline stripped) hashed with SHA-256, as MAVProxy's
``signing setup PASSPHRASE`` and QGroundControl do. Write a passphrase file with a trailing
newline (``echo``) so that a 32-character passphrase is not taken for a raw key.
"""

from __future__ import annotations

import hashlib
import hmac
import time
from collections import Counter
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

__all__ = ["ALLOWED_UNSIGNED", "KEY_LEN", "KeyFileError", "Verifier", "is_signed",
           "key_from_passphrase", "load_key_file", "signature", "timestamp_now"]

M = mavlink
SIGNING_EPOCH_UNIX_S = 1420070400         # 2015-01-01T00:00:00Z
UNITS_PER_S = 100_000                     # the timestamp counts 10 µs
KEY_LEN = 32
SIG_BLOCK_LEN = M.MAVLINK_SIGNATURE_BLOCK_LEN   # 13: link id, timestamp, signature
SIG_LEN = 6
#: a new stream is refused if its timestamp is this far behind ours (the spec's one minute)
NEW_STREAM_LAG_UNITS = 60 * UNITS_PER_S
#: the messages accepted unsigned while signing is on (the radio's own, and the heartbeat)
ALLOWED_UNSIGNED = frozenset({M.MAVLINK_MSG_ID_HEARTBEAT, M.MAVLINK_MSG_ID_RADIO_STATUS})
_V2_OVERHEAD = M.HEADER_LEN_V2 + 2        # header + CRC


class KeyFileError(ValueError):
    """A key file that cannot be read or holds no usable key; the message names the file."""


def timestamp_now(t_unix_s: float | None = None) -> int:
    """The signing timestamp of ``t_unix_s`` (default now): 10 µs units since 2015-01-01."""
    t = time.time() if t_unix_s is None else t_unix_s
    return max(0, int((t - SIGNING_EPOCH_UNIX_S) * UNITS_PER_S))


def key_from_passphrase(passphrase: str) -> bytes:
    """The 32-byte key of a passphrase: SHA-256 of its UTF-8 bytes (MAVProxy, QGroundControl)."""
    if not passphrase:
        raise ValueError("empty passphrase")
    return hashlib.sha256(passphrase.encode("utf-8")).digest()


def load_key_file(path: str | Path) -> bytes:
    """The key in ``path``: 32 raw bytes, or else a passphrase hashed with SHA-256."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise KeyFileError(f"{p}: cannot read the signing key file ({exc.strerror or exc})"
                           ) from exc
    if len(data) == KEY_LEN:
        if data == bytes(KEY_LEN):
            raise KeyFileError(f"{p}: an all-zero key means 'no signing'")
        return data
    try:
        text = data.decode("utf-8").rstrip("\r\n")
    except UnicodeDecodeError as exc:
        raise KeyFileError(f"{p}: neither 32 raw key bytes nor a UTF-8 passphrase "
                           f"({len(data)} bytes)") from exc
    if not text.strip():
        raise KeyFileError(f"{p}: empty passphrase")
    return key_from_passphrase(text)


def signature(key: bytes, signed_part: bytes) -> bytes:
    """The 6-byte signature of a frame whose bytes up to and including the timestamp are
    ``signed_part``."""
    return hashlib.sha256(key + signed_part).digest()[:SIG_LEN]


class Verifier:
    """Accepts or rejects received frames for one key; keeps the last timestamp of every stream
    (link id, system id, component id) and our own timestamp (the newest seen or sent).

    With ``key`` None signing is off and every frame is accepted."""

    def __init__(self, key: bytes | None = None, timestamp: int = 0,
                 allowed_unsigned: frozenset[int] = ALLOWED_UNSIGNED) -> None:
        if key is not None and len(key) != KEY_LEN:
            raise ValueError(f"a signing key has {KEY_LEN} bytes (got {len(key)})")
        self.key = key
        self.timestamp = timestamp
        self.allowed_unsigned = allowed_unsigned
        self.streams: dict[tuple[int, int, int], int] = {}
        self.accepted = 0
        self.accepted_unsigned = 0
        self.rejected: Counter[str] = Counter()

    @property
    def enabled(self) -> bool:
        return self.key is not None

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())

    def verify(self, frame: bytes | bytearray) -> str | None:
        """Why ``frame`` (one whole MAVLink frame) would be rejected, or None if it is valid:
        the signature is checked before the timestamp, and nothing is stored."""
        if self.key is None:
            return None
        n = len(frame)
        if n < 1:
            return "malformed"
        if frame[0] == M.PROTOCOL_MARKER_V1:
            return "mavlink1"
        if frame[0] != M.PROTOCOL_MARKER_V2 or n < _V2_OVERHEAD:
            return "malformed"
        msgid = frame[7] | frame[8] << 8 | frame[9] << 16
        if not frame[2] & M.MAVLINK_IFLAG_SIGNED:
            return None if msgid in self.allowed_unsigned else "unsigned"
        if msgid not in M.mavlink_map:
            return "unknown-id"
        if n != _V2_OVERHEAD + frame[1] + SIG_BLOCK_LEN:
            return "malformed"
        if not hmac.compare_digest(signature(self.key, bytes(frame[:-SIG_LEN])),
                                   bytes(frame[-SIG_LEN:])):
            return "bad-signature"
        ts = int.from_bytes(frame[-12:-6], "little")
        last = self.streams.get((frame[-13], frame[5], frame[6]))
        if last is not None:
            return "replay" if ts <= last else None
        return "stale" if ts + NEW_STREAM_LAG_UNITS < self.timestamp else None

    def check(self, frame: bytes | bytearray) -> str | None:
        """``verify``, then (a valid signed frame) store its stream's timestamp and advance our
        own to it; counts the outcome. None: accept; else the reason: mavlink1, unsigned,
        unknown-id, malformed, bad-signature, replay or stale."""
        why = self.verify(frame)
        if why is not None:
            self.rejected[why] += 1
            return why
        if self.key is None or not frame[2] & M.MAVLINK_IFLAG_SIGNED:
            self.accepted_unsigned += self.key is not None
            self.accepted += 1
            return None
        ts = int.from_bytes(frame[-12:-6], "little")
        self.streams[(frame[-13], frame[5], frame[6])] = ts
        self.timestamp = max(self.timestamp, ts)
        self.accepted += 1
        return None

    def prepare_send(self, mav: mavlink.MAVLink, link_id: int = 0) -> None:
        """Make ``mav`` sign what it packs next with this key (or nothing, signing off), with a
        timestamp no older than the clock, our newest, and its own last one."""
        s = mav.signing
        if self.key is None:
            s.sign_outgoing, s.secret_key = False, None
            return
        s.secret_key, s.sign_outgoing, s.link_id = self.key, True, link_id
        # pymavlink's own receive check must never reject: ``check`` decides
        s.allow_unsigned_callback = _accept_all
        s.timestamp = self.timestamp = max(self.timestamp, s.timestamp, timestamp_now())


def _accept_all(_mav: object, _msgid: int) -> bool:
    return True


def is_signed(frame: bytes | bytearray) -> bool:
    """True if ``frame`` is a MAVLink 2 frame with the signed flag (whatever its signature)."""
    return len(frame) > 2 and frame[0] == M.PROTOCOL_MARKER_V2 and bool(
        frame[2] & M.MAVLINK_IFLAG_SIGNED)
