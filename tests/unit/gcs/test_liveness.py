"""When the ground station takes a vehicle for gone (``gcs.link.liveness``): the link rule
(any frame of the vehicle, 5 s) that every wait of ``VehicleLink`` applies, the TUI's
heartbeat rule with its hysteresis, and the try counts from the measured loss."""

import math
import random
import threading
import time
from dataclasses import replace

import pytest
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from gcs.link.errors import LinkError  # noqa: E402
from gcs.link.liveness import (  # noqa: E402
    FOUND_HEARTBEATS,
    LINK_LOST_S,
    VEHICLE_LOST_S,
    VehicleLiveness,
    link_lost,
)
from gcs.link.quality import tries_for  # noqa: E402
from gcs.link.state import StateModel, VehicleState  # noqa: E402
from gcs.link.vehicle import VehicleLink  # noqa: E402
from vehicle_sim.harness import free_udp_port  # noqa: E402

M = mavlink


class Sender:
    """Frames as vehicle 1's autopilot sends them, decoded as the ground station gets them."""

    def __init__(self, compid: int = M.MAV_COMP_ID_AUTOPILOT1) -> None:
        self.mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=compid)
        self.parser = mavlink.MAVLink(None)

    def frame(self, msg):
        buf = msg.pack(self.mav)
        self.mav.seq = (self.mav.seq + 1) % 256
        return self.parser.decode(bytearray(buf))

    def heartbeat(self):
        return self.frame(self.mav.heartbeat_encode(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4,
                                                    M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 0,
                                                    M.MAV_STATE_STANDBY))

    def attitude(self, t_ms: int):
        return self.frame(self.mav.attitude_encode(t_ms, 0, 0, 0, 0, 0, 0))


@pytest.fixture
def link():
    # udpin: nothing is sent before a peer spoke, so the test sends no datagram
    lk = VehicleLink(f"udpin:127.0.0.1:{free_udp_port()}")
    yield lk
    lk.close()


def test_a_wait_goes_on_while_frames_come_though_heartbeats_went_missing(link):
    tx = Sender()
    core = link._core
    core.dispatch(tx.heartbeat(), "HEARTBEAT")
    # that heartbeat was the last for 4 s (four in a row lost, as at 30 % loss now and then)
    core.model(1).apply(tx.heartbeat(), "HEARTBEAT", now=time.monotonic() - 4.0)
    stop = threading.Event()

    def stream():
        k = 0
        while not stop.is_set():
            core.dispatch(tx.attitude(k * 50), "ATTITUDE")
            with core.cond:
                core.cond.notify_all()
            k += 1
            time.sleep(0.02)

    feeder = threading.Thread(target=stream)
    feeder.start()
    try:
        seq0 = link.state.seq
        link.wait_until(lambda s: s.seq >= seq0 + 20, wall_s=5.0, what="20 more frames")
        link.pause(0.05)
    finally:
        stop.set()
        feeder.join()
    assert time.monotonic() - link.state.last_heartbeat_wall > 3.0


def test_a_vehicle_silent_for_more_than_5_s_ends_a_wait_and_a_pause(link):
    tx = Sender()
    core = link._core
    core.dispatch(tx.heartbeat(), "HEARTBEAT")
    model = core.model(1)
    then = time.monotonic() - (LINK_LOST_S + 1.0)
    model.apply(tx.heartbeat(), "HEARTBEAT", now=then)
    model.snapshot = replace(model.snapshot, last_frame_wall=then)    # nothing heard since
    with pytest.raises(LinkError, match=r"link lost: nothing heard from vehicle 1 for 6 s"):
        link.wait_until(lambda s: False, wall_s=2.0, what="HOME_POSITION")
    with pytest.raises(LinkError, match="link lost"):
        link.pause(0.01)


