"""MAVLink 2 signing on the vehicle (``flightplan.signing`` does the byte work).

The key comes from ``--signing-key-file`` (that file wins at every start), else from the state
directory, else from SETUP_SIGNING: a vehicle without a key takes an unsigned SETUP_SIGNING
from any link (the first ground station to provision it is trusted); once it has a key, only a
SETUP_SIGNING signed with that key gets through (the receive check drops the others), and none
while armed. An all-zero key with timestamp 0 turns signing off (MAVProxy's ``signing
remove``). With a key the vehicle signs everything it sends, and accepts unsigned only
HEARTBEAT and RADIO_STATUS; MAVLink 1 frames, unknown message ids, bad signatures, replayed and
stale timestamps are dropped (``Verifier``).

Key and timestamp persist in ``<state_dir>/signing.bin`` in PX4's layout (32 key bytes, then
the timestamp as little-endian uint64), written atomically. The stored timestamp is a
reservation ``RESERVE_UNITS`` (20 s) ahead of the one in use, renewed once half of it is spent,
so no timestamp ever sent is above the stored one minus half the reservation: a restart (even
after kill -9, even with a clock that went back) starts there and never signs with a timestamp
a ground station has seen already, and is at most 10 s ahead of the clock, well inside the
minute a receiver allows a new stream.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from pathlib import Path

from flightplan.signing import KEY_LEN, UNITS_PER_S, Verifier, is_signed, timestamp_now
from vehicle_sim.persist import read_with_fallback, write_atomic

SIGNING_FILE = "signing.bin"
#: how far ahead of the timestamp in use the stored one is (10 µs units)
RESERVE_UNITS = 20 * UNITS_PER_S
_FILE = struct.Struct("<32sQ")


def _parse_signing_file(data: bytes) -> tuple[bytes | None, int]:
    if len(data) != _FILE.size:
        raise ValueError(f"{len(data)} bytes, expected {_FILE.size}")
    key, ts = _FILE.unpack(data)
    return (None if key == bytes(KEY_LEN) else key), ts


class VehicleSigning:
    """The vehicle's signing state: its ``Verifier``, the key's origin and its persistence."""

    def __init__(self, key: bytes | None = None, state_dir: str | Path | None = None,
                 log: Callable[[str], None] = print,
                 clock: Callable[[], int] = timestamp_now) -> None:
        self.path = Path(state_dir) / SIGNING_FILE if state_dir is not None else None
        self.log = log
        self.clock = clock
        stored_key, stored_ts = None, 0
        if self.path is not None:
            stored, warnings = read_with_fallback(self.path, _parse_signing_file)
            for w in warnings:
                log(f"signing: {w}")
            if stored is not None:
                stored_key, stored_ts = stored
        self.source = "key file" if key is not None else "state dir" if stored_key else "none"
        floor = max(0, stored_ts - RESERVE_UNITS // 2) if stored_ts else 0
        self.verifier = Verifier(key if key is not None else stored_key, max(floor, clock()))
        self._reserved = 0
        if self.enabled:
            self._reserve()

    @property
    def enabled(self) -> bool:
        return self.verifier.enabled

    @property
    def rejected(self) -> int:
        return self.verifier.rejected_total

    def accept(self, msg) -> bool:
        """Whether a received message passes (called for every decoded message)."""
        return self.verifier.check(msg.get_msgbuf()) is None

    def trusted(self, msg) -> bool:
        """Whether an accepted message may steer the link (its reply address): signed with the
        key, or any message while signing is off."""
        return not self.enabled or is_signed(msg.get_msgbuf())

    def before_send(self, mav) -> None:
        """Set ``mav`` up to sign (or not) what it packs next; renews the stored reservation."""
        self.verifier.timestamp = max(self.verifier.timestamp, self.clock())
        self.verifier.prepare_send(mav)
        if self.enabled and self.verifier.timestamp > self._reserved - RESERVE_UNITS // 2:
            self._reserve()

    def set_key(self, key: bytes | None, initial_timestamp: int = 0) -> None:
        """Use ``key`` (None: signing off) from now on, and store it."""
        ts = max(self.verifier.timestamp, initial_timestamp, self.clock())
        self.verifier = Verifier(key, ts)
        self.source = "SETUP_SIGNING" if key is not None else "none"
        self._reserved = 0
        self._reserve()

    def _reserve(self) -> None:
        """Store the key with a timestamp ``RESERVE_UNITS`` ahead of the one in use."""
        reserved = self.verifier.timestamp + RESERVE_UNITS
        if self.path is not None:
            try:
                write_atomic(self.path, _FILE.pack(self.verifier.key or bytes(KEY_LEN),
                                                   reserved), mode=0o600)
            except OSError as exc:
                self.log(f"signing: could not store the key and timestamp ({exc})")
        self._reserved = reserved

    def setup(self, secret_key: bytes, initial_timestamp: int, armed: bool) -> str:
        """Apply a SETUP_SIGNING that passed the receive check; returns what happened."""
        if armed:
            return "signing: key change refused while armed"
        if secret_key == bytes(KEY_LEN) and initial_timestamp == 0:
            self.set_key(None)
            return "signing: disabled"
        self.set_key(bytes(secret_key), initial_timestamp)
        return "signing: key set, signing on"


class SigningHandling:
    """The endpoint's SETUP_SIGNING handler (mixed into ``MavlinkEndpoint``)."""

    signing: VehicleSigning

    def _on_setup_signing(self, link, msg, peer) -> None:
        key = bytes(msg.secret_key)[:KEY_LEN].ljust(KEY_LEN, b"\0")
        text = self.signing.setup(key, int(msg.initial_timestamp), self.commander.armed)
        self.log(text)
        self.statustext(text)
