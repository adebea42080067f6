"""A MAVLink FTP client that reads files (``flightplan.ftp``): OpenFileRO, BurstReadFile with
ReadFile for any chunk a burst lost, TerminateSession.

Each request is resent with the same sequence number until its reply (sequence + 1, its opcode
in ``req_opcode``) comes or the operation's time budget runs out, after a timeout from the
measured round trip (``FTP_MIN_RETRY_S`` .. ``FTP_RETRY_S``); a NAK ends the read with an
``FtpError`` naming the path and the MAV_FTP_ERR. One transfer per vehicle at a time (PX4 has a
single session); a vehicle that says NOSESSIONSAVAILABLE gets ResetSessions and one more try,
as QGroundControl resets them.
"""

from __future__ import annotations

import random
import threading
import time
from collections.abc import Callable

from flightplan.ftp import MAX_DATA_LEN, OPCODE_NAMES, FtpPayload, nak_error, unpack_u32

from .cancel import CancelToken
from .constants import AP_COMP, M
from .errors import FtpError
from .replies import ftp_reply

#: wait for one reply before resending (wall s) at most, and at least (a fast link, whose
#: measured round trip is shorter: MAVLink recommends 50 ms there)
FTP_RETRY_S = 0.2
FTP_MIN_RETRY_S = 0.05
#: a whole file read gives up after this long (wall s)
FTP_BUDGET_S = 10.0
_seq_lock = threading.Lock()
# a fresh start per process: a vehicle answers a repeat of its sender's last request again,
# which a new process counting from 0 could otherwise send by chance
_seq = [random.randrange(0x10000)]


def _next_seq() -> int:
    with _seq_lock:
        _seq[0] = (_seq[0] + 1) & 0xFFFF
        return _seq[0]


