"""The mission protocol for mission, fence and rally: upload, download, clear, falling back to
MISSION_REQUEST/MISSION_ITEM for autopilots that do not send MISSION_REQUEST_INT. Replies are
matched by sender, mission type and sequence; one transfer per vehicle and mission type runs at
a time. Upload and download report progress and can be cancelled: the ground station then sends
MISSION_ACK OPERATION_CANCELLED, and the vehicle keeps the mission it had.

Transfers hold up on a lossy link: a step is retried by a time budget, not a count. What went
last (the count, an item, a request) is sent again when no answer comes within a timeout from
the measured round trip (``flightplan.retry``; the spec's timeouts are the ceiling), and the
transfer is given up only when ``MISSION_PROGRESS_BUDGET_S`` passes without progress (a new
item asked for or received). Duplicated and reordered replies are tolerated: every request in
range is answered (a repeated one means our item was lost; an older one is stale or the vehicle
started over), a stale MISSION_ACK (ACCEPTED before the last item; an item refused or the
upload cancelled before any item went, or during a download: the vehicle repeating its answer
to an earlier upload's repeated item) is ignored, items of another seq than asked are dropped.
``last_transfer`` keeps each transfer's ``retries``."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from flightplan.mission import MissionItem
from flightplan.retry import RetryTimer
from flightplan.wire import (
    MISSION_MIN_RETRY_S,
    MISSION_PROGRESS_BUDGET_S,
    decode_mission_xy,
    encode_mission_xy,
)

from .cancel import CancelToken
from .constants import (
    AP_COMP,
    DEFAULT_TIMEOUT_S,
    ITEM_TIMEOUT_S,
    MISSION_RESULT_NAMES,
    M,
)
from .errors import Cancelled, MissionError
from .replies import mission

REQUESTS = ("MISSION_REQUEST_INT", "MISSION_REQUEST")
ITEMS = ("MISSION_ITEM_INT", "MISSION_ITEM")
#: MISSION_ACK results that refuse an item of an upload: one that comes before this upload sent
#: an item, or during a download, is a stale answer to an earlier upload's (repeated) item
ITEM_REFUSALS = frozenset(
    code for name, code in vars(M).items()
    if isinstance(code, int) and name != "MAV_MISSION_INVALID_SEQUENCE"
    and name.startswith(("MAV_MISSION_INVALID", "MAV_MISSION_UNSUPPORTED_FRAME",
                         "MAV_MISSION_OPERATION_CANCELLED")))
#: a download asks with MISSION_REQUEST after this long without an answer to MISSION_REQUEST_INT
#: for its first item (then alternates), wall s
FLOAT_FALLBACK_S = 2 * DEFAULT_TIMEOUT_S


def _refused(m) -> str:
    return f"MAV_MISSION_{MISSION_RESULT_NAMES.get(m.type, m.type)}"


@dataclass
class TransferReport:
    """How one mission transfer went: ``retries`` counts what was sent again (the count, items
    or requests: sends beyond one per step); times are wall s."""

    direction: str                 # "upload" or "download"
    mission_type: int
    count: int
    retries: int = 0
    duration_s: float = 0.0
    ok: bool = False


class MissionsMixin:
    """Mission methods of ``VehicleLink`` (uses its core, target and cancel tokens)."""

    #: the report of the last upload or download (also when it failed)
    last_transfer: TransferReport | None = None
    #: how long a transfer may go without progress before it is given up (wall s)
    mission_budget_s: float = MISSION_PROGRESS_BUDGET_S

    def _round_trip(self) -> RetryTimer:
        """The vehicle's round-trip estimate, shared with the param and FTP exchanges (one
        link, one round trip): a transfer starts from what they measured."""
        timer = self.__dict__.get("_round_trip_timer")
        if timer is None:
            timer = self.__dict__["_round_trip_timer"] = RetryTimer(MISSION_MIN_RETRY_S,
                                                                    DEFAULT_TIMEOUT_S)
        return timer

    def _item_msg(self, target: int, it: MissionItem, mission_type: int, as_int: bool):
        if as_int:
            x, y = encode_mission_xy(it.frame, it.lat_deg, it.lon_deg)
            return self.mav.mission_item_int_encode(
                target, AP_COMP, it.seq, it.frame, it.command, 0,
                int(it.autocontinue), it.param1, it.param2, it.param3, it.param4, x, y,
                it.alt_m, mission_type)
        return self.mav.mission_item_encode(
            target, AP_COMP, it.seq, it.frame, it.command, 0,
            int(it.autocontinue), it.param1, it.param2, it.param3, it.param4, it.lat_deg,
            it.lon_deg, it.alt_m, mission_type)

    def _send_cancel(self, target: int, mission_type: int) -> None:
        self.send(self.mav.mission_ack_encode(target, AP_COMP, M.MAV_MISSION_OPERATION_CANCELLED,
                                              mission_type))

    def upload(self, items: list[MissionItem], mission_type: int = M.MAV_MISSION_TYPE_MISSION,
               progress: Callable[[int, int], None] | None = None,
               cancel: CancelToken | None = None) -> None:
        """Upload a mission (or fence / rally list); MissionError on any failure.

        ``progress(seq, n)`` as items are sent and ``(n, n)`` at the end. When ``cancel`` is
        cancelled mid-way, MISSION_ACK OPERATION_CANCELLED is sent and Cancelled raised.
        The transfer's report is kept as ``last_transfer``.
        """
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        n = len(items)
        report = self.last_transfer = TransferReport("upload", mission_type, n)
        t0 = time.monotonic()
        try:
            with core.key_lock(target, "mission", mission_type), \
                    core.expect(mission(target, mission_type, REQUESTS,
                                        core.gcs_sysid)) as replies:
                token.check("upload")
                try:
                    self._upload(items, mission_type, replies, token, progress, report)
                except Cancelled:
                    self._send_cancel(target, mission_type)
                    raise
        finally:
            report.duration_s = time.monotonic() - t0
            core.quality.note_retry("mission", report.retries)

    def _upload(self, items, mission_type, replies, token, progress, report) -> None:
        target, n, timer = self.target_sysid, len(items), self._round_trip()
        last_sent = self.mav.mission_count_encode(target, AP_COMP, n, mission_type)
        self.send(last_sent)
        sent_at = last_progress = time.monotonic()
        tries = 1                   # sends of last_sent (one: its answer is an RTT sample)
        highest = -1                # the highest seq the vehicle asked for

        def answered(now: float) -> None:
            if tries == 1:
                timer.sample(now - sent_at)
            else:
                timer.lower_bound(now - sent_at)

        while True:
            if highest < 0 or highest == n - 1:     # only we can resend the count / last item
                wait = timer.timeout_s(DEFAULT_TIMEOUT_S, tries)
            else:                                   # the vehicle re-requests first
                wait = 2 * timer.timeout_s(ITEM_TIMEOUT_S, tries)
            m = replies.get(wait, token, "upload")
            now = time.monotonic()
            if m is None:
                if now - last_progress >= self.mission_budget_s:
                    raise MissionError(
                        f"upload: no progress from the vehicle for {self.mission_budget_s:g} s "
                        f"(at item {max(highest, 0)} of {n}, {report.retries} retries)")
                self.send(last_sent)
                report.retries += 1
                tries, sent_at = tries + 1, now
                continue
            if m.get_type() == "MISSION_ACK":
                if m.type in ITEM_REFUSALS and highest < 0:
                    continue                # stale: about an earlier upload's item
                if m.type != M.MAV_MISSION_ACCEPTED:
                    raise MissionError(f"upload refused: {_refused(m)}{self._last_text()}")
                if highest < n - 1:
                    continue                # stale: an earlier transfer's
                answered(now)
                if mission_type == M.MAV_MISSION_TYPE_MISSION:
                    self.clear_reached()              # the old items' seqs mean nothing now
                report.ok = True
                if progress:
                    progress(n, n)
                return
            if not 0 <= m.seq < n:
                raise MissionError(f"upload: vehicle asked for item {m.seq} of {n}")
            as_int = m.get_type() == "MISSION_REQUEST_INT"
            if as_int:
                self.__dict__["_mission_speaks_int"] = True
            msg = self._item_msg(target, items[m.seq], mission_type, as_int=as_int)
            self.send(msg)
            if m.seq <= highest:            # asked again (our item was lost) or stale
                report.retries += 1
                if m.seq == highest:
                    last_sent, tries, sent_at = msg, tries + 1, now
                continue
            answered(now)
            highest, last_sent, tries = m.seq, msg, 1
            sent_at = last_progress = now
            if progress:
                progress(m.seq, n)

    def download(self, mission_type: int = M.MAV_MISSION_TYPE_MISSION,
                 progress: Callable[[int, int], None] | None = None,
                 cancel: CancelToken | None = None) -> list[MissionItem]:
        """Download a mission (or fence / rally list); ``progress(received, count)``. The
        transfer's report is kept as ``last_transfer``."""
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        report = self.last_transfer = TransferReport("download", mission_type, 0)
        t0 = time.monotonic()
        try:
            with core.key_lock(target, "mission", mission_type), \
                    core.expect(mission(target, mission_type, ("MISSION_COUNT", *ITEMS),
                                        core.gcs_sysid)) as replies:
                try:
                    out = self._download(target, mission_type, replies, token, progress,
                                         report)
                except Cancelled:
                    self._send_cancel(target, mission_type)
                    raise
        finally:
            report.duration_s = time.monotonic() - t0
            core.quality.note_retry("mission", report.retries)
        report.ok = True
        return out

    def _ask(self, req, replies, types, ceiling_s, token, report, what, seq=None):
        """Send ``req`` (a message, or a callable giving the one to send on each try) until a
        reply of ``types`` (and ``seq``) comes; MissionError ``what`` after the budget."""
        timer = self._round_trip()
        start = time.monotonic()
        tries = 0
        while True:
            msg = req() if callable(req) else req
            sent_at = time.monotonic()
            self.send(msg)
            tries += 1
            m = self._wait_mission(replies, types, timer.timeout_s(ceiling_s, tries), token,
                                   seq=seq)
            now = time.monotonic()
            if m is not None:
                if tries == 1:
                    timer.sample(now - sent_at)
                else:
                    timer.lower_bound(now - sent_at)
                return m
            if now - start >= self.mission_budget_s:
                raise MissionError(f"{what} (no answer for {self.mission_budget_s:g} s, "
                                   f"{report.retries} retries)")
            report.retries += 1

    def _download(self, target, mission_type, replies, token, progress,
                  report) -> list[MissionItem]:
        req = self.mav.mission_request_list_encode(target, AP_COMP, mission_type)
        count = self._ask(req, replies, ("MISSION_COUNT",), DEFAULT_TIMEOUT_S, token, report,
                          "download: the vehicle sent no MISSION_COUNT").count
        report.count = count
        out: list[MissionItem] = []
        # the protocol is settled by the first item; one that spoke INT before is not asked
        # with MISSION_REQUEST (its MISSION_ITEM would round the positions to float32)
        use_int, answered = [True], [bool(self.__dict__.get("_mission_speaks_int"))]
        started = time.monotonic()

        for seq in range(count):
            def request(seq=seq):
                if not answered[0] and time.monotonic() - started >= FLOAT_FALLBACK_S:
                    use_int[0] = not use_int[0]   # no answer to either yet: try the other
                if use_int[0]:
                    return self.mav.mission_request_int_encode(target, AP_COMP, seq,
                                                               mission_type)
                return self.mav.mission_request_encode(target, AP_COMP, seq, mission_type)

            item = self._ask(request, replies, ITEMS, ITEM_TIMEOUT_S * 4, token, report,
                             f"download: item {seq} never arrived", seq=seq)
            answered[0] = True
            if item.get_type() == "MISSION_ITEM_INT":
                self.__dict__["_mission_speaks_int"] = True
                lat, lon = decode_mission_xy(item.frame, item.x, item.y)
            else:
                lat, lon = item.x, item.y
            out.append(MissionItem(item.seq, item.command, item.frame, item.param1, item.param2,
                                   item.param3, item.param4, lat, lon, item.z,
                                   bool(item.autocontinue)))
            if progress:
                progress(seq + 1, count)
        self.send(self.mav.mission_ack_encode(target, AP_COMP, M.MAV_MISSION_ACCEPTED,
                                              mission_type))
        return out

    @staticmethod
    def _wait_mission(replies, types: tuple[str, ...], timeout_s: float, token,
                      seq: int | None = None):
        """The next reply of ``types`` (and ``seq``) within ``timeout_s``, else None;
        MissionError on a refusing MISSION_ACK (but not on an item's refusal or a cancel,
        unless ``types`` wants an ACK: those answer an earlier upload, repeated late)."""
        deadline = time.monotonic() + timeout_s
        while True:
            m = replies.get(deadline - time.monotonic(), token, "mission transfer")
            if m is None:
                return None
            if m.get_type() == "MISSION_ACK":
                if m.type in ITEM_REFUSALS and "MISSION_ACK" not in types:
                    continue        # about an earlier upload's item, not this download
                if m.type != M.MAV_MISSION_ACCEPTED:
                    raise MissionError(f"vehicle refused: {_refused(m)}")
                if "MISSION_ACK" in types:
                    return m
                continue
            if m.get_type() in types and (seq is None or m.seq == seq):
                return m

    def clear(self, mission_type: int = M.MAV_MISSION_TYPE_MISSION,
              cancel: CancelToken | None = None) -> None:
        """Clear the vehicle's mission (or fence / rally list)."""
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        with core.key_lock(target, "mission", mission_type), \
                core.expect(mission(target, mission_type, (), core.gcs_sysid)) as replies:
            clear = self.mav.mission_clear_all_encode(target, AP_COMP, mission_type)
            self._ask(clear, replies, ("MISSION_ACK",), DEFAULT_TIMEOUT_S, token,
                      TransferReport("clear", mission_type, 0), "clear: no MISSION_ACK")
        if mission_type == M.MAV_MISSION_TYPE_MISSION:
            self.clear_reached()
