"""The vehicle's mission upload over a hostile link, without sockets (``MissionProtocol`` on a
fake endpoint and a fake clock): duplicated and reordered items, repeated counts, a lost final
MISSION_ACK, refused items and cancels leave the stored mission as it was; the request is
resent while the partner is quiet and the transfer cancelled only after 5 s without a word."""

from types import SimpleNamespace

import pytest
from pymavlink.dialects.v20 import common as mavlink

from flightplan.wire import MISSION_PROTOCOL_TIMEOUT_S, encode_mission_xy
from gcs.netem.campaign import random_mission, wire_bytes
from vehicle_sim.mavlink import mission_protocol
from vehicle_sim.mavlink.link import Peer

M = mavlink
GCS = Peer(255, 190)
OLD = random_mission(4, seed=99)
NEW = random_mission(6, seed=1)


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


class Endpoint(mission_protocol.MissionProtocol):
    """What ``MissionProtocol`` needs of ``MavlinkEndpoint``; records what it sends."""

    def __init__(self) -> None:
        self.mav = M.MAVLink(None, srcSystem=1, srcComponent=1)
        self.missions = {0: list(OLD)}
        self.transfers = {}
        self.sent: list = []
        self.stores: list = []
        self.texts: list[str] = []
        self.commander = SimpleNamespace(mission_current=0)

    def _send(self, link, msg) -> None:
        self.sent.append(msg)

    def mission_store(self, mission_type, items) -> None:
        self.stores.append((mission_type, items))

    def statustext(self, text, severity) -> None:
        self.texts.append(text)

    def take(self) -> list[tuple]:
        out = [(m.get_type(), getattr(m, "seq", getattr(m, "type", None))) for m in self.sent]
        self.sent.clear()
        return out


@pytest.fixture
def ep(monkeypatch):
    clock = Clock()
    monkeypatch.setattr(mission_protocol, "time", SimpleNamespace(monotonic=clock))
    e = Endpoint()
    e.clock = clock
    return e


def count(e: Endpoint, n: int, peer: Peer = GCS) -> None:
    e._on_mission_count(None, e.mav.mission_count_encode(1, 1, n, 0), peer)


def item(e: Endpoint, it, peer: Peer = GCS, **change) -> None:
    it = it.__class__(**{**it.__dict__, **change})
    x, y = encode_mission_xy(it.frame, it.lat_deg, it.lon_deg)
    msg = e.mav.mission_item_int_encode(1, 1, it.seq, it.frame, it.command, 0,
                                        int(it.autocontinue), it.param1, it.param2, it.param3,
                                        it.param4, x, y, it.alt_m, 0)
    e._on_mission_item_int(None, msg, peer)


def ack(e: Endpoint, code: int, peer: Peer = GCS) -> None:
    e._on_mission_ack(None, e.mav.mission_ack_encode(1, 1, code, 0), peer)


def stored(e: Endpoint) -> bytes:
    return wire_bytes(e.missions[0])


def test_duplicated_and_reordered_items_still_give_the_mission_once(ep):
    count(ep, 6)
    assert ep.take() == [("MISSION_REQUEST_INT", 0)]
    item(ep, NEW[0])
    item(ep, NEW[0])                         # a duplicate: ignored
    item(ep, NEW[2])                         # ahead of the expected one: asked for 1 again
    assert ep.take() == [("MISSION_REQUEST_INT", 1), ("MISSION_REQUEST_INT", 1)]
    for it in NEW[1:]:
        item(ep, it)
        item(ep, it)
    assert ep.take()[-1] == ("MISSION_ACK", M.MAV_MISSION_ACCEPTED)
    assert stored(ep) == wire_bytes(NEW) and len(ep.stores) == 1


def test_a_repeated_count_asks_again_and_a_count_after_items_starts_over(ep):
    count(ep, 6)
    count(ep, 6)                             # our request was lost: asked again, not reset
    assert ep.take() == [("MISSION_REQUEST_INT", 0)] * 2
    assert ep.transfers[0].retries == 1
    item(ep, NEW[0])
    item(ep, NEW[1])
    count(ep, 6)                             # a new upload (its cancel got lost): from 0
    assert ep.take()[-1] == ("MISSION_REQUEST_INT", 0)
    assert ep.transfers[0].items == [] and ep.transfers[0].expected == 0
    for it in NEW:
        item(ep, it)
    assert stored(ep) == wire_bytes(NEW)