class FtpMixin:
    """``ftp_read`` of ``VehicleLink`` (uses its core, target and cancel tokens)."""

    def _ftp_retry_s(self, tries: int) -> float:
        """Wait for a reply this long after the ``tries``-th send: the vehicle's round-trip
        estimate (shared with the param and mission exchanges, ``flightplan.retry``) within
        [``FTP_MIN_RETRY_S``, ``FTP_RETRY_S``]."""
        est = self._round_trip().timeout_s(FTP_RETRY_S, tries)
        return min(FTP_RETRY_S, max(FTP_MIN_RETRY_S, est))

    def _ftp_send(self, p: FtpPayload, comp: int) -> None:
        self.send(self.mav.file_transfer_protocol_encode(0, self.target_sysid, comp, p.pack()))

    def _ftp_request(self, replies, req: FtpPayload, comp: int, deadline: float,
                     token: CancelToken, what: str) -> FtpPayload:
        """Send ``req`` until its ACK or NAK arrives; FtpError when the budget runs out."""
        want_seq = (req.seq + 1) & 0xFFFF
        tries = 0
        while True:
            self._ftp_send(req, comp)
            tries += 1
            sent_at = time.monotonic()
            end = min(deadline, sent_at + self._ftp_retry_s(tries))
            while True:
                m = replies.get(end - time.monotonic(), token, what)
                if m is None:
                    break
                p = FtpPayload.unpack(m.payload)
                if p.seq == want_seq and p.req_opcode == req.opcode:
                    rtt = time.monotonic() - sent_at
                    if tries == 1:
                        self._round_trip().sample(rtt)
                    else:
                        self._round_trip().lower_bound(rtt)
                    return p
            if time.monotonic() >= deadline:
                raise FtpError(f"{what}: no answer to {OPCODE_NAMES.get(req.opcode)} "
                               f"from the vehicle")

    def ftp_read(self, path: str, comp: int = AP_COMP, budget_s: float = FTP_BUDGET_S,
                 progress: Callable[[int, int], None] | None = None,
                 cancel: CancelToken | None = None) -> bytes:
        """The file ``path`` on component ``comp`` of the vehicle, read over MAVLink FTP.

        ``progress(bytes_received, size)`` as chunks arrive; FtpError if the vehicle NAKs
        (e.g. FILENOTFOUND) or stops answering within ``budget_s`` wall seconds; Cancelled.
        """
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        what = f"FTP read of {path}"
        deadline = time.monotonic() + budget_s
        with core.key_lock(target, "ftp"), \
                core.expect(ftp_reply(target, core.gcs_sysid)) as replies:
            opened = self._ftp_open(replies, path, comp, deadline, token, what)
            session, size = opened
            try:
                return self._ftp_fetch(replies, session, size, comp, deadline, token, what,
                                       progress)
            finally:
                # no timeout for TerminateSession (devguide): sent once, its ACK not awaited
                self._ftp_send(FtpPayload.request(_next_seq(), M.MAV_FTP_OPCODE_TERMINATESESSION,
                                                  session), comp)

    def _ftp_open(self, replies, path: str, comp: int, deadline: float, token: CancelToken,
                  what: str) -> tuple[int, int]:
        """(session, file size) of OpenFileRO ``path``."""
        raw = path.encode("ascii")
        if len(raw) > MAX_DATA_LEN:
            raise FtpError(f"{what}: path longer than {MAX_DATA_LEN} bytes")
        for attempt in range(2):
            p = self._ftp_request(replies, FtpPayload.request(
                _next_seq(), M.MAV_FTP_OPCODE_OPENFILERO, data=raw), comp, deadline, token, what)
            if p.opcode == M.MAV_FTP_OPCODE_ACK:
                try:
                    return p.session, unpack_u32(p.data)
                except ValueError:
                    raise FtpError(f"{what}: OpenFileRO ACK without the file size") from None
            if nak_error(p) == "NOSESSIONSAVAILABLE" and attempt == 0:
                self._ftp_request(replies, FtpPayload.request(
                    _next_seq(), M.MAV_FTP_OPCODE_RESETSESSION), comp, deadline, token, what)
                continue
            raise FtpError(f"{what}: the vehicle refused: {nak_error(p)}")
        raise AssertionError("unreachable")   # pragma: no cover

    def _ftp_fetch(self, replies, session: int, size: int, comp: int, deadline: float,
                   token: CancelToken, what: str,
                   progress: Callable[[int, int], None] | None) -> bytes:
        """The ``size`` bytes of an open session: one burst, then ReadFile for what it lost."""
        chunks: dict[int, bytes] = {}
        have = 0
        if size:
            burst = FtpPayload.request(_next_seq(), M.MAV_FTP_OPCODE_BURSTREADFILE, session,
                                       0, size=MAX_DATA_LEN)
            self._ftp_send(burst, comp)
            end = min(deadline, time.monotonic() + self._ftp_retry_s(1))
            while time.monotonic() < end:
                m = replies.get(end - time.monotonic(), token, what)
                if m is None:
                    break
                p = FtpPayload.unpack(m.payload)
                if p.req_opcode != M.MAV_FTP_OPCODE_BURSTREADFILE or p.session != session:
                    continue
                if p.opcode == M.MAV_FTP_OPCODE_NAK:
                    if nak_error(p) == "EOF":
                        break
                    raise FtpError(f"{what}: the vehicle refused: {nak_error(p)}")
                if p.offset not in chunks:
                    chunks[p.offset] = p.data
                    have += len(p.data)
                    if progress:
                        progress(min(have, size), size)
                end = min(deadline, time.monotonic() + self._ftp_retry_s(1))
                if p.burst_complete:
                    break
        offset = 0
        data = bytearray()
        while offset < size:                  # fill the gaps the burst left
            chunk = chunks.get(offset)
            if not chunk:
                p = self._ftp_request(replies, FtpPayload.request(
                    _next_seq(), M.MAV_FTP_OPCODE_READFILE, session, offset,
                    size=min(MAX_DATA_LEN, size - offset)), comp, deadline, token, what)
                if p.opcode == M.MAV_FTP_OPCODE_NAK or not p.data:
                    raise FtpError(f"{what}: the vehicle refused at byte {offset} of {size}: "
                                   f"{nak_error(p) if p.data else 'empty read'}")
                chunk = p.data
                have += len(chunk)
                if progress:
                    progress(min(have, size), size)
            data += chunk[:size - offset]
            offset += len(chunk)
        return bytes(data)
