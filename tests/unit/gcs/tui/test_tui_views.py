"""Pilot tests of the TUI without a vehicle: editing and undo, refused form values, a file
that does not parse, the plan's files in every format, the replayed fly view."""

from __future__ import annotations

import math

import pytest

from gcs.tui.app import GcsApp
from gcs.tui.library import load
from gcs.tui.screens.dialogs import PathScreen
from gcs.tui.screens.segment_form import SegmentForm
from gcs.tui.screens.settings_form import SettingsForm
from tests.unit.gcs.tui.helpers import CIRCLE, recorded_session, wait_for


async def circle_form(pilot, app) -> None:
    """Open the form of segment 2, the geocentric circle."""
    await pilot.press("down", "down", "e")
    assert await wait_for(pilot, lambda: isinstance(app.screen, SegmentForm))


@pytest.mark.asyncio
async def test_add_a_segment_of_another_type():
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        await pilot.press("down", "a")                  # after the line
        assert await wait_for(pilot, lambda: isinstance(app.screen, SegmentForm))
        app.screen.query_one("#type").value = "loiter"
        assert await wait_for(pilot, lambda: app.screen.query("#f-time_s"))
        app.screen.query_one("#f-time_s").value = "12"
        await pilot.pause()
        await pilot.press("ctrl+s")
        assert await wait_for(pilot, lambda: not isinstance(app.screen, SegmentForm))
        segs = app.doc.mission.segments
        assert [s.TYPE for s in segs] == ["takeoff", "line", "loiter", "geocentric_circle",
                                          "land"]
        assert segs[2].time_s == 12.0


@pytest.mark.asyncio
async def test_edit_a_segment_and_undo_it():
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        original = app.doc.mission
        await circle_form(pilot, app)
        radius = app.screen.query_one("#f-radius_m")
        radius.value = "30"
        await pilot.pause()
        await pilot.press("ctrl+s")
        assert await wait_for(pilot, lambda: not isinstance(app.screen, SegmentForm))
        assert app.doc.mission.segments[2].radius_m == 30.0
        assert app.doc.dirty
        await pilot.press("ctrl+z")
        assert app.doc.mission is original
        assert app.doc.mission.segments[2].radius_m == 25.0
        await pilot.press("ctrl+y")
        assert app.doc.mission.segments[2].radius_m == 30.0


@pytest.mark.asyncio
async def test_an_invalid_form_value_is_refused_with_a_message():
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        await circle_form(pilot, app)
        form = app.screen
        form.query_one("#f-radius_m").value = "-5"
        await pilot.pause()
        assert "radius_m: must be > 0" in form.error_text
        assert form.query_one("#ok").disabled
        await pilot.press("ctrl+s")                     # refused: the form stays open
        await pilot.pause()
        assert app.screen is form
        form.query_one("#f-radius_m").value = "abc"
        await pilot.pause()
        assert "radius_m: not a number" in form.error_text
        await pilot.press("escape")
        await pilot.pause()
        assert app.doc.mission.segments[2].radius_m == 25.0 and not app.doc.dirty


@pytest.mark.asyncio
async def test_the_form_shows_the_feasibility_verdict_as_you_type():
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        await circle_form(pilot, app)
        form = app.screen
        assert "feasible" in str(form.query_one("#verdict").render())
        form.query_one("#f-radius_m").value = "1"
        form.query_one("#f-v_cr_mps").value = "12"
        await pilot.pause()
        assert "INFEASIBLE" in str(form.query_one("#verdict").render())


@pytest.mark.asyncio
async def test_a_file_that_does_not_parse_shows_the_parsers_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[home]\nlat = 53\nlon = 8\nalt = 10\n[[segment]]\n'
                   'type = "line"\nspeed = 4\n')
    app = GcsApp(tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.press("ctrl+l")
        assert await wait_for(pilot, lambda: isinstance(app.screen, PathScreen))
        app.screen.query_one("#path").value = str(bad)
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, PathScreen)       # stays open, showing the error
        err = str(app.screen.query_one("#error").render())
        assert "bad.toml" in err and "unknown field 'speed'" in err


