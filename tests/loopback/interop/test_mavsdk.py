"""Third-party client tests: MAVSDK 4 (in-process C library, asyncio API) flies `vehicle-sim`.

Each test starts the real vehicle process on a free loopback port (``vehicle_sim.harness``), runs
at ``--speed 10`` and talks to it only through MAVSDK's public plugins, the way PX4's own
``test/mavsdk_tests`` drive a SITL vehicle. Durations and timeouts that describe the flight
are simulated seconds, measured on the vehicle's clock (ground truth ``timestamp_us``, i.e.
HIL_STATE_QUATERNION.time_usec, streamed at 15 Hz after ``set_rate_ground_truth``); every
wait also has a generous wall-clock limit so a hung vehicle fails the test instead of hanging
it. Nothing sleeps for synchronisation: each step waits for a telemetry condition.
"""

from __future__ import annotations

import asyncio
import json
import math
import threading
import time
from contextlib import asynccontextmanager

import pymap3d
import pytest
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
from mavsdk.asyncio.plugins.action import ActionAsync
from mavsdk.asyncio.plugins.gimbal import GimbalAsync
from mavsdk.asyncio.plugins.mavlink_direct import (
    MavlinkDirectAsync,
    MavlinkDirectError,
    MavlinkMessage,
)
from mavsdk.asyncio.plugins.mission import MissionAsync, MissionItem, MissionPlan
from mavsdk.asyncio.plugins.offboard import OffboardAsync, PositionNedYaw
from mavsdk.asyncio.plugins.param import ParamAsync
from mavsdk.asyncio.plugins.telemetry import FlightMode, LandedState, TelemetryAsync
from mavsdk.autopilot import Autopilot
from mavsdk.plugins.action import OrbitYawBehavior
from mavsdk.plugins.gimbal import ControlMode, GimbalMode, SendMode

from vehicle_sim.harness import vehicle_process

SPEED = 10.0                 # --speed of the vehicle process
WALL_FACTOR = 3.0            # wall limit = simulated timeout / SPEED * WALL_FACTOR + WALL_SLACK_S
WALL_SLACK_S = 5.0
GROUND_TRUTH_HZ = 15.0

pytestmark = pytest.mark.timeout(60)


def wall_limit(sim_s: float) -> float:
    return sim_s / SPEED * WALL_FACTOR + WALL_SLACK_S


# ---------------------------------------------------------------------------------- helpers
class VehicleLog:
    """Drains the vehicle's stdout (so its pipe never fills) and keeps it for diagnostics."""

    def __init__(self, proc) -> None:
        self.lines: list[str] = []
        self._t = threading.Thread(target=self._run, args=(proc,), daemon=True)
        self._t.start()

    def _run(self, proc) -> None:
        for line in proc.stdout:
            self.lines.append(line.rstrip())

    def tail(self, n: int = 25) -> str:
        return "\n".join(self.lines[-n:])


