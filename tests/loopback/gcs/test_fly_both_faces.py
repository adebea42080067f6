"""One plan flown through both faces against one vehicle-sim (issue 17): `gcs fly` (the CLI
process) and the TUI's `f` key (the app driven by Textual's pilot) go through the one workflow
of ``gcs.fly``, so what reached the vehicle must be the same: the params set, the mission items
uploaded, the flight commands it accepted and the modes it flew. Each face records its .tlog;
what the vehicle answered is read there (its PARAM_VALUE echoes, MISSION_ACK, COMMAND_ACKs and
HEARTBEAT modes). Also `gcs` without `--sysid` talks to a vehicle that is not system 1, and
with an absent `--sysid N` names the one heard."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil  # noqa: E402 (flightplan, imported above, sets MAVLINK20)

from flightplan.geodesy import geodetic_to_ned
from gcs.tui.app import GcsApp
from gcs.tui.screens.dialogs import ConfirmScreen
from gcs.tui.session import LiveSession
from tests.loopback.gcs.test_lossy_cli import HOP as LOSSY_HOP
from tests.unit.gcs.tui.helpers import wait_for
from vehicle_sim.harness import vehicle_process

M = mavutil.mavlink
ROOT = Path(__file__).resolve().parents[3]
GCS = [sys.executable, "-m", "gcs.cli"]
SPEED = 10.0
SYSID = 7                    # not 1: both faces find it without --sysid
GCS_SYSID = 255
#: items as NED metres from home agree to this (the 1e-7 deg of MISSION_ITEM_INT: ~1 cm)
ITEM_NED_TOL_M = 0.03
FLIGHT_COMMANDS = {M.MAV_CMD_DO_SET_MODE, M.MAV_CMD_COMPONENT_ARM_DISARM,
                   M.MAV_CMD_DO_SET_MISSION_CURRENT}
HOP = LOSSY_HOP.format(seed=0, cruise=3.0, north=12.0)    # takeoff 5 m, 12 m north, land


@pytest.fixture(scope="module")
def vehicle():
    with vehicle_process("--sysid", str(SYSID), speed=SPEED, seed=4) as (proc, ports):
        yield proc, f"udpin:127.0.0.1:{ports[0]}"


def run_gcs(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([*GCS, *args], capture_output=True, text=True, timeout=timeout,
                          cwd=ROOT)


def reached(tlog: Path) -> dict:
    """What reached the vehicle in one face's flight, read in its .tlog: params set (as the
    vehicle echoed them), mission items (as sent, the upload ACCEPTED), flight commands the
    vehicle ACCEPTED, the vehicle's modes from its first MISSION on and its armed flag from
    its first arming on (each collapsed: a heartbeat between two changes may not come)."""
    conn = mavutil.mavlink_connection(str(tlog), dialect="common")
    sent_params, echoed, items, acks, modes = {}, {}, {}, [], []
    home = None
    arming: list[bool] = []
    accepted_upload = False
    while (m := conn.recv_match()) is not None:
        t, src = m.get_type(), m.get_srcSystem()
        if src == GCS_SYSID and t == "PARAM_SET":
            sent_params[m.param_id] = m.param_value
        elif src == SYSID and t == "PARAM_VALUE":
            echoed[m.param_id] = m.param_value
        elif src == SYSID and t == "HOME_POSITION" and not items:
            home = (m.latitude * 1e-7, m.longitude * 1e-7, m.altitude * 1e-3)
        elif src == GCS_SYSID and t == "MISSION_ITEM_INT" and m.mission_type == 0:
            # the plan is placed at the vehicle's home (re-set at each arming, as PX4): its
            # items compared as NED metres from the home the vehicle reported before them
            n, e, _ = geodetic_to_ned(m.x * 1e-7, m.y * 1e-7, 0.0, home[0], home[1], 0.0)
            items[m.seq] = ((m.frame, m.command, m.autocontinue,
                             tuple(None if math.isnan(p) else p
                                   for p in (m.param1, m.param2, m.param3, m.param4))),
                            (float(n), float(e), m.z))
        elif src == SYSID and t == "MISSION_ACK" and m.mission_type == 0:
            accepted_upload = accepted_upload or m.type == M.MAV_MISSION_ACCEPTED
        elif src == SYSID and t == "COMMAND_ACK" and m.command in FLIGHT_COMMANDS and \
                m.result == M.MAV_RESULT_ACCEPTED:
            if not acks or acks[-1] != m.command:
                acks.append(m.command)
        elif src == SYSID and t == "HEARTBEAT" and m.autopilot != M.MAV_AUTOPILOT_INVALID:
            name = mavutil.interpret_px4_mode(m.base_mode, m.custom_mode)
            armed = bool(m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
            if (modes or name == "MISSION") and (not modes or modes[-1] != name):
                modes.append(name)
            if (arming or armed) and (not arming or arming[-1] != armed):
                arming.append(armed)
    assert accepted_upload, f"{tlog}: no accepted mission upload"
    got = {name: echoed.get(name) for name in sent_params}     # the vehicle's last word
    assert got == sent_params, (sent_params, got)
    return {"params": got, "items": [items[k] for k in sorted(items)], "commands": acks,
            "modes": modes, "arming": arming}


@pytest.mark.asyncio
async def test_the_same_plan_through_both_faces_reaches_the_vehicle_the_same(vehicle,
                                                                            tmp_path):
    _, url = vehicle
    plan = tmp_path / "hop.toml"
    plan.write_text(HOP)
    out = run_gcs("fly", str(plan), "--connect", url, "--tlog", str(tmp_path / "cli.tlog"))
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "COMPLETED" in out.stdout
    assert " not set (" not in out.stdout, out.stdout        # every param of the plan set
    app = GcsApp(LiveSession(url, None, str(tmp_path / "tui.tlog")), str(plan))
    async with app.run_test(size=(100, 30)) as pilot:
        ses = app.session
        assert await wait_for(pilot, lambda: ses.link_status()[0] == "ok", 20)
        assert ses.sysid == SYSID
        await pilot.press("f1", "f")
        assert await wait_for(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5)
        await pilot.press("y")
        assert await wait_for(pilot, lambda: any("fly plan: " in m and "armed" in m
                                                 for m in app.messages), 60), app.messages
        assert await wait_for(pilot, lambda: not ses.state.armed and
                              ses.state.landed_state == M.MAV_LANDED_STATE_ON_GROUND, 60), \
            ses.state
        await pilot.pause(0.5)                  # the landed heartbeat into the log
        assert not any(" not set (" in m for m in app.messages), app.messages
    cli, tui = reached(tmp_path / "cli.tlog"), reached(tmp_path / "tui.tlog")
    assert cli["params"] and cli["params"] == tui["params"]
    assert len(cli["items"]) >= 3 and len(cli["items"]) == len(tui["items"])
    assert [a for a, _ in cli["items"]] == [a for a, _ in tui["items"]]
    np.testing.assert_allclose([p for _, p in cli["items"]], [p for _, p in tui["items"]],
                               atol=ITEM_NED_TOL_M)
    assert cli["commands"] == tui["commands"] == [M.MAV_CMD_DO_SET_MISSION_CURRENT,
                                                  M.MAV_CMD_DO_SET_MODE,
                                                  M.MAV_CMD_COMPONENT_ARM_DISARM]
    assert cli["modes"] == tui["modes"], (cli["modes"], tui["modes"])
    assert cli["modes"][0] == "MISSION"
    assert cli["arming"] == tui["arming"] == [True, False]      # armed, landed and disarmed


def test_without_sysid_gcs_talks_to_the_first_autopilot_and_names_it_when_absent(vehicle):
    _, url = vehicle
    out = run_gcs("param", "get", "MPC_XY_CRUISE", "--connect", url, "--timeout", "5")
    assert out.returncode == 0, out.stderr                 # found vehicle 7 without --sysid
    assert out.stdout.startswith("MPC_XY_CRUISE = ")
    out = run_gcs("param", "get", "MPC_XY_CRUISE", "--connect", url, "--sysid", "3",
                  "--timeout", "2")
    assert out.returncode == 3
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "no vehicle with sysid 3" in lines[0], out.stderr
    assert f"heard: sysid {SYSID} (--sysid {SYSID}" in lines[0]
