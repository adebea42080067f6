"""Mode switches at speed (issue 7): every trajectory started in flight brakes from the
current S_d state, so S_d stays on the vehicle and the vehicle never swings back.

Unit tests of the brake segment, then headless flights: the flight stack (``core.FlightCore``,
estimator in the loop) driven by the ``Commander`` as ``process.VehicleProcess.step_block``
does, without MAVLink, deterministic (seeded). The vehicle flies at 5 m/s on a line or an
orbit, a mode is commanded, and through the switch
* |S_d - estimated position| stays under 0.5 m,
* the position along the direction of flight at the switch never falls back by more than
  0.2 m below its running maximum before the vehicle has stopped (no swing back).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink

from flightplan import trajectory, transition
from flightplan.geodesy import DEFAULT_HOME
from flightplan.mission import MissionItem
from flightplan.settings import NavigatorSettings
from vehicle_sim.autopilot.core import CONTROL_DT_S, FlightCore, sd_rows
from vehicle_sim.commander.commander import Commander
from vehicle_sim.commander.navigator import MissionNavigator
from vehicle_sim.commander.settings import FailsafeSettings
from vehicle_sim.commander.types import ManualInput, Mode, OffboardSetpoint, VehicleStatus

ALT_M = 10.0
SPEED_MPS = 5.0
SD_ERR_MAX_M = 0.5
SWING_TOL_M = 0.2


# ------------------------------------------------------------------------------- unit tests
@pytest.mark.parametrize("ramp", ["cos", "x3", "jerk", "x", "jump"])
def test_brake_is_continuous_monotonic_and_within_the_ramp_limit(ramp):
    v0, a0 = np.array([5.0, 0.0, 0.0]), np.array([0.0, 25.0 / 15.0, 0.0])   # on a circle
    b = transition.plan_brake([1.0, 2.0, -10.0], v0, a0, 0.3, 1.0 / 3.0, ramp, 5.0, 3.0)
    a_lim, _ = transition.brake_limits(ramp, 5.0, 3.0)
    t = np.linspace(0.0, b.duration_s, 2001)
    st = b.sample(t)
    # starts at the given state, ends at rest at its end point
    assert np.allclose(st.pos_ned[0], [1.0, 2.0, -10.0])
    assert np.allclose(st.vel_ned[0], v0) and np.allclose(st.acc_ned[0], a0)
    assert st.yaw_rate_radps[0] == pytest.approx(1.0 / 3.0)
    assert np.allclose(st.vel_ned[-1], 0.0, atol=1e-6) and np.allclose(st.acc_ned[-1], 0.0,
                                                                       atol=1e-6)
    end = b.sample(np.array([b.duration_s, b.duration_s + 5.0]))
    assert np.allclose(end.pos_ned, b.end_position_ned) and np.allclose(end.vel_ned, 0.0)
    # velocity is the derivative of position, acceleration that of velocity (closed form)
    dt = np.diff(t)[:, None]
    assert np.max(np.abs(np.diff(st.pos_ned, axis=0) / dt
                         - 0.5 * (st.vel_ned[1:] + st.vel_ned[:-1]))) < 1e-4
    assert np.max(np.abs(np.diff(st.vel_ned, axis=0) / dt
                         - 0.5 * (st.acc_ned[1:] + st.acc_ned[:-1]))) < 1e-3
    # acceleration continuous (no step between samples), within the ramp's peak (or |a0|)
    assert np.max(np.abs(np.diff(st.acc_ned, axis=0))) < 0.02
    assert np.max(np.linalg.norm(st.acc_ned, axis=1)) <= max(a_lim, 25.0 / 15.0) + 1e-6
    # never backwards along the initial direction
    assert np.min(st.vel_ned[:, 0]) >= 0.0
    assert np.all(np.diff(st.pos_ned[:, 0]) >= -1e-12)


def test_brake_from_rest_is_none_and_a_hover_start_is_unchanged():
    assert transition.plan_brake([0, 0, -5], [0.01, 0, 0], [0, 0, 0.01], 0.0, 0.0, "cos", 5,
                                 3) is None
    b = transition.plan_brake([0, 0, -5], [0.0, 0.0, 0.0], [0.0, 0.0, 0.5], 0.0, 0.0, "cos", 5, 3)
    assert b is not None and b.duration_s > 0
    assert transition.with_lead_in(None, []) == []


def test_straight_brake_at_cruise_speed_takes_t_alter():
    b = transition.plan_brake([0, 0, -5], [0.0, 5.0, 0.0], [0, 0, 0], 0.0, 0.0, "cos", 5.0, 3.0)
    assert b.duration_s == pytest.approx(3.0, rel=1e-6)
    # distance of a cos ramp down from 5 m/s over 3 s: 5 * 3 * R(1) = 7.5 m
    assert b.end_position_ned == pytest.approx([0.0, 7.5, -5.0])


def test_brake_rejects_bad_input_by_name():
    with pytest.raises(ValueError, match="vel_ned"):
        transition.plan_brake([0, 0, 0], [1, float("nan"), 0], [0, 0, 0], 0, 0, "cos", 5, 3)
    with pytest.raises(ValueError, match="ramp"):
        transition.plan_brake([0, 0, 0], [1, 0, 0], [0, 0, 0], 0, 0, "nope", 5, 3)


# --------------------------------------------------------------------------- headless flight
class Flight:
    """Commander + FlightCore stepped like ``VehicleProcess.step_block`` (20 ms blocks)."""

    def __init__(self, seed: int = 0, sensing: str = "ideal") -> None:
        self.core = FlightCore((0.0, 0.0, 0.0), 0.0, controller="feedforward", sensing=sensing,
                               seed=seed, home=DEFAULT_HOME)
        self.nav = NavigatorSettings()
        self.failsafe = FailsafeSettings()
        self.cmd = Commander(DEFAULT_HOME, lambda: self.nav, self._navigator,
                             lambda: self.failsafe)
        self.log: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        self.true_log: list[np.ndarray] = []
        self.offboard_vel: np.ndarray | None = None
        self.sticks: ManualInput | None = None     # streamed as MANUAL_CONTROL would be
        self.cmd.status = self.status()

    @staticmethod
    def _navigator(items, home, settings):
        return MissionNavigator(items, home[0], home[1], home[2], settings)

    def status(self) -> VehicleStatus:
        c = self.core
        return VehicleStatus(t_s=c.t_s, pos_ned=c.position_ned(), vel_ned=c.velocity_ned(),
                             yaw_rad=float(c.euler()[2]), on_ground=c.on_ground(),
                             estimator_ok=c.estimator_converged(), wall_s=c.t_s)

    def step(self, n: int = 2) -> None:
        c, core = self.cmd, self.core
        st = self.status()
        if self.offboard_vel is not None:
            c.offboard_setpoint(OffboardSetpoint(vel=self.offboard_vel.copy(), t_s=st.t_s,
                                                 wall_s=st.t_s))
        if self.sticks is not None:
            c.manual_control_input(dataclasses.replace(self.sticks, t_s=st.t_s, wall_s=st.t_s))
        c.update_status(st)
        t = (core.cycle + np.arange(n)) * CONTROL_DT_S
        sd, resting = c.sample(t)
        self.log.append((st.t_s, sd.pos_ned[0].copy(), st.pos_ned, st.vel_ned))
        self.true_log.append(core.true_position_ned())
        rows = sd_rows(sd.pos_ned, sd.vel_ned, sd.acc_ned, sd.yaw_rad, sd.yaw_rate_radps)
        core.advance(rows, armed=c.armed, reset_integrators=resting)
        c.status = self.status()

    def fly(self, seconds: float, until=None) -> bool:
        t_end = self.core.t_s + seconds
        while self.core.t_s < t_end:
            self.step()
            if until is not None and until():
                return True
        return until is None

    def take_off(self) -> None:
        assert self.fly(30.0, self.core.estimator_converged)
        assert self.cmd.arm()[0].value == "accepted"
        assert self.cmd.takeoff(ALT_M)[0].value == "accepted"
        assert self.fly(40.0, lambda: self.cmd.mode == Mode.HOLD)
        self.fly(2.0)

    def speed(self) -> float:
        return float(np.linalg.norm(self.core.velocity_ned()[:2]))

    def cruise_on_line(self) -> None:
        """At 5 m/s due north, about 40 m into a long line."""
        p = self.cmd.status.pos_ned
        self.cmd.reposition(np.array([p[0] + 200.0, p[1], -ALT_M]), 0.0)
        self.fly(11.0)
        assert abs(self.speed() - SPEED_MPS) < 0.2

    def cruise_on_orbit(self) -> None:
        """At 5 m/s on an orbit of radius 15 m (nose at the centre)."""
        p = self.cmd.status.pos_ned
        self.cmd.orbit(15.0, SPEED_MPS, 0, np.array([p[0] + 15.0, p[1]]), -ALT_M)
        self.fly(14.0)
        assert abs(self.speed() - SPEED_MPS) < 0.2


def switch_figures(f: Flight, command, window_s: float = 20.0,
                   fall_window_s: float = 12.0) -> tuple[float, float]:
    """Command at speed; return (max |S_d - position| m over ``window_s``, largest fall-back
    along the direction of flight at the switch m over ``fall_window_s``) of simulated time.
    The commanded legs never head back along that direction within ``fall_window_s``."""
    st = f.cmd.status
    p0 = st.pos_ned.copy()
    u = st.vel_ned.copy()
    u[2] = 0.0
    u /= np.linalg.norm(u)
    n0 = len(f.log)
    command()
    f.fly(window_s)
    rows = f.log[n0:]
    # while airborne: a landing's S_d presses on below the ground after touchdown
    err = max(float(np.linalg.norm(sd - pos)) for _, sd, pos, _ in rows if -pos[2] > 1.0)
    along = np.array([float(np.dot(pos - p0, u)) for t, _, pos, _ in rows
                      if t - rows[0][0] <= fall_window_s])
    fall = float(np.max(np.maximum.accumulate(along) - along))
    return err, fall


def _ahead(f: Flight, forward_m: float, side_m: float) -> np.ndarray:
    """The point ``forward_m`` ahead along the flight direction and ``side_m`` to its right
    (NED m, at the flight altitude)."""
    p, v = f.cmd.status.pos_ned, f.cmd.status.vel_ned
    u = np.array([v[0], v[1], 0.0]) / max(1e-6, math.hypot(v[0], v[1]))
    right = np.array([-u[1], u[0], 0.0])
    q = p + forward_m * u + side_m * right
    q[2] = -ALT_M
    return q


def _rtl(f):
    return f.cmd.rtl()              # climbs to 30 m first: vertical within the fall window


def _land(f):
    return f.cmd.land()


def _hold(f):
    # a goto flies in HOLD already (as PX4's reposition in LOITER): then position mode, with
    # the sticks centred (PX4 takes Position mode only with stick input)
    if f.cmd.mode != Mode.HOLD:
        return f.cmd.set_mode(Mode.HOLD)
    f.sticks = ManualInput(source="test")
    f.step()
    res = f.cmd.set_mode(Mode.POSCTL)
    assert res[0].value == "accepted" and f.cmd.mode == Mode.POSCTL, res
    return res


def _goto(f):
    return f.cmd.reposition(_ahead(f, 10.0, 30.0), None)


def _orbit(f):
    c = _ahead(f, 40.0, 0.0)
    return f.cmd.orbit(12.0, SPEED_MPS, 0, c[:2], c[2])


def _mission(f):
    """A mission to one waypoint ahead on the right, started at speed."""
    lat, lon, _ = f.cmd.geodetic_of(_ahead(f, 10.0, 30.0))
    items = [MissionItem(0, mavlink.MAV_CMD_NAV_WAYPOINT,
                         mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, 0, 0, 0, float("nan"), lat, lon,
                         ALT_M)]
    f.cmd.set_mission(items)      # not in MISSION mode: stored only
    return f.cmd.start_mission(0)


SWITCHES = {"rtl": _rtl, "land": _land, "hold": _hold, "goto": _goto, "orbit": _orbit,
            "mission": _mission}


# Orbit from an orbit is left out: the new orbit starts as orbit-from-a-line does.
CASES = [(c, s) for c in ("orbit", "line") for s in sorted(SWITCHES)
         if (c, s) != ("orbit", "orbit")]


@pytest.mark.parametrize("cruise,switch", CASES)
def test_switch_at_speed_keeps_sd_on_the_vehicle_without_swing_back(cruise, switch):
    f = Flight(seed=1)
    f.take_off()
    (f.cruise_on_orbit if cruise == "orbit" else f.cruise_on_line)()
    err, fall = switch_figures(f, lambda: SWITCHES[switch](f))
    assert err < SD_ERR_MAX_M, f"|S_d - position| reached {err:.2f} m"
    assert fall < SWING_TOL_M, f"swung back by {fall:.2f} m"


@pytest.mark.parametrize("action,mode", [(0, Mode.POSCTL), (5, Mode.HOLD), (4, Mode.LAND)])
def test_offboard_loss_at_speed_brakes_into_the_failsafe_mode(action, mode):
    """COM_OBL_RC_ACT 0 (position), 5 (hold) and 4 (land): each brakes from 5 m/s."""
    f = Flight(seed=2)
    # the first stage only: no QT_OBL_LAND_T landing within the window
    f.failsafe = dataclasses.replace(f.failsafe, of_loss_action=action, of_loss_land_s=0.0)
    f.take_off()
    f.offboard_vel = np.array([SPEED_MPS, 0.0, 0.0])
    f.fly(1.0)
    assert f.cmd.set_mode(Mode.OFFBOARD)[0].value == "accepted"
    f.fly(8.0)
    assert abs(f.speed() - SPEED_MPS) < 0.3

    def lose():
        f.offboard_vel = None

    err, fall = switch_figures(f, lose, window_s=12.0)
    assert f.cmd.mode == mode and f.cmd.failsafe is not None
    assert err < SD_ERR_MAX_M, f"|S_d - position| reached {err:.2f} m"
    assert fall < SWING_TOL_M, f"swung back by {fall:.2f} m"
    if mode == Mode.LAND:
        # it comes down where it stopped, once braked: no drift
        p = f.cmd.status.pos_ned.copy()
        f.fly(3.0)
        assert np.linalg.norm(f.cmd.status.pos_ned[:2] - p[:2]) < 0.3


def test_offboard_loss_with_the_default_params_holds_and_does_not_land():
    """With the vehicle's default params the offboard-loss fallback (COM_OBL_RC_ACT 0) holds
    position until setpoints return, as PX4's waits for RC: QT_OBL_LAND_T is off (0)."""
    from vehicle_sim.params.store import ParamStore

    f = Flight(seed=2)
    f.failsafe = FailsafeSettings.from_params(ParamStore().get)
    assert f.failsafe.of_loss_land_s == 0.0
    f.take_off()
    f.offboard_vel = np.array([2.0, 0.0, 0.0])
    f.fly(1.0)
    assert f.cmd.set_mode(Mode.OFFBOARD)[0].value == "accepted"
    f.fly(3.0)
    f.offboard_vel = None
    f.fly(25.0)                        # well past the 10 s the landing used to follow
    assert f.cmd.mode == Mode.POSCTL and f.cmd.failsafe is not None
    assert -f.cmd.status.pos_ned[2] > ALT_M - 1.0 and not f.core.on_ground()


