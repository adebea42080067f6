"""The vehicle's own param metadata over loopback: COMPONENT_METADATA and MAVLink FTP from
vehicle-sim read by the ground-station link (blocking and asyncio faces); a lossy FTP server
(the burst's gaps filled by ReadFile, lost replies resent); vehicles that NAK the request or
do not answer give None quickly."""

from __future__ import annotations

import asyncio
import math
import threading
import time

import pytest
from pymavlink import mavutil  # noqa: E402

from flightplan.component_metadata import (  # noqa: E402
    MSG_ID_COMPONENT_METADATA,
    ParamMeta,
    decode_file,
    parse_params,
)
from flightplan.ftp import FtpPayload  # noqa: E402
from gcs.link import AsyncVehicleLink, FtpError, VehicleLink  # noqa: E402
from vehicle_sim.harness import free_udp_port, vehicle_process  # noqa: E402
from vehicle_sim.mavlink.ftp_server import FtpServer  # noqa: E402
from vehicle_sim.mavlink.link import Peer  # noqa: E402
from vehicle_sim.mavlink.metadata_files import PARAMS_PATH  # noqa: E402
from vehicle_sim.params.table import PARAM_DEFS  # noqa: E402

M = mavutil.mavlink


def _table() -> dict[str, ParamMeta]:
    def bound(v: float) -> float | None:
        return v if math.isfinite(v) else None          # none given where PX4 gives none

    return {d.name: ParamMeta(d.name, d.type, d.default, bound(d.min), bound(d.max), d.unit,
                              d.description) for d in PARAM_DEFS}


@pytest.fixture(scope="module")
def vehicle_link():
    with vehicle_process(speed=1.0) as (_proc, ports):
        link = VehicleLink(f"udpin:127.0.0.1:{ports[0]}")
        try:
            link.connect(30)
            yield link
        finally:
            link.close()


def test_ftp_read_of_the_param_metadata_equals_the_param_table(vehicle_link):
    seen: list[tuple[int, int]] = []
    data = vehicle_link.ftp_read(PARAMS_PATH, progress=lambda got, n: seen.append((got, n)))
    assert parse_params(decode_file(data, PARAMS_PATH)) == _table()
    assert seen and seen[-1] == (len(data), len(data))


def test_ftp_read_of_an_unknown_path_is_a_clear_error(vehicle_link):
    t0 = time.monotonic()
    with pytest.raises(FtpError, match=r"/etc/extras/nope\.json.*FILENOTFOUND"):
        vehicle_link.ftp_read("/etc/extras/nope.json")
    assert time.monotonic() - t0 < 2.0
    # the failed open left no session behind: the next read works
    assert vehicle_link.ftp_read(PARAMS_PATH)


def test_param_metadata_is_the_vehicles_table_cached_and_async(vehicle_link):
    meta = vehicle_link.param_metadata()
    assert meta == _table()
    assert vehicle_link.param_metadata() is meta                 # cached per vehicle

    async def via_async():
        return await AsyncVehicleLink(vehicle_link).param_metadata()

    assert asyncio.run(via_async()) is meta


class _FakeVehicle(threading.Thread):
    """An autopilot on one UDP port: heartbeats; REQUEST_MESSAGE(COMPONENT_METADATA) answered
    by ``mode`` ("nak": UNSUPPORTED, "silent": nothing, "lossy": the vehicle's own FTP server
    dropping every third burst packet and the first reply to every ReadFile)."""

    def __init__(self, port: int, mode: str) -> None:
        super().__init__(daemon=True)
        self.mode = mode
        self.conn = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=1,
                                               source_component=1, dialect="common")
        self.running = True
        self.ftp = _LossyFtp(self.conn) if mode == "lossy" else None
        self.requests = 0

    def run(self) -> None:
        last_hb = 0.0
        while self.running:
            if time.monotonic() - last_hb > 0.2:
                self.conn.mav.heartbeat_send(M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, 0, 0,
                                             M.MAV_STATE_STANDBY)
                last_hb = time.monotonic()
            msg = self.conn.recv_match(blocking=True, timeout=0.05)
            if msg is None:
                continue
            t = msg.get_type()
            if t == "COMMAND_LONG" and msg.command == M.MAV_CMD_REQUEST_MESSAGE \
                    and int(msg.param1) == MSG_ID_COMPONENT_METADATA:
                self.requests += 1
                if self.mode == "silent":
                    continue
                if self.mode == "lossy":
                    self.conn.mav.send(self.ftp._component_metadata())
                result = M.MAV_RESULT_UNSUPPORTED if self.mode == "nak" \
                    else M.MAV_RESULT_ACCEPTED
                self.conn.mav.command_ack_send(msg.command, result, 0, 0,
                                               msg.get_srcSystem(), msg.get_srcComponent())
            elif t == "FILE_TRANSFER_PROTOCOL" and self.ftp is not None:
                self.ftp._on_file_transfer_protocol(
                    None, msg, Peer(msg.get_srcSystem(), msg.get_srcComponent()))

    def stop(self) -> None:
        self.running = False
        self.join(timeout=2)
        self.conn.close()


class _LossyFtp(FtpServer):
    def __init__(self, conn) -> None:
        self.conn = conn
        self.mav = conn.mav
        self.telemetry = lambda: type("T", (), {"time_s": 1.0})
        self.burst_count = 0
        self.read_seqs: set[int] = set()
        self.dropped = 0
        self._ftp_init()

    def _send(self, link, msg) -> None:
        p = FtpPayload.unpack(msg.payload)
        if p.req_opcode == M.MAV_FTP_OPCODE_BURSTREADFILE:
            self.burst_count += 1
            if self.burst_count % 3 == 2:
                self.dropped += 1
                return
        if p.req_opcode == M.MAV_FTP_OPCODE_READFILE and p.seq not in self.read_seqs:
            self.read_seqs.add(p.seq)
            self.dropped += 1
            return
        self.conn.mav.send(msg)


@pytest.fixture
def fake_vehicle(request):
    port = free_udp_port()
    link = VehicleLink(f"udpin:127.0.0.1:{port}")
    fake = _FakeVehicle(port, request.param)
    fake.start()
    try:
        link.connect(10)
        yield link, fake
    finally:
        fake.stop()
        link.close()


@pytest.mark.parametrize("fake_vehicle", ["lossy"], indirect=True)
def test_a_lossy_link_still_gives_the_whole_file(fake_vehicle):
    link, fake = fake_vehicle
    meta = link.param_metadata()
    assert meta == _table()
    assert fake.ftp.dropped >= 3 and fake.ftp.read_seqs         # gaps were filled, resent


@pytest.mark.parametrize("fake_vehicle", ["nak", "silent"], indirect=True)
def test_a_vehicle_without_metadata_gives_none_quickly(fake_vehicle):
    link, fake = fake_vehicle
    t0 = time.monotonic()
    assert link.param_metadata() is None
    assert time.monotonic() - t0 < 2.5
    assert fake.requests >= 1
    asked = fake.requests
    assert link.param_metadata() is None                         # cached: not asked again
    assert fake.requests == asked
