"""The mission protocol for mission, fence and rally: upload, download, clear, with the spec's
timeouts and retries, falling back to MISSION_REQUEST/MISSION_ITEM for autopilots that do not
send MISSION_REQUEST_INT. Replies are matched by sender, mission type and sequence; one
transfer per vehicle and mission type runs at a time. Upload and download report progress and
can be cancelled: the ground station then sends MISSION_ACK OPERATION_CANCELLED, and the
vehicle keeps the mission it had."""

from __future__ import annotations

import time
from collections.abc import Callable

from flightplan.mission import MissionItem
from flightplan.wire import decode_mission_xy, encode_mission_xy

from .cancel import CancelToken
from .constants import (
    AP_COMP,
    DEFAULT_TIMEOUT_S,
    ITEM_TIMEOUT_S,
    MAX_RETRIES,
    MISSION_RESULT_NAMES,
    M,
)
from .errors import Cancelled, MissionError
from .replies import mission

REQUESTS = ("MISSION_REQUEST_INT", "MISSION_REQUEST")
ITEMS = ("MISSION_ITEM_INT", "MISSION_ITEM")


def _refused(m) -> str:
    return f"MAV_MISSION_{MISSION_RESULT_NAMES.get(m.type, m.type)}"


class MissionsMixin:
    """Mission methods of ``VehicleLink`` (uses its core, target and cancel tokens)."""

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
        """
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        n = len(items)
        with core.key_lock(target, "mission", mission_type), \
                core.expect(mission(target, mission_type, REQUESTS, core.gcs_sysid)) as replies:
            token.check("upload")
            count_msg = self.mav.mission_count_encode(target, AP_COMP, n, mission_type)
            self.send(count_msg)
            last_sent = count_msg
            retries = 0
            while True:
                try:
                    m = replies.get(DEFAULT_TIMEOUT_S, token, "upload")
                except Cancelled:
                    self._send_cancel(target, mission_type)
                    raise
                if m is None:
                    retries += 1
                    if retries > MAX_RETRIES:
                        raise MissionError(f"upload: no answer from the vehicle after "
                                           f"{MAX_RETRIES} retries")
                    self.send(last_sent)
                    continue
                t = m.get_type()
                if t == "MISSION_ACK":
                    if m.type == M.MAV_MISSION_ACCEPTED:
                        if mission_type == M.MAV_MISSION_TYPE_MISSION:
                            self.clear_reached()          # the old items' seqs mean nothing now
                        if progress:
                            progress(n, n)
                        return
                    raise MissionError(f"upload refused: {_refused(m)}{self._last_text()}")
                if not 0 <= m.seq < n:
                    raise MissionError(f"upload: vehicle asked for item {m.seq} of {n}")
                last_sent = self._item_msg(target, items[m.seq], mission_type,
                                           as_int=(t == "MISSION_REQUEST_INT"))
                self.send(last_sent)
                retries = 0
                if progress:
                    progress(m.seq, n)

    def download(self, mission_type: int = M.MAV_MISSION_TYPE_MISSION,
                 progress: Callable[[int, int], None] | None = None,
                 cancel: CancelToken | None = None) -> list[MissionItem]:
        """Download a mission (or fence / rally list); ``progress(received, count)``."""
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        with core.key_lock(target, "mission", mission_type), \
                core.expect(mission(target, mission_type, ("MISSION_COUNT", *ITEMS),
                                    core.gcs_sysid)) as replies:
            try:
                return self._download(target, mission_type, replies, token, progress)
            except Cancelled:
                self._send_cancel(target, mission_type)
                raise

    def _download(self, target, mission_type, replies, token, progress) -> list[MissionItem]:
        req = self.mav.mission_request_list_encode(target, AP_COMP, mission_type)
        count = None
        for _ in range(MAX_RETRIES + 1):
            self.send(req)
            m = self._wait_mission(replies, ("MISSION_COUNT",), DEFAULT_TIMEOUT_S, token)
            if m is not None:
                count = m.count
                break
        if count is None:
            raise MissionError("download: the vehicle sent no MISSION_COUNT")
        out: list[MissionItem] = []
        use_int = True
        for seq in range(count):
            item = None
            for attempt in range(MAX_RETRIES + 1):
                if use_int:
                    self.send(self.mav.mission_request_int_encode(target, AP_COMP, seq,
                                                                  mission_type))
                else:
                    self.send(self.mav.mission_request_encode(target, AP_COMP, seq, mission_type))
                item = self._wait_mission(replies, ITEMS, ITEM_TIMEOUT_S * 4, token, seq=seq)
                if item is not None:
                    break
                if attempt == 1:
                    use_int = not use_int          # fall back to the float protocol
            if item is None:
                raise MissionError(f"download: item {seq} never arrived")
            if item.get_type() == "MISSION_ITEM_INT":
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
        MissionError on a refusing MISSION_ACK."""
        deadline = time.monotonic() + timeout_s
        while True:
            m = replies.get(deadline - time.monotonic(), token, "mission transfer")
            if m is None:
                return None
            if m.get_type() == "MISSION_ACK":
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
            for _ in range(MAX_RETRIES + 1):
                self.send(self.mav.mission_clear_all_encode(target, AP_COMP, mission_type))
                if self._wait_mission(replies, ("MISSION_ACK",), DEFAULT_TIMEOUT_S,
                                      token) is not None:
                    if mission_type == M.MAV_MISSION_TYPE_MISSION:
                        self.clear_reached()
                    return
        raise MissionError("clear: no MISSION_ACK")
