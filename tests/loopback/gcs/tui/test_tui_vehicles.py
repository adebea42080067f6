"""Several vehicles on one link: both are listed and drawn, ``v`` switches the one shown and
commanded."""

from __future__ import annotations

import pytest

from gcs.tui.app import GcsApp
from gcs.tui.session import LiveSession
from tests.unit.gcs.tui.helpers import wait_for
from vehicle_sim.harness import vehicle_process
from vehicle_sim.params.store import ParamStore


@pytest.mark.asyncio
async def test_two_vehicles_on_one_link_and_the_selector(tmp_path):
    # the second vehicle is system 2 by its stored MAV_SYS_ID (as a PX4 instance is), so a
    # param read shows which vehicle answered whichever of the two is heard first
    ParamStore(tmp_path / "v2").set("MAV_SYS_ID", 2)
    with vehicle_process(speed=4.0, seed=1) as (_, ports), \
            vehicle_process("--home", "47.3979,8.5459,488", "--udp-out",
                            f"127.0.0.1:{ports[0]}", speed=4.0, seed=2,
                            state_dir=str(tmp_path / "v2")):
        app = GcsApp(LiveSession(f"udpin:127.0.0.1:{ports[0]}", None,
                                 str(tmp_path / "two.tlog")))
        async with app.run_test(size=(100, 30)) as pilot:
            ses = app.session
            assert await wait_for(pilot, lambda: len(ses.vehicles()) == 2, 30)
            first = ses.sysid
            assert await wait_for(pilot, lambda: all(ses.history(s).samples
                                                     for s in ses.vehicles()), 20)
            await pilot.pause(0.5)
            assert "others" in str(app.screen.query_one("#link").render())
            assert len(app.screen.query_one("#map").map_layers.others) == 1
            await pilot.press("v")
            other = ({1, 2} - {first}).pop()
            assert ses.sysid == other and ses.link.target_sysid == other
            await pilot.pause(0.3)
            assert f"sysid {other}" in str(app.screen.query_one("#link").render())
            value, _ = ses.link.param_get("MAV_SYS_ID")
            assert value == other
