"""Commander unit tests (no process, no MAVLink): commanded speed changes, DO_ORBIT yaw
behaviours, auto-disarm after landing in any mode, PX4 failsafe actions and RTL to rally
points. The vehicle "flies" its S_d exactly (the status fed back is the desired state), so
every test is fast and deterministic; times are simulated seconds.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flightplan.geodesy import ned_to_geodetic
from flightplan.mission import (
    MAV_CMD_DO_CHANGE_SPEED,
    MAV_CMD_NAV_WAYPOINT,
    MAV_FRAME_GLOBAL_RELATIVE_ALT,
    MAV_FRAME_MISSION,
    MissionItem,
)
from flightplan.settings import NavigatorSettings
from vehicle_sim.commander.commander import Commander
from vehicle_sim.commander.navigator import MissionNavigator
from vehicle_sim.commander.orbit import OrbitLimits
from vehicle_sim.commander.settings import FailsafeSettings
from vehicle_sim.commander.types import Mode, OffboardSetpoint, VehicleStatus

HOME = (47.3977, 8.5456, 488.0)
BLOCK = 10                      # controller cycles (10 ms) per commander block


def make_commander(**settings) -> Commander:
    """A commander whose settings are the defaults with ``settings`` (fields of either the
    navigator or the failsafe settings) replaced."""
    nav = NavigatorSettings()._replace(
        **{k: v for k, v in settings.items() if k in NavigatorSettings._fields})
    fs = dataclasses.replace(FailsafeSettings(), **{
        k: v for k, v in settings.items() if k not in NavigatorSettings._fields})

    def factory(items, home, s):
        return MissionNavigator(items, home[0], home[1], home[2], s)

    return Commander(HOME, lambda: nav, factory, lambda: fs)


class Flight:
    """Feeds the commander a vehicle that is exactly where its S_d says."""

    def __init__(self, c: Commander, pos=(0.0, 0.0, 0.0), yaw: float = 0.0) -> None:
        self.c = c
        self.t = 0.0
        self.pos = np.array(pos, dtype=float)
        self.vel = np.zeros(3)
        self.yaw = yaw
        self.on_ground = self.pos[2] >= 0.0
        self.battery = 1.0
        self.hb_t: float | None = None       # last GCS heartbeat (sim s); wall = sim here
        self.log: list[tuple[float, np.ndarray, np.ndarray, float]] = []
        self.status()

    def status(self) -> VehicleStatus:
        st = VehicleStatus(t_s=self.t, pos_ned=self.pos.copy(), vel_ned=self.vel.copy(),
                           yaw_rad=self.yaw, on_ground=self.on_ground, estimator_ok=True,
                           battery_remaining=self.battery, wall_s=self.t)
        if self.hb_t is not None:
            st.gcs_heartbeat_t_s = st.gcs_heartbeat_wall_s = self.hb_t
        self.c.update_status(st)
        self.c.status = st
        return st

    def run(self, seconds: float, heartbeat: bool = False, offboard: OffboardSetpoint | None = None
            ) -> None:
        end = self.t + seconds
        while self.t < end - 1e-9:
            if heartbeat:
                self.hb_t = self.t
            if offboard is not None:
                offboard.t_s = offboard.wall_s = self.t
                self.c.offboard_setpoint(offboard)
            self.status()
            t = self.t + np.arange(BLOCK) * 0.01
            sd, _ = self.c.sample(t)
            for i in range(BLOCK):
                self.log.append((float(t[i]), sd.pos_ned[i].copy(), sd.vel_ned[i].copy(),
                                 float(sd.yaw_rad[i])))
            self.t += BLOCK * 0.01
            if self.c.armed:
                self.pos = sd.pos_ned[-1].copy()
                self.vel = sd.vel_ned[-1].copy()
                self.yaw = float(sd.yaw_rad[-1])
            if self.pos[2] >= 0.0:
                self.pos[2] = 0.0
                self.vel[:] = 0.0
            self.on_ground = self.pos[2] >= -0.01

    def hspeed(self) -> np.ndarray:
        return np.array([math.hypot(v[0], v[1]) for _, _, v, _ in self.log])

    def times(self) -> np.ndarray:
        return np.array([t for t, _, _, _ in self.log])


def airborne(alt: float = 10.0, yaw: float = 0.0, **settings) -> tuple[Commander, Flight]:
    """A commander armed and holding at ``alt`` m (after a takeoff)."""
    c = make_commander(**settings)
    f = Flight(c)
    assert c.arm()[0].value == "accepted"
    c.takeoff(alt)
    f.run(alt / 2.0 + 8.0)
    assert c.mode == Mode.HOLD and abs(f.pos[2] + alt) < 0.1
    f.yaw = yaw
    f.status()
    return c, f


def wp(seq: int, n: float, e: float, alt: float = 10.0) -> MissionItem:
    lat, lon, _ = ned_to_geodetic(n, e, 0.0, *HOME)
    return MissionItem(seq, MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL_RELATIVE_ALT, 0, 0, 0,
                       math.nan, lat, lon, alt)


def speed_item(seq: int, v: float) -> MissionItem:
    return MissionItem(seq, MAV_CMD_DO_CHANGE_SPEED, MAV_FRAME_MISSION, 1, v, -1, 0, 0, 0, 0)


def assert_ramped(f: Flight, t_from: float, v_to: float, t_alter: float = 3.0) -> None:
    """From ``t_from`` the S_d speed moves to ``v_to`` without a step and gets there within
    t_alter (plus a block)."""
    t, v = f.times(), f.hspeed()
    m = t >= t_from
    assert np.max(np.abs(np.diff(v[m]))) < 0.1, "speed stepped instead of ramping"
    at = (t >= t_from + t_alter + 0.2) & (t < t_from + t_alter + 2.0)
    assert np.allclose(v[at], v_to, atol=0.02), (v[at].min(), v[at].max())


# --- 1. DO_CHANGE_SPEED as a command ------------------------------------------------------
@pytest.mark.parametrize("v_new", [9.0, 2.0])
def test_change_speed_during_goto_ramps_to_the_new_speed(v_new):
    c, f = airborne()
    c.reposition(np.array([300.0, 0.0, -10.0]), None)
    f.run(8.0)
    assert f.hspeed()[-1] == pytest.approx(5.0, abs=0.01)
    t0 = f.t
    assert c.change_speed(1, v_new)[0].value == "accepted"
    f.run(6.0)
    assert_ramped(f, t0, v_new)
    # the goto still ends at its target, at rest
    f.run(300.0 / v_new)
    assert np.allclose(f.pos, [300.0, 0.0, -10.0], atol=0.01)
    assert f.hspeed()[-1] < 0.01


def test_change_speed_in_mission_changes_this_and_later_legs_until_a_speed_item():
    c, f = airborne()
    c.set_mission([wp(0, 120, 0), wp(1, 120, 120), speed_item(2, 3.0), wp(3, 0, 120)])
    c.set_mode(Mode.MISSION)
    f.run(10.0)
    assert f.hspeed()[-1] == pytest.approx(5.0, abs=0.01)
    t0 = f.t
    c.change_speed(1, 8.0)
    f.run(6.0)
    assert_ramped(f, t0, 8.0)
    # the next leg (120 m east) cruises at 8 m/s
    while c.mission_current < 1:
        f.run(1.0)
    f.run(8.0)
    assert f.hspeed()[-1] == pytest.approx(8.0, abs=0.01)
    # after the DO_CHANGE_SPEED item, its 3 m/s
    while c.mission_current < 3:
        f.run(1.0)
    f.run(8.0)
    assert f.hspeed()[-1] == pytest.approx(3.0, abs=0.01)


def test_change_speed_in_mission_other_types_only_from_the_next_leg():
    """PX4 ignores p1 for storing, but acts at once only for p1 = 1 (ground speed): a climb
    speed type (2) of 8 m/s leaves the leg under way at 5 m/s and the next leg cruises at 8."""
    c, f = airborne()
    c.set_mission([wp(0, 120, 0), wp(1, 120, 120)])
    c.set_mode(Mode.MISSION)
    f.run(10.0)
    assert c.change_speed(2, 8.0)[0].value == "accepted"
    f.run(6.0)
    assert f.hspeed()[-1] == pytest.approx(5.0, abs=0.01)
    while c.mission_current < 1:
        f.run(1.0)
    f.run(8.0)
    assert f.hspeed()[-1] == pytest.approx(8.0, abs=0.01)


@pytest.mark.parametrize("speed_type", [0, 2, 3, 7, math.nan])
def test_change_speed_any_type_is_accepted_and_stored_for_the_next_goto(speed_type):
    """Today's refusals (an unknown type, a speed type that is not 1) are PX4's ACCEPTED with
    no immediate effect: the goto under way keeps 5 m/s, the next goto in HOLD flies 3."""
    c, f = airborne()
    c.reposition(np.array([100.0, 0.0, -10.0]), None)
    f.run(8.0)
    assert c.change_speed(speed_type, 3.0)[0].value == "accepted"
    f.run(2.0)
    assert f.hspeed()[-1] == pytest.approx(5.0, abs=0.01)
    c.reposition(np.array([100.0, 200.0, -10.0]), None)
    f.run(25.0)
    assert f.hspeed()[-1] == pytest.approx(3.0, abs=0.01)


def test_change_speed_zero_or_negative_resets_without_acting_at_once():
    """p2 <= 0 (-1, -2 alike: PX4 reads -1 as "reset") goes back to MPC_XY_CRUISE for the next
    goto; the goto under way keeps its speed (no immediate effect without p2 > 0)."""
    c, f = airborne()
    c.reposition(np.array([300.0, 0.0, -10.0]), None)
    f.run(8.0)
    c.change_speed(1, 9.0)
    f.run(6.0)
    assert f.hspeed()[-1] == pytest.approx(9.0, abs=0.01)
    for p2 in (-1.0, -2.0, 0.0):
        assert c.change_speed(1, p2)[0].value == "accepted"
    f.run(2.0)
    assert f.hspeed()[-1] == pytest.approx(9.0, abs=0.01)
    c.reposition(np.array([300.0, 300.0, -10.0]), None)
    f.run(25.0)
    assert f.hspeed()[-1] == pytest.approx(5.0, abs=0.01)


def test_change_speed_in_orbit_has_no_effect():
    """PX4's orbit task ignores DO_CHANGE_SPEED (FlightTaskOrbit derives from the manual
    altitude task); its speed comes from DO_ORBIT p2 only."""
    c, f = airborne()
    c.orbit(20.0, 3.0, 0, np.array([0.0, 20.0]), -10.0)
    f.run(25.0)
    assert f.hspeed()[-1] == pytest.approx(3.0, abs=0.01)
    c.change_speed(1, 4.5)
    f.run(6.0)
    assert f.hspeed()[-1] == pytest.approx(3.0, abs=0.01)


def test_commanded_speed_ends_with_its_mode():
    c, f = airborne()
    c.change_speed(1, 9.0)
    c.rtl()                                  # a new mode: back to MPC_XY_CRUISE (5 m/s)
    c.set_mode(Mode.HOLD)
    c.reposition(np.array([100.0, 0.0, -10.0]), None)
    f.run(10.0)
    assert f.hspeed()[-1] == pytest.approx(5.0, abs=0.01)


# --- 2. DO_ORBIT yaw behaviours -----------------------------------------------------------
@pytest.mark.parametrize("behaviour", [0, 1, 2, 3, 4])
def test_orbit_yaw_behaviours(behaviour):
    yaw0 = 1.0                               # the heading when DO_ORBIT arrives (not north)
    c, f = airborne(yaw=yaw0)
    centre = np.array([0.0, 15.0, -10.0])    # the vehicle starts on the circle (r = 15)
    c.orbit(15.0, 3.0, behaviour, centre[:2], centre[2])
    f.run(20.0)
    for t, pos, vel, yaw in f.log[-300:]:
        to_centre = math.atan2(centre[1] - pos[1], centre[0] - pos[0])
        along = math.atan2(vel[1], vel[0])
        want = {0: to_centre, 1: yaw0, 2: yaw0, 3: along, 4: yaw0}[behaviour]
        assert abs(math.remainder(yaw - want, 2 * math.pi)) < 1e-6, (behaviour, t, yaw, want)


def bearing_deg(pos, centre) -> float:
    return math.degrees(math.atan2(pos[1] - centre[1], pos[0] - centre[0]))


def circle_log(f: Flight, seconds: float, centre) -> tuple[np.ndarray, np.ndarray]:
    """Radius (m) and unwrapped bearing (deg, increasing = clockwise seen from above) of the
    S_d around ``centre`` over the last ``seconds``."""
    rows = [(math.hypot(p[0] - centre[0], p[1] - centre[1]), bearing_deg(p, centre))
            for t, p, _, _ in f.log if t >= f.t - seconds]
    r, b = np.array(rows).T
    return r, np.degrees(np.unwrap(np.radians(b)))


def test_orbit_with_nothing_given_circles_1m_at_1mps_around_where_it_was():
    """PX4 FlightTaskOrbit::activate: radius 1 m, 1 m/s clockwise, the centre where the
    vehicle is; all-NaN params keep those."""
    c, f = airborne()
    here = f.pos.copy()
    assert c.orbit(math.nan, math.nan, math.nan, None, None)[0].value == "accepted"
    assert c.mode == Mode.ORBIT
    f.run(20.0)
    r, b = circle_log(f, 6.0, here)
    assert np.allclose(r, 1.0, atol=0.01)
    assert f.hspeed()[-1] == pytest.approx(1.0, abs=0.01)
    assert b[-1] > b[0]                                   # clockwise
    assert abs(f.pos[2] - here[2]) < 0.01


def test_orbit_nan_keeps_the_radius_and_centre_and_a_new_speed_ramps_on_the_circle():
    c, f = airborne()
    centre = np.array([0.0, 20.0])
    c.orbit(20.0, 3.0, 0, centre, -10.0)
    f.run(30.0)
    t0 = f.t
    c.orbit(math.nan, 4.0, math.nan, None, None)          # only the speed
    f.run(8.0)
    assert_ramped(f, t0, 4.0)
    r, _ = circle_log(f, 8.0, centre)
    assert np.allclose(r, 20.0, atol=0.01), "left the circle for a speed change"


@pytest.mark.parametrize("radius", [0.0, 0.5, -0.5, 1500.0])
def test_orbit_radius_out_of_limits_is_accepted_not_flown_and_the_vehicle_stays(radius):
    """PX4: the ACK is ACCEPTED, then "Orbit radius limit exceeded" and FlightModeManager
    switches to its failsafe task, which stays where the vehicle is, still in ORBIT."""
    c, f = airborne()
    c.reposition(np.array([100.0, 0.0, -10.0]), None)
    f.run(8.0)                                            # at 5 m/s north
    assert c.orbit(radius, 3.0, 0, np.array([0.0, 30.0]), -10.0)[0].value == "accepted"
    assert "Orbit radius limit exceeded" in texts(c)
    assert c.mode == Mode.ORBIT
    f.run(10.0)
    assert f.hspeed()[-1] < 0.01
    stop = f.pos.copy()
    f.run(5.0)
    assert np.allclose(f.pos, stop, atol=0.01)
    # the next DO_ORBIT starts afresh (radius 1 m around where it is now)
    c.orbit(math.nan, math.nan, math.nan, None, None)
    f.run(20.0)
    r, _ = circle_log(f, 5.0, stop)
    assert np.allclose(r, 1.0, atol=0.02)


def test_orbit_radius_limit_is_mc_orbit_rad_max():
    c, f = airborne()
    lim = OrbitLimits(radius_max_m=50.0)
    c.orbit(60.0, 3.0, 0, np.array([0.0, 60.0]), -10.0, lim)
    assert "Orbit radius limit exceeded" in texts(c)
    c.orbit(50.0, 3.0, 0, np.array([0.0, 50.0]), -10.0, lim)
    f.run(40.0)
    r, _ = circle_log(f, 5.0, (0.0, 50.0))
    assert np.allclose(r, 50.0, atol=0.01)


@pytest.mark.parametrize("radius, speed, want", [(10.0, 8.0, math.sqrt(20.0)),
                                                 (1000.0, 15.0, 12.0), (200.0, 15.0, 12.0)])
def test_orbit_speed_is_clamped_to_mpc_xy_vel_max_and_the_centripetal_limit(radius, speed,
                                                                             want):
    """v clamped to MPC_XY_VEL_MAX (12 m/s) and below sqrt(2 m/s^2 * r)."""
    c, f = airborne()
    c.orbit(radius, speed, 0, np.array([0.0, radius]), -10.0)
    f.run(radius / 3.0 + 15.0)
    assert f.hspeed()[-1] == pytest.approx(want, abs=0.01)


def test_orbit_negative_speed_reverses_the_direction():
    c, f = airborne()
    centre = np.array([0.0, 15.0])
    c.orbit(15.0, -3.0, 0, centre, -10.0)                 # + radius, - speed
    f.run(15.0)
    _, b = circle_log(f, 5.0, centre)
    assert b[-1] < b[0] - 30.0                            # counter-clockwise
    c2, f2 = airborne()
    c2.orbit(-15.0, 3.0, 0, centre, -10.0)                # - radius: counter-clockwise too
    f2.run(15.0)
    _, b2 = circle_log(f2, 5.0, centre)
    assert b2[-1] < b2[0] - 30.0


def test_orbit_approach_flies_to_the_nearest_circle_point_nose_to_the_centre():
    """Off the circle PX4 first flies straight to its nearest point, at the centre's altitude,
    nose toward the centre whatever the yaw behaviour; then the behaviour applies."""
    c, f = airborne(yaw=1.0)
    centre = np.array([60.0, 0.0])
    c.orbit(10.0, 2.0, 1, centre, -20.0)                  # hold initial heading (1.0 rad)
    f.run(4.0)
    assert abs(math.remainder(f.yaw - 0.0, 2 * math.pi)) < 0.05   # nose north, at the centre
    f.run(40.0)
    assert abs(f.pos[2] + 20.0) < 0.01                    # the centre's altitude
    r, _ = circle_log(f, 10.0, centre)
    assert np.allclose(r, 10.0, atol=0.01)
    assert abs(math.remainder(f.yaw - 1.0, 2 * math.pi)) < 1e-6


# --- 3. auto-disarm after landing in every mode --------------------------------------------
def descend_offboard(c: Commander, f: Flight) -> None:
    sp = OffboardSetpoint(vel=np.array([0.0, 0.0, 1.0]))
    f.run(0.5, offboard=sp)
    assert c.set_mode(Mode.OFFBOARD)[0].value == "accepted"
    f.run(14.0, offboard=sp)                 # 10 m at 1 m/s, then on the ground


def test_auto_disarm_after_landing_in_offboard():
    c, f = airborne()
    descend_offboard(c, f)
    assert f.on_ground and not c.armed, "still armed on the ground in offboard"


def test_auto_disarm_after_landing_in_hold_by_goto_to_the_ground():
    c, f = airborne()
    c.reposition(np.array([5.0, 0.0, 0.0]), None)
    f.run(15.0)
    assert f.on_ground and c.mode == Mode.HOLD and not c.armed


def test_auto_disarm_after_landing_off_and_preflight_disarm_any_mode():
    c, f = airborne(disarm_land_s=0.0)
    descend_offboard(c, f)
    assert f.on_ground and c.armed           # COM_DISARM_LAND <= 0: off
    # armed on the ground in OFFBOARD without taking off: COM_DISARM_PRFLT (10 s)
    c = make_commander()
    f = Flight(c)
    sp = OffboardSetpoint(pos=np.array([0.0, 0.0, 0.0]))
    f.run(0.5, offboard=sp)
    c.set_mode(Mode.OFFBOARD)
    c.arm()
    f.run(9.0, offboard=sp)
    assert c.armed
    f.run(2.0, offboard=sp)
    assert not c.armed, "no pre-flight auto-disarm in offboard"


# --- 4. failsafes -------------------------------------------------------------------------
def texts(c: Commander) -> list[str]:
    return [e.text for e in c.events if e.kind == "text"]


def test_datalink_loss_hold_resumes_the_mission_when_the_link_returns():
    c, f = airborne(dl_loss_action=1, dl_loss_timeout_s=5.0)
    c.set_mission([wp(0, 200, 0), wp(1, 0, 0)])
    c.set_mode(Mode.MISSION)
    f.run(4.0, heartbeat=True)
    assert c.mode == Mode.MISSION
    f.run(6.0)                               # no GCS heartbeat for > COM_DL_LOSS_T
    assert c.mode == Mode.HOLD
    assert any("GCS connection lost" in t for t in texts(c))
    n_held = f.pos[0]
    f.run(3.0)
    assert abs(f.pos[0] - n_held) < 3.0      # braking, then holding
    f.run(1.0, heartbeat=True)
    assert any("GCS connection regained" in t for t in texts(c))
    assert c.mode == Mode.MISSION            # PX4 v1.14/v1.15: Hold clears, mission resumes
    f.run(5.0, heartbeat=True)
    assert f.pos[0] > n_held + 10.0


def test_datalink_loss_return_stays_after_the_link_returns():
    c, f = airborne(dl_loss_action=2, dl_loss_timeout_s=5.0)
    f.run(1.0, heartbeat=True)
    f.run(7.0)
    assert c.mode == Mode.RTL
    f.run(2.0, heartbeat=True)
    assert c.mode == Mode.RTL


def test_datalink_never_seen_is_never_lost():
    c, f = airborne(dl_loss_action=3, dl_loss_timeout_s=5.0)
    f.run(20.0)
    assert c.mode == Mode.HOLD
    assert not any("GCS connection" in t for t in texts(c))


def test_datalink_loss_is_ignored_in_land_and_terminate_disarms():
    c, f = airborne(dl_loss_action=2, dl_loss_timeout_s=5.0)
    f.run(1.0, heartbeat=True)
    c.land()
    f.run(7.0)
    assert c.mode == Mode.LAND
    c, f = airborne(dl_loss_action=5, dl_loss_timeout_s=5.0)
    f.run(1.0, heartbeat=True)
    f.run(7.0)
    assert not c.armed                       # 5: terminate


def test_low_battery_actions_follow_px4_numbering():
    # COM_LOW_BAT_ACT 3: LOW warns, CRITICAL returns, EMERGENCY lands
    c, f = airborne(low_bat_action=3)
    f.battery = 0.12
    f.run(0.5)
    assert c.mode == Mode.HOLD and any("Battery low" in t for t in texts(c))
    f.battery = 0.06
    f.run(0.5)
    assert c.mode == Mode.RTL
    f.battery = 0.04                         # below BAT_EMERGEN_THR (0.05)
    f.run(0.5)
    assert c.mode == Mode.LAND
    # 2: land at critical
    c, f = airborne(low_bat_action=2)
    f.battery = 0.06
    f.run(0.5)
    assert c.mode == Mode.LAND
    # 0: warnings only
    c, f = airborne(low_bat_action=0)
    f.battery = 0.04
    f.run(0.5)
    assert c.mode == Mode.HOLD and any("Battery" in t for t in texts(c))


def test_geofence_action_numbering():
    for gf_action, want in ((2, Mode.HOLD), (3, Mode.RTL), (5, Mode.LAND)):
        c, f = airborne(gf_action=gf_action, gf_max_hor_dist_m=20.0)
        c.reposition(np.array([40.0, 0.0, -10.0]), None)
        f.run(8.0)
        assert c.mode == want, gf_action
    c, f = airborne(gf_action=4, gf_max_hor_dist_m=20.0)      # 4: terminate
    c.reposition(np.array([40.0, 0.0, -10.0]), None)
    f.run(8.0)
    assert not c.armed


@pytest.mark.parametrize("action, want", [(0, Mode.POSCTL), (3, Mode.RTL), (4, Mode.LAND),
                                          (5, Mode.HOLD)])
def test_offboard_loss_action_and_return_to_offboard(action, want):
    c, f = airborne(of_loss_action=action)
    sp = OffboardSetpoint(pos=np.array([0.0, 0.0, -10.0]))
    f.run(0.5, offboard=sp)
    c.set_mode(Mode.OFFBOARD)
    f.run(2.0, offboard=sp)
    f.run(2.0)                               # setpoints stop: COM_OF_LOSS_T = 1 s
    assert c.mode == want
    f.run(1.0, offboard=sp)                  # they resume: a mode fallback clears (PX4)
    assert c.mode == Mode.OFFBOARD


# --- 5. RTL to the nearest rally point -----------------------------------------------------
def rally(n: float, e: float) -> MissionItem:
    lat, lon, _ = ned_to_geodetic(n, e, 0.0, *HOME)
    return MissionItem(0, 5100, MAV_FRAME_GLOBAL_RELATIVE_ALT, 0, 0, 0, 0, lat, lon, 15.0)


def test_rtl_goes_to_the_closest_rally_point():
    c, f = airborne()
    c.rally_points = [rally(80.0, 0.0), rally(0.0, -60.0), rally(5.0, 5.0)]
    c.reposition(np.array([70.0, 10.0, -10.0]), None)
    f.run(25.0)
    c.rtl()
    f.run(80.0)
    assert f.on_ground
    assert f.pos[0] == pytest.approx(80.0, abs=0.05) and f.pos[1] == pytest.approx(0.0, abs=0.05)


def test_rtl_goes_home_when_it_is_closer_or_the_rally_point_is_near_home():
    c, f = airborne()
    c.rally_points = [rally(80.0, 0.0), rally(8.0, 0.0)]   # 8 m from home: ignored
    c.reposition(np.array([30.0, 0.0, -10.0]), None)
    f.run(15.0)
    c.rtl()
    f.run(80.0)
    assert f.on_ground and math.hypot(f.pos[0], f.pos[1]) < 0.05


def test_arming_again_in_offboard_after_an_auto_disarm_flies_the_setpoints():
    c, f = airborne()
    descend_offboard(c, f)
    assert not c.armed and c.mode == Mode.OFFBOARD
    sp = OffboardSetpoint(pos=np.array([0.0, 0.0, -5.0]))
    f.run(0.5, offboard=sp)
    assert c.arm()[0].value == "accepted"
    f.run(8.0, offboard=sp)
    assert c.armed and f.pos[2] == pytest.approx(-5.0, abs=0.01)


def test_a_mode_command_ends_a_failsafe_that_could_clear():
    c, f = airborne(of_loss_action=5)
    sp = OffboardSetpoint(pos=np.array([0.0, 0.0, -10.0]))
    f.run(0.5, offboard=sp)
    c.set_mode(Mode.OFFBOARD)
    f.run(2.0, offboard=sp)
    f.run(2.0)
    assert c.mode == Mode.HOLD
    c.set_mode(Mode.HOLD)                    # the same mode, commanded: PX4 counts it
    f.run(1.0, offboard=sp)
    assert c.mode == Mode.HOLD


# --- 6. faults (issue 10): offboard second stage, position loss, geofence timing, action 0 --
def in_offboard(**settings) -> tuple[Commander, Flight, OffboardSetpoint]:
    """Airborne, in OFFBOARD on a stream of position setpoints for a second."""
    c, f = airborne(**settings)
    sp = OffboardSetpoint(pos=np.array([0.0, 0.0, -10.0]))
    f.run(0.5, offboard=sp)
    assert c.set_mode(Mode.OFFBOARD)[0].value == "accepted"
    f.run(1.0, offboard=sp)
    return c, f, sp


def test_offboard_hold_fallback_lands_after_com_obl_land_t_and_stays_landing():
    c, f, sp = in_offboard(of_loss_land_s=3.0)
    f.run(1.2)                                   # COM_OF_LOSS_T 1 s: position hold
    assert c.mode == Mode.POSCTL
    f.run(2.7)
    assert c.mode == Mode.POSCTL                 # 3 s in the hold not yet over
    f.run(0.5)
    assert c.mode == Mode.LAND
    assert any("still lost, landing" in e.text for e in c.events)
    f.run(1.0, offboard=sp)                      # a land of the second stage does not clear
    assert c.mode == Mode.LAND


def test_offboard_hold_fallback_without_com_obl_land_t_holds_on():
    c, f, _ = in_offboard(of_loss_land_s=0.0)
    f.run(30.0)
    assert c.mode == Mode.POSCTL


def test_position_loss_descends_level_and_clears_back_to_the_mode():
    c, f = airborne()
    c.set_mode(Mode.HOLD)
    st = c.status
    lost = dataclasses.replace(st, position_aided=False)
    c.update_status(lost)
    assert c.mode == Mode.LAND and c.failsafe == "position"
    roll, pitch, yaw, thrust = c.attitude_override()
    assert roll == pitch == 0.0 and yaw == st.yaw_rad
    assert thrust < 0.5                          # not sinking yet: less than hover thrust
    sinking = dataclasses.replace(lost, vel_ned=np.array([3.0, 0.0, 0.7]))
    c.update_status(sinking)
    assert c.attitude_override()[3] == pytest.approx(0.5)    # at MPC_LAND_SPEED: hover
    c.update_status(dataclasses.replace(st, t_s=st.t_s + 1.0))
    assert c.mode == Mode.HOLD and c.attitude_override() is None
    assert [e.text for e in c.events if "position" in e.text.lower()][-2:] == [
        "Failsafe: no position estimate, descending", "Position estimate regained"]


def test_position_uncertainty_over_com_pos_fs_eph_is_a_loss():
    c, f = airborne(pos_fs_eph_m=5.0)
    c.update_status(dataclasses.replace(c.status, position_eph_m=4.9))
    assert c.mode == Mode.HOLD
    c.update_status(dataclasses.replace(c.status, position_eph_m=5.1))
    assert c.mode == Mode.LAND


def test_geofence_acts_in_the_block_that_sees_the_breach():
    c, f = airborne(gf_action=3, gf_max_hor_dist_m=20.0)
    c.update_status(dataclasses.replace(c.status, pos_ned=np.array([19.9, 0.0, -10.0])))
    assert c.mode == Mode.HOLD
    c.update_status(dataclasses.replace(c.status, pos_ned=np.array([20.1, 0.0, -10.0])))
    assert c.mode == Mode.RTL


def test_action_params_zero_change_no_mode_and_gf_action_0_is_silent():
    c, f = airborne(gf_action=0, gf_max_hor_dist_m=20.0, low_bat_action=0, dl_loss_action=0,
                    dl_loss_timeout_s=5.0)
    n = len(c.events)
    c.update_status(dataclasses.replace(c.status, pos_ned=np.array([30.0, 0.0, -10.0])))
    f.hb_t = f.t
    f.run(1.0)
    f.battery = 0.04                             # emergency
    f.run(8.0)                                   # and the GCS silent for longer than 5 s
    texts = [e.text for e in list(c.events)[n:]]
    assert c.mode == Mode.HOLD and c.armed
    assert "Battery dangerously low" in texts
    assert any(t.startswith("GCS connection lost") for t in texts)
    assert not any("Geofence" in t for t in texts)


def test_without_a_position_only_descend_can_run():
    c, f = airborne()
    lost = dataclasses.replace(c.status, position_aided=False)
    c.update_status(lost)
    assert c.mode == Mode.LAND
    for call in (lambda: c.set_mode(Mode.MISSION), lambda: c.set_mode(Mode.HOLD), c.rtl,
                 lambda: c.reposition(np.array([10.0, 0.0, -10.0]), None),
                 lambda: c.orbit(10.0, 3.0, 0, np.array([10.0, 0.0]), -10.0)):
        res, text = call()
        assert res.value == "temporarily_rejected" and "no position estimate" in text
    assert c.land()[0].value == "accepted" and c.mode == Mode.LAND
    assert c.attitude_override() is not None             # still the level Descend
    c.update_status(dataclasses.replace(lost, position_aided=True, t_s=lost.t_s + 0.1))
    assert c.mode == Mode.HOLD                           # the refused commands left it so