class Drone:
    """One MAVSDK system with the plugins the tests use and a clock on the vehicle's time."""

    def __init__(self, system, log: VehicleLog) -> None:
        self.system = system
        self.log = log
        self.telemetry = TelemetryAsync(system)
        self.action = ActionAsync(system)
        self.mission = MissionAsync(system)
        self.offboard = OffboardAsync(system)
        self.param = ParamAsync(system)
        self.truth = None                 # latest GroundTruth
        self.sim_s: float | None = None   # vehicle time of the latest ground truth (s)
        self.texts: list[str] = []        # STATUSTEXTs as MAVSDK decoded them
        self.max_truth_alt_m = float("-inf")   # highest true altitude AMSL since reset
        self._tasks: list[asyncio.Task] = []

    def destroy(self) -> None:
        for p in (self.offboard, self.mission, self.action, self.param, self.telemetry):
            p.destroy()

    # ---- the vehicle's clock
    async def start_clock(self) -> None:
        await self.telemetry.set_rate_ground_truth(GROUND_TRUTH_HZ)
        self._tasks.append(asyncio.create_task(self._clock()))
        self._tasks.append(asyncio.create_task(self._status_texts()))
        deadline = time.monotonic() + wall_limit(5.0)
        while self.sim_s is None:
            assert time.monotonic() < deadline, "no ground truth (HIL_STATE_QUATERNION) after " \
                "set_rate_ground_truth(15)\n" + self.log.tail()
            await asyncio.sleep(0.01)

    async def _clock(self) -> None:
        async for gt in self.telemetry.subscribe_ground_truth():
            self.truth = gt
            self.sim_s = gt.timestamp_us / 1e6
            self.max_truth_alt_m = max(self.max_truth_alt_m, gt.absolute_altitude_m)

    async def _status_texts(self) -> None:
        async for st in self.telemetry.subscribe_status_text():
            self.texts.append(f"{st.type.name}: {st.text}")

    async def stop_clock(self) -> None:
        for task in self._tasks:
            task.cancel()
            try:
                await task
            except asyncio.CancelledError:
                pass

    def diagnostics(self) -> str:
        return ("status texts: " + " | ".join(self.texts[-12:])
                + "\nvehicle log:\n" + self.log.tail())

    # ---- waiting for conditions
    async def wait_for(self, gen, pred, sim_timeout_s: float, what: str):
        """First value of the subscription ``gen`` for which ``pred`` holds, within
        ``sim_timeout_s`` simulated seconds; AssertionError (with the last value) otherwise."""
        t0 = self.sim_s
        last = None

        async def run():
            nonlocal last
            async for v in gen:
                last = v
                if pred(v):
                    return v
                if t0 is not None and self.sim_s - t0 > sim_timeout_s:
                    break
            return None

        try:
            v = await asyncio.wait_for(run(), wall_limit(sim_timeout_s))
        except asyncio.TimeoutError:
            v = None
        finally:
            await gen.aclose()
        took = (self.sim_s - t0) if t0 is not None else float("nan")
        assert v is not None and not took > sim_timeout_s, (
            f"{what}: not within {sim_timeout_s:g} s simulated (waited {took:.1f} s); "
            f"last value: {last}\n{self.diagnostics()}")
        return v

    async def truth_for(self, sim_duration_s: float) -> list:
        """Ground-truth samples over the next ``sim_duration_s`` simulated seconds."""
        samples = []
        t0 = self.sim_s
        gen = self.telemetry.subscribe_ground_truth()

        async def run():
            async for gt in gen:
                samples.append(gt)
                if gt.timestamp_us / 1e6 - t0 >= sim_duration_s:
                    return

        try:
            await asyncio.wait_for(run(), wall_limit(sim_duration_s))
        except asyncio.TimeoutError:
            raise AssertionError(f"ground truth stalled ({len(samples)} samples)\n"
                                 + self.diagnostics()) from None
        finally:
            await gen.aclose()
        return samples

    # ---- common steps
    async def wait_ready(self) -> None:
        await self.wait_for(self.telemetry.subscribe_health(),
                            lambda h: h.is_armable and h.is_local_position_ok
                            and h.is_global_position_ok and h.is_home_position_ok,
                            30.0, "health ok and armable")
        assert await self.telemetry.health_all_ok()

    async def home(self):
        home = await self.wait_for(self.telemetry.subscribe_home(),
                                   lambda h: math.isfinite(h.latitude_deg), 10.0, "home")
        return home

    async def take_off(self, alt_m: float) -> None:
        await self.action.set_takeoff_altitude(alt_m)
        await self.action.arm()
        await self.action.takeoff()
        await self.wait_for(self.telemetry.subscribe_position(),
                            lambda p: abs(p.relative_altitude_m - alt_m) <= 0.35,
                            30.0, f"take off to {alt_m} m")

    async def wait_disarmed(self, sim_timeout_s: float) -> None:
        await self.wait_for(self.telemetry.subscribe_armed(), lambda a: not a, sim_timeout_s,
                            "disarmed")


@asynccontextmanager
async def connected(port: int, log: VehicleLog):
    mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    drone = None
    try:
        await mavsdk.add_any_connection(f"udpin://127.0.0.1:{port}")
        system = await mavsdk.first_autopilot(timeout_s=25.0)
        assert system is not None, "MAVSDK found no autopilot within 25 s\n" + log.tail()
        drone = Drone(system, log)
        await drone.start_clock()
        yield drone
    finally:
        if drone is not None:
            await drone.stop_clock()
            drone.destroy()
        mavsdk.destroy()


def fly(scenario) -> None:
    """Run ``scenario(drone)`` against a fresh vehicle process."""
    with vehicle_process(speed=SPEED, ports=1) as (proc, ports):
        log = VehicleLog(proc)

        async def main():
            async with connected(ports[0], log) as drone:
                await scenario(drone)

        asyncio.run(main())
        assert proc.poll() is None, "vehicle process died\n" + log.tail()


