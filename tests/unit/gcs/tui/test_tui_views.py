"""Pilot tests of the TUI without a vehicle: a file that does not parse, the plan's files in every
format, the replayed fly view, the command palette."""

from __future__ import annotations

import math

import pytest
from textual.command import CommandList, CommandPalette

from gcs.formats import load
from gcs.link.quality import LinkQualityMonitor
from gcs.tui.app import GcsApp
from gcs.tui.screens.dialogs import PathScreen
from tests.unit.gcs.tui.helpers import CIRCLE, recorded_session, wait_for


def palette_offers(app: GcsApp, text: str) -> bool:
    """The command palette is open and its first match is ``text``."""
    if not isinstance(app.screen, CommandPalette):
        return False
    hits = app.screen.query(CommandList)
    return bool(hits) and hits.first().option_count > 0 and \
        text in str(hits.first().get_option_at_index(0).prompt)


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
async def test_the_fly_view_shows_link_loss_retries_and_signing():
    """A replay with link figures: the status panel shows the recent loss rate and the
    retries, the top line the signing state; injected loss, retries and a signing change
    show on the next tick.  A replay without figures shows "—"."""
    clock = [500.0]
    quality = LinkQualityMonitor(clock=lambda: clock[0])
    ses = recorded_session()
    ses.quality = quality
    for seq in range(40):                                   # a clean link: 0.0 %
        quality.note_frame(ses.sysid, 1, seq)
    app = GcsApp(ses, tick=False)
    app.doc.mission = load(CIRCLE)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        app.tick()
        await pilot.pause()
        text = str(app.screen.query_one("#status").render())
        assert "Loss     0.0 % (10 s)" in text and "Retries  0" in text
        assert "signing off" in str(app.screen.query_one("#link").render())
        for seq in range(40, 100, 4):                       # 14 gaps of 3 frames
            quality.note_frame(ses.sysid, 1, seq)
        quality.note_retry("mission")
        quality.note_retry("param")
        quality.set_signing("on")
        app.tick()
        await pilot.pause()
        text = str(app.screen.query_one("#status").render())
        q = quality.snapshot(ses.sysid)
        assert (q.recent_received, q.recent_lost) == (55, 42)
        assert "Loss     43.3 % (10 s)" in text and "Retries  2" in text
        assert "signing on" in str(app.screen.query_one("#link").render())
        ses.quality = None                                  # a replay has no link
        app.tick()
        await pilot.pause()
        text = str(app.screen.query_one("#status").render())
        assert "Loss     —" in text and "Retries  —" in text
        assert "signing —" in str(app.screen.query_one("#link").render())


@pytest.mark.asyncio
async def test_the_command_palette_runs_any_action_by_name():
    app = GcsApp(mission_file=str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await pilot.pause()
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"Write mission")
        assert await wait_for(pilot, lambda: palette_offers(app, "Write mission"))
        await pilot.press("enter")
        assert await wait_for(pilot, lambda: any("no vehicle link" in m for m in app.messages))
