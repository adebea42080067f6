"""The ground station's MAVLink client against a scripted fake autopilot: retransmission of
commands, mission transfers with lost messages, the MISSION_REQUEST fallback, params, tlogs."""

import socket
import struct
import threading
import time

import pytest
from pymavlink import mavutil  # noqa: E402

from flightplan.mission import MissionItem  # noqa: E402
from gcs.client import CommandError, LinkError, MissionError, VehicleLink  # noqa: E402
from vehicle_sim.harness import free_udp_port

M = mavutil.mavlink


class FakeAutopilot(threading.Thread):
    """A PX4-looking peer that can drop or alter what it answers."""

    def __init__(self, gcs_port: int, drop_first_commands: int = 0, old_requests: bool = False,
                 drop_item_requests: int = 0, refuse_seq: int | None = None,
                 stale_refusals: bool = False) -> None:
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.gcs = ("127.0.0.1", gcs_port)
        self.mav = M.MAVLink(None, srcSystem=1, srcComponent=1)
        self.drop_first_commands = drop_first_commands
        self.old_requests = old_requests
        self.drop_item_requests = drop_item_requests
        self.refuse_seq = refuse_seq
        # a refusal repeated late for an earlier upload, ahead of every count and list answer
        self.stale_refusals = stale_refusals
        self.commands_seen: list[tuple[int, int]] = []      # (command, confirmation)
        self.items: dict[int, object] = {}
        self.count = 0
        self.stored: list = []
        self.params = {"MIS_TAKEOFF_ALT": (2.5, M.MAV_PARAM_TYPE_REAL32),
                       "TRJ_RAMP": (5, M.MAV_PARAM_TYPE_INT32)}
        self.running = True
        self.t0 = time.monotonic()

    def send(self, msg) -> None:
        self.sock.sendto(msg.pack(self.mav), self.gcs)

    def param_msg(self, name: str):
        value, ptype = self.params[name]
        wire = struct.unpack("<f", struct.pack("<i", value))[0] if ptype == 6 else value
        idx = sorted(self.params).index(name)
        return self.mav.param_value_encode(name.encode(), wire, ptype, len(self.params), idx)

    def run(self) -> None:
        last_hb = 0.0
        while self.running:
            now = time.monotonic()
            if now - last_hb > 0.2:
                last_hb = now
                self.send(self.mav.heartbeat_encode(2, 12, 1, 3 << 16, 3))
                self.send(self.mav.attitude_encode(int((now - self.t0) * 1000), 0, 0, 0, 0, 0, 0))
            try:
                data, _ = self.sock.recvfrom(4096)
            except TimeoutError:
                continue
            parser = M.MAVLink(None)
            for msg in parser.parse_buffer(data) or []:
                self.handle(msg)

    def stale_refusal(self) -> None:
        if self.stale_refusals:
            self.send(self.mav.mission_ack_encode(255, 190, M.MAV_MISSION_INVALID_PARAM5_X, 0))

    def request(self, seq: int) -> None:
        if self.drop_item_requests > 0:
            self.drop_item_requests -= 1
            return                                   # the GCS must resend after its timeout
        if self.old_requests:
            self.send(self.mav.mission_request_encode(255, 190, seq, 0))
        else:
            self.send(self.mav.mission_request_int_encode(255, 190, seq, 0))

    def handle(self, msg) -> None:
        t = msg.get_type()
        if t == "COMMAND_LONG":
            self.commands_seen.append((msg.command, msg.confirmation))
            if len(self.commands_seen) <= self.drop_first_commands:
                return
            result = M.MAV_RESULT_DENIED if msg.command == M.MAV_CMD_COMPONENT_ARM_DISARM \
                else M.MAV_RESULT_ACCEPTED
            self.send(self.mav.command_ack_encode(msg.command, result, 0, 0, 255, 190))
        elif t == "MISSION_COUNT":
            self.count, self.items = msg.count, {}
            self.stale_refusal()
            self.request(0)
        elif t in ("MISSION_ITEM_INT", "MISSION_ITEM"):
            if self.refuse_seq is not None and msg.seq == self.refuse_seq:
                self.send(self.mav.mission_ack_encode(255, 190, M.MAV_MISSION_INVALID_PARAM1, 0))
                return
            self.items[msg.seq] = msg
            if msg.seq + 1 < self.count:
                self.request(msg.seq + 1)
            else:
                self.stored = [self.items[i] for i in range(self.count)]
                self.send(self.mav.mission_ack_encode(255, 190, M.MAV_MISSION_ACCEPTED, 0))
        elif t == "MISSION_REQUEST_LIST":
            self.stale_refusal()
            self.send(self.mav.mission_count_encode(255, 190, len(self.stored), 0))
        elif t == "MISSION_REQUEST_INT":
            it = self.stored[msg.seq]
            self.send(self.mav.mission_item_int_encode(
                255, 190, it.seq, it.frame, it.command, 0, 1, it.param1, it.param2, it.param3,
                it.param4, it.x, it.y, it.z, 0))
        elif t == "PARAM_REQUEST_READ":
            name = msg.param_id
            if name in self.params:
                self.send(self.param_msg(name))
        elif t == "PARAM_SET":
            if msg.param_id in self.params:
                ptype = self.params[msg.param_id][1]
                v = struct.unpack("<i", struct.pack("<f", msg.param_value))[0] if ptype == 6 \
                    else msg.param_value
                self.params[msg.param_id] = (v, ptype)
                self.send(self.param_msg(msg.param_id))
        elif t == "PARAM_REQUEST_LIST":
            for name in sorted(self.params):
                self.send(self.param_msg(name))


