"""Which vehicle the TUI shows and commands (issue 17): without ``--sysid`` the first autopilot
on the link (``gcs tui`` and every ``gcs`` command default to it); ``v`` switches to any vehicle
present, also away from one asked for that is not on the link, which the top line says."""

from __future__ import annotations

from dataclasses import replace

import pytest

from gcs.cli.parser import build_parser
from gcs.tui.app import GcsApp
from gcs.tui.session import ReplaySession
from tests.unit.gcs.tui.helpers import replay_session, wait_for


class AbsentAsked(ReplaySession):
    """A replay of vehicle 10 while vehicle ``asked`` is the one asked for (``--sysid``)."""

    def __init__(self, asked: int) -> None:
        last = replay_session(t_end_s=2.0).vehicles()[1]
        super().__init__([replace(last, sysid=10)], url="udpin:0.0.0.0:14550")
        self.asked_sysid = self._sysid = asked

    @property
    def link(self):
        return object()                  # a live link (never called here)

    def select(self, sysid: int) -> None:
        super().select(sysid)
        self.asked_sysid = self._sysid


@pytest.mark.parametrize("cmd", [["tui"], ["fly", "x.toml"], ["upload", "x.toml"],
                                 ["download", "-o", "x.plan"], ["param", "list"],
                                 ["command", "arm"], ["signing", "off"]])
def test_every_vehicle_command_defaults_to_the_first_autopilot_heard(cmd):
    assert build_parser().parse_args(cmd).sysid is None


@pytest.mark.asyncio
async def test_v_switches_from_an_absent_vehicle_to_the_one_on_the_link():
    ses = AbsentAsked(1)
    app = GcsApp(ses, tick=False)
    async with app.run_test(size=(142, 30)) as pilot:
        app.tick()
        assert ses.link_status() == ("waiting", "no vehicle 1 on udpin:0.0.0.0:14550")
        assert any("vehicle 1 is not on the link; heard: 10 (v switches)" in m
                   for m in app.messages), app.messages
        await pilot.press("f1", "v")
        assert await wait_for(pilot, lambda: ses.sysid == 10, 2), app.messages
        assert ses.link_status()[0] != "waiting"
        assert any("showing and commanding vehicle 10" in m for m in app.messages)
        await pilot.press("v")                         # the only vehicle: nothing to switch to
        await pilot.pause()
        assert ses.sysid == 10 and "one vehicle on the link" in app.messages[-1]
