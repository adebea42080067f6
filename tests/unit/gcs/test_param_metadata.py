"""Component metadata over MAVLink FTP, without sockets: the shared codecs (flightplan.ftp,
flightplan.component_metadata), the vehicle's metadata files and FTP server, and the ground
station's check of a plan against the vehicle's own param ranges (gcs fly / gcs upload)."""

from __future__ import annotations

import math
import os
import struct
import zlib
from types import SimpleNamespace

import pytest
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from flightplan.component_metadata import (  # noqa: E402
    COMP_METADATA_TYPE_PARAMETER,
    ParamMeta,
    bounds_of,
    component_metadata_msg,
    decode_file,
    parse_general,
    parse_mftp_uri,
    parse_params,
)
from flightplan.extras import missing_extra  # noqa: E402
from flightplan.ftp import MAX_DATA_LEN, PAYLOAD_LEN, FtpPayload, crc32, nak_error  # noqa: E402

if missing_extra("sim"):        # `make test-gcs`: gcs installed without the simulator
    pytest.skip(missing_extra("sim"), allow_module_level=True)

from vehicle_sim.mavlink.ftp_server import BURST_MAX_BYTES, FtpServer  # noqa: E402
from vehicle_sim.mavlink.link import Peer  # noqa: E402
from vehicle_sim.mavlink.metadata_files import (  # noqa: E402
    GENERAL_PATH,
    PARAMS_PATH,
    metadata_files,
)
from vehicle_sim.params.table import PARAM_DEFS  # noqa: E402

M = mavlink
GCS_PEER = Peer(255, 190)
ACK, NAK = M.MAV_FTP_OPCODE_ACK, M.MAV_FTP_OPCODE_NAK


# ------------------------------------------------------------------ codecs

LINE_100M = os.path.join(os.path.dirname(__file__), "..", "..", "..", "missions", "line_100m.toml")

def test_ftp_payload_layout_and_reply():
    p = FtpPayload.request(0x1234, M.MAV_FTP_OPCODE_READFILE, session=2, offset=0x01020304,
                           size=100)
    raw = bytes(p.pack())
    assert len(raw) == PAYLOAD_LEN
    assert raw[:12] == bytes([0x34, 0x12, 2, M.MAV_FTP_OPCODE_READFILE, 100, 0, 0, 0,
                              4, 3, 2, 1])
    r = p.reply(ACK, b"abc")
    assert (r.seq, r.opcode, r.req_opcode, r.size, r.data) == (0x1235, ACK, p.opcode, 3, b"abc")
    back = FtpPayload.unpack(r.pack())
    assert back == r
    n = p.nak(M.MAV_FTP_ERR_FILENOTFOUND)
    assert (n.opcode, n.size, nak_error(n)) == (NAK, 1, "FILENOTFOUND")
    assert FtpPayload.request(0xFFFF, 0).reply(ACK).seq == 0          # wraps at 16 bits


def test_ftp_payload_rejects_oversized_data():
    with pytest.raises(ValueError):
        FtpPayload.request(1, M.MAV_FTP_OPCODE_WRITEFILE, data=bytes(MAX_DATA_LEN + 1)).pack()
    raw = bytearray(PAYLOAD_LEN)
    raw[4] = MAX_DATA_LEN + 1
    with pytest.raises(ValueError):
        FtpPayload.unpack(raw)


def test_crc32_is_px4_crc32part_from_zero():
    data = b"123456789"
    # zlib inverts before and after; PX4's crc32part (and QGC's check of fileCrc) does not
    assert crc32(data) == (~zlib.crc32(data, 0xFFFFFFFF)) & 0xFFFFFFFF
    assert crc32(data[4:], crc32(data[:4])) == crc32(data)
    assert crc32(b"") == 0


def test_component_metadata_message_round_trips_through_pymavlink():
    mav = M.MAVLink(None, srcSystem=1, srcComponent=1)
    buf = component_metadata_msg(1234, 0xDEADBEEF, "mftp:///etc/x.json").pack(mav)
    parser = M.MAVLink(None)
    (msg,) = parser.parse_buffer(buf)
    assert msg.get_type() == "COMPONENT_METADATA"
    assert (msg.time_boot_ms, msg.file_crc, msg.uri) == (1234, 0xDEADBEEF, "mftp:///etc/x.json")
    with pytest.raises(ValueError):
        component_metadata_msg(0, 0, "mftp://" + "x" * 100)


def test_mftp_uri():
    assert parse_mftp_uri("mftp:///etc/a.json") == (None, "/etc/a.json")
    assert parse_mftp_uri("mftp://[;comp=100]/info/v.json") == (100, "/info/v.json")
    with pytest.raises(ValueError):
        parse_mftp_uri("https://example.com/parameters.json")


