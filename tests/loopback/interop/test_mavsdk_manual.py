"""Manual control through real MAVSDK 4.1 (``manual_control`` plugin), as MAVSDK-Python's
``examples/manual_control.py`` drives PX4 SITL: sticks are streamed as MANUAL_CONTROL (here at
20 Hz of wall time, like a joystick), ``start_position_control`` / ``start_altitude_control``
switch modes, and every figure is judged on the vehicle's ground truth (HIL_STATE_QUATERNION)
or its attitude, on the vehicle's clock: full forward stick flies at ``MPC_VEL_MANUAL`` along
the heading, centred sticks stop and hold, full throttle climbs at ``MPC_Z_VEL_MAX_UP``, the yaw
stick turns at ``MPC_MAN_Y_MAX``, Altitude mode holds the altitude but not the position, and
when the stream stops the vehicle returns (``NAV_RCL_ACT`` 2) after ``COM_RC_LOSS_T``.
"""

from __future__ import annotations

import asyncio
import math
import time

import numpy as np
import pytest
from mavsdk.asyncio.plugins.manual_control import ManualControlAsync
from mavsdk.asyncio.plugins.telemetry import FlightMode

from tests.loopback.interop.test_mavsdk import SPEED, Drone, fly, ned_of, wall_limit

pytestmark = pytest.mark.timeout(150)

STICK_PERIOD_S = 0.05          # wall time between two MANUAL_CONTROL (a 20 Hz joystick)
CENTRE = (0.0, 0.0, 0.5, 0.0)  # MAVSDK's x (pitch), y (roll), z (throttle 0..1), r (yaw)
PX4_MC_YAWRATE_MAX_DPS = 200.0  # PX4's default (mc_att_control_params.c): above MPC_MAN_Y_MAX


class Joystick:
    """Streams ``value`` through MAVSDK's ``set_manual_control_input`` until stopped; keeps
    when the last one went (vehicle clock and wall clock)."""

    def __init__(self, d: Drone) -> None:
        self.d = d
        self.mc = ManualControlAsync(d.system)
        self.value = CENTRE
        self.running = True
        self.last_sim_s: float | None = None
        self.last_wall_s: float | None = None
        self.task = asyncio.create_task(self._run())

    async def _run(self) -> None:
        while self.running:
            await self.mc.set_manual_control_input(*self.value)
            self.last_sim_s, self.last_wall_s = self.d.sim_s, time.monotonic()
            await asyncio.sleep(STICK_PERIOD_S)

    async def stop(self) -> None:
        self.running = False
        await self.task


def north_east(samples, home) -> np.ndarray:
    return np.array([ned_of(g.latitude_deg, g.longitude_deg, g.absolute_altitude_m, home)
                     for g in samples])


def span_s(samples) -> float:
    return (samples[-1].timestamp_us - samples[0].timestamp_us) / 1e6


# A position hold holds the vehicle's own estimate, so the true position wanders by the change
# of the estimator's horizontal error: sigma = 0.115 m per axis in hover with the default
# sensors (8 seeds x 75 s, headless), so the distance from a window's first sample has
# sigma_d = sqrt(2) sigma = 0.16 m per axis. A bound of 0.3 m (1.8 sigma_d) was exceeded in 16 %
# of 3 s hover windows (0.43 m in CI). Judged instead over HOLD_WINDOW_S: no sample further than
# 6 sigma_d from the first, and the least-squares drift speed below HOLD_DRIFT_MAX_MPS, which a
# centred stick that kept a velocity (or a setpoint that crept) exceeds; for a held setpoint it
# is the slope of the estimator's error over 10 s (hover: 0.07 m/s at most in 104 windows).
HOLD_WINDOW_S = 10.0
HOLD_RADIUS_M = 1.0
HOLD_DRIFT_MAX_MPS = 0.1


def assert_holds(samples, home, what: str) -> None:
    """The true horizontal position holds: within HOLD_RADIUS_M of the first sample and no
    drift faster than HOLD_DRIFT_MAX_MPS (least squares over the window)."""
    ne = north_east(samples, home)[:, :2]
    t = np.array([(g.timestamp_us - samples[0].timestamp_us) / 1e6 for g in samples])
    radius = float(np.max(np.linalg.norm(ne - ne[0], axis=1)))
    drift = float(np.hypot(*np.polyfit(t, ne, 1)[0]))
    assert radius < HOLD_RADIUS_M and drift < HOLD_DRIFT_MAX_MPS, \
        f"{what}: {radius:.2f} m from the start, drifting {drift:.3f} m/s over {t[-1]:.1f} s"


async def yaw_rate_dps(d: Drone, sim_s: float) -> float:
    """The mean yaw rate (deg/s) over the next ``sim_s`` simulated seconds (ATTITUDE)."""
    samples = []
    gen = d.telemetry.subscribe_attitude_euler()

    async def run():
        async for e in gen:
            samples.append((e.timestamp_us / 1e6, e.yaw_deg))
            if samples[-1][0] - samples[0][0] >= sim_s:
                return

    try:
        await asyncio.wait_for(run(), wall_limit(sim_s))
    finally:
        await gen.aclose()
    t = np.array([s[0] for s in samples])
    yaw = np.unwrap(np.radians([s[1] for s in samples]))
    return math.degrees((yaw[-1] - yaw[0]) / (t[-1] - t[0]))


