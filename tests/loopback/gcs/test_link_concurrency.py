"""The ground-station link under concurrency, cancellation and several vehicles, against a
scripted fake link (one UDP socket carrying fake autopilots, as a router would): concurrent
callers each get their own replies, state comes as immutable numbered snapshots at the rate a
subscriber asks for, long operations can be cancelled, and the asyncio face awaits the same."""

import asyncio
import dataclasses
import heapq
import itertools
import socket
import struct
import threading
import time

import pytest
from pymavlink import mavutil  # noqa: E402

from flightplan.mission import MissionItem  # noqa: E402
from gcs.client import VehicleLink  # noqa: E402
from vehicle_sim.harness import free_udp_port

M = mavutil.mavlink
REAL32, INT32 = M.MAV_PARAM_TYPE_REAL32, M.MAV_PARAM_TYPE_INT32
ALL_SENSORS = (M.MAV_SYS_STATUS_SENSOR_3D_GYRO | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
               | M.MAV_SYS_STATUS_SENSOR_GPS | M.MAV_SYS_STATUS_PREARM_CHECK)


class FakeVehicle:
    """The protocol side of one fake autopilot (answers through ``link.send_later``)."""

    def __init__(self, link: "FakeLink", sysid: int, lat_deg: float) -> None:
        self.link, self.sysid, self.lat_deg = link, sysid, lat_deg
        self.mav = M.MAVLink(None, srcSystem=sysid, srcComponent=1)
        self.params = {"P_A": (1.5, REAL32), "P_B": (7, INT32), "P_C": (0.25, REAL32)}
        self.commands_seen: list[int] = []
        self.hold_acks = 0                    # collect this many commands, then ACK in reverse
        self._held: list[int] = []
        self.results: dict[int, int] = {}
        self.item_delay_s = 0.0
        self.transfers: dict[int, dict] = {}
        self.stored: dict[int, list] = {0: [], 1: [], 2: []}
        self.cancels: list[tuple[int, int]] = []          # (MAV_MISSION result, mission type)
        self.items_received_after_cancel = 0
        self.armed = False
        self.armed_at = 0.0
        self.auto_disarm_s: float | None = None      # "lands" this long after arming
        # on arming, fly the mission at once, unseen: no armed heartbeat, only the items
        # reached and the mission complete (a short flight at a high --speed on a busy host)
        self.flies_unseen = False
        self.flown = False
        self.never_arms = False               # ACKs the arm command, stays disarmed

    def send(self, msg, delay_s: float = 0.0) -> None:
        self.link.send_later(msg.pack(self.mav), delay_s)

    def param_msg(self, name: str):
        value, ptype = self.params[name]
        wire = struct.unpack("<f", struct.pack("<i", value))[0] if ptype == INT32 else value
        return self.mav.param_value_encode(name.encode(), wire, ptype, len(self.params),
                                           sorted(self.params).index(name))

    def ack(self, command: int) -> None:
        self.send(self.mav.command_ack_encode(command, self.results.get(
            command, M.MAV_RESULT_ACCEPTED), 0, 0, 255, 190))

    def request(self, mt: int, seq: int) -> None:
        self.send(self.mav.mission_request_int_encode(255, 190, seq, mt), self.item_delay_s)

    def handle(self, msg) -> None:
        t = msg.get_type()
        mt = getattr(msg, "mission_type", 0)
        if t == "COMMAND_LONG":
            self.commands_seen.append(msg.command)
            if msg.command == M.MAV_CMD_COMPONENT_ARM_DISARM and self.never_arms:
                pass
            elif msg.command == M.MAV_CMD_COMPONENT_ARM_DISARM and self.flies_unseen:
                self.flown = msg.param1 == 1
                for seq in range(len(self.stored[0]) if self.flown else 0):
                    self.send(self.mav.mission_item_reached_encode(seq), 0.01)
            elif msg.command == M.MAV_CMD_COMPONENT_ARM_DISARM:
                self.armed = msg.param1 == 1
                self.armed_at = time.monotonic()
            if self.hold_acks:
                self._held.append(msg.command)
                if len(self._held) >= self.hold_acks:
                    for c in reversed(self._held):
                        self.ack(c)
                    self._held = []
                return
            self.ack(msg.command)
        elif t == "PARAM_REQUEST_READ":
            if msg.param_id in self.params:
                self.send(self.param_msg(msg.param_id), 0.01)
        elif t == "PARAM_REQUEST_LIST":
            for i, name in enumerate(sorted(self.params)):
                self.send(self.param_msg(name), 0.02 * i)
        elif t == "MISSION_COUNT":
            self.transfers[mt] = {"count": msg.count, "items": {}}
            self.request(mt, 0)
        elif t in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            tr = self.transfers.get(mt)
            if tr is None:
                self.items_received_after_cancel += bool(self.cancels)
                return
            tr["items"][msg.seq] = msg
            if msg.seq + 1 < tr["count"]:
                self.request(mt, msg.seq + 1)
            else:
                self.stored[mt] = [tr["items"][i] for i in range(tr["count"])]
                del self.transfers[mt]
                self.send(self.mav.mission_ack_encode(255, 190, M.MAV_MISSION_ACCEPTED, mt))
        elif t == "MISSION_ACK":
            if msg.type != M.MAV_MISSION_ACCEPTED:
                self.cancels.append((msg.type, mt))
                self.transfers.pop(mt, None)        # the previous mission stays stored
        elif t == "MISSION_REQUEST_LIST":
            self.send(self.mav.mission_count_encode(255, 190, len(self.stored[mt]), mt), 0.02)
        elif t == "MISSION_REQUEST_INT":
            it = self.stored[mt][msg.seq]
            self.send(self.mav.mission_item_int_encode(
                255, 190, it.seq, it.frame, it.command, 0, 1, it.param1, it.param2, it.param3,
                it.param4, it.x, it.y, it.z, mt), 0.02)


