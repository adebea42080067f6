"""The TUI's flights are ``gcs.fly``'s, as ``gcs fly`` flies them (issue 17): its write, fly and
offboard keys, driven by Textual's pilot against a scripted vehicle (``fake_vehicle``), refuse
a plan outside the vehicle's own param ranges, start the plan where the vehicle stands (waited
for, not taken as home), arm on the CLI's rule of "ready", and start the offboard trajectory
at the first snapshot that shows the vehicle armed, not at the arm's late ACK."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from flightplan.component_metadata import ParamMeta
from gcs.tui.app import GcsApp
from gcs.tui.screens.dialogs import ConfirmScreen
from tests.unit.gcs.tui.fake_vehicle import FakeSession, FakeVehicle
from tests.unit.gcs.tui.helpers import CIRCLE, wait_for

#: how long (wall s) after the fly key the vehicle's position comes
POSITION_LATE_S = 0.5
NARROW = {"MPC_XY_CRUISE": ParamMeta("MPC_XY_CRUISE", "REAL32", 5.0, 0.5, 4.0, "m/s", "")}


def said(app: GcsApp, text: str) -> bool:
    return any(text in m for m in app.messages)


async def press_and_confirm(pilot, app: GcsApp, *keys: str) -> None:
    await pilot.press(*keys)
    assert await wait_for(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5)
    await pilot.press("y")


@pytest.mark.asyncio
async def test_a_plan_outside_the_vehicles_own_range_is_refused_by_write_fly_and_offboard():
    veh = FakeVehicle()
    veh.meta = NARROW                              # the circle's v_cr_mps 5 is above 4 m/s
    app = GcsApp(FakeSession(veh), str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        for what, keys in (("upload", ("ctrl+w",)), ("fly plan", ("f1", "f")),
                           ("offboard", ("o",))):
            if what == "upload":
                await pilot.press(*keys)
            else:
                await press_and_confirm(pilot, app, *keys)
            assert await wait_for(pilot, lambda w=what: said(app, f"{w}: "), 5), app.messages
            line = next(m for m in app.messages if f"{what}: " in m)
            assert "outside the vehicle's own range" in line, line
            assert "v_cr_mps" in line and "MPC_XY_CRUISE" in line and "[0.5, 4]" in line
    assert not veh.uploads and ("arm",) not in veh.calls and not veh.setpoints


@pytest.mark.asyncio
async def test_the_flight_starts_where_the_vehicle_stands_once_its_position_is_known():
    veh = FakeVehicle(local_ned=(float("nan"),) * 3)     # no LOCAL_POSITION_NED yet
    app = GcsApp(FakeSession(veh), str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await press_and_confirm(pilot, app, "f1", "f")
        # the position comes well after the upload would be done
        threading.Timer(POSITION_LATE_S, lambda: veh.set(local_ned=(6.0, -4.0, 0.0))).start()
        assert await wait_for(pilot, lambda: said(app, "fly plan: 6 items uploaded"), 10), \
            app.messages
        ref = app.session.reference
        assert ref is not None
        np.testing.assert_allclose(ref.path.pos_ned[0], [6.0, -4.0, 0.0], atol=1e-6)


@pytest.mark.asyncio
async def test_arming_waits_for_the_pre_arm_checks_of_a_vehicle_not_left_in_a_flight_mode():
    # pre-arm failing in HOLD: not a mode whose pre-arm waits on what the flight brings
    # (OFFBOARD, MISSION), so the flight waits for the checks, as gcs fly does
    veh = FakeVehicle(mode="HOLD", prearm_ok=False)
    app = GcsApp(FakeSession(veh), str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await press_and_confirm(pilot, app, "f1", "f")
        assert await wait_for(pilot, lambda: ("upload", 0, 6) in veh.calls, 5)
        await pilot.pause(0.3)
        assert ("arm",) not in veh.calls and not veh.state.armed, veh.calls
        veh.set(prearm_ok=True)
        assert await wait_for(pilot, lambda: said(app, "fly plan: 6 items uploaded, MISSION, "
                                                       "armed"), 10), app.messages
        assert veh.calls.index(("mode", "MISSION")) < veh.calls.index(("arm",))


@pytest.mark.asyncio
async def test_a_vehicle_left_in_offboard_is_ready_for_a_mission_when_healthy_with_a_home():
    veh = FakeVehicle(mode="OFFBOARD", prearm_ok=False)   # no setpoints: pre-arm fails
    app = GcsApp(FakeSession(veh), str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await press_and_confirm(pilot, app, "f1", "f")
        assert await wait_for(pilot, lambda: said(app, "fly plan: 6 items uploaded, MISSION, "
                                                       "armed"), 10), app.messages


@pytest.mark.asyncio
async def test_the_offboard_trajectory_starts_when_the_vehicle_is_seen_armed_not_at_the_ack():
    veh = FakeVehicle(speed=10.0)
    veh.arm_ack_delay_s = 0.5          # 5 s of vehicle time (PX4's COM_DISARM_PRFLT: 10 s)
    app = GcsApp(FakeSession(veh), str(CIRCLE), tick=False)
    async with app.run_test(size=(100, 30)) as pilot:
        await press_and_confirm(pilot, app, "f1", "o")
        assert await wait_for(pilot, lambda: said(app, "offboard: streaming"), 10), app.messages
        assert veh.armed_at_s is not None and app.session.reference is not None
        late = app.session.reference.t0_vehicle_s - veh.armed_at_s
        assert 0.0 <= late < 1.0, late                  # vehicle s; the ACK came 5 s later
        await pilot.press("o")                          # stop: HOLD while the stream flows
        assert await wait_for(pilot, lambda: said(app, "offboard stream stopped"), 5)
        assert veh.state.mode == "HOLD" and app.offboard is None