def ned_of(lat: float, lon: float, alt: float, home) -> tuple[float, float, float]:
    return pymap3d.geodetic2ned(lat, lon, alt, home.latitude_deg, home.longitude_deg,
                                home.absolute_altitude_m)


def geodetic_of(n: float, e: float, d: float, home) -> tuple[float, float, float]:
    return pymap3d.ned2geodetic(n, e, d, home.latitude_deg, home.longitude_deg,
                                home.absolute_altitude_m)


async def request_message(direct: MavlinkDirectAsync, msg_id: int) -> dict | None:
    """COMMAND_LONG 512 for ``msg_id`` through MAVSDK (retransmitted by it); the final
    COMMAND_ACK's fields, or None when none came."""
    fields = {"target_system": 1, "target_component": 1, "command": 512, "confirmation": 0,
              "param1": float(msg_id), "param2": 0.0, "param3": 0.0, "param4": 0.0,
              "param5": 0.0, "param6": 0.0, "param7": 0.0}
    cmd = MavlinkMessage(message_name="COMMAND_LONG", target_system_id=1, target_component_id=1,
                         fields_json=json.dumps(fields))
    try:
        ack = await direct.send_command(cmd)
    except MavlinkDirectError:
        return None
    return json.loads(ack.fields_json)


# ---------------------------------------------------------------------------------- tests
def test_connects_and_becomes_healthy_and_armable():
    async def scenario(d: Drone):
        assert await d.system.get_system_id() == 1
        assert await d.system.autopilot_type() == Autopilot.PX4
        await d.wait_ready()
        h = await d.telemetry.health()
        assert h.is_gyrometer_calibration_ok and h.is_accelerometer_calibration_ok
        assert h.is_magnetometer_calibration_ok and h.is_armable
        assert await d.telemetry.armed() is False
        assert (await d.telemetry.landed_state()) == LandedState.ON_GROUND
        home = await d.home()
        assert abs(home.absolute_altitude_m - 488.0) < 0.5, home       # PX4 SITL's default
        # On discovery MAVSDK asks for AUTOPILOT_VERSION and HOME_POSITION with COMMAND_LONG
        # 512 REQUEST_MESSAGE (its Mission plugin also for GIMBAL_MANAGER_INFORMATION); every
        # one needs a final COMMAND_ACK, ACCEPTED for messages the vehicle has.
        direct = MavlinkDirectAsync(d.system)
        try:
            for msg_id, want in ((148, [0]), (242, [0]), (280, [0, 1, 2, 3, 4])):
                ack = await request_message(direct, msg_id)
                assert ack is not None and ack["result"] in want, (
                    f"REQUEST_MESSAGE {msg_id}: COMMAND_ACK {ack} (want result in {want})\n"
                    + d.diagnostics())
        finally:
            direct.destroy()

    fly(scenario)


def test_takeoff_to_10m_and_hold():
    async def scenario(d: Drone):
        await d.wait_ready()
        home = await d.home()
        await d.action.set_takeoff_altitude(10.0)
        assert abs(await d.action.get_takeoff_altitude() - 10.0) < 1e-4
        assert abs(await d.param.get_param_float("MIS_TAKEOFF_ALT") - 10.0) < 1e-4
        await d.take_off(10.0)
        await d.wait_for(d.telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD,
                         15.0, "Hold after takeoff")
        await d.wait_for(d.telemetry.subscribe_landed_state(),
                         lambda s: s == LandedState.IN_AIR, 5.0, "landed state IN_AIR")
        # hold: estimate (GLOBAL_POSITION_INT) and ground truth stay within +-0.35 m of 10 m
        truth = await d.truth_for(5.0)
        # (at --speed 10 under load the vehicle's block-wise stream scheduler caps every
        # stream at 10 Hz simulated, so only ask for half the requested 15 Hz)
        assert len(truth) >= 0.5 * 5.0 * GROUND_TRUTH_HZ, f"{len(truth)} ground truth samples"
        worst = max(abs(gt.absolute_altitude_m - home.absolute_altitude_m - 10.0)
                    for gt in truth)
        assert worst <= 0.35, f"true altitude strayed {worst:.2f} m from 10 m while holding"
        pos = await d.telemetry.position()
        assert abs(pos.relative_altitude_m - 10.0) <= 0.35, pos
        n, e, _ = ned_of(truth[-1].latitude_deg, truth[-1].longitude_deg,
                         truth[-1].absolute_altitude_m, home)
        assert math.hypot(n, e) < 1.0, f"drifted {math.hypot(n, e):.2f} m from the takeoff spot"
        await d.action.land()
        await d.wait_disarmed(40.0)

    fly(scenario)