@pytest.fixture
def pair(request, tmp_path):
    port = free_udp_port()
    fake = FakeAutopilot(port, **getattr(request, "param", {}))
    fake.start()
    link = VehicleLink(f"udpin:127.0.0.1:{port}", tlog=str(tmp_path / "c.tlog"))
    link.connect(5.0)
    yield fake, link, tmp_path / "c.tlog"
    link.close()
    fake.running = False
    fake.join(2)


ITEMS = [MissionItem(i, 16, 3, 0, 0.5, 0, float("nan"), 53.1467 + 1e-4 * i, 8.1811, 10.0)
         for i in range(5)]


@pytest.mark.parametrize("pair", [{"drop_first_commands": 2}], indirect=True)
def test_command_is_retransmitted_until_acked(pair):
    fake, link, _ = pair
    assert link.command(M.MAV_CMD_NAV_LAND, retries=3, timeout_s=0.2) == M.MAV_RESULT_ACCEPTED
    assert fake.commands_seen == [(21, 0), (21, 1), (21, 2)]     # confirmation counts up
    with pytest.raises(CommandError, match="COMPONENT_ARM_DISARM refused: DENIED"):
        link.arm()


@pytest.mark.parametrize("pair", [{"drop_first_commands": 100}], indirect=True)
def test_command_without_ack_fails_after_the_retries(pair):
    fake, link, _ = pair
    with pytest.raises(CommandError, match="no COMMAND_ACK after 3 tries"):
        link.command(M.MAV_CMD_NAV_LAND, retries=2, timeout_s=0.1)
    assert len(fake.commands_seen) == 3


@pytest.mark.parametrize("pair", [{"drop_item_requests": 2}], indirect=True)
def test_upload_survives_lost_requests_and_download_matches(pair):
    fake, link, _ = pair
    link.upload(ITEMS)
    assert [m.seq for m in fake.stored] == [0, 1, 2, 3, 4]
    back = link.download()
    assert [(b.seq, round(b.lat_deg, 7), b.alt_m) for b in back] == \
        [(i.seq, round(i.lat_deg, 7), i.alt_m) for i in ITEMS]


@pytest.mark.parametrize("pair", [{"old_requests": True}], indirect=True)
def test_upload_falls_back_to_mission_request(pair):
    fake, link, _ = pair
    link.upload(ITEMS)
    assert all(m.get_type() == "MISSION_ITEM" for m in fake.stored)
    assert fake.stored[3].x == pytest.approx(ITEMS[3].lat_deg, abs=1e-6)


