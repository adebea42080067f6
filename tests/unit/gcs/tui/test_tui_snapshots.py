"""Snapshot tests of the fly, plan and params views at 80x24, from a fixed telemetry replay
(snapshots recorded from a real flight, ``tests/data/tui/circle_replay.json``; no live link,
no clock), so they are deterministic. Update with --snapshot-update."""

from __future__ import annotations

from gcs.formats import load
from gcs.tui.app import GcsApp
from tests.unit.gcs.tui.helpers import CIRCLE, recorded_session

SIZE = (80, 24)
PARAMS = {"MPC_XY_CRUISE": 5.0, "MPC_Z_V_AUTO_UP": 2.0, "MPC_Z_V_AUTO_DN": 1.5,
          "MIS_TAKEOFF_ALT": 10.0, "TRJ_RAMP": 5, "TRJ_T_ALTER": 18.0, "NAV_ACC_RAD": 2.0,
          "COM_DISARM_LAND": 2.0, "BAT1_N_CELLS": 4, "MAV_SYS_ID": 1}


def fly_app() -> GcsApp:
    app = GcsApp(recorded_session(), tick=False)
    app.doc.mission = load(CIRCLE)
    return app


async def two_ticks(pilot) -> None:
    pilot.app.tick()
    pilot.app.tick()                   # the slow half: map and plots
    pilot.app.clear_notifications()
    await pilot.pause()


def test_fly_view(snap_compare):
    assert snap_compare(fly_app(), terminal_size=SIZE, run_before=two_ticks)


def test_fly_view_zoomed_and_panned(snap_compare):
    assert snap_compare(fly_app(), terminal_size=SIZE, press=["plus", "plus", "left", "up"],
                        run_before=two_ticks)


def test_plan_view(snap_compare, monkeypatch):
    monkeypatch.chdir(CIRCLE.parent.parent)    # the file is shown relative to the cwd
    app = GcsApp(recorded_session(), mission_file=str(CIRCLE), tick=False)
    assert snap_compare(app, terminal_size=SIZE, press=["down", "down"], run_before=two_ticks)


def test_params_view(snap_compare):
    app = GcsApp(recorded_session(), tick=False)
    app.params = dict(PARAMS)
    app.params_version = 1
    app.params_info = f"{len(PARAMS)} params from vehicle 1"

    async def to_params(pilot) -> None:
        await pilot.press("f3")
        await two_ticks(pilot)
    assert snap_compare(app, terminal_size=SIZE, run_before=to_params)