MISSION_LEGS = [   # north, east (m from home), altitude above home (m), vehicle action
    (0.0, 0.0, 10.0, MissionItem.VehicleAction.TAKEOFF),
    (30.0, 0.0, 12.0, MissionItem.VehicleAction.NONE),
    (30.0, 30.0, 15.0, MissionItem.VehicleAction.NONE),
    (0.0, 30.0, 12.0, MissionItem.VehicleAction.LAND),
]
MISSION_SPEED = 5.0


def test_mission_upload_fly_land_download():
    async def scenario(d: Drone):
        await d.wait_ready()
        home = await d.home()
        items = []
        for n, e, alt, action in MISSION_LEGS:
            lat, lon, _ = geodetic_of(n, e, 0.0, home)
            items.append(MissionItem(latitude_deg=lat, longitude_deg=lon,
                                     relative_altitude_m=alt, speed_m_s=MISSION_SPEED,
                                     is_fly_through=False, vehicle_action=action))
        await d.mission.set_return_to_launch_after_mission(False)
        await d.mission.upload_mission(MissionPlan(items))

        await d.action.arm()
        await d.mission.start_mission()
        await d.wait_for(d.telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.MISSION,
                         5.0, "flight mode Mission")
        # 3 legs of 30 m at 5 m/s, a 10 m climb and a 12 m landing: well under 120 s
        prog = await d.wait_for(d.mission.subscribe_mission_progress(),
                                lambda p: p.total == len(items) and p.current == p.total,
                                120.0, "mission progress current == total")
        assert prog.total == len(items)
        assert await d.mission.is_mission_finished() is True
        await d.wait_disarmed(40.0)
        gt = d.truth
        n, e, d_ = ned_of(gt.latitude_deg, gt.longitude_deg, gt.absolute_altitude_m, home)
        assert math.hypot(n - 0.0, e - 30.0) < 2.0, f"landed at N {n:.1f} E {e:.1f}, not 0/30"
        assert abs(d_) < 0.5, f"not on the ground after disarm (down {d_:.2f} m)"

        plan = await d.mission.download_mission()
        got = plan.mission_items
        assert len(got) == len(items), [str(i) for i in got]
        for i, (want, have) in enumerate(zip(items, got, strict=True)):
            where = f"item {i}: uploaded {want}\ndownloaded {have}"
            assert abs(have.latitude_deg - want.latitude_deg) <= 1e-7, where
            assert abs(have.longitude_deg - want.longitude_deg) <= 1e-7, where
            assert abs(have.relative_altitude_m - want.relative_altitude_m) <= 0.01, where
            assert abs(have.speed_m_s - want.speed_m_s) <= 1e-4, where
            assert have.vehicle_action == want.vehicle_action, where
            assert have.is_fly_through is False, where
        assert await d.mission.get_return_to_launch_after_mission() is False

    fly(scenario)