class FakeLink(threading.Thread):
    """One UDP socket carrying fake autopilots (and optionally a foreign GCS heartbeat first);
    ``stream_hz`` ATTITUDE messages per second from the first vehicle."""

    def __init__(self, gcs_port: int, sysids: tuple[int, ...] = (1,), stream_hz: float = 0.0,
                 foreign_gcs: bool = False) -> None:
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.002)
        self.gcs = ("127.0.0.1", gcs_port)
        self.vehicles = {s: FakeVehicle(self, s, 47.0 + s) for s in sysids}
        self.stream_hz = stream_hz
        self.foreign = M.MAVLink(None, srcSystem=200, srcComponent=190) if foreign_gcs else None
        self._out: list = []
        self._tie = itertools.count()
        self._lock = threading.Lock()
        self.running = True
        self.t0 = time.monotonic()
        self.streamed = 0

    def send_later(self, frame: bytes, delay_s: float = 0.0) -> None:
        with self._lock:
            heapq.heappush(self._out, (time.monotonic() + delay_s, next(self._tie), frame))

    def _flush(self, now: float) -> None:
        while True:
            with self._lock:
                if not self._out or self._out[0][0] > now:
                    return
                _, _, frame = heapq.heappop(self._out)
            self.sock.sendto(frame, self.gcs)

    def run(self) -> None:
        parser = M.MAVLink(None)
        last_hb = -1.0
        first = next(iter(self.vehicles.values()))
        while self.running:
            now = time.monotonic()
            if now - last_hb > 0.2:
                last_hb = now
                if self.foreign is not None:
                    self.sock.sendto(self.foreign.heartbeat_encode(
                        M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 4).pack(self.foreign),
                        self.gcs)
                for v in self.vehicles.values():
                    ms = int((now - self.t0) * 1000)
                    if v.armed and v.auto_disarm_s is not None and \
                            now - v.armed_at > v.auto_disarm_s:
                        v.armed = False
                    armed = M.MAV_MODE_FLAG_SAFETY_ARMED if v.armed else 0
                    for m in (v.mav.heartbeat_encode(2, 12, 1 | armed,
                                                     (4 << 16) | (v.sysid << 24), 3),
                              v.mav.global_position_int_encode(
                                  ms, int(v.lat_deg * 1e7), int(8e7), 500000, 1000 * v.sysid,
                                  0, 0, 0, 0),
                              v.mav.sys_status_encode(ALL_SENSORS, ALL_SENSORS, ALL_SENSORS,
                                                      0, 0, 0, 90, 0, 0, 0, 0, 0, 0),
                              v.mav.mission_current_encode(
                                  max(0, len(v.stored[0]) - 1) if v.flown else 0,
                                  len(v.stored[0]),
                                  M.MISSION_STATE_COMPLETE if v.flown else 0,
                                  2 if v.armed else 1),
                              v.mav.home_position_encode(int(v.lat_deg * 1e7), int(8e7),
                                                         500000, 0, 0, 0, [1, 0, 0, 0],
                                                         0, 0, 0)):
                        self.sock.sendto(m.pack(v.mav), self.gcs)
            if self.stream_hz > 0:
                due = int((now - self.t0) * self.stream_hz)
                while self.streamed < due:
                    self.streamed += 1
                    ms = int(self.streamed * 1000 / self.stream_hz)
                    self.sock.sendto(first.mav.attitude_encode(ms, 0, 0, 0, 0, 0, 0)
                                     .pack(first.mav), self.gcs)
            self._flush(now)
            try:
                data, _ = self.sock.recvfrom(4096)
            except TimeoutError:
                continue
            for msg in parser.parse_buffer(data) or []:
                target = getattr(msg, "target_system", 0)
                for v in self.vehicles.values():
                    if target in (0, v.sysid):
                        v.handle(msg)


