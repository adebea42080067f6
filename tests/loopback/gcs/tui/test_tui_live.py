"""Pilot tests of the TUI against a vehicle-sim on loopback, driven by keys: connect, open a
mission file, upload, fly it (MISSION, arm), watch the mode and position change, land; set a
param; download the mission back; a refused command shows the vehicle's result; a vehicle
that goes silent is shown as lost and then found again."""

from __future__ import annotations

import math
import os
import signal
from dataclasses import astuple

import pytest

from gcs.formats import load
from gcs.tui.app import GcsApp
from gcs.tui.screens.dialogs import ConfirmScreen, PathScreen
from gcs.tui.screens.params import ParamEdit
from gcs.tui.session import LiveSession
from tests.unit.gcs.tui.helpers import CIRCLE, wait_for
from vehicle_sim.harness import vehicle_process

SPEED = 10.0


@pytest.fixture(scope="module")
def vehicle():
    with vehicle_process(speed=SPEED, seed=3) as (proc, ports):
        yield proc, f"udpin:127.0.0.1:{ports[0]}"


def app_for(url: str, tmp_path, file: str | None = None) -> GcsApp:
    return GcsApp(LiveSession(url, None, str(tmp_path / "tui.tlog")), file)


async def connected(pilot, app: GcsApp) -> None:
    assert await wait_for(pilot, lambda: app.session.link_status()[0] == "ok", 20)


async def connected_and_uploaded(pilot, app: GcsApp) -> None:
    """Connected, and the loaded plan written to the vehicle (ctrl+w)."""
    await connected(pilot, app)
    await pilot.press("ctrl+w")
    assert await wait_for(pilot, lambda: said(app, "uploaded 6"), 30), app.messages


def said(app: GcsApp, text: str) -> bool:
    return any(text in m for m in app.messages)