def test_every_frame_but_a_radios_report_is_a_sign_of_life():
    tx = Sender()
    model = StateModel(1)
    assert model.apply(tx.heartbeat(), "HEARTBEAT", now=100.0)
    assert model.snapshot.heartbeats == 1 and model.snapshot.last_frame_wall == 100.0
    # a frame that changes nothing else moves the time, at most every 0.1 s
    vfr = tx.frame(tx.mav.vfr_hud_encode(0, 0, 0, 0, 0, 0))
    assert not model.apply(vfr, "VFR_HUD", now=100.05)
    assert model.apply(vfr, "VFR_HUD", now=100.2)
    assert model.snapshot.last_frame_wall == 100.2
    # a camera's heartbeat (not the autopilot's) is life too, but no autopilot heartbeat
    cam = Sender(M.MAV_COMP_ID_CAMERA)
    hb = cam.frame(cam.mav.heartbeat_encode(M.MAV_TYPE_CAMERA, M.MAV_AUTOPILOT_INVALID, 0, 0,
                                            M.MAV_STATE_ACTIVE))
    assert model.apply(hb, "HEARTBEAT", now=101.0)
    assert model.snapshot.heartbeats == 1 and model.snapshot.last_frame_wall == 101.0
    radio = tx.frame(tx.mav.radio_status_encode(200, 200, 100, 0, 0, 0, 0))
    assert not model.apply(radio, "RADIO_STATUS", now=103.0)
    assert model.snapshot.last_frame_wall == 101.0
    assert link_lost(model.snapshot, 101.0 + LINK_LOST_S + 0.1)
    assert not link_lost(model.snapshot, 101.0 + LINK_LOST_S - 0.1)
    assert not link_lost(VehicleState(), 1e9)           # never heard: nothing to lose


class Seen:
    """What the display rule reads of a snapshot."""

    def __init__(self) -> None:
        self.last_heartbeat_wall = 0.0
        self.last_frame_wall = 0.0
        self.heartbeats = 0


def _lossy_hours(hours: float, loss: float, seed: int, poll_hz: float = 10.0):
    """(poll time, what was seen) of a 1 Hz-heartbeat, 20 Hz-telemetry vehicle at ``loss``."""
    rng = random.Random(seed)
    seen = Seen()
    t, next_hb, next_frame = 0.0, 0.0, 0.0
    while t < hours * 3600.0:
        while next_frame <= t:
            if rng.random() >= loss:
                seen.last_frame_wall = next_frame
            next_frame += 0.05
        while next_hb <= t:
            if rng.random() >= loss:
                seen.last_heartbeat_wall, seen.heartbeats = next_hb, seen.heartbeats + 1
            next_hb += 1.0
        yield t, seen
        t += 1.0 / poll_hz


def test_the_display_does_not_flicker_at_30_percent_loss_where_the_old_rule_did():
    live = VehicleLiveness()
    lost_polls = old_rule_losses = 0
    old_lost = False
    for t, seen in _lossy_hours(2.0, 0.3, seed=16):
        if seen.last_heartbeat_wall == 0.0:
            continue
        lost_polls += live.update(seen, t).lost
        now_lost = t - seen.last_heartbeat_wall > 3.0       # the heartbeat-only 3 s rule
        old_rule_losses += now_lost and not old_lost
        old_lost = now_lost
    assert lost_polls == 0
    assert old_rule_losses > 100         # 0.3^3 of 7200 heartbeats: ~190 "losses" in 2 h


def test_the_display_rule_comes_back_only_after_two_heartbeats():
    live = VehicleLiveness()
    seen = Seen()
    seen.last_heartbeat_wall = seen.last_frame_wall = 10.0
    seen.heartbeats = 5
    assert not live.update(seen, 10.5).lost
    v = live.update(seen, 10.0 + LINK_LOST_S + 0.5)         # the link went silent
    assert v.lost and v.text == "LINK LOST 6 s"
    seen.last_heartbeat_wall = seen.last_frame_wall = 20.0  # one heartbeat: still lost
    seen.heartbeats = 6
    v = live.update(seen, 20.1)
    assert v.lost and f"1 of {FOUND_HEARTBEATS} heartbeats" in v.text
    seen.last_heartbeat_wall = seen.last_frame_wall = 21.0
    seen.heartbeats = 7
    assert not live.update(seen, 21.1).lost
    # frames without heartbeats: lost after VEHICLE_LOST_S
    seen.last_frame_wall = 21.0 + VEHICLE_LOST_S + 0.5
    v = live.update(seen, seen.last_frame_wall)
    assert v.lost and v.text.startswith("VEHICLE LOST: no heartbeat for")