def test_mission_from_hover_has_no_brake_and_unchanged_timing():
    """A mission started in a hover starts its first leg at once, as before (zero brake): the
    commander's S_d over the whole leg is, sample for sample, that of a navigator started
    without any lead-in at the same time, place and yaw, and it is moving 0.2 s after the
    start."""
    f = Flight(seed=3)
    f.take_off()
    f.fly(3.0)
    st = f.cmd.status
    p = st.pos_ned
    lat, lon, _ = f.cmd.geodetic_of(np.array([p[0] + 20.0, p[1], -ALT_M]))
    items = [MissionItem(0, mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                         0, 0, 0, float("nan"), lat, lon, ALT_M)]
    f.cmd.set_mission(items)
    f.cmd.start_mission(0)
    nav = f.cmd.navigator
    assert not any(isinstance(s, transition.Brake) for s in nav._traj.segments)
    assert isinstance(nav._traj.segments[0], trajectory.Line)
    plain = Flight._navigator(items, DEFAULT_HOME, nav.settings)
    plain.start(0, st.pos_ned.copy(), st.yaw_rad, st.t_s, on_ground=False)
    t = st.t_s + np.arange(0.0, nav._traj.duration_s + 1.0, 0.05)
    got, _ = nav.sample(t, st.pos_ned)
    want, _ = plain.sample(t, st.pos_ned)
    assert nav._traj.duration_s == plain._traj.duration_s
    assert np.array_equal(got.pos_ned, want.pos_ned)
    assert np.array_equal(got.vel_ned, want.vel_ned)
    assert got.vel_ned[4, 0] > 0.0 and t[4] - st.t_s == pytest.approx(0.2)


