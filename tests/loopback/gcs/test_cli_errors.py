"""What a new user hit in the ground station (issue 8), through a real `gcs` process: a bad
value is exit 2 with one line and no traceback, `gcs report` of random bytes exits 2, a busy
UDP port with a vehicle on it or an armed vehicle is refused (exit 3) in one line, `gcs upload`
names every param it sets. The in-process checks of the other values and errors are in
``tests/unit/gcs/test_cli.py``."""

import json
import random
import subprocess
import sys
import time
from pathlib import Path

import pytest
from pymavlink import mavutil  # noqa: E402

from tests.unit.gcs.test_cli import one_line_error
from vehicle_sim.harness import Gcs, free_udp_port, vehicle_process

ROOT = Path(__file__).resolve().parents[3]
GCS = [sys.executable, "-m", "gcs.cli"]
M = mavutil.mavlink


def run_gcs(*args, timeout=120):
    return subprocess.run([*GCS, *args], capture_output=True, text=True, timeout=timeout,
                          cwd=ROOT)


@pytest.mark.parametrize("args, needle", [
    (["command", "takeoff", "abc"], "'abc'"),
])
def test_bad_command_values_are_exit_2_with_one_line(args, needle):
    # a port nobody sends to: the values must be refused before any vehicle is looked for
    out = run_gcs(*args, "--connect", f"udpin:127.0.0.1:{free_udp_port()}", "--timeout", "1")
    one_line_error(out, 2, needle)


def test_report_of_random_bytes_is_exit_2(tmp_path):
    junk = tmp_path / "junk.tlog"
    junk.write_bytes(random.Random(8).randbytes(20000))
    out = run_gcs("report", str(junk), "-o", str(tmp_path / "rep"))
    one_line_error(out, 2, "junk.tlog: not a telemetry log")


def test_a_busy_port_is_refused_even_with_a_vehicle_on_it(tmp_path):
    """Two `gcs` on one port would split the vehicle's datagrams: the second is refused."""
    with vehicle_process(speed=10.0, seed=5) as (_, ports):
        holder = mavutil.mavlink_connection(f"udpin:127.0.0.1:{ports[0]}", source_system=254)
        try:
            out = run_gcs("fly", "missions/line_100m.toml", "--connect",
                          f"udpin:127.0.0.1:{ports[0]}", "--tlog", str(tmp_path / "f.tlog"))
            one_line_error(out, 3, f"UDP port {ports[0]}")
        finally:
            holder.close()


@pytest.fixture(scope="module")
def vehicle2():
    """A vehicle sending to two ports: the gcs under test on the first, the test's own
    pymavlink ground station on the second."""
    with vehicle_process(speed=10.0, ports=2, seed=6) as (proc, ports):
        yield proc, ports


def test_upload_names_every_param_it_sets(vehicle2, tmp_path):
    _, ports = vehicle2
    url = f"udpin:127.0.0.1:{ports[0]}"
    out = run_gcs("upload", "missions/fixed_wing_schedule.toml", "--connect", url)
    assert out.returncode == 0, out.stdout + out.stderr
    from gcs.formats import load

    params = load(str(ROOT / "missions" / "fixed_wing_schedule.toml")).vehicle_params()
    assert params, "the mission sets no vehicle params: pick one that does"
    for name in params:
        assert f"param {name} = " in out.stdout, out.stdout


def _wait_armed_in_air(gcs: Gcs, min_alt_m: float, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    armed = alt = None
    while time.monotonic() < deadline:
        gcs.heartbeat()
        hb = gcs.wait("HEARTBEAT", 1.0, cond=lambda m: m.get_srcSystem() == 1)
        pos = gcs.wait("GLOBAL_POSITION_INT", 1.0)
        if hb is not None:
            armed = bool(hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
        if pos is not None:
            alt = pos.relative_alt / 1000.0
        if armed and alt is not None and alt > min_alt_m:
            return
    raise AssertionError(f"the vehicle did not take off (armed {armed}, alt {alt})")


def test_fly_refuses_an_armed_vehicle_without_takeover(vehicle2, tmp_path):
    _, ports = vehicle2
    gcs = Gcs(ports[1])
    try:
        gcs.heartbeat()
        assert gcs.wait("HOME_POSITION", 20.0) is not None or gcs.wait("HEARTBEAT", 5.0)
        deadline = time.monotonic() + 60.0
        ack = None
        while time.monotonic() < deadline:         # wait for pre-arm, then arm and take off
            gcs.heartbeat()
            ack = gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
            if ack is not None and ack.result == M.MAV_RESULT_ACCEPTED:
                break
            time.sleep(0.5)
        assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED, ack
        ack = gcs.command(M.MAV_CMD_NAV_TAKEOFF, float("nan"), 0, 0, float("nan"),
                          float("nan"), float("nan"), float("nan"))
        assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED, ack
        _wait_armed_in_air(gcs, 1.5)   # PX4 default MIS_TAKEOFF_ALT 2.5 m
        summary = tmp_path / "s.json"
        out = run_gcs("fly", "missions/line_100m.toml", "--connect",
                      f"udpin:127.0.0.1:{ports[0]}", "--tlog", str(tmp_path / "f.tlog"),
                      "--summary-json", str(summary))
        assert out.returncode == 3, out.stdout + out.stderr
        assert "already armed" in out.stderr and "--takeover" in out.stderr, out.stderr
        assert "in the air" in out.stderr
        assert "uploaded" not in out.stdout and not summary.exists()
        # nothing was uploaded: the vehicle still flies what it was told
        gcs.heartbeat()
        hb = gcs.wait("HEARTBEAT", 5.0, cond=lambda m: m.get_srcSystem() == 1)
        assert hb is not None and hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
        # told --takeover, it flies the plan from where the vehicle is, and lands
        out = run_gcs("fly", "missions/line_100m.toml", "--takeover", "--connect",
                      f"udpin:127.0.0.1:{ports[0]}", "--tlog", str(tmp_path / "t.tlog"),
                      "--summary-json", str(summary))
        assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
        s = json.loads(summary.read_text())
        assert s["completed"] is True and s["takeover"] is True
    finally:
        gcs.command(M.MAV_CMD_NAV_LAND, 0, 0, 0, float("nan"), float("nan"), float("nan"),
                    float("nan"))
        gcs.close()
