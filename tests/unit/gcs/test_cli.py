"""What a new user hit in the ground station (issue 8), with `gcs` run in this process
(``gcs.cli.main``): bad values are exit 2 with one line, a busy local port (UDP or TCP) or a
serial device that does not open is refused (exit 3) in one line, `gcs report` of an empty file
exits 2, a log that never disarms says so. The same behaviours through a real `gcs` process, and
those that need a vehicle, are in ``tests/loopback/gcs/test_cli_errors.py``."""

import json
import os
import socket
from pathlib import Path
from types import SimpleNamespace

import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import free_udp_port

M = mavutil.mavlink


def run_main(capsys, *args):
    """``gcs`` run in this process (no interpreter start-up): exit code and output. An
    exception that escapes ``main`` fails the test, as a traceback would; argparse's own
    errors end in SystemExit with their exit code."""
    from gcs.cli import main

    try:
        code = main(list(args))
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    return SimpleNamespace(returncode=code, stdout=cap.out, stderr=cap.err)


def one_line_error(out, code, needle):
    assert out.returncode == code, (out.returncode, out.stdout, out.stderr)
    assert "Traceback" not in out.stderr
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, out.stderr
    assert needle in lines[0], lines[0]


# the same check of ["command", "takeoff", "abc"] runs a real `gcs` process (loopback tree)
@pytest.mark.parametrize("args, needle", [
    (["command", "takeoff", "-5"], "-5"),
    (["command", "takeoff", "0"], "> 0 m"),
    (["command", "takeoff", "nan"], "finite"),
    (["command", "mode", "HOVERING"], "unknown mode 'HOVERING'"),
    (["param", "set", "MPC_XY_CRUISE", "fast"], "'fast'"),
    (["command", "arm", "now"], "takes no argument"),
])
def test_bad_command_values_are_exit_2_with_one_line(args, needle, capsys):
    # a port nobody sends to: the values must be refused before any vehicle is looked for
    out = run_main(capsys, *args, "--connect", f"udpin:127.0.0.1:{free_udp_port()}",
                   "--timeout", "1")
    one_line_error(out, 2, needle)


def test_report_of_an_empty_file_is_exit_2(tmp_path, capsys):
    empty = tmp_path / "empty.tlog"
    empty.write_bytes(b"")
    out = run_main(capsys, "report", str(empty), "-o", str(tmp_path / "rep"))
    one_line_error(out, 2, "empty.tlog: empty file")
    assert not list((tmp_path / "rep").glob("*.png"))


def _frame(mav, t_us: int, msg) -> bytes:
    return t_us.to_bytes(8, "big") + msg.pack(mav)


def _armed_log(path: Path, disarm: bool) -> None:
    """A synthetic log: 1 Hz heartbeats and 10 Hz positions over 20 s, armed from t = 2 s,
    disarmed at t = 12 s if ``disarm``."""
    mav = M.MAVLink(None, srcSystem=1, srcComponent=1)
    out = b""
    t0_us = 1_700_000_000_000_000
    for k in range(200):
        t = k * 0.1
        t_us = t0_us + int(t * 1e6)
        out += _frame(mav, t_us, M.MAVLink_local_position_ned_message(
            int(t * 1000), 0.0, 0.0, -5.0, 0.0, 0.0, 0.0))
        if k % 10 == 0:
            armed = t >= 2.0 and (not disarm or t < 12.0)
            base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (M.MAV_MODE_FLAG_SAFETY_ARMED
                                                          if armed else 0)
            out += _frame(mav, t_us, M.MAVLink_heartbeat_message(
                M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, base, (4 << 16) | (3 << 24),
                M.MAV_STATE_ACTIVE, 3))
    path.write_bytes(out)


def test_a_log_that_never_disarms_says_so(tmp_path, capsys):
    log = tmp_path / "armed.tlog"
    _armed_log(log, disarm=False)
    out = run_main(capsys, "report", str(log), "-o", str(tmp_path / "rep"))
    assert out.returncode == 0, out.stderr
    assert "ended before the vehicle disarmed" in out.stdout, out.stdout
    md = (tmp_path / "rep" / "summary.md").read_text()
    assert "ended before the vehicle disarmed" in md
    assert "| log truncated | no |" not in md
    # the duration runs from the arming (t = 2 s) to the log's end (t = 19.9 s)
    row = next(ln for ln in md.splitlines() if ln.startswith("| duration"))
    assert abs(float(row.split("|")[2]) - 17.9) < 0.15, row