def test_mission_with_camera_action_and_gimbal_pitch_is_accepted_and_flown():
    """MAVSDK's mission plugin turns camera_action TAKE_PHOTO into IMAGE_START_CAPTURE and
    gimbal_pitch_deg into DO_GIMBAL_MANAGER_CONFIGURE + DO_GIMBAL_MANAGER_PITCHYAW items; PX4
    takes such a mission. The vehicle must too, fly it, shoot one photo per TAKE_PHOTO
    waypoint (CAMERA_IMAGE_CAPTURED at that waypoint) and report the pitch."""
    legs = [(0.0, 0.0, 10.0, MissionItem.VehicleAction.TAKEOFF, MissionItem.CameraAction.NONE),
            (20.0, 0.0, 10.0, MissionItem.VehicleAction.NONE, MissionItem.CameraAction.TAKE_PHOTO),
            (20.0, 20.0, 10.0, MissionItem.VehicleAction.NONE,
             MissionItem.CameraAction.TAKE_PHOTO),
            (20.0, 20.0, 10.0, MissionItem.VehicleAction.LAND, MissionItem.CameraAction.NONE)]

    async def scenario(d: Drone):
        await d.wait_ready()
        home = await d.home()
        items = []
        for n, e, alt, action, camera in legs:
            lat, lon, _ = geodetic_of(n, e, 0.0, home)
            items.append(MissionItem(
                latitude_deg=lat, longitude_deg=lon, relative_altitude_m=alt,
                speed_m_s=MISSION_SPEED, is_fly_through=False, gimbal_pitch_deg=-45.0,
                gimbal_yaw_deg=0.0, camera_action=camera, loiter_time_s=float("nan"),
                camera_photo_interval_s=float("nan"), acceptance_radius_m=float("nan"),
                yaw_deg=float("nan"), camera_photo_distance_m=float("nan"),
                vehicle_action=action))
        direct = MavlinkDirectAsync(d.system)
        images: list[dict] = []
        gimbal: list[dict] = []

        async def collect(name: str, into: list) -> None:
            async for m in direct.subscribe_message(name):
                into.append(json.loads(m.fields_json))

        tasks = [asyncio.create_task(collect("CAMERA_IMAGE_CAPTURED", images)),
                 asyncio.create_task(collect("GIMBAL_DEVICE_ATTITUDE_STATUS", gimbal))]
        try:
            await d.mission.set_return_to_launch_after_mission(False)
            await d.mission.upload_mission(MissionPlan(items))      # raises if refused
            await d.action.arm()
            await d.mission.start_mission()
            await d.wait_for(d.mission.subscribe_mission_progress(),
                             lambda p: p.total > 0 and p.current == p.total, 120.0,
                             "mission progress current == total")
            await d.wait_disarmed(40.0)
        finally:
            for t in tasks:
                t.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)
            direct.destroy()
        assert [im["image_index"] for im in images] == [0, 1], d.diagnostics()
        for im, (n, e, *_rest) in zip(images, legs[1:3], strict=True):
            got = ned_of(im["lat"] / 1e7, im["lon"] / 1e7, im["alt"] / 1e3, home)
            assert math.hypot(got[0] - n, got[1] - e) < 1.0, f"photo at {got}, not {n}/{e}"
        pitches = []
        for g in gimbal:
            w, x, y, z = g["q"]
            pitches.append(math.degrees(math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))))
        assert any(abs(p + 45.0) < 0.5 for p in pitches), pitches[-5:]

    fly(scenario)


OFFBOARD_TARGETS = ((10.0, 0.0, -10.0), (10.0, 10.0, -12.0), (0.0, 0.0, -10.0))   # NED m


def test_offboard_position_setpoints():
    """PX4's offboard test: position setpoints (type_mask 0x09F8 in LOCAL_NED, resent by MAVSDK
    every 50 ms wall), each goto within 0.3 m in 10 s. The altitude also has to stay within
    1.5 m of the band between the previous and the new setpoint: a horizontal step must not
    cost height control."""
    async def scenario(d: Drone):
        await d.wait_ready()
        await d.take_off(10.0)
        await d.offboard.set_position_ned(PositionNedYaw(0.0, 0.0, -10.0, 0.0))
        await d.offboard.start()
        await d.wait_for(d.telemetry.subscribe_flight_mode(),
                         lambda m: m == FlightMode.OFFBOARD, 3.0, "flight mode Offboard")
        assert await d.offboard.is_active()
        prev = (0.0, 0.0, -10.0)
        for target in OFFBOARD_TARGETS:
            await d.offboard.set_position_ned(PositionNedYaw(*target, 0.0))
            lo, hi = min(prev[2], target[2]) - 1.5, max(prev[2], target[2]) + 1.5
            excursion = {"up": 0.0, "down": 0.0}

            def near(pv, t=target, lo=lo, hi=hi, ex=excursion):
                p = pv.position
                ex["up"] = max(ex["up"], lo - p.down_m)
                ex["down"] = max(ex["down"], p.down_m - hi)
                return math.dist((p.north_m, p.east_m, p.down_m), t) <= 0.3

            try:
                await d.wait_for(d.telemetry.subscribe_position_velocity_ned(), near, 10.0,
                                 f"offboard goto {target} within 0.3 m")
            except AssertionError as exc:
                raise AssertionError(f"{exc}\naltitude left the {lo:.1f}..{hi:.1f} m down band "
                                     f"by {excursion['up']:.1f} m up / {excursion['down']:.1f}"
                                     " m down") from None
            assert excursion["up"] <= 0.0 and excursion["down"] <= 0.0, (
                f"goto {prev} -> {target}: altitude left the band by {excursion['up']:.1f} m up"
                f" / {excursion['down']:.1f} m down\n{d.diagnostics()}")
            mode = await d.telemetry.flight_mode()
            assert mode == FlightMode.OFFBOARD, f"left offboard ({mode}) at {target}\n" \
                + d.diagnostics()
            assert await d.offboard.is_active(), "offboard dropped out at " + str(target)
            prev = target
        assert not any("Failsafe" in t for t in d.texts), d.diagnostics()
        await d.offboard.stop()
        await d.wait_for(d.telemetry.subscribe_flight_mode(),
                         lambda m: m != FlightMode.OFFBOARD, 3.0, "leave offboard")
        assert not await d.offboard.is_active()

    fly(scenario)