@pytest.mark.asyncio
async def test_save_and_open_every_format(tmp_path):
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        for ext in (".toml", ".plan", ".waypoints"):
            out = tmp_path / f"circle{ext}"
            await pilot.press("ctrl+s")
            assert await wait_for(pilot, lambda: isinstance(app.screen, PathScreen))
            app.screen.query_one("#path").value = str(out)
            await pilot.press("enter")
            assert await wait_for(pilot, lambda: not isinstance(app.screen, PathScreen))
            assert out.exists()
            await pilot.press("ctrl+l")
            assert await wait_for(pilot, lambda: isinstance(app.screen, PathScreen))
            app.screen.query_one("#path").value = str(out)
            await pilot.press("enter")
            assert await wait_for(pilot, lambda: not isinstance(app.screen, PathScreen))
            assert app.doc.path == out
            assert [it.command for it in load(out).to_items()] == \
                [it.command for it in load(CIRCLE).to_items()]


@pytest.mark.asyncio
async def test_reorder_with_pgup_pgdn_refuses_an_invalid_order():
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        await pilot.press("down", "pagedown")           # the line after the circle
        assert [s.TYPE for s in app.doc.mission.segments] == \
            ["takeoff", "geocentric_circle", "line", "land"]
        await pilot.press("pagedown")                   # after the land: refused
        assert [s.TYPE for s in app.doc.mission.segments][-1] == "land"
        assert any("refused" in m for m in app.messages)
        await pilot.press("ctrl+z")
        assert [s.TYPE for s in app.doc.mission.segments] == \
            ["takeoff", "line", "geocentric_circle", "land"]


@pytest.mark.asyncio
async def test_the_fly_view_shows_a_replayed_flight():
    ses = recorded_session()
    app = GcsApp(ses, tick=False)
    app.doc.mission = load(CIRCLE)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        app.tick()
        app.tick()
        await pilot.pause()
        text = str(app.screen.query_one("#status").render())
        assert "MISSION" in text and "ARMED" in text and "3D, " in text
        nums = str(app.screen.query_one("#numbers").render())
        assert "Err now" in nums
        assert 0.0 < ses.error_now_m < 1.5                 # a real flight's tracking error
        assert 0.0 < ses.history().mean_error.mean < 1.0
        assert any("Takeoff detected" in m for m in app.messages)
        track = app.screen.query_one("#map").map_layers.track
        assert len(track) > 100 and math.dist(track[-1], (50.0, 0.0)) == \
            pytest.approx(25.0, abs=1.5)                   # on the circle round (50, 0)


@pytest.mark.asyncio
async def test_mission_settings_edit_validates_and_undoes():
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        await pilot.press("s")
        assert await wait_for(pilot, lambda: isinstance(app.screen, SettingsForm))
        form = app.screen
        form.query_one("#f-v_cr_mps").value = "50"            # beyond MPC_XY_CRUISE's range
        await pilot.pause()
        assert "v_cr_mps: must be in" in form.error_text and form.query_one("#ok").disabled
        form.query_one("#f-v_cr_mps").value = "4"
        await pilot.pause()
        await pilot.press("ctrl+s")
        assert await wait_for(pilot, lambda: not isinstance(app.screen, SettingsForm))
        assert app.doc.mission.settings.v_cr_mps == 4.0
        await pilot.press("ctrl+z")
        assert app.doc.mission.settings.v_cr_mps == 5.0


@pytest.mark.asyncio
async def test_the_command_palette_runs_any_action_by_name():
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"Write mission")
        await pilot.pause(0.5)
        await pilot.press("enter")
        assert await wait_for(pilot, lambda: any("no vehicle link" in m for m in app.messages))