def test_blend_line_only_straight_on_and_with_room_to_stop():
    b = transition.plan_brake([0, 0, -10], [5.0, 0, 0], [0, 0, 0], 0.0, 0.0, "cos", 5.0, 3.0)
    kw = dict(v_cr_mps=5.0, climb_rate_mps=2.0, sink_rate_mps=1.5, ramp="cos", t_alter_s=3.0,
              yaw_rad=0.0)
    line = transition.blend_line(b, [100.0, 0.5, -10.0], **kw)
    assert line is not None
    st = line.sample(np.array([0.0]))
    assert np.allclose(st.pos_ned[0], [0, 0, -10])
    assert np.linalg.norm(st.vel_ned[0]) == pytest.approx(5.0)
    assert transition.blend_line(b, [100.0, 10.0, -10.0], **kw) is None       # a turn: brake
    assert transition.blend_line(b, [-100.0, 0.0, -10.0], **kw) is None       # behind: brake
    assert transition.blend_line(b, [5.0, 0.0, -10.0], **kw) is None          # too close to stop
    turning = transition.plan_brake([0, 0, -10], [5.0, 0, 0], [0, 1.0, 0], 0.0, 0.0, "cos", 5.0,
                                    3.0)
    assert transition.blend_line(turning, [100.0, 0.0, -10.0], **kw) is None