def test_return_to_launch_lands_at_home():
    async def scenario(d: Drone):
        await d.wait_ready()
        home = await d.home()
        await d.action.set_return_to_launch_altitude(15.0)
        assert abs(await d.action.get_return_to_launch_altitude() - 15.0) < 1e-4
        await d.take_off(10.0)
        lat, lon, alt = geodetic_of(30.0, 0.0, -10.0, home)
        await d.action.goto_location(lat, lon, alt, 0.0)

        def away(pv):
            p = pv.position
            return math.hypot(p.north_m - 30.0, p.east_m) <= 1.0

        await d.wait_for(d.telemetry.subscribe_position_velocity_ned(), away, 30.0,
                         "goto 30 m north")
        d.max_truth_alt_m = float("-inf")
        await d.action.return_to_launch()
        await d.wait_for(d.telemetry.subscribe_flight_mode(),
                         lambda m: m == FlightMode.RETURN_TO_LAUNCH, 3.0, "flight mode RTL")
        await d.wait_disarmed(90.0)
        climb = d.max_truth_alt_m - home.absolute_altitude_m
        assert 14.0 <= climb <= 16.5, f"RTL return altitude {climb:.1f} m, RTL_RETURN_ALT is 15"
        gt = d.truth
        n, e, dd = ned_of(gt.latitude_deg, gt.longitude_deg, gt.absolute_altitude_m, home)
        assert math.hypot(n, e) <= 2.0, f"RTL landed {math.hypot(n, e):.2f} m from home"
        assert abs(dd) < 0.5, f"not on the ground after disarm (down {dd:.2f} m)"
        assert (await d.telemetry.landed_state()) == LandedState.ON_GROUND

    fly(scenario)


def test_arm_the_moment_health_is_ok_and_set_home():
    """The first script a MAVSDK user writes: arm as soon as ``health()`` has global position
    and home OK (not waiting for is_armable). Then ``action.set_home`` moves home (PX4
    DO_SET_HOME), HOME_POSITION follows, and the vehicle does not move."""
    async def scenario(d: Drone):
        await d.wait_for(d.telemetry.subscribe_health(),
                         lambda h: h.is_global_position_ok and h.is_home_position_ok,
                         30.0, "global position and home OK")
        await d.action.arm()                    # raises ActionError if denied
        await d.wait_for(d.telemetry.subscribe_armed(), lambda a: a, 5.0, "armed")
        await d.action.disarm()
        home = await d.home()
        lat, lon, _ = geodetic_of(25.0, 5.0, 0.0, home)
        before = await d.telemetry.position_velocity_ned()
        await d.action.set_home(False, lat, lon, home.absolute_altitude_m + 3.0)
        new = await d.wait_for(d.telemetry.subscribe_home(),
                               lambda h: abs(h.latitude_deg - lat) < 1e-5, 10.0, "new home")
        n, e, dd = ned_of(new.latitude_deg, new.longitude_deg, new.absolute_altitude_m, home)
        assert (n, e, dd) == pytest.approx((25.0, 5.0, -3.0), abs=0.5), new
        after = await d.telemetry.position_velocity_ned()
        assert math.hypot(after.position.north_m - before.position.north_m,
                          after.position.east_m - before.position.east_m) < 0.5
        await d.action.set_home(True, 0.0, 0.0, 0.0)           # use the current position
        back = await d.wait_for(d.telemetry.subscribe_home(),
                                lambda h: abs(h.latitude_deg - lat) > 1e-5, 10.0, "home back")
        n, e, _ = ned_of(back.latitude_deg, back.longitude_deg, back.absolute_altitude_m, home)
        assert math.hypot(n, e) < 1.0

    for _ in range(3):                  # three fresh starts
        fly(scenario)