def test_a_log_that_disarms_is_not_called_cut_short(tmp_path, capsys):
    log = tmp_path / "landed.tlog"
    _armed_log(log, disarm=True)
    out = run_main(capsys, "report", str(log), "-o", str(tmp_path / "rep"))
    assert out.returncode == 0, out.stderr
    md = (tmp_path / "rep" / "summary.md").read_text()
    assert "| log truncated | no |" in md and "ended before" not in md
    row = next(ln for ln in md.splitlines() if ln.startswith("| duration"))
    assert abs(float(row.split("|")[2]) - 10.0) < 0.15, row


def test_a_busy_udp_port_is_refused_naming_it(tmp_path, capsys):
    port = free_udp_port()
    # another ground station holds the port (pymavlink's udpin, which sets SO_REUSEADDR)
    holder = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=254)
    try:
        out = run_main(capsys, "param", "list", "--connect", f"udpin:127.0.0.1:{port}",
                       "--timeout", "2")
        one_line_error(out, 3, f"UDP port {port}")
        assert "already in use" in out.stderr
    finally:
        holder.close()


def test_a_busy_tcp_port_is_refused_naming_it(capsys):
    """tcpin binds a local port too: a second `gcs` there is refused like on UDP."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as holder:
        holder.bind(("127.0.0.1", 0))
        holder.listen(1)
        port = holder.getsockname()[1]
        out = run_main(capsys, "param", "list", "--connect", f"tcpin:127.0.0.1:{port}",
                       "--timeout", "2")
    one_line_error(out, 3, f"TCP port {port}")
    assert "already in use" in out.stderr


def test_a_serial_device_that_does_not_exist_is_one_clear_line(tmp_path, capsys):
    device = str(tmp_path / "ttyUSB9")
    out = run_main(capsys, "param", "list", "--connect", f"{device},57600", "--timeout", "2")
    one_line_error(out, 3, f"cannot open serial port {device}: no such device")


@pytest.mark.skipif(not os.path.exists("/dev/null"), reason="needs /dev/null")
def test_a_device_that_is_not_a_serial_port_is_one_clear_line(capsys):
    out = run_main(capsys, "param", "list", "--connect", "/dev/null", "--timeout", "2")
    one_line_error(out, 3, "cannot open serial port /dev/null: not a serial device")


@pytest.mark.parametrize("url, expected", [
    ("udpin:0.0.0.0:14550", ("UDP", "0.0.0.0", 14550)),
    ("udp:127.0.0.1:14551", ("UDP", "127.0.0.1", 14551)),
    ("tcpin:0.0.0.0:5760", ("TCP", "0.0.0.0", 5760)),
    ("udpout:127.0.0.1:14550", None),
    ("tcp:127.0.0.1:5760", None),
    ("/dev/ttyACM0,57600", None),
])
def test_which_urls_bind_a_local_port(url, expected):
    from gcs.link.urls import listen_port, serial_device

    assert listen_port(url) == expected
    assert (serial_device(url) is not None) == url.startswith("/dev/")


def test_json_summary_of_a_report_keeps_its_fields(tmp_path):
    """Added fields only: the report's summary still has every documented key."""
    from gcs.analysis.flightlog import FlightLog
    from gcs.analysis.metrics import summarize

    log = tmp_path / "armed.tlog"
    _armed_log(log, disarm=False)
    s = summarize(FlightLog.read(log))
    for key in ("completed", "mode", "duration_s", "tracking_error_m", "path_deviation_m",
                "heading_error_deg", "estimation_error_m", "segments", "tlog", "truth",
                "truncated", "samples"):
        assert key in s
    assert s["ended_armed"] is True and s["truncated"] is False
    json.dumps(s)


def test_port_probe_does_not_hold_the_port():
    from gcs.link.urls import check_port_free

    port = free_udp_port()
    check_port_free(f"udpin:127.0.0.1:{port}")
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", port))                   # free again after the probe


def test_tcp_port_probe_does_not_hold_the_port():
    from gcs.link.urls import check_port_free

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    check_port_free(f"tcpin:127.0.0.1:{port}")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as pymavlink's tcpin
        s.bind(("127.0.0.1", port))                   # free again after the probe
        s.listen(1)