@pytest.mark.asyncio
async def test_open_upload_fly_watch_and_land(vehicle, tmp_path):
    _, url = vehicle
    app = app_for(url, tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        ses = app.session
        await connected(pilot, app)
        await pilot.press("ctrl+l")
        assert await wait_for(pilot, lambda: isinstance(app.screen, PathScreen))
        app.screen.query_one("#path").value = str(CIRCLE)
        await pilot.press("enter")
        assert await wait_for(pilot, lambda: app.doc.path == CIRCLE)
        await pilot.press("ctrl+w")                       # write: no confirmation
        assert await wait_for(pilot, lambda: said(app, "uploaded 6 mission items"), 30)
        assert await wait_for(pilot, lambda: ses.state.prearm_ok or ses.state.health_ok, 30)
        await pilot.press("f1", "f")
        assert await wait_for(pilot, lambda: isinstance(app.screen, ConfirmScreen))
        await pilot.press("y")
        assert await wait_for(pilot, lambda: ses.state.mode == "MISSION" and ses.state.armed,
                              30), app.messages
        start = ses.state.local_ned
        assert await wait_for(pilot, lambda: ses.state.rel_alt_m > 5.0, 30)
        assert await wait_for(pilot, lambda: math.dist(start, ses.state.local_ned) > 8.0, 30)
        assert ses.reference is not None and math.isfinite(ses.error_now_m)
        assert ses.error_now_m < 3.0
        assert "MISSION" in str(app.screen.query_one("#status").render())
        q = ses.link_quality()                              # counted from the live frames
        assert q.received > 100 and q.loss_pct < 5.0 and q.signing == "off", q
        status = str(app.screen.query_one("#status").render())
        assert "Loss     " in status and " % (10 s)" in status and "Retries  " in status
        assert "signing off" in str(app.screen.query_one("#link").render())
        await pilot.press("ctrl+q")                         # armed: asks first
        assert await wait_for(pilot, lambda: isinstance(app.screen, ConfirmScreen))
        await pilot.press("n")
        assert await wait_for(pilot, lambda: not isinstance(app.screen, ConfirmScreen))
        await pilot.press("l")
        assert await wait_for(pilot, lambda: isinstance(app.screen, ConfirmScreen))
        await pilot.press("y")
        assert await wait_for(pilot, lambda: said(app, "land: ACCEPTED"), 10), app.messages
        assert await wait_for(pilot, lambda: ses.state.mode == "LAND", 10)
        assert await wait_for(pilot, lambda: not ses.state.armed, 60), ses.state
    assert (tmp_path / "tui.tlog").stat().st_size > 10000          # the run's telemetry log


@pytest.mark.asyncio
async def test_offboard_streaming_of_the_plan_starts_and_stops(vehicle, tmp_path):
    _, url = vehicle
    app = app_for(url, tmp_path, str(CIRCLE))
    async with app.run_test(size=(80, 24)) as pilot:
        ses = app.session
        await connected(pilot, app)
        assert await wait_for(pilot, lambda: not ses.state.armed and ses.state.health_ok, 60)
        await pilot.press("f1", "o")
        assert await wait_for(pilot, lambda: isinstance(app.screen, ConfirmScreen))
        await pilot.press("y")
        assert await wait_for(pilot, lambda: said(app, "offboard: streaming"), 30), app.messages
        assert ses.state.mode == "OFFBOARD" and ses.state.armed
        assert await wait_for(pilot, lambda: ses.state.rel_alt_m > 3.0, 30)
        assert ses.reference is not None and ses.error_now_m < 3.0
        await pilot.press("o")                             # stop: the vehicle holds
        assert await wait_for(pilot, lambda: said(app, "offboard stream stopped"), 15)
        assert ses.state.mode == "HOLD" and app.offboard is None
        await pilot.press("l", "y")
        assert await wait_for(pilot, lambda: not ses.state.armed, 60), ses.state


@pytest.mark.asyncio
async def test_a_cancelled_upload_leaves_the_vehicles_mission(vehicle, tmp_path):
    _, url = vehicle
    app = app_for(url, tmp_path, str(CIRCLE))
    async with app.run_test(size=(80, 24)) as pilot:
        await connected_and_uploaded(pilot, app)
        await pilot.press("down", "x")                     # a different plan: no line
        n = len(app.doc.mission.to_items())
        assert n == 5
        progress = app.transfer_progress
        seen = []

        def cancel_midway(what: str, done: int, total: int) -> None:
            progress(what, done, total)
            seen.append(app.transfer)
            if done >= 1:
                app.action_cancel_transfer()               # as Esc does
        app.transfer_progress = cancel_midway
        await pilot.press("ctrl+w")
        assert await wait_for(pilot, lambda: said(app, "upload cancelled"), 30), app.messages
        assert seen and seen[0][0] == "mission" and seen[0][2] == n
        assert len(app.session.link.download(0)) == 6      # the previous mission stays


@pytest.mark.asyncio
async def test_download_the_mission_back_and_a_plan_file_goes_item_for_item(vehicle, tmp_path):
    _, url = vehicle
    app = app_for(url, tmp_path, str(CIRCLE))
    async with app.run_test(size=(80, 24)) as pilot:
        await connected_and_uploaded(pilot, app)
        app.messages.clear()
        await pilot.press("ctrl+r")
        assert await wait_for(pilot, lambda: said(app, "downloaded"), 30), app.messages
        m = app.doc.mission
        assert m.source is not None and not m.edited
        assert [it.command for it in m.to_items()] == [it.command
                                                       for it in load(CIRCLE).to_items()]
        # saved as .plan, opened and uploaded unedited: the vehicle gets the file's items
        plan = tmp_path / "back.plan"
        assert app.save_file(str(plan)) is None
        assert app.open_file(str(plan)) is None
        file_items = app.doc.mission.to_items()
        await pilot.press("ctrl+w")
        assert await wait_for(pilot, lambda: said(app, "uploaded 6"), 30), app.messages
        got = app.session.link.download(0)
        assert [repr(astuple(a)) for a in got] == [repr(astuple(b)) for b in file_items]
        await pilot.press("ctrl+z")                       # the open is not undoable; the
        assert app.doc.path == plan                       # download before it was


@pytest.mark.asyncio
async def test_set_a_param(vehicle, tmp_path):
    _, url = vehicle
    app = app_for(url, tmp_path)
    async with app.run_test(size=(100, 30)) as pilot:
        await connected(pilot, app)
        await pilot.press("f3")
        assert await wait_for(pilot, lambda: len(app.params) > 20, 30), app.params_info
        assert await wait_for(pilot, lambda: "vehicle's metadata" in app.params_info, 10), \
            app.params_info                              # ranges from the vehicle itself
        assert app.param_meta["MPC_XY_CRUISE"].max == pytest.approx(20.0)
        await pilot.press("slash", *"XY_CR", "enter")         # a unique part of the name
        await pilot.pause()
        await pilot.press("e")
        assert await wait_for(pilot, lambda: isinstance(app.screen, ParamEdit))
        app.screen.query_one("#value").value = "99"           # outside the range: refused
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, ParamEdit)
        assert "outside" in str(app.screen.query_one("#error").render())
        app.screen.query_one("#value").value = "6.5"
        await pilot.press("enter")
        assert await wait_for(pilot, lambda: said(app, "param MPC_XY_CRUISE = 6.5"), 10)
        value, _ = app.session.link.param_get("MPC_XY_CRUISE")
        assert value == pytest.approx(6.5)
        app.session.link.param_set("MPC_XY_CRUISE", 5.0)


@pytest.mark.asyncio
async def test_a_refused_command_shows_the_vehicles_result(vehicle, tmp_path):
    _, url = vehicle
    app = app_for(url, tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        ses = app.session
        await connected(pilot, app)
        assert await wait_for(pilot, lambda: not ses.state.armed, 60)
        await pilot.press("f1", "c")                         # mode OFFBOARD, no setpoints
        await pilot.pause()
        app.screen.dismiss("OFFBOARD")
        assert await wait_for(pilot, lambda: said(app, "mode OFFBOARD:"), 15), app.messages
        line = next(m for m in app.messages if "mode OFFBOARD:" in m)
        assert "refused" in line and ("DENIED" in line or "FAILED" in line
                                      or "TEMPORARILY_REJECTED" in line), line


@pytest.mark.asyncio
async def test_a_vehicle_that_goes_silent_is_lost_then_found(vehicle, tmp_path):
    proc, url = vehicle
    app = app_for(url, tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        ses = app.session
        await connected(pilot, app)
        os.kill(proc.pid, signal.SIGSTOP)
        try:
            assert await wait_for(pilot, lambda: ses.link_status()[0] == "lost", 10)
            await pilot.pause(0.3)
            assert "LINK LOST" in str(app.screen.query_one("#link").render())
            assert said(app, "link lost")
        finally:
            os.kill(proc.pid, signal.SIGCONT)
        assert await wait_for(pilot, lambda: ses.link_status()[0] == "found", 10)
        assert await wait_for(pilot, lambda: said(app, "link found again"), 5)