def test_set_current_speed_changes_the_speed_of_a_goto():
    """action.set_current_speed (DO_CHANGE_SPEED, ground speed) acts on the goto under way."""
    async def scenario(d: Drone):
        await d.wait_ready()
        home = await d.home()
        await d.take_off(10.0)
        lat, lon, alt = geodetic_of(300.0, 0.0, -10.0, home)
        await d.action.goto_location(lat, lon, alt, 0.0)
        await d.wait_for(d.telemetry.subscribe_position_velocity_ned(),
                         lambda pv: pv.velocity.north_m_s > 4.5, 30.0, "goto cruise at 5 m/s")
        await d.action.set_current_speed(9.0)
        await d.wait_for(d.telemetry.subscribe_position_velocity_ned(),
                         lambda pv: pv.velocity.north_m_s > 8.5, 15.0,
                         "9 m/s after set_current_speed")

    fly(scenario)


# MAVSDK-Python's examples/do_orbit.py: its orbit centre (near PX4 SITL's home) and parameters
ORBIT_EXAMPLE_LAT, ORBIT_EXAMPLE_LON = 47.398036222362471, 8.5450146439425509


def test_do_orbit_as_mavsdk_examples_do_orbit_flies_10m_above_the_start():
    """The calls of MAVSDK-Python's ``examples/do_orbit.py`` in its order: the position's
    absolute altitude + 10 m, arm, takeoff, then ``action.do_orbit`` (radius 10 m, 2 m/s, nose
    to the centre, its centre, that AMSL altitude), 60 s of orbit, RTL. MAVSDK sends DO_ORBIT
    as COMMAND_INT in frame 3 with the AMSL altitude in z; PX4 v1.14-v1.16 ignore the frame,
    and so must the vehicle (read as relative to home it climbed without end). Judged on
    ground truth: the circle's altitude, radius and speed."""
    async def scenario(d: Drone):
        await d.wait_for(d.telemetry.subscribe_health(),
                         lambda h: h.is_global_position_ok and h.is_home_position_ok,
                         30.0, "global position and home OK")
        pos = await d.telemetry.position()
        orbit_height = pos.absolute_altitude_m + 10.0
        await d.action.arm()
        await d.action.takeoff()
        await d.wait_for(d.telemetry.subscribe_landed_state(),
                         lambda s: s == LandedState.IN_AIR, 15.0, "in the air after takeoff")
        d.max_truth_alt_m = float("-inf")
        await d.action.do_orbit(10.0, 2.0, OrbitYawBehavior.HOLD_FRONT_TO_CIRCLE_CENTER,
                                ORBIT_EXAMPLE_LAT, ORBIT_EXAMPLE_LON, orbit_height)
        # PX4's ORBIT is main mode POSCTL, sub mode ORBIT: MAVSDK shows it as POSCTL
        await d.wait_for(d.telemetry.subscribe_flight_mode(),
                         lambda m: m == FlightMode.POSCTL, 3.0, "flight mode Orbit (POSCTL)")
        truth = await d.truth_for(60.0)                 # the example's asyncio.sleep(60)
        assert d.max_truth_alt_m < orbit_height + 1.0, (
            f"climbed to {d.max_truth_alt_m - orbit_height:+.1f} m of the orbit altitude\n"
            + d.diagnostics())
        t_end = truth[-1].timestamp_us / 1e6
        late = [gt for gt in truth if gt.timestamp_us / 1e6 > t_end - 25.0]   # on the circle
        radii, alts, ne = [], [], []
        for gt in late:
            n, e, _ = pymap3d.geodetic2ned(gt.latitude_deg, gt.longitude_deg, orbit_height,
                                           ORBIT_EXAMPLE_LAT, ORBIT_EXAMPLE_LON, orbit_height)
            radii.append(math.hypot(n, e))
            alts.append(gt.absolute_altitude_m - orbit_height)
            ne.append((n, e))
        assert len(late) > 50, f"{len(late)} ground truth samples on the circle"
        assert max(abs(r - 10.0) for r in radii) < 0.6, (min(radii), max(radii))
        assert max(abs(a) for a in alts) < 0.5, (min(alts), max(alts))
        path_m = sum(math.dist(a, b) for a, b in zip(ne, ne[1:], strict=False))
        span_s = (late[-1].timestamp_us - late[0].timestamp_us) / 1e6
        assert abs(path_m / span_s - 2.0) < 0.2, f"mean speed {path_m / span_s:.2f} m/s"
        await d.action.return_to_launch()
        await d.wait_for(d.telemetry.subscribe_flight_mode(),
                         lambda m: m == FlightMode.RETURN_TO_LAUNCH, 3.0, "flight mode RTL")

    fly(scenario)