def test_sticks_fly_position_and_altitude_mode_and_their_loss_returns():
    async def scenario(d: Drone):
        await d.wait_ready()
        home = await d.home()
        await d.param.set_param_float("MC_YAWRATE_MAX", PX4_MC_YAWRATE_MAX_DPS)
        vel_manual = await d.param.get_param_float("MPC_VEL_MANUAL")
        climb_max = await d.param.get_param_float("MPC_Z_VEL_MAX_UP")
        yaw_max = await d.param.get_param_float("MPC_MAN_Y_MAX")
        loss_t = await d.param.get_param_float("COM_RC_LOSS_T")
        stick = Joystick(d)
        try:
            await d.take_off(10.0)
            await d.wait_for(d.telemetry.subscribe_flight_mode(),
                             lambda m: m == FlightMode.HOLD, 15.0, "Hold after takeoff")
            await stick.mc.start_position_control()
            await d.wait_for(d.telemetry.subscribe_flight_mode(),
                             lambda m: m == FlightMode.POSCTL, 3.0, "Position mode")
            # centred sticks hold the position (horizontally, as the hold below; the altitude is
            # still settling from the takeoff here and its hold is judged further down)
            assert_holds(await d.truth_for(HOLD_WINDOW_S), home, "drifted when centred")
            # full forward: MPC_VEL_MANUAL along the nose
            stick.value = (1.0, 0.0, 0.5, 0.0)
            await d.truth_for(10.0)
            s = await d.truth_for(2.0)
            ne = north_east(s, home)
            v = (ne[-1] - ne[0]) / span_s(s)
            assert math.hypot(v[0], v[1]) == pytest.approx(vel_manual, abs=0.5), v
            heading = (await d.telemetry.heading()).heading_deg
            track = math.degrees(math.atan2(v[1], v[0])) % 360.0
            assert abs((track - heading + 180.0) % 360.0 - 180.0) < 5.0, (track, heading)
            assert abs(v[2]) < 0.3, "altitude not held while flying forward"
            # centred: brakes to a stop and holds there, as from the hover above once the
            # estimate has settled (after a stop from 10 m/s the estimator's tilt transient
            # makes any hold, HOLD after a goto at that speed alike, wander by up to 1 m for
            # 20-30 s)
            stick.value = CENTRE
            await d.truth_for(20.0)
            assert_holds(await d.truth_for(HOLD_WINDOW_S), home, "no hold")
            # full throttle: MPC_Z_VEL_MAX_UP; centred: the altitude holds
            stick.value = (0.0, 0.0, 1.0, 0.0)
            await d.truth_for(2.0)
            s = await d.truth_for(2.0)
            climb = (s[-1].absolute_altitude_m - s[0].absolute_altitude_m) / span_s(s)
            assert climb == pytest.approx(climb_max, abs=0.2)
            stick.value = CENTRE
            await d.truth_for(2.0)
            s = await d.truth_for(3.0)
            alts = [g.absolute_altitude_m for g in s]
            assert max(alts) - min(alts) < 0.3, "altitude not held when centred"
            # full yaw stick: MPC_MAN_Y_MAX (clockwise)
            stick.value = (0.0, 0.0, 0.5, 1.0)
            await d.truth_for(1.0)
            rate = await yaw_rate_dps(d, 1.0)
            assert rate == pytest.approx(yaw_max, rel=0.1), rate
            stick.value = CENTRE
            await d.truth_for(2.0)
            assert abs(await yaw_rate_dps(d, 1.0)) < 2.0, "heading not held when centred"
            # Altitude mode: the stick tilts, centred the vehicle coasts on (no position
            # hold) and the altitude holds (once the estimator's tilt transient of the hard
            # acceleration has passed)
            await stick.mc.start_altitude_control()
            await d.wait_for(d.telemetry.subscribe_flight_mode(),
                             lambda m: m == FlightMode.ALTCTL, 3.0, "Altitude mode")
            alt0 = d.truth.absolute_altitude_m
            stick.value = (1.0, 0.0, 0.5, 0.0)
            await d.truth_for(2.0)
            stick.value = CENTRE
            await d.truth_for(3.0)
            s = await d.truth_for(3.0)
            ne = north_east(s, home)
            v = (ne[-1] - ne[0]) / span_s(s)
            assert math.hypot(v[0], v[1]) > 3.0, f"Altitude mode held the position: {v}"
            assert max(abs(g.absolute_altitude_m - alt0) for g in s) < 0.3, "altitude not held"
            # the stream stops: manual control lost after COM_RC_LOSS_T, NAV_RCL_ACT 2 returns
        finally:
            await stick.stop()
        await d.wait_for(d.telemetry.subscribe_flight_mode(),
                         lambda m: m == FlightMode.RETURN_TO_LAUNCH, 5.0 + loss_t * SPEED,
                         "Return after the sticks stopped")
        gone_wall = time.monotonic() - stick.last_wall_s
        gone_sim = d.sim_s - stick.last_sim_s
        # lost when both clocks passed COM_RC_LOSS_T (PX4 SITL scales it by the speed factor)
        assert gone_sim >= loss_t and gone_wall >= loss_t, (gone_sim, gone_wall)
        assert gone_wall < loss_t + 1.5, f"loss seen {gone_wall:.2f} s (wall) after the sticks"
        deadline = time.monotonic() + wall_limit(2.0)
        while not any("Manual control lost" in t for t in d.texts):
            assert time.monotonic() < deadline, "no STATUSTEXT 'Manual control lost'\n" \
                + d.diagnostics()
            await asyncio.sleep(0.02)

    fly(scenario)
