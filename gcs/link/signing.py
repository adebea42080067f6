"""MAVLink 2 signing on the ground station's link (``flightplan.signing`` does the byte work).

With a key (``--signing-key-file``) the link signs everything it sends and its reader drops
every received frame that ``Verifier`` rejects: unsigned (except HEARTBEAT and RADIO_STATUS),
MAVLink 1, unknown message ids, bad signature, replayed or stale timestamp. The signature is
checked before the timestamp is stored, so a forged frame with a future timestamp cannot lock
the vehicle out. Without a key everything is accepted and nothing is signed; the link still
notes whether the vehicle signs (a vehicle that does will ignore this station's commands).

Changing the vehicle's key (``gcs signing setup``/``off``): ``expect_key`` makes the reader
switch to the new key (or to none) as soon as the vehicle's first frame shows it took it.
"""

from __future__ import annotations

import threading

from flightplan.signing import Verifier, is_signed

from .constants import M


class LinkSigning:
    """The signing state of one connection (used by its reader and its senders)."""

    def __init__(self, key: bytes | None = None) -> None:
        self.verifier = Verifier(key)
        self.peer_signs = False          # a signed frame was seen (whatever the key)
        self._pending: Verifier | None = None
        self._pending_off = False
        self.switched = threading.Event()

    @property
    def enabled(self) -> bool:
        return self.verifier.enabled

    @property
    def key(self) -> bytes | None:
        return self.verifier.key

    def accept(self, msg) -> bool:
        """Whether the reader passes a received message on (called for every message)."""
        frame = msg.get_msgbuf()
        signed = is_signed(frame)
        self.peer_signs |= signed
        if self._pending is not None and signed and self._pending.verify(frame) is None:
            self._switch(self._pending)
        elif (self._pending_off and not signed
              and msg.get_msgId() not in self.verifier.allowed_unsigned):
            self._switch(Verifier(None))
        return self.verifier.check(frame) is None

    def _switch(self, verifier: Verifier) -> None:
        verifier.timestamp = max(verifier.timestamp, self.verifier.timestamp)
        self.verifier = verifier
        self._pending, self._pending_off = None, False
        self.switched.set()

    def expect_key(self, key: bytes | None) -> None:
        """Switch to ``key`` (None: signing off) once the vehicle's frames show it uses it."""
        self.switched.clear()
        if key is None:
            self._pending, self._pending_off = None, True
        else:
            self._pending, self._pending_off = Verifier(key), False

    def before_send(self, mav) -> None:
        """Make ``mav`` sign (or not) what it packs next (call under the send lock)."""
        self.verifier.prepare_send(mav)

    def state(self) -> str:
        """``off``, ``on`` or ``on, N rejected``; ``off (the vehicle signs)`` when it does."""
        if not self.enabled:
            return "off (the vehicle signs)" if self.peer_signs else "off"
        n = self.verifier.rejected_total
        return f"on, {n} rejected" if n else "on"


def setup_signing_message(mav, target_sysid: int, key: bytes | None, initial_timestamp: int):
    """SETUP_SIGNING for ``target_sysid``'s autopilot: ``key`` (None: all zeros and timestamp
    0, which turns the vehicle's signing off)."""
    if key is None:
        return mav.setup_signing_encode(target_sysid, M.MAV_COMP_ID_AUTOPILOT1, [0] * 32, 0)
    return mav.setup_signing_encode(target_sysid, M.MAV_COMP_ID_AUTOPILOT1, list(key),
                                    initial_timestamp)