@pytest.mark.parametrize("pair", [{"stale_refusals": True}], indirect=True)
def test_a_refusal_repeated_late_for_an_earlier_upload_fails_no_later_transfer(pair):
    fake, link, _ = pair
    link.upload(ITEMS)
    assert [m.seq for m in fake.stored] == [0, 1, 2, 3, 4]
    assert [b.seq for b in link.download()] == [0, 1, 2, 3, 4]


@pytest.mark.parametrize("pair", [{"refuse_seq": 2}], indirect=True)
def test_upload_error_names_the_mission_result(pair):
    _, link, _ = pair
    with pytest.raises(MissionError, match="MAV_MISSION_INVALID_PARAM1"):
        link.upload(ITEMS)


def test_params_and_int32_encoding(pair):
    fake, link, _ = pair
    assert link.param_get("TRJ_RAMP") == (5, M.MAV_PARAM_TYPE_INT32)
    assert link.param_set("TRJ_RAMP", 3) == 3
    assert fake.params["TRJ_RAMP"] == (3, M.MAV_PARAM_TYPE_INT32)
    assert link.param_set("MIS_TAKEOFF_ALT", 7.5) == pytest.approx(7.5)
    assert link.param_list() == {"MIS_TAKEOFF_ALT": 7.5, "TRJ_RAMP": 3}
    with pytest.raises(Exception, match="NO_SUCH"):
        link.param_get("NO_SUCH", retries=1, timeout_s=0.1)


def test_tlog_records_both_directions_readably(pair):
    fake, link, path = pair
    link.command(M.MAV_CMD_NAV_LAND)
    link.close()
    log = mavutil.mavlink_connection(str(path))
    srcs, types = set(), set()
    while True:
        m = log.recv_match()
        if m is None:
            break
        srcs.add(m.get_srcSystem())
        types.add(m.get_type())
    assert {1, 255} <= srcs
    assert {"HEARTBEAT", "COMMAND_LONG", "COMMAND_ACK"} <= types
    with open(path, "rb") as fh:
        stamp = struct.unpack(">Q", fh.read(8))[0]
    assert abs(stamp / 1e6 - time.time()) < 60


def test_no_vehicle_is_a_clear_error():
    link = VehicleLink(f"udpin:127.0.0.1:{free_udp_port()}")
    try:
        with pytest.raises(LinkError, match="no vehicle"):
            link.connect(0.5)
    finally:
        link.close()


def test_params_the_vehicle_lacks_are_skipped_and_named(pair):
    from gcs.fly.transfer import apply_params

    fake, link, _ = pair
    notes = apply_params(link, {"TRJ_RAMP": 2, "TRJ_T_ALTER": 6.0})
    assert fake.params["TRJ_RAMP"] == (2, M.MAV_PARAM_TYPE_INT32)
    # every param set is named (issue 8: "gcs upload names every param it sets"), and the
    # one the vehicle lacks is skipped and named
    assert notes[0] == "param TRJ_RAMP = 2 (was 5)"
    assert len(notes) == 2 and notes[1].startswith("TRJ_T_ALTER not set")


@pytest.mark.parametrize("how", ["cancel_all", "token"])
def test_offboard_stream_stops_on_the_links_cancel(pair, how):
    """A cancel stops the setpoint stream by itself, with no Ctrl-C handler calling stop()."""
    from flightplan.trajectory import Hold, Trajectory
    from gcs.fly.offboard import OffboardStreamer
    from gcs.link.cancel import CancelToken

    _, link, _ = pair
    link.wait_until(lambda s: link.clock_known, wall_s=5.0, what="the clock rate")
    token = CancelToken()
    streamer = OffboardStreamer(link, Trajectory([Hold((0.0, 0.0, -5.0), 60.0)]),
                                cancel=token if how == "token" else None)
    streamer.start()
    try:
        link.wait_until(lambda s: streamer.sent >= 5, wall_s=5.0, what="the stream")
        link.cancel_all("test") if how == "cancel_all" else token.cancel("test")
        deadline = time.monotonic() + 2.0
        while streamer.streaming and time.monotonic() < deadline:
            time.sleep(0.02)
        sent = streamer.sent
        time.sleep(0.3)                       # 15 setpoints' worth at 50 Hz
        assert streamer.sent == sent and not streamer.streaming
    finally:
        streamer.stop()