def test_gimbal_as_mavsdk_examples_gimbal_is_found_taken_and_moved():
    """The calls of MAVSDK-Python's ``examples/gimbal.py``: the gimbal list (gimbal protocol
    v2 discovery: GIMBAL_MANAGER_INFORMATION and GIMBAL_DEVICE_INFORMATION on REQUEST_MESSAGE
    from the autopilot component, as PX4 announces its gimbal), take control, angles once
    (DO_GIMBAL_MANAGER_PITCHYAW), rates streamed (GIMBAL_MANAGER_SET_ATTITUDE), a ROI,
    release. Each move is judged on the gimbal's attitude the vehicle reports
    (GIMBAL_DEVICE_ATTITUDE_STATUS, as MAVSDK decodes it)."""
    async def scenario(d: Drone):
        gimbal = GimbalAsync(d.system)
        try:
            found = await d.wait_for(gimbal.subscribe_gimbal_list(), lambda g: g.gimbals, 10.0,
                                     "a gimbal in MAVSDK's gimbal list")
            item = found.gimbals[0]
            gid = item.gimbal_id
            assert item.gimbal_manager_component_id == 1 and item.gimbal_device_id == 1, item
            assert item.model_name == "simulated gimbal", item

            def pitch_yaw(a):
                return a.euler_angle_forward.pitch_deg, a.euler_angle_forward.yaw_deg

            async def attitude(pred, what, sim_s=3.0):
                return await d.wait_for(gimbal.subscribe_attitude(),
                                        lambda a: a.gimbal_id == gid and pred(*pitch_yaw(a)),
                                        sim_s, what)

            await gimbal.take_control(gid, ControlMode.PRIMARY)
            await d.wait_for(gimbal.subscribe_control_status(),
                             lambda c: c.control_mode == ControlMode.PRIMARY, 3.0,
                             "primary control")
            await gimbal.set_angles(gid, 0, 0, 0, GimbalMode.YAW_FOLLOW, SendMode.ONCE)
            await gimbal.set_angles(gid, 0, -90, 0, GimbalMode.YAW_FOLLOW, SendMode.ONCE)
            await attitude(lambda p, y: abs(p + 90.0) < 1.0, "look down (pitch -90)")
            await gimbal.set_angles(gid, 0, 0, 0, GimbalMode.YAW_FOLLOW, SendMode.ONCE)
            await attitude(lambda p, y: abs(p) < 1.0, "back to horizontal")
            await gimbal.set_angular_rates(gid, 0, 5, 0, GimbalMode.YAW_FOLLOW,
                                           SendMode.STREAM)
            a = await attitude(lambda p, y: p > 15.0, "slowly look up (5 deg/s)", 5.0)
            assert pitch_yaw(a)[0] < 25.0, pitch_yaw(a)
            await gimbal.set_angles(gid, 0, 0, 90, GimbalMode.YAW_FOLLOW, SendMode.ONCE)
            await attitude(lambda p, y: abs(p) < 1.0 and abs(y - 90.0) < 1.0, "look right")
            await gimbal.set_angular_rates(gid, 0, 0, -5, GimbalMode.YAW_FOLLOW,
                                           SendMode.STREAM)
            await attitude(lambda p, y: 65.0 < y < 80.0, "slowly look to the left", 5.0)
            # the example's ROI, on the ground 34 m south and 56 m east of PX4 SITL's home:
            # the gimbal turns to its bearing (the vehicle stands at home, nose north)
            lat, lon = 47.39743832, 8.5463316
            n, e, _ = pymap3d.geodetic2ned(lat, lon, 488.0, d.truth.latitude_deg,
                                           d.truth.longitude_deg, 488.0)
            heading = (await d.telemetry.attitude_euler()).yaw_deg
            bearing = (math.degrees(math.atan2(e, n)) - heading + 180.0) % 360.0 - 180.0
            await gimbal.set_roi_location(gid, lat, lon, 488)
            await attitude(lambda p, y: abs((y - bearing + 180.0) % 360.0 - 180.0) < 2.0,
                           f"look at the ROI (bearing {bearing:.0f} deg)")
            await gimbal.release_control(gid)
            await d.wait_for(gimbal.subscribe_control_status(),
                             lambda c: c.control_mode == ControlMode.NONE, 3.0,
                             "control released")
        finally:
            gimbal.destroy()

    fly(scenario)
