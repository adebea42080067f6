"""The vehicle's MAVLink input under bad input, in process (no sockets, no physics): each
datagram decoded on its own, seeded fuzz frames (``vehicle_sim.fuzz``) through the endpoint's
``_datagram``, NaN setpoints that never count as an offboard stream, and a mission upload that
still works afterwards."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from vehicle_sim.fuzz import Fuzzer  # noqa: E402
from vehicle_sim.process import ProcessConfig, VehicleProcess  # noqa: E402

M = mavlink
GCS_ADDR = ("127.0.0.1", 14550)
NAN = math.nan


class RecordingLink:
    """A vehicle link without a socket: what the vehicle sends is kept in ``sent``."""

    def __init__(self, real) -> None:
        self.__dict__.update({k: v for k, v in vars(real).items() if k != "sock"})
        self.sent: list[bytes] = []

    def send(self, data: bytes) -> None:
        self.sent.append(data)

    def close(self) -> None:
        pass

    def replies(self, msg_type: str) -> list:
        parser = M.MAVLink(None)
        out = []
        for data in self.sent:
            out += [m for m in parser.parse_buffer(data) or [] if m.get_type() == msg_type]
        return out


@pytest.fixture
def vehicle():
    """A vehicle process object (not started) whose one link records instead of sending."""
    vp = VehicleProcess(ProcessConfig(udp_out=[("127.0.0.1", 9)], quiet=True))
    ep = vp.endpoint
    link = RecordingLink(ep.links[0])
    ep.links[0].close()
    ep.links = [link]
    ep.logged = []
    ep.log = ep.logged.append
    yield vp, ep, link
    ep.close()


def _gcs() -> M.MAVLink:
    return M.MAVLink(None, srcSystem=255, srcComponent=190)


def _hb(mav: M.MAVLink) -> bytes:
    return mav.heartbeat_encode(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0,
                                M.MAV_STATE_ACTIVE).pack(mav)


def _malformed(kind: str) -> bytes:
    gcs = _gcs()
    f = bytearray(gcs.command_long_encode(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0,
                                          0, 0, 0).pack(gcs))
    if kind == "long by one":
        f[1] += 1
    elif kind == "truncated":
        f = f[:20]
    elif kind == "length 255":
        f[1] = 255
    elif kind == "bad crc":
        f[-2] ^= 0x10
    return bytes(f)


@pytest.mark.parametrize("kind", ["long by one", "truncated", "length 255", "bad crc"])
def test_frames_after_a_malformed_one_are_read_in_the_same_datagram_and_the_next(vehicle,
                                                                                 kind):
    _, ep, link = vehicle
    gcs = _gcs()
    request = gcs.command_long_encode(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0,
                                      M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0)
    ep._datagram(link, _malformed(kind) + _hb(gcs) + request.pack(gcs), GCS_ADDR)
    assert ep.gcs_heartbeat_wall_s is not None, "the heartbeat after the bad frame was lost"
    assert len(link.replies("AUTOPILOT_VERSION")) == 1
    ep.gcs_heartbeat_wall_s = None
    ep._datagram(link, _malformed(kind), GCS_ADDR)
    ep._datagram(link, _hb(gcs), GCS_ADDR)
    assert ep.gcs_heartbeat_wall_s is not None
    assert not ep.commander.armed          # the broken ARM never ran


def _finite_state(vp: VehicleProcess) -> list[str]:
    """Names of the vehicle-state values that are not finite (empty: all finite)."""
    c = vp.commander
    bad = []
    tel = vp.telemetry()
    for name in ("pos_ned_m", "vel_ned_mps", "euler_rad", "home_ned_m", "time_s",
                 "origin_alt_m", "home_alt_m"):
        v = getattr(tel, name, None)
        if v is not None and not np.all(np.isfinite(np.asarray(v, dtype=float))):
            bad.append(name)
    if not np.all(np.isfinite(np.asarray(c.home, dtype=float))):
        bad.append("commander.home")
    sp = c.offboard
    for name in ("pos", "vel", "acc", "yaw", "yaw_rate", "attitude", "attitude_rates"):
        v = getattr(sp, name, None)
        if v is not None and not np.all(np.isfinite(np.asarray(v, dtype=float))):
            bad.append(f"offboard.{name}")
    sd, _ = c.sample(np.array([0.0, 0.01]))
    for name in ("pos_ned", "vel_ned", "acc_ned", "yaw_rad", "yaw_rate_radps"):
        if not np.all(np.isfinite(getattr(sd, name))):
            bad.append(f"S_d.{name}")
    for it in c.mission_items:
        if not all(math.isfinite(getattr(it, k)) for k in ("x", "y", "z")):
            bad.append(f"mission item {it.seq}")
    for name in ("MPC_XY_CRUISE", "COM_DL_LOSS_T", "MIS_DIST_1WP", "RTL_RETURN_ALT"):
        if not math.isfinite(float(vp.params.get(name))):
            bad.append(name)
    return bad


def _upload(ep, link, items: list[tuple[float, float, float]]) -> int:
    """A mission upload from the ground station through ``_datagram``; the MISSION_ACK type."""
    gcs = _gcs()
    ep._datagram(link, gcs.mission_count_encode(1, 1, len(items), 0).pack(gcs), GCS_ADDR)
    for _ in range(4 * len(items) + 4):
        acks = [m for m in link.replies("MISSION_ACK") if m.target_system == 255]
        if acks:
            return acks[-1].type
        reqs = link.replies("MISSION_REQUEST_INT")
        assert reqs, "the vehicle asked for no item"
        seq = reqs[-1].seq
        lat, lon, alt = items[seq]
        cmd = M.MAV_CMD_NAV_TAKEOFF if seq == 0 else M.MAV_CMD_NAV_WAYPOINT
        item = gcs.mission_item_int_encode(1, 1, seq, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, cmd,
                                           0, 1, 0, 0, 0, NAN, round(lat * 1e7),
                                           round(lon * 1e7), alt, 0)
        link.sent.clear()
        ep._datagram(link, item.pack(gcs), GCS_ADDR)
    raise AssertionError("upload did not end")


def test_seeded_fuzz_frames_leave_the_vehicle_sane_and_a_mission_upload_works(vehicle):
    vp, ep, link = vehicle
    assert _finite_state(vp) == []
    frames = 0
    for d in Fuzzer(seed=7).datagrams(3000):
        ep._datagram(link, d.data, GCS_ADDR)
        frames += d.frames
    assert frames >= 3000 and ep.rx_bad > 500 and ep.rx_count > 1000
    assert [t for t in ep.logged if t.startswith("ignored malformed")] == []
    assert _finite_state(vp) == []
    link.sent.clear()
    ep.transfers.clear()
    tel = vp.telemetry()
    lat, lon = tel.home_lat_deg, tel.home_lon_deg
    items = [(lat, lon, 10.0), (lat + 2e-4, lon, 10.0), (lat + 2e-4, lon + 3e-4, 12.0)]
    assert _upload(ep, link, items) == M.MAV_MISSION_ACCEPTED
    assert len(vp.missions[0]) == 3


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_fuzz_generator_is_seeded_and_covers_every_kind(seed):
    a = [d.data for d in Fuzzer(seed).datagrams(300)]
    b = [d.data for d in Fuzzer(seed).datagrams(300)]
    assert a == b
    kinds = {d.kind for d in Fuzzer(seed).datagrams(600)}
    assert kinds == {"random", "bad_magic", "bad_crc", "incompat", "length", "truncated",
                     "unknown_id", "mavlink1", "hostile", "mixed"}


def test_non_finite_used_setpoint_fields_are_refused_and_are_no_stream(vehicle):
    """Used fields must be finite, or the setpoint is refused and does not keep an offboard
    stream alive; fields the type_mask ignores may be NaN."""
    _, ep, link = vehicle
    c = ep.commander
    gcs = _gcs()
    before = (ep.offboard_count, c.offboard_last_t)
    pos_only = 0x0DF8          # position used; velocity, acceleration, yaw rate ignored
    for bad in (NAN, math.inf, -math.inf, 3.4028234663852886e38):
        for msg in (gcs.set_position_target_local_ned_encode(
                        0, 1, 1, M.MAV_FRAME_LOCAL_NED, pos_only, bad, 0, -5, 0, 0, 0, 0, 0, 0,
                        0, 0),
                    gcs.set_position_target_local_ned_encode(
                        0, 1, 1, M.MAV_FRAME_LOCAL_NED, 0x0DC7, 0, 0, 0, 1, bad, 0, 0, 0, 0, 0,
                        0),
                    gcs.set_position_target_global_int_encode(
                        0, 1, 1, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, pos_only, 473977420,
                        85455940, bad, 0, 0, 0, 0, 0, 0, 0, 0),
                    gcs.set_attitude_target_encode(0, 1, 1, 0x07, [1, 0, 0, bad], 0, 0, 0,
                                                   0.5)):
            ep._datagram(link, msg.pack(gcs), GCS_ADDR)
    assert (ep.offboard_count, c.offboard_last_t) == before
    ok = gcs.set_position_target_local_ned_encode(0, 1, 1, M.MAV_FRAME_LOCAL_NED, pos_only, 0, 0,
                                                  -5, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN)
    ep._datagram(link, ok.pack(gcs), GCS_ADDR)
    assert ep.offboard_count == before[0] + 1


def test_each_link_numbers_its_frames(vehicle):
    """Every frame the vehicle sends carries the next sequence number of its link (a ground
    station counts lost frames by the gaps, and tells duplicated datagrams by them)."""
    _, ep, link = vehicle
    gcs = _gcs()
    for _ in range(3):
        ep._datagram(link, gcs.command_long_encode(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0,
                                                   M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0,
                                                   0, 0, 0).pack(gcs), GCS_ADDR)
    ep.statustext("hello")
    parser = M.MAVLink(None)
    seqs = [m.get_seq() for d in link.sent for m in parser.parse_buffer(d) or []]
    assert len(seqs) == 7 and seqs == list(range(seqs[0], seqs[0] + 7))


@pytest.mark.parametrize("alt", [1e30, 3.4028234663852886e38, -1e7, math.inf, 60000.0])
def test_a_mission_with_an_absurd_altitude_is_refused_and_the_old_one_stays(vehicle, alt):
    vp, ep, link = vehicle
    tel = vp.telemetry()
    lat, lon = tel.home_lat_deg, tel.home_lon_deg
    assert _upload(ep, link, [(lat, lon, 10.0), (lat + 1e-4, lon, 12.0)]) == \
        M.MAV_MISSION_ACCEPTED
    link.sent.clear()
    assert _upload(ep, link, [(lat, lon, 10.0), (lat + 1e-4, lon, alt)]) == \
        M.MAV_MISSION_INVALID_PARAM7
    assert [it.alt_m for it in vp.missions[0]] == [10.0, 12.0]