def test_decode_file_refuses_garbage():
    with pytest.raises(ValueError, match="not a metadata JSON"):
        decode_file(b"\xfd7zXZ\0garbage", "/p.json.xz")
    with pytest.raises(ValueError):
        parse_params({"version": 1})


# ------------------------------------------------------------------ the vehicle's files
def test_vehicle_param_metadata_file_equals_the_param_table():
    meta = metadata_files()
    general = decode_file(meta.files[GENERAL_PATH], GENERAL_PATH)
    assert meta.general_uri == "mftp://" + GENERAL_PATH
    assert meta.general_crc == crc32(meta.files[GENERAL_PATH])
    uri, crc = parse_general(general)[COMP_METADATA_TYPE_PARAMETER]
    assert parse_mftp_uri(uri) == (None, PARAMS_PATH)
    assert crc == crc32(meta.files[PARAMS_PATH])
    assert meta.files[PARAMS_PATH].startswith(b"\xfd7zXZ\0")           # .json.xz, as PX4
    params = parse_params(decode_file(meta.files[PARAMS_PATH], PARAMS_PATH))
    assert list(params) == [d.name for d in PARAM_DEFS]
    for d in PARAM_DEFS:
        bounds = [b if math.isfinite(b) else None for b in (d.min, d.max)]  # none: not given
        assert params[d.name] == ParamMeta(d.name, d.type, d.default, *bounds, d.unit,
                                           d.description), d.name
        assert ("not in PX4" in params[d.name].description) == d.project, d.name


# ------------------------------------------------------------------ the vehicle's FTP server
class _Server(FtpServer):
    """The FTP mixin with a recording ``_send``, as the endpoint hosts it."""

    def __init__(self) -> None:
        self.mav = M.MAVLink(None, srcSystem=1, srcComponent=1)
        self.telemetry = lambda: SimpleNamespace(time_s=12.5)
        self.sent: list = []
        self._ftp_init()

    def _send(self, link, msg) -> None:
        self.sent.append(msg)

    def ask(self, req: FtpPayload, peer: Peer = GCS_PEER) -> list[FtpPayload]:
        self.sent.clear()
        msg = self.mav.file_transfer_protocol_encode(0, 1, 1, req.pack())
        self._on_file_transfer_protocol(None, msg, peer)
        for m in self.sent:
            assert (m.target_system, m.target_component) == (peer.sysid, peer.compid)
        return [FtpPayload.unpack(m.payload) for m in self.sent]


def _open(server: _Server, seq: int, path: str = PARAMS_PATH) -> FtpPayload:
    (r,) = server.ask(FtpPayload.request(seq, M.MAV_FTP_OPCODE_OPENFILERO, data=path.encode()))
    return r


def test_ftp_server_open_read_eof_terminate():
    s = _Server()
    data = s.ftp_files[PARAMS_PATH]
    r = _open(s, 10)
    assert (r.opcode, r.seq, r.req_opcode) == (ACK, 11, M.MAV_FTP_OPCODE_OPENFILERO)
    assert struct.unpack("<I", r.data)[0] == len(data)
    (r,) = s.ask(FtpPayload.request(11, M.MAV_FTP_OPCODE_READFILE, r.session, 5, size=50))
    assert (r.opcode, r.offset, r.data) == (ACK, 5, data[5:55])
    (r,) = s.ask(FtpPayload.request(12, M.MAV_FTP_OPCODE_READFILE, r.session, len(data),
                                    size=50))
    assert (r.opcode, nak_error(r)) == (NAK, "EOF")
    (r,) = s.ask(FtpPayload.request(13, M.MAV_FTP_OPCODE_TERMINATESESSION, r.session))
    assert r.opcode == ACK and not s.ftp_sessions
    (r,) = s.ask(FtpPayload.request(14, M.MAV_FTP_OPCODE_READFILE, r.session, 0, size=50))
    assert nak_error(r) == "INVALIDSESSION"


def test_ftp_server_burst_streams_the_file():
    s = _Server()
    data = s.ftp_files[GENERAL_PATH]
    session = _open(s, 1, GENERAL_PATH).session
    replies = s.ask(FtpPayload.request(2, M.MAV_FTP_OPCODE_BURSTREADFILE, session, 0,
                                       size=MAX_DATA_LEN))
    assert [r.seq for r in replies] == list(range(3, 3 + len(replies)))
    assert all(r.opcode == ACK and r.req_opcode == M.MAV_FTP_OPCODE_BURSTREADFILE
               for r in replies)
    assert [r.burst_complete for r in replies] == [0] * (len(replies) - 1) + [1]
    assert b"".join(r.data for r in replies) == data
    assert len(data) < BURST_MAX_BYTES