def test_a_lost_final_ack_is_sent_again_for_the_repeated_last_item(ep):
    count(ep, 6)
    for it in NEW:
        item(ep, it)
    assert ep.take()[-1] == ("MISSION_ACK", M.MAV_MISSION_ACCEPTED)
    item(ep, NEW[-1])                        # the ground station did not hear the ACK
    item(ep, NEW[2])                         # a stale duplicate: nothing
    assert ep.take() == [("MISSION_ACK", M.MAV_MISSION_ACCEPTED)]
    assert len(ep.stores) == 1
    item(ep, NEW[-1], peer=Peer(7, 1))       # someone else: nothing
    assert ep.take() == []


def test_a_refused_item_ends_the_upload_at_once_and_keeps_the_old_mission(ep):
    count(ep, 6)
    for it in NEW[:3]:
        item(ep, it)
    ep.take()
    item(ep, NEW[3], lat_deg=95.0)
    assert ep.take() == [("MISSION_ACK", M.MAV_MISSION_INVALID_PARAM5_X)]
    assert not ep.transfers and stored(ep) == wire_bytes(OLD) and ep.stores == []
    item(ep, NEW[3], lat_deg=95.0)           # the refusal got lost: refused again
    assert ep.take() == [("MISSION_ACK", M.MAV_MISSION_INVALID_PARAM5_X)]
    assert "item 3" in ep.texts[0]


@pytest.mark.parametrize("code", [M.MAV_MISSION_OPERATION_CANCELLED, M.MAV_MISSION_ERROR])
def test_a_cancel_from_the_partner_keeps_the_old_mission(ep, code):
    count(ep, 6)
    item(ep, NEW[0])
    ack(ep, code, peer=Peer(7, 1))           # not the partner: the upload goes on
    assert 0 in ep.transfers
    ack(ep, code)
    assert not ep.transfers
    for it in NEW[1:]:
        item(ep, it)                         # late items of the cancelled upload
    assert stored(ep) == wire_bytes(OLD) and ep.stores == []


def test_another_partner_is_refused_while_an_upload_runs(ep):
    count(ep, 6)
    count(ep, 3, peer=Peer(7, 1))
    assert ep.take()[-1] == ("MISSION_ACK", M.MAV_MISSION_ERROR)
    assert ep.transfers[0].peer == GCS


def test_requests_are_resent_while_quiet_and_cancelled_only_after_5_s_without_a_word(ep):
    count(ep, 6)
    ep.take()
    resent = 0
    while ep.clock.t < 100.0 + MISSION_PROTOCOL_TIMEOUT_S - 0.01:
        ep.clock.t += 0.01
        ep.service_transfers()
        resent += len(ep.take())
    assert 0 in ep.transfers
    # 0.25 s at most
    assert resent >= MISSION_PROTOCOL_TIMEOUT_S / mission_protocol.MISSION_ITEM_TIMEOUT_S - 1
    ep.clock.t += 0.02
    ep.service_transfers()
    assert ep.take() == [("MISSION_ACK", M.MAV_MISSION_OPERATION_CANCELLED)]
    assert not ep.transfers and stored(ep) == wire_bytes(OLD)
    assert ep.texts == ["Mission upload timed out"]


def test_a_slow_upload_that_makes_progress_is_never_cancelled(ep):
    # an item every 4 s (the old vehicle gave up after 5 unanswered requests, about 3 s)
    count(ep, 6)
    for it in NEW:
        for _ in range(400):
            ep.clock.t += 0.01
            ep.service_transfers()
        item(ep, it)
    msgs = ep.take()
    assert msgs[-1] == ("MISSION_ACK", M.MAV_MISSION_ACCEPTED)
    assert ("MISSION_ACK", M.MAV_MISSION_OPERATION_CANCELLED) not in msgs
    assert stored(ep) == wire_bytes(NEW)


def test_the_retry_timeout_follows_the_round_trip(ep):
    count(ep, 6)
    for it in NEW[:5]:
        ep.clock.t += 0.002                  # answered within 2 ms
        item(ep, it)
    ep.take()
    waited = 0.0
    while not ep.take():
        ep.clock.t += 0.001
        waited += 0.001
        ep.service_transfers()
    assert waited < 0.05                     # much sooner than PX4's fixed 0.25 s


def test_asking_for_the_list_gives_up_the_partners_upload_silently(ep):
    # the ground station cancelled, its MISSION_ACK got lost, and it downloads to check: the
    # upload must not time out later with an OPERATION_CANCELLED into that download
    count(ep, 6)
    item(ep, NEW[0])
    ep._on_mission_request_list(None, ep.mav.mission_request_list_encode(1, 1, 0), GCS)
    assert ep.take()[-1] == ("MISSION_COUNT", None) and not ep.transfers
    ep.clock.t += 2 * MISSION_PROTOCOL_TIMEOUT_S
    ep.service_transfers()
    assert ep.take() == [] and stored(ep) == wire_bytes(OLD)
