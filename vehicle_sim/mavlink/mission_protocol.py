"""The MAVLink mission protocol of the vehicle, for missions, fences and rally points: uploads
(MISSION_COUNT, requests, MISSION_ACK), downloads, clear and set-current. MISSION_ITEM_INT
scaling is ``flightplan.wire``'s. Part of ``MavlinkEndpoint``.

Uploads hold up on a lossy link as PX4's mission manager does: the request for the expected
item is resent while no item comes (after a timeout from the measured round trip,
``flightplan.retry``, at most PX4's 0.25 s), for as long as the partner keeps sending; the
transfer is cancelled only after ``MISSION_PROTOCOL_TIMEOUT_S`` (5 s, PX4's) without a word
from it. Duplicated and reordered items are ignored (only the expected seq is taken), a repeated
MISSION_COUNT before the first item is answered with the request again, the last item repeated
after the end (the ground station lost the MISSION_ACK) gets the same MISSION_ACK again. The
stored mission changes only when a whole upload arrived and is valid; an item the vehicle
refuses (``validate_item``) or a MISSION_ACK with an error from the partner ends the transfer
with the old mission in place, and so does the partner asking for the list (it has given the
upload up; its cancel was lost). Downloads are stateless: any request in range is answered."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink

from flightplan.mission import MissionItem, validate_mission
from flightplan.mission.validation import validate_item
from flightplan.retry import RetryTimer
from flightplan.wire import (
    MISSION_ITEM_TIMEOUT_S,
    MISSION_MIN_RETRY_S,
    MISSION_PROTOCOL_TIMEOUT_S,
    decode_mission_xy,
    encode_mission_xy,
)
from vehicle_sim.mavlink.fields import all_finite
from vehicle_sim.mavlink.link import Link, Peer

M = mavlink
MISSION_TYPES = (M.MAV_MISSION_TYPE_MISSION, M.MAV_MISSION_TYPE_FENCE, M.MAV_MISSION_TYPE_RALLY)
MAX_MISSION_ITEMS = 2000


@dataclass
class Transfer:
    """An upload in progress (vehicle side); times are wall (monotonic) s."""

    mission_type: int
    count: int
    peer: Peer
    link: Link
    items: list = field(default_factory=list)
    expected: int = 0
    last_request_wall: float = 0.0        # when the request for ``expected`` last went out
    tries: int = 0                        # how often it went (once: its answer is an RTT sample)
    last_rx_wall: float = 0.0             # when the partner last sent anything for it
    retries: int = 0                      # requests sent again


@dataclass(frozen=True)
class Outcome:
    """How the last upload of a mission type ended: its partner, the seq of its last (or
    refused) item and the MISSION_ACK code, to answer a repeated item with the same ACK."""

    peer: Peer
    seq: int
    code: int


class MissionProtocol:
    """The mission protocol's message handlers (mixin of ``MavlinkEndpoint``)."""

    def _mission_retry(self) -> RetryTimer:
        timer = getattr(self, "_mission_retry_timer", None)
        if timer is None:
            timer = self._mission_retry_timer = RetryTimer(MISSION_MIN_RETRY_S,
                                                           MISSION_ITEM_TIMEOUT_S)
        return timer

    def _mission_outcomes(self) -> dict[int, Outcome]:
        out = getattr(self, "_mission_outcome", None)
        if out is None:
            out = self._mission_outcome = {}
        return out

    def _mission_ack(self, link: Link, peer: Peer, code: int, mission_type: int) -> None:
        self._send(link, self.mav.mission_ack_encode(peer.sysid, peer.compid, code, mission_type))

    def _finish(self, tr: Transfer, seq: int, code: int) -> None:
        """End ``tr`` with MISSION_ACK ``code`` (remembered for a repeated item ``seq``)."""
        self.transfers.pop(tr.mission_type, None)
        self._mission_outcomes()[tr.mission_type] = Outcome(tr.peer, seq, code)
        self._mission_ack(tr.link, tr.peer, code, tr.mission_type)

    def _on_mission_count(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        if mt not in MISSION_TYPES:
            self._mission_ack(link, peer, M.MAV_MISSION_UNSUPPORTED, mt)
            return
        now = time.monotonic()
        tr = self.transfers.get(mt)
        if tr is not None and tr.peer != peer and now - tr.last_rx_wall < \
                MISSION_PROTOCOL_TIMEOUT_S:
            self._mission_ack(link, peer, M.MAV_MISSION_ERROR, mt)     # busy with another
            return
        if tr is not None and tr.count == msg.count and tr.expected == 0:
            tr.last_rx_wall = now             # our request was lost (or the count repeated)
            self._request_item(link, tr, resend=True)
            return
        # anything else starts over: a new count, or the same count after items arrived (a
        # new upload whose cancel got lost must not be mixed with the old one's items)
        self.transfers.pop(mt, None)
        if msg.count > MAX_MISSION_ITEMS:
            self._mission_ack(link, peer, M.MAV_MISSION_NO_SPACE, mt)
            return
        if msg.count == 0:
            self._store(mt, [])
            self._mission_ack(link, peer, M.MAV_MISSION_ACCEPTED, mt)
            return
        tr = Transfer(mt, msg.count, peer, link, last_rx_wall=now)
        self.transfers[mt] = tr
        self._request_item(link, tr)

    def _request_item(self, link: Link, tr: Transfer, resend: bool = False) -> None:
        tr.last_request_wall = time.monotonic()
        tr.tries = tr.tries + 1 if resend else 1
        if resend:
            tr.retries += 1
        self._send(link, self.mav.mission_request_int_encode(tr.peer.sysid, tr.peer.compid,
                                                             tr.expected, tr.mission_type))

    def _on_mission_item_int(self, link: Link, msg, peer: Peer) -> None:
        self._mission_item(link, msg, peer, *decode_mission_xy(msg.frame, msg.x, msg.y))

    def _on_mission_item(self, link: Link, msg, peer: Peer) -> None:
        self._mission_item(link, msg, peer, msg.x, msg.y)

    def _mission_item(self, link: Link, msg, peer: Peer, lat: float, lon: float) -> None:
        mt = getattr(msg, "mission_type", 0)
        tr = self.transfers.get(mt)
        if tr is None or tr.peer != peer:
            done = self._mission_outcomes().get(mt)
            if tr is None and done is not None and done.peer == peer and msg.seq == done.seq:
                self._mission_ack(link, peer, done.code, mt)    # our MISSION_ACK was lost
            return
        now = time.monotonic()
        tr.last_rx_wall = now
        if msg.seq != tr.expected:
            if msg.seq > tr.expected:           # out of order: ask again for the expected one
                self._request_item(link, tr, resend=True)
            return                              # an older one: a duplicate, ignored
        if tr.tries == 1:
            self._mission_retry().sample(now - tr.last_request_wall)
        else:
            self._mission_retry().lower_bound(now - tr.last_request_wall)
        item = MissionItem(seq=msg.seq, command=msg.command, frame=msg.frame,
                           param1=msg.param1, param2=msg.param2, param3=msg.param3,
                           param4=msg.param4, lat_deg=lat, lon_deg=lon, alt_m=msg.z,
                           autocontinue=bool(msg.autocontinue))
        if mt != M.MAV_MISSION_TYPE_MISSION:
            if not all_finite(msg.param1, msg.param2, msg.param3, msg.param4, msg.z):
                self._finish(tr, msg.seq, M.MAV_MISSION_INVALID)
                return
        else:
            issues = validate_item(item, tr.count)
            if issues:
                self._refuse(tr, issues[0])
                return
        tr.items.append(item)
        tr.expected += 1
        if tr.expected < tr.count:
            self._request_item(link, tr)
            return
        if mt == M.MAV_MISSION_TYPE_MISSION:
            errors = validate_mission(tr.items)
            if errors:
                self._refuse(tr, errors[0], seq=msg.seq)
                return           # the stored mission stays as it was
        self._store(mt, tr.items)
        self._finish(tr, msg.seq, M.MAV_MISSION_ACCEPTED)

    def _refuse(self, tr: Transfer, issue, seq: int | None = None) -> None:
        """End ``tr`` with the MISSION_ACK of a validation ``issue`` and a STATUSTEXT."""
        item_seq, reason = issue[0], issue[1]
        self._finish(tr, item_seq if seq is None else seq, int(reason))
        why = getattr(issue, "message", "") or getattr(reason, "name", "")
        self.statustext(f"Mission rejected: item {item_seq}: {why}"[:50], M.MAV_SEVERITY_WARNING)

    def _store(self, mission_type: int, items: list) -> None:
        self.missions[mission_type] = list(items)
        self.mission_store(mission_type, list(items))

    def _on_mission_request_list(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        tr = self.transfers.get(mt)
        if tr is not None and tr.peer == peer:
            del self.transfers[mt]      # it gave up its upload (the cancel got lost): no ACK
        if mt not in MISSION_TYPES:
            self._mission_ack(link, peer, M.MAV_MISSION_UNSUPPORTED, mt)
            return
        self._send(link, self.mav.mission_count_encode(peer.sysid, peer.compid,
                                                       len(self.missions.get(mt, [])), mt))

    def _item_msg(self, peer: Peer, it: MissionItem, mission_type: int, as_int: bool):
        current = 1 if (mission_type == 0 and it.seq == self.commander.mission_current) else 0
        if as_int:
            x, y = encode_mission_xy(it.frame, it.lat_deg, it.lon_deg)
            return self.mav.mission_item_int_encode(
                peer.sysid, peer.compid, it.seq, it.frame, it.command, current,
                int(it.autocontinue), it.param1, it.param2, it.param3, it.param4, x, y,
                it.alt_m, mission_type)
        return self.mav.mission_item_encode(
            peer.sysid, peer.compid, it.seq, it.frame, it.command, current, int(it.autocontinue),
            it.param1, it.param2, it.param3, it.param4, it.lat_deg, it.lon_deg, it.alt_m,
            mission_type)

    def _on_mission_request_int(self, link: Link, msg, peer: Peer) -> None:
        self._send_item(link, msg, peer, True)

    def _on_mission_request(self, link: Link, msg, peer: Peer) -> None:
        self._send_item(link, msg, peer, False)

    def _send_item(self, link: Link, msg, peer: Peer, as_int: bool) -> None:
        mt = getattr(msg, "mission_type", 0)
        items = self.missions.get(mt, [])
        if not 0 <= msg.seq < len(items):
            self._mission_ack(link, peer, M.MAV_MISSION_INVALID_SEQUENCE, mt)
            return
        self._send(link, self._item_msg(peer, items[msg.seq], mt, as_int))

    def _on_mission_ack(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        tr = self.transfers.get(mt)
        if msg.type != M.MAV_MISSION_ACCEPTED and tr is not None and tr.peer == peer:
            del self.transfers[mt]                 # the client cancelled its upload

    def _on_mission_clear_all(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        if mt == M.MAV_MISSION_TYPE_ALL:
            for t in MISSION_TYPES:
                self._store(t, [])
        elif mt in MISSION_TYPES:
            self._store(mt, [])
        else:
            self._mission_ack(link, peer, M.MAV_MISSION_UNSUPPORTED, mt)
            return
        self._mission_ack(link, peer, M.MAV_MISSION_ACCEPTED, mt)

    def _on_mission_set_current(self, link: Link, msg, peer: Peer) -> None:
        if self.commander.set_mission_current(msg.seq):
            self.send_mission_current()
        else:
            self._mission_ack(link, peer, M.MAV_MISSION_INVALID_SEQUENCE, 0)

    def service_transfers(self) -> None:
        """Resend the request of every upload whose item is late (the retry timer's timeout);
        cancel one whose partner sent nothing for ``MISSION_PROTOCOL_TIMEOUT_S``."""
        now = time.monotonic()
        timer = self._mission_retry()
        for tr in list(self.transfers.values()):
            if now - tr.last_rx_wall >= MISSION_PROTOCOL_TIMEOUT_S:
                self._finish(tr, -1, M.MAV_MISSION_OPERATION_CANCELLED)
                self.statustext("Mission upload timed out", M.MAV_SEVERITY_WARNING)
            elif now - tr.last_request_wall >= timer.timeout_s(tries=tr.tries):
                self._request_item(tr.link, tr, resend=True)