def test_goto_straight_on_at_speed_blends_without_slowing_down():
    f = Flight(seed=4)
    f.take_off()
    f.cruise_on_line()
    n0 = len(f.log)
    err, fall = switch_figures(f, lambda: f.cmd.reposition(_ahead(f, 60.0, 0.0), None),
                               window_s=6.0)
    speeds = [float(np.linalg.norm(v[:2])) for _, _, _, v in f.log[n0:]]
    assert min(speeds) > 4.8, f"slowed to {min(speeds):.2f} m/s"
    assert err < SD_ERR_MAX_M and fall < SWING_TOL_M


def test_mission_land_started_at_speed_lands_and_finishes():
    """A NAV_LAND mission started at speed: brake, go to the point, land; the descent index
    of the first step accounts for the brake (touchdown completes the mission)."""
    f = Flight(seed=5)
    f.take_off()
    f.cruise_on_line()
    lat, lon, _ = f.cmd.geodetic_of(_ahead(f, 20.0, 10.0))
    items = [MissionItem(0, mavlink.MAV_CMD_NAV_LAND, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                         0, 0, 0, float("nan"), lat, lon, 0.0)]
    f.cmd.set_mission(items)
    err, fall = switch_figures(f, lambda: f.cmd.start_mission(0), window_s=15.0)
    assert err < SD_ERR_MAX_M and fall < SWING_TOL_M
    assert f.fly(120.0, lambda: not f.cmd.armed), "did not land and disarm"
    assert f.cmd.mission_state.name == "COMPLETE"
    assert any(e.kind == "mission_finished" for e in f.cmd.events)


def test_non_finite_state_gives_no_brake_rather_than_an_error():
    f = Flight(seed=6)
    f.take_off()
    f.cruise_on_line()
    st = f.cmd.status
    st.vel_ned = np.array([float("nan"), 0.0, 0.0])
    f.cmd.source = None                      # no S_d to brake from: the estimate is used
    assert f.cmd._brake_here() is None
