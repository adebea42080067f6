"""The MAVLink mission protocol of the vehicle, for missions, fences and rally points: uploads
(MISSION_COUNT, requests with the spec's timeouts and retries, MISSION_ACK), downloads, clear
and set-current. MISSION_ITEM_INT scaling is ``flightplan.wire``'s. Part of ``MavlinkEndpoint``."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink

from flightplan.mission import MissionItem, validate_mission
from flightplan.wire import (
    MISSION_DEFAULT_TIMEOUT_S,
    MISSION_ITEM_TIMEOUT_S,
    MISSION_MAX_RETRIES,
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
    """An upload in progress (vehicle side)."""

    mission_type: int
    count: int
    peer: Peer
    link: Link
    items: list = field(default_factory=list)
    expected: int = 0
    last_request_wall: float = 0.0
    retries: int = 0


class MissionProtocol:
    """The mission protocol's message handlers (mixin of ``MavlinkEndpoint``)."""

    def _mission_ack(self, link: Link, peer: Peer, code: int, mission_type: int) -> None:
        self._send(link, self.mav.mission_ack_encode(peer.sysid, peer.compid, code, mission_type))

    def _on_mission_count(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
        if mt not in MISSION_TYPES:
            self._mission_ack(link, peer, M.MAV_MISSION_UNSUPPORTED, mt)
            return
        if msg.count > MAX_MISSION_ITEMS:
            self._mission_ack(link, peer, M.MAV_MISSION_NO_SPACE, mt)
            return
        if msg.count == 0:
            self._store(mt, [])
            self._mission_ack(link, peer, M.MAV_MISSION_ACCEPTED, mt)
            return
        tr = Transfer(mt, msg.count, peer, link)
        self.transfers[mt] = tr
        self._request_item(link, tr)

    def _request_item(self, link: Link, tr: Transfer) -> None:
        tr.last_request_wall = time.monotonic()
        self._send(link, self.mav.mission_request_int_encode(tr.peer.sysid, tr.peer.compid,
                                                             tr.expected, tr.mission_type))

    def _on_mission_item_int(self, link: Link, msg, peer: Peer) -> None:
        self._mission_item(link, msg, peer, *decode_mission_xy(msg.frame, msg.x, msg.y))

    def _on_mission_item(self, link: Link, msg, peer: Peer) -> None:
        self._mission_item(link, msg, peer, msg.x, msg.y)

    def _mission_item(self, link: Link, msg, peer: Peer, lat: float, lon: float) -> None:
        mt = getattr(msg, "mission_type", 0)
        tr = self.transfers.get(mt)
        if tr is None:
            return
        if msg.seq != tr.expected:
            if msg.seq > tr.expected:           # out of order: ask again for the expected one
                self._request_item(link, tr)
            return
        item = MissionItem(seq=msg.seq, command=msg.command, frame=msg.frame,
                           param1=msg.param1, param2=msg.param2, param3=msg.param3,
                           param4=msg.param4, lat_deg=lat, lon_deg=lon, alt_m=msg.z,
                           autocontinue=bool(msg.autocontinue))
        if mt != M.MAV_MISSION_TYPE_MISSION and not all_finite(msg.param1, msg.param2, msg.param3,
                                                            msg.param4, msg.z):
            del self.transfers[mt]
            self._mission_ack(link, peer, M.MAV_MISSION_INVALID, mt)
            return
        tr.items.append(item)
        tr.expected += 1
        tr.retries = 0
        if tr.expected < tr.count:
            self._request_item(link, tr)
            return
        del self.transfers[mt]
        if mt == M.MAV_MISSION_TYPE_MISSION:
            errors = validate_mission(tr.items)
            if errors:
                seq, reason = errors[0][0], errors[0][1]
                self._mission_ack(link, peer, int(reason), mt)
                why = getattr(errors[0], "message", "") or getattr(reason, "name", "")
                self.statustext(f"Mission rejected: item {seq}: {why}"[:50],
                                M.MAV_SEVERITY_WARNING)
                return           # the stored mission stays as it was
        self._store(mt, tr.items)
        self._mission_ack(link, peer, M.MAV_MISSION_ACCEPTED, mt)

    def _store(self, mission_type: int, items: list) -> None:
        self.missions[mission_type] = list(items)
        self.mission_store(mission_type, list(items))

    def _on_mission_request_list(self, link: Link, msg, peer: Peer) -> None:
        mt = getattr(msg, "mission_type", 0)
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
        if msg.type != M.MAV_MISSION_ACCEPTED and mt in self.transfers:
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
        """Re-request items whose answer is late; give up after MISSION_MAX_RETRIES (the spec's
        timeouts)."""
        now = time.monotonic()
        for mt, tr in list(self.transfers.items()):
            timeout = MISSION_ITEM_TIMEOUT_S if tr.expected > 0 else MISSION_DEFAULT_TIMEOUT_S
            if now - tr.last_request_wall < timeout:
                continue
            link = tr.link
            if tr.retries >= MISSION_MAX_RETRIES:
                del self.transfers[mt]
                self._mission_ack(link, tr.peer, M.MAV_MISSION_OPERATION_CANCELLED, mt)
                self.statustext("Mission upload timed out", M.MAV_SEVERITY_WARNING)
                continue
            tr.retries += 1
            self._request_item(link, tr)