def test_ftp_server_naks_unknown_paths_writes_and_opcodes():
    s = _Server()
    r = _open(s, 1, "/etc/extras/nope.json")
    assert (r.opcode, nak_error(r)) == (NAK, "FILENOTFOUND")
    (r,) = s.ask(FtpPayload.request(2, M.MAV_FTP_OPCODE_CREATEFILE, data=b"/x"))
    assert nak_error(r) == "FILEPROTECTED"
    (r,) = s.ask(FtpPayload.request(3, 77))
    assert nak_error(r) == "UNKNOWNCOMMAND"
    raw = bytearray(FtpPayload.request(4, M.MAV_FTP_OPCODE_READFILE).pack())
    raw[4] = MAX_DATA_LEN + 1
    s.sent.clear()
    s._on_file_transfer_protocol(None, s.mav.file_transfer_protocol_encode(0, 1, 1, list(raw)),
                                 GCS_PEER)
    (r,) = [FtpPayload.unpack(m.payload) for m in s.sent]
    assert (r.seq, nak_error(r)) == (5, "INVALIDDATASIZE")


def test_ftp_server_answers_a_repeated_request_again_and_runs_out_of_sessions():
    s = _Server()
    first = _open(s, 7)
    again = _open(s, 7)                     # the ACK was lost: same sequence number
    assert again == first and len(s.ftp_sessions) == 1
    seq = 8
    while len(s.ftp_sessions) < 4:
        assert _open(s, seq).opcode == ACK
        seq += 1
    assert nak_error(_open(s, seq)) == "NOSESSIONSAVAILABLE"
    (r,) = s.ask(FtpPayload.request(seq + 1, M.MAV_FTP_OPCODE_RESETSESSION))
    assert r.opcode == ACK and not s.ftp_sessions
    (r,) = s.ask(FtpPayload.request(seq + 2, M.MAV_FTP_OPCODE_CALCFILECRC,
                                    data=PARAMS_PATH.encode()))
    assert struct.unpack("<I", r.data)[0] == crc32(s.ftp_files[PARAMS_PATH])


def test_component_metadata_message_names_the_general_file():
    s = _Server()
    msg = s._component_metadata()
    assert msg.uri == "mftp://" + GENERAL_PATH
    assert msg.file_crc == crc32(s.ftp_files[GENERAL_PATH])
    assert msg.time_boot_ms == 12500


# ------------------------------------------------------------------ gcs: the vehicle's ranges
NARROW = {"MPC_XY_CRUISE": ParamMeta("MPC_XY_CRUISE", "REAL32", 5.0, 0.5, 4.0, "m/s", "")}


def test_bounds_of_takes_params_with_both_bounds():
    meta = {**NARROW, "X": ParamMeta("X", "REAL32", 1.0, None, 3.0, "", "")}
    assert bounds_of(meta) == {"MPC_XY_CRUISE": (0.5, 4.0)}


def _plan():
    from gcs.formats import load

    return load(LINE_100M)


def test_mission_check_uses_the_vehicles_bounds():
    mission = _plan()                               # v_cr_mps 5: inside the table's (0, 20]
    mission.check()
    with pytest.raises(ValueError) as exc:
        mission.check(bounds=bounds_of(NARROW))
    text = str(exc.value)
    assert "v_cr_mps" in text and "MPC_XY_CRUISE" in text and "[0.5, 4]" in text


class _FakeLink:
    """What ``gcs fly`` / ``gcs upload`` use of the link before they talk to the vehicle."""

    def __init__(self, meta) -> None:
        self.meta = meta
        self.state = SimpleNamespace(armed=False)
        self.asked = 0

    def param_metadata(self):
        self.asked += 1
        return self.meta

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


def test_check_vehicle_ranges_is_silent_without_metadata(capsys):
    from gcs.fly.ranges import check_vehicle_ranges

    link = _FakeLink(None)
    assert check_vehicle_ranges(link, _plan()) == []
    assert link.asked == 1
    assert capsys.readouterr() == ("", "")


@pytest.mark.parametrize("cmd", ["upload", "fly"])
def test_fly_and_upload_refuse_a_setting_outside_the_vehicles_range(cmd, monkeypatch, capsys,
                                                                    tmp_path):
    import gcs.cli.fly
    import gcs.cli.mission
    from gcs.cli.parser import main

    link = _FakeLink(NARROW)
    monkeypatch.setattr(gcs.cli.fly, "open_link", lambda *a, **k: link)
    monkeypatch.setattr(gcs.cli.mission, "open_link", lambda *a, **k: link)
    plan = LINE_100M
    extra = ["--tlog", str(tmp_path / "f.tlog")] if cmd == "fly" else []
    assert main([cmd, plan, *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert "v_cr_mps" in err and "MPC_XY_CRUISE" in err and "[0.5, 4]" in err
    assert "vehicle's own range" in err


def test_ftp_server_replays_only_an_identical_request():
    s = _Server()
    assert _open(s, 7).opcode == ACK
    r = _open(s, 7, "/etc/extras/other.json")       # same seq and opcode, another request
    assert (r.opcode, nak_error(r)) == (NAK, "FILENOTFOUND")
