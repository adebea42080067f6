"""Pilot tests of the plan view's editing without a vehicle: segment and settings forms that
validate as you type (refused values, the feasibility verdict), undo and redo, reordering."""

from __future__ import annotations

import pytest

from gcs.tui.app import GcsApp
from gcs.tui.screens.segment_form import SegmentForm
from gcs.tui.screens.settings_form import SettingsForm
from tests.unit.gcs.tui.helpers import CIRCLE, wait_for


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