def test_tries_from_the_measured_loss():
    assert tries_for(math.nan, 4) == 4 and tries_for(0.0, 4) == 4 and tries_for(1.0, 4) == 4
    n = tries_for(30.0, 4)
    fail = 1.0 - 0.7 ** 2                # a round trip at 30 % loss each way
    assert fail ** n < 1e-5 <= fail ** (n - 1)
    assert n == 18
    assert tries_for(99.0, 4) == 20      # capped


class FakeParams:
    """An in-process vehicle for the param protocol: what the link sends is answered through
    its reader (``dispatch``), each answer dropped with ``loss`` (seeded), as a lossy link."""

    def __init__(self, link, values: dict[str, float], loss: float = 0.0, seed: int = 0,
                 stale: dict[str, float] | None = None) -> None:
        self.link, self.values, self.loss = link, dict(values), loss
        self.rng = random.Random(seed)
        self.stale = dict(stale or {})       # one late answer with an old value, first
        self.tx = Sender()
        self.requests = 0
        link._core.send = self.receive

    def _answer(self, name: str, value: float) -> None:
        names = sorted(self.values)
        msg = self.tx.frame(self.tx.mav.param_value_encode(
            name.encode(), value, M.MAV_PARAM_TYPE_REAL32, len(names), names.index(name)))
        self.link._core.dispatch(msg, "PARAM_VALUE")

    def receive(self, msg, copies: int = 1) -> None:
        t = msg.get_type()
        if t not in ("PARAM_REQUEST_READ", "PARAM_SET"):
            return
        self.requests += 1
        if self.rng.random() < self.loss:
            return                                         # the request lost
        name = msg.param_id
        if name not in self.values:
            return                                         # as PX4: no answer
        if name in self.stale:
            self._answer(name, self.stale.pop(name))
        if t == "PARAM_SET" and name != "REFUSES":
            self.values[name] = msg.param_value
        if self.rng.random() >= self.loss:                 # the answer lost, or not
            self._answer(name, self.values[name])


def test_a_set_takes_the_echo_of_its_value_after_a_late_answer_with_the_old_one(link):
    FakeParams(link, {"MPC_XY_CRUISE": 5.0}, stale={"MPC_XY_CRUISE": 5.0})
    assert link.param_set("MPC_XY_CRUISE", 6.5, param_type=M.MAV_PARAM_TYPE_REAL32) == 6.5


def test_two_disagreeing_echoes_are_a_refusal(link):
    from gcs.link.errors import ParamError

    fake = FakeParams(link, {"REFUSES": 1.0})
    with pytest.raises(ParamError, match="kept 1.0"):
        link.param_set("REFUSES", 2.0, param_type=M.MAV_PARAM_TYPE_REAL32)
    assert fake.requests == 2


def test_reads_and_sets_get_through_30_percent_loss_each_way(link):
    # the loss the link measured on the vehicle's frames decides the tries
    q = link._core.quality
    for k in range(1000):
        if k % 10 >= 3:                                    # 30 % of the frames missing
            q.note_frame(1, 1, k % 256)
    assert abs(q.refreshed(1).recent_loss_pct - 30.0) < 1.0
    assert link.loss_tries(4) >= 17
    names = {f"P{i}": float(i) for i in range(12)}
    fake = FakeParams(link, names, loss=0.3, seed=16)
    for name, value in names.items():
        assert link.param_get(name)[0] == pytest.approx(value)
        assert link.param_set(name, value + 0.5, param_type=M.MAV_PARAM_TYPE_REAL32) == \
            pytest.approx(value + 0.5)
    assert fake.requests > 24                              # resends were needed