def start(tmp_path, target_sysid=1, **kw):
    port = free_udp_port()
    fake = FakeLink(port, **kw)
    # the link's socket is bound before the first frame goes out: started the other way round,
    # a bind between vehicle 1's and vehicle 2's heartbeat of one burst made 2 "the first heard"
    link = VehicleLink(f"udpin:127.0.0.1:{port}", target_sysid=target_sysid,
                       tlog=str(tmp_path / "c.tlog"))
    fake.start()
    return fake, link


@pytest.fixture
def pair(tmp_path):
    fake, link = start(tmp_path)
    link.connect(5.0)
    yield fake, link
    link.close()
    fake.running = False
    fake.join(2)


def items(n: int) -> list[MissionItem]:
    return [MissionItem(i, M.MAV_CMD_NAV_WAYPOINT, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 0, 0.5,
                        0, float("nan"), 47.0 + 1e-4 * i, 8.0, 10.0 + i) for i in range(n)]


def run_threads(*fns):
    """Run the callables at once; their results (or exceptions) in order."""
    out: list = [None] * len(fns)
    barrier = threading.Barrier(len(fns))

    def wrap(i, fn):
        barrier.wait()
        try:
            out[i] = fn()
        except Exception as exc:  # noqa: BLE001 - reported to the test
            out[i] = exc
    threads = [threading.Thread(target=wrap, args=(i, f)) for i, f in enumerate(fns)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    return out


def test_concurrent_commands_each_get_their_own_ack(pair):
    fake, link = pair
    v = fake.vehicles[1]
    cmds = [M.MAV_CMD_NAV_LAND, M.MAV_CMD_NAV_RETURN_TO_LAUNCH, M.MAV_CMD_DO_SET_HOME,
            M.MAV_CMD_DO_CHANGE_SPEED, M.MAV_CMD_DO_SET_MISSION_CURRENT,
            M.MAV_CMD_REQUEST_MESSAGE]
    # distinct results, so a caller that got someone else's ACK would see the wrong one
    v.results = {c: (M.MAV_RESULT_ACCEPTED if i % 2 == 0 else M.MAV_RESULT_TEMPORARILY_REJECTED)
                 for i, c in enumerate(cmds)}
    v.hold_acks = len(cmds)             # every ACK comes only after every command was sent
    got = run_threads(*[lambda c=c: link.command(c, retries=0, timeout_s=5.0, check=False)
                        for c in cmds])
    assert got == [v.results[c] for c in cmds]
    assert sorted(v.commands_seen) == sorted(cmds)            # each sent once: none lost


def test_param_reads_during_mission_upload_and_download_of_another_type(pair):
    fake, link = pair
    v = fake.vehicles[1]
    link.upload(items(3), M.MAV_MISSION_TYPE_FENCE)
    v.item_delay_s = 0.05                                      # a slow mission upload
    mission = items(12)
    reads = [lambda n=n: link.param_get(n) for n in ("P_A", "P_B", "P_C", "P_A")]
    got = run_threads(lambda: link.upload(mission),
                      lambda: link.download(M.MAV_MISSION_TYPE_FENCE), *reads)
    assert got[0] is None, got[0]
    assert [(b.seq, b.alt_m) for b in got[1]] == [(i.seq, i.alt_m) for i in items(3)]
    assert got[2:] == [(1.5, REAL32), (7, INT32), (0.25, REAL32), (1.5, REAL32)]
    assert [m.z for m in v.stored[0]] == [i.alt_m for i in mission]


def test_concurrent_param_reads_and_list(pair):
    fake, link = pair
    got = run_threads(link.param_list, *[lambda n=n: link.param_get(n) for n in sorted(
        fake.vehicles[1].params)])
    assert got[0] == {"P_A": 1.5, "P_B": 7, "P_C": 0.25}
    assert got[1:] == [(1.5, REAL32), (7, INT32), (0.25, REAL32)]


def test_two_vehicles_on_one_link_are_seen_at_once(tmp_path):
    fake, link = start(tmp_path, target_sysid=None, sysids=(1, 2), foreign_gcs=True)
    try:
        link.connect(5.0)
        link.wait_until(lambda s: len(link.vehicles()) == 2, wall_s=5.0, what="two vehicles")
        states = link.vehicles()
        assert set(states) == {1, 2}                     # the foreign GCS is no vehicle
        assert link.target_sysid == 1                    # the first autopilot heard
        link.wait_until(lambda s: all(x.lat_deg == x.lat_deg for x in link.vehicles().values()),
                        wall_s=5.0, what="positions")
        states = link.vehicles()
        assert states[1].lat_deg == pytest.approx(48.0) and states[1].sysid == 1
        assert states[2].lat_deg == pytest.approx(49.0) and states[2].sysid == 2
        assert states[1].rel_alt_m == pytest.approx(1.0)
        assert states[2].rel_alt_m == pytest.approx(2.0)
        two = link.vehicle(2)
        assert two.state.sysid == 2 and two.state.lat_deg == pytest.approx(49.0)
        got = run_threads(lambda: link.command(M.MAV_CMD_NAV_LAND, retries=0, timeout_s=3.0),
                          lambda: two.command(M.MAV_CMD_NAV_RETURN_TO_LAUNCH, retries=0,
                                              timeout_s=3.0))
        assert got == [M.MAV_RESULT_ACCEPTED, M.MAV_RESULT_ACCEPTED]
        assert fake.vehicles[1].commands_seen == [M.MAV_CMD_NAV_LAND]
        assert fake.vehicles[2].commands_seen == [M.MAV_CMD_NAV_RETURN_TO_LAUNCH]
        assert two.param_get("P_B") == (7, INT32)
    finally:
        link.close()
        fake.running = False
        fake.join(2)


def test_explicit_sysid_ignores_the_other_vehicle(tmp_path):
    fake, link = start(tmp_path, target_sysid=2, sysids=(1, 2))
    try:
        link.connect(5.0)
        link.wait_until(lambda s: s.lat_deg == s.lat_deg, wall_s=5.0, what="a position")
        assert link.state.sysid == 2 and link.state.lat_deg == pytest.approx(49.0)
    finally:
        link.close()
        fake.running = False
        fake.join(2)


def test_snapshots_are_immutable_and_numbered(pair):
    _, link = pair
    s1 = link.state
    seq1, lat1 = s1.seq, s1.lat_deg
    link.wait_until(lambda s: s.seq > seq1 + 3, wall_s=5.0, what="newer snapshots")
    s2 = link.state
    assert s2.seq > s1.seq and s2 is not s1
    assert (s1.seq, s1.lat_deg) == (seq1, lat1)              # the old snapshot did not change
    assert dataclasses.is_dataclass(s1) and type(s1).__dataclass_params__.frozen
    with pytest.raises(dataclasses.FrozenInstanceError):
        s1.armed = True
    assert isinstance(s2.reached, frozenset) and isinstance(s2.texts, tuple)


def test_subscriber_gets_the_latest_snapshot_at_its_rate(tmp_path):
    fake, link = start(tmp_path, stream_hz=200.0)
    try:
        link.connect(5.0)
        got: list = []
        threads: set = set()

        def on_state(s):
            got.append((time.monotonic(), s.seq))
            threads.add(threading.current_thread().name)

        seq0 = link.state.seq
        with link.subscribe(on_state, rate_hz=10.0):
            time.sleep(2.0)
        seq_end = link.state.seq
        span_s = got[-1][0] - got[0][0] if len(got) > 1 else 0.0
        assert 5 <= len(got) <= 22, got                      # ~10/s for 2 s, never 200/s
        assert len(got) - 1 <= 10.0 * span_s + 1.5
        seqs = [q for _, q in got]
        assert seqs == sorted(set(seqs))                      # newer each time, no repeats
        assert seq_end - seq0 > 150                           # the reader kept up with 200/s
        assert "gcs-rx" not in threads                        # not on the reader thread
    finally:
        link.close()
        fake.running = False
        fake.join(2)


def test_cancelled_upload_sends_operation_cancelled_and_keeps_the_old_mission(pair):
    from gcs.client import Cancelled, CancelToken

    fake, link = pair
    v = fake.vehicles[1]
    old = items(3)
    link.upload(old)
    v.item_delay_s = 0.05
    token = CancelToken()
    seen: list[int] = []

    def progress(seq, n):
        seen.append(seq)
        if seq >= 4:
            token.cancel()

    with pytest.raises(Cancelled, match="upload cancelled"):
        link.upload(items(20), progress=progress, cancel=token)
    deadline = time.monotonic() + 3.0
    while not v.cancels and time.monotonic() < deadline:
        time.sleep(0.02)
    assert v.cancels == [(M.MAV_MISSION_OPERATION_CANCELLED, M.MAV_MISSION_TYPE_MISSION)]
    assert 4 <= max(seen) < 19
    time.sleep(0.3)
    assert v.items_received_after_cancel <= 1                  # at most the one in flight
    back = link.download()
    assert [(b.seq, b.alt_m) for b in back] == [(i.seq, i.alt_m) for i in old]


def test_cancel_all_stops_waits_and_downloads(pair):
    from gcs.client import Cancelled

    fake, link = pair
    t = threading.Timer(0.3, link.cancel_all)
    t.start()
    t0 = time.monotonic()
    with pytest.raises(Cancelled):
        link.wait_until(lambda s: False, wall_s=20.0, what="never")
    assert time.monotonic() - t0 < 3.0
    # a token for the caller's own loop (an offboard stream) follows cancel_all too
    token = link.cancel_token()
    threading.Timer(0.2, link.cancel_all).start()
    t0 = time.monotonic()
    assert token.wait(20.0) and token.cancelled
    assert time.monotonic() - t0 < 3.0
    assert not link.cancel_token().cancelled
    # a later operation runs normally, and progress is reported
    link.upload(items(4))
    steps: list = []
    assert len(link.download(progress=lambda k, n: steps.append((k, n)))) == 4
    assert steps == [(1, 4), (2, 4), (3, 4), (4, 4)]
    fake.vehicles[1].item_delay_s = 0.0
    seen: list = []
    assert link.param_list(progress=lambda k, n: seen.append((k, n)))["P_B"] == 7
    assert seen[-1] == (3, 3)


def test_asyncio_face_awaits_commands_states_and_cancels(pair):
    from gcs.client import AsyncVehicleLink

    fake, link = pair
    v = fake.vehicles[1]

    async def main():
        alink = AsyncVehicleLink(link)
        result = await alink.command(M.MAV_CMD_NAV_LAND)
        seqs = []
        async for snap in alink.states(rate_hz=20.0):
            seqs.append(snap.seq)
            if len(seqs) == 3:
                break
        value = await alink.param_get("P_B")
        v.item_delay_s = 0.1
        task = asyncio.create_task(alink.upload(items(30)))
        while 0 not in v.transfers:                    # the upload is under way
            await asyncio.sleep(0.02)
        await asyncio.sleep(0.2)
        task.cancel()
        with pytest.raises(asyncio.CancelledError):
            await task
        return result, seqs, value

    result, seqs, value = asyncio.run(asyncio.wait_for(main(), 20.0))
    assert result == M.MAV_RESULT_ACCEPTED
    assert seqs == sorted(set(seqs)) and len(seqs) == 3
    assert value == (7, INT32)
    deadline = time.monotonic() + 3.0
    while not v.cancels and time.monotonic() < deadline:
        time.sleep(0.02)
    assert v.cancels == [(M.MAV_MISSION_OPERATION_CANCELLED, M.MAV_MISSION_TYPE_MISSION)]


def test_a_mission_flight_stops_on_cancel_all(pair):
    from gcs.client import Cancelled
    from gcs.fly.flight import fly_mission

    fake, link = pair
    v = fake.vehicles[1]
    v.auto_disarm_s = 8.0                  # without a cancel the flight would end only then

    def cancel_when_flying():
        link.wait_until(lambda s: s.armed, wall_s=10.0, what="arming")
        time.sleep(0.3)
        link.cancel_all()
    canceller = threading.Thread(target=cancel_when_flying, daemon=True)
    canceller.start()
    t0 = time.monotonic()
    try:
        result = fly_mission(link, items(3), planned_s=600.0, ready_timeout_s=10.0)
        assert not result.completed and "cancelled" in result.reason, result
    except Cancelled:
        pass                               # cancelled before the flight loop: also stopped
    assert v.armed                         # it was still flying when cancelled
    assert time.monotonic() - t0 < 6.0
    canceller.join(5)


def test_a_mission_flown_between_two_snapshots_still_counts(pair, monkeypatch):
    """A vehicle that armed, flew and disarmed before the ground station saw it armed (the
    items it reached say it flew): the flight is complete, not a timeout waiting to arm."""
    from gcs.fly import flight

    monkeypatch.setattr(flight, "ARM_START_WALL_S", 3.0)
    fake, link = pair
    fake.vehicles[1].flies_unseen = True
    result = flight.fly_mission(link, items(3), planned_s=10.0, ready_timeout_s=10.0)
    assert result.completed, result


def test_a_mission_that_never_starts_says_what_the_vehicle_does(pair, monkeypatch):
    from gcs.client import LinkError
    from gcs.fly import flight

    monkeypatch.setattr(flight, "ARM_START_WALL_S", 1.0)
    fake, link = pair
    fake.vehicles[1].never_arms = True
    with pytest.raises(LinkError, match=r"arm and start the mission \(vehicle disarmed, "
                                        r"mode [A-Z]+, mission"):
        flight.fly_mission(link, items(3), planned_s=10.0, ready_timeout_s=10.0)


def test_a_slow_listener_delays_no_reply(pair):
    _, link = pair
    heard: list[str] = []

    def slow(msg):
        heard.append(threading.current_thread().name)
        time.sleep(0.5)                     # far slower than the telemetry comes in

    link.add_listener(slow)
    time.sleep(1.0)                         # let a backlog build up
    t0 = time.monotonic()
    assert link.command(M.MAV_CMD_NAV_LAND, retries=0, timeout_s=1.5) == M.MAV_RESULT_ACCEPTED
    assert time.monotonic() - t0 < 1.5
    assert heard and "gcs-rx" not in heard


def test_an_offboard_flight_stops_its_stream_on_cancel_all(tmp_path):
    """The offboard stream watches the link's cancel token: cancel_all() ends the flight as a
    cancelled one and the setpoints stop, with no Ctrl-C handler involved."""
    from flightplan.trajectory import Hold, Trajectory
    from gcs.fly.flight import fly_offboard

    fake, link = start(tmp_path, stream_hz=50.0)
    v = fake.vehicles[1]
    setpoints: list[float] = []
    handle = v.handle

    def counting(msg):
        if msg.get_type() == "SET_POSITION_TARGET_LOCAL_NED":
            setpoints.append(time.monotonic())
        handle(msg)
    v.handle = counting

    def cancel_when_armed():
        link.wait_until(lambda s: s.armed, wall_s=10.0, what="arming")
        link.cancel_all("test cancel")
    canceller = threading.Thread(target=cancel_when_armed, daemon=True)
    try:
        link.connect(5.0)
        canceller.start()
        result = fly_offboard(link, Trajectory([Hold((0.0, 0.0, -5.0), 60.0)]),
                              ready_timeout_s=10.0, on_cancel="none")
        assert result.cancelled and not result.completed, result
        assert "test cancel" in result.reason, result.reason
        assert setpoints, "no setpoint was streamed"
        n = len(setpoints)
        time.sleep(0.3)                    # 15 setpoints' worth at 50 Hz
        assert len(setpoints) == n, "the stream went on after the cancel"
    finally:
        canceller.join(5)
        link.close()
        fake.running = False
        fake.join(2)
