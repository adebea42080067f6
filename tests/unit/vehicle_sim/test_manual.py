"""Manual control (MANUAL_CONTROL sticks) without a process: PX4's stick curves, the scaling of
the message, the Position/Altitude mode setpoints, the mode checks and the manual-control-loss
failsafe with its timing. The vehicle "flies" its S_d exactly (``test_commander.Flight``), so
every figure is the setpoint PX4's flight tasks would give; times are simulated seconds.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from tests.unit.vehicle_sim.test_commander import BLOCK, Flight, make_commander  # noqa: E402
from vehicle_sim.commander.failsafe import Action, ManualControlMonitor  # noqa: E402
from vehicle_sim.commander.manual import (  # noqa: E402
    ManualSource,
    deadzone,
    expo,
    expo_deadzone,
)
from vehicle_sim.commander.settings import ManualSettings  # noqa: E402
from vehicle_sim.commander.types import ManualInput, Mode, VehicleStatus  # noqa: E402
from vehicle_sim.mavlink.endpoint import MavlinkEndpoint  # noqa: E402
from vehicle_sim.mavlink.manual_control import decode_sticks  # noqa: E402
from vehicle_sim.mavlink.telemetry import Telemetry  # noqa: E402
from vehicle_sim.plant.params import DEFAULT_VEHICLE, GRAVITY_MPS2  # noqa: E402

CENTRE = ManualInput(source="api")
S = ManualSettings()


class StickFlight(Flight):
    """``test_commander.Flight`` with a joystick streaming ``sticks`` every block (None:
    nothing sent), as MAVSDK's set_manual_control_input would."""

    def __init__(self, c, pos=(0.0, 0.0, 0.0), yaw: float = 0.0) -> None:
        self.sticks: ManualInput | None = None
        super().__init__(c, pos, yaw)

    def status(self) -> VehicleStatus:
        if getattr(self, "sticks", None) is not None:
            self.c.manual_control_input(dataclasses.replace(self.sticks, t_s=self.t,
                                                            wall_s=self.t))
        return super().status()

    def speed(self) -> float:
        return float(np.hypot(self.vel[0], self.vel[1]))


def in_posctl(mode: Mode = Mode.POSCTL, yaw: float = 0.0, **settings):
    """Armed, at 10 m, in ``mode`` with the sticks centred and streaming."""
    c = make_commander(**settings)
    f = StickFlight(c)
    assert c.arm()[0].value == "accepted"
    c.takeoff(10.0)
    f.run(14.0)
    assert c.mode == Mode.HOLD
    f.yaw = yaw
    f.sticks = CENTRE
    f.run(0.2)
    res = c.set_mode(mode)
    assert res[0].value == "accepted", res
    assert isinstance(c.source, ManualSource)
    c.source.yaw = f.yaw = yaw                  # the heading the test flies with
    return c, f


def texts(c) -> list[str]:
    return [e.text for e in c.events if e.kind == "text"]


# --- 1. PX4's stick curves and the message's scaling ---------------------------------------
def test_stick_curves_are_px4s_deadzone_then_expo():
    assert deadzone(0.1, 0.1) == 0.0 and deadzone(-0.05, 0.1) == 0.0
    assert deadzone(0.55, 0.1) == pytest.approx(0.5) and deadzone(-1.0, 0.1) == -1.0
    assert expo(0.5, 0.6) == pytest.approx(0.4 * 0.5 + 0.6 * 0.125)
    assert expo_deadzone(0.55, 0.6, 0.1) == pytest.approx(0.275)
    assert expo_deadzone(1.0, 0.6, 0.1) == 1.0 and expo_deadzone(-2.0, 0.6, 0.1) == -1.0


def test_manual_control_axes_scale_as_px4s_receiver():
    # x pitch, y roll, r yaw /1000; z 0..1000 with 500 at the centre (MAVSDK sends z*1000)
    assert decode_sticks(1000, -1000, 1000, 500) == (-1.0, 1.0, 0.5, 1.0)
    assert decode_sticks(0, 0, 500, 0) == (0.0, 0.0, 0.0, 0.0)
    assert decode_sticks(0, 0, 0, 0)[3] == -1.0
    # out of range (INT16_MAX marks an invalid axis) leaves the axis centred, as PX4
    assert decode_sticks(32767, -1001, 1001, 32767) == (0.0, 0.0, 0.0, 0.0)
    assert decode_sticks(0, 0, -1, 0)[3] == 0.0


def test_manual_control_handler_checks_the_target_and_names_the_link():
    c = make_commander()
    tel = Telemetry(time_s=3.0)
    ep = MavlinkEndpoint([], 1, c, None, lambda: tel, lambda *a: None, {})

    class L:
        name = "gcs"

    for target, taken in ((2, False), (1, True), (0, True)):
        c.manual = None
        ep._on_manual_control(L(), mavlink.MAVLink_manual_control_message(
            target, 1000, 0, 1000, 0, 0), None)
        assert (c.manual is not None) == taken, target
    assert c.manual.pitch == 1.0 and c.manual.throttle == 1.0
    assert c.manual.source == "gcs" and c.manual.t_s == 3.0


# --- 2. Position mode ---------------------------------------------------------------------
def test_full_forward_stick_flies_at_mpc_vel_manual_along_the_heading():
    c, f = in_posctl(yaw=math.radians(90.0))           # nose east
    f.sticks = ManualInput(pitch=1.0, source="api")
    f.run(3.0)
    v3 = f.speed()
    f.run(12.0)
    assert f.speed() == pytest.approx(S.vel_manual_mps, abs=0.05)
    assert abs(f.vel[0]) < 0.01 and f.vel[1] > 0              # east, along the nose
    # PX4's virtual drag: a first-order approach with time constant V / (2 MPC_ACC_HOR)
    assert 0.6 * S.vel_manual_mps < v3 < 0.9 * S.vel_manual_mps
    f.sticks = ManualInput(pitch=1.0, roll=1.0, source="api")   # a corner of the gimbal
    f.run(15.0)
    assert f.speed() == pytest.approx(S.vel_manual_mps, abs=0.05)


def test_mpc_vel_manual_and_the_deadzone_act():
    c, f = in_posctl()
    c.manual_settings = lambda: dataclasses.replace(S, vel_manual_mps=4.0)
    f.sticks = ManualInput(roll=-1.0, source="api")
    f.run(15.0)
    assert f.speed() == pytest.approx(4.0, abs=0.02) and f.vel[1] < 0   # west (left)
    c, f = in_posctl()
    p0 = f.pos.copy()
    f.sticks = ManualInput(pitch=0.09, roll=-0.09, throttle=0.09, yaw=0.09, source="api")
    f.run(5.0)                                      # within MAN_DEADZONE 0.1: nothing moves
    assert np.allclose(f.pos, p0) and f.yaw == 0.0


def test_centred_sticks_brake_to_a_stop_and_hold_the_position():
    c, f = in_posctl()
    f.sticks = ManualInput(pitch=1.0, source="api")
    f.run(15.0)
    f.sticks = CENTRE
    f.run(4.0)                                      # boosted drag: stopped within 4 s
    assert np.all(c.source.vel == 0.0)
    p = f.pos.copy()
    f.run(10.0)
    assert np.array_equal(f.pos, p)                 # held exactly, no creep
    dec = -np.diff(f.hspeed()) / 0.01               # the boosted brake, within the tilt limit
    assert 0.5 * S.acc_hor_mps2 < dec.max() <= math.tan(S.tilt_max_air_rad) * GRAVITY_MPS2 + 1e-6


def test_centred_sticks_lock_the_position_so_a_push_is_flown_back():
    """Centred sticks lock a position (FlightTaskManualPosition), not a zero velocity: a
    vehicle pushed off the held point (a gust) is brought back to it, where a velocity hold
    would stay wherever it was pushed."""
    c, f = in_posctl()
    f.sticks = ManualInput(pitch=1.0, source="api")
    f.run(15.0)
    f.sticks = CENTRE
    f.run(6.0)
    held = f.pos.copy()
    f.pos = held + np.array([2.0, -1.5, 0.0])       # pushed 2.5 m off, still centred
    f.run(2.0)
    back = np.array([p for t, p, _v, _y in f.log[-BLOCK:]])
    assert np.allclose(back[:, :2], held[:2]), "the held point moved with the vehicle"


def test_throttle_stick_climbs_and_descends_at_the_px4_limits_then_holds_altitude():
    c, f = in_posctl()
    n0 = len(f.log)
    f.sticks = ManualInput(throttle=1.0, source="api")
    f.run(5.0)
    assert f.vel[2] == pytest.approx(-S.z_vel_max_up_mps)
    f.sticks = ManualInput(throttle=-1.0, source="api")
    f.run(5.0)
    assert f.vel[2] == pytest.approx(S.z_vel_max_dn_mps)
    f.sticks = CENTRE
    f.run(3.0)
    z = f.pos[2]
    f.run(5.0)
    assert f.vel[2] == 0.0 and f.pos[2] == z
    vz = np.array([v[2] for _, _, v, _ in f.log[n0:]])
    az = np.diff(vz) / 0.01
    assert az.min() > -S.acc_up_max_mps2 - 1e-6 and az.max() < S.acc_down_max_mps2 + 1e-6


def test_yaw_stick_turns_at_mpc_man_y_max_and_centred_holds_the_heading():
    c, f = in_posctl()
    f.sticks = ManualInput(yaw=1.0, source="api")
    f.run(1.0)
    assert c.source.yaw_rate == pytest.approx(S.yaw_rate_max_radps, rel=1e-3)
    f.sticks = ManualInput(yaw=-1.0, source="api")
    f.run(1.0)
    assert c.source.yaw_rate == pytest.approx(-S.yaw_rate_max_radps, rel=1e-3)
    f.sticks = CENTRE
    f.run(1.0)
    yaw = f.yaw
    f.run(3.0)
    assert c.source.yaw_rate == 0.0 and f.yaw == yaw


def test_on_the_ground_it_rests_until_the_throttle_stick_is_above_65_percent():
    c = make_commander()
    f = StickFlight(c)
    f.sticks = CENTRE
    f.run(0.5)
    assert c.set_mode(Mode.POSCTL)[0].value == "accepted"
    assert c.arm()[0].value == "accepted"
    f.sticks = ManualInput(throttle=0.25, source="api")
    f.run(3.0)
    assert f.on_ground and c.armed
    f.sticks = ManualInput(throttle=0.5, source="api")
    f.run(3.0)
    assert not f.on_ground and f.vel[2] < -0.5


# --- 3. Altitude mode ----------------------------------------------------------------------
def test_altitude_mode_tilts_by_stick_and_holds_no_horizontal_position():
    st = VehicleStatus(t_s=0.0, pos_ned=np.array([0.0, 0.0, -10.0]),
                       vel_ned=np.array([3.0, 0.0, 0.0]), yaw_rad=0.0, on_ground=False,
                       estimator_ok=True)
    src = ManualSource(st, lambda: S, True, (st.pos_ned, np.zeros(3), np.zeros(3), 0.0, 0.0))
    src.sticks = dataclasses.replace(CENTRE, pitch=0.05)     # no deadzone on the tilt
    sd = src.sample(np.array([0.01]), st)
    assert sd.vel_ned[0, 0] == pytest.approx(3.0, abs=0.01)  # from the estimate: no braking
    a_full = math.tan(S.tilt_max_man_rad) * GRAVITY_MPS2
    drag = DEFAULT_VEHICLE.c_d1 * 3.0 * 3.0 / DEFAULT_VEHICLE.mass_kg   # the vehicle's own
    assert sd.acc_ned[0, 0] == pytest.approx(0.05 * a_full - drag, abs=1e-3)
    src.sticks = dataclasses.replace(CENTRE, pitch=1.0)
    st2 = dataclasses.replace(st, t_s=0.02, pos_ned=np.array([50.0, 7.0, -10.0]))
    sd = src.sample(np.array([0.03]), st2)
    assert sd.pos_ned[0, :2] == pytest.approx([50.03, 7.0], abs=0.001)  # where the vehicle is
    assert sd.acc_ned[0, 0] == pytest.approx(a_full - drag, abs=1e-3)


def test_altitude_mode_frees_the_horizontal_integrals_and_holds_altitude():
    c, f = in_posctl(Mode.ALTCTL)
    assert c.free_horizontal()
    f.sticks = ManualInput(throttle=1.0, source="api")
    f.run(3.0)
    assert f.vel[2] == pytest.approx(-S.z_vel_max_up_mps)
    c.set_mode(Mode.POSCTL)
    assert not c.free_horizontal()


# --- 4. mode checks and input selection ----------------------------------------------------
def test_position_mode_needs_sticks_when_armed_and_arming_in_it_needs_them():
    c = make_commander()
    f = StickFlight(c)
    f.run(0.5)
    # disarmed: always allowed (PX4 UserModeIntention), but arming is then refused
    assert c.set_mode(Mode.POSCTL)[0].value == "accepted"
    assert "no manual control input" in c.prearm_failure()
    assert c.arm()[0].value == "denied"
    c.set_mode(Mode.HOLD)
    assert c.arm()[0].value == "accepted"
    c.takeoff(10.0)
    f.run(14.0)
    for mode in (Mode.POSCTL, Mode.ALTCTL):
        res = c.set_mode(mode)
        assert res[0].value == "temporarily_rejected" and "no manual control" in res[1]
        assert c.mode == Mode.HOLD
    f.sticks = CENTRE
    f.run(0.2)
    assert c.set_mode(Mode.ALTCTL)[0].value == "accepted" and c.mode == Mode.ALTCTL


@pytest.mark.parametrize("rc_in_mode, taken", [(0, False), (1, True), (2, True), (3, True),
                                                (4, False)])
def test_com_rc_in_mode_decides_whether_sticks_count(rc_in_mode, taken):
    c = make_commander(rc_in_mode=rc_in_mode)
    f = StickFlight(c)
    f.sticks = CENTRE
    f.run(0.5)
    assert c.manual_control_ok() == taken


def test_the_first_link_with_sticks_is_kept_while_it_is_fresh():
    c = make_commander()
    f = StickFlight(c)
    f.sticks = CENTRE
    f.run(0.3)
    c.manual_control_input(ManualInput(pitch=1.0, source="gcs", t_s=f.t, wall_s=f.t))
    assert c.manual.source == "api"
    f.sticks = None
    f.run(0.6)                                     # api silent for > COM_RC_LOSS_T
    c.manual_control_input(ManualInput(pitch=1.0, source="gcs", t_s=f.t, wall_s=f.t))
    assert c.manual.source == "gcs"


def test_sticks_count_as_lost_only_when_both_clocks_passed_com_rc_loss_t():
    c = make_commander()
    f = StickFlight(c)
    f.run(1.0)
    c.manual_control_input(ManualInput(source="api", t_s=1.0, wall_s=100.0))
    late = VehicleStatus(t_s=3.0, pos_ned=np.zeros(3), vel_ned=np.zeros(3), yaw_rad=0.0,
                         on_ground=True, estimator_ok=True, wall_s=100.4)
    c.status = late                       # 2 s simulated (a --speed run), 0.4 s wall
    assert c.manual_control_ok()
    c.status = dataclasses.replace(late, wall_s=100.51)
    assert not c.manual_control_ok()
    c.status = dataclasses.replace(late, t_s=1.5, wall_s=200.0)
    assert c.manual_control_ok()          # 0.5 s simulated: still within COM_RC_LOSS_T


# --- 5. the manual-control-loss failsafe ---------------------------------------------------
def test_loss_in_position_mode_returns_after_com_rc_loss_t():
    c, f = in_posctl()
    f.run(1.0)
    t_last = f.t - BLOCK * 0.01                  # the last block that sent sticks
    f.sticks = None
    while c.mode == Mode.POSCTL and f.t < t_last + 2.0:
        f.run(BLOCK * 0.01)
    assert c.mode == Mode.RTL                    # NAV_RCL_ACT 2 (default): Return
    assert t_last + 0.5 < f.t <= t_last + 0.5 + 2 * BLOCK * 0.01 + 1e-9
    assert any(t.startswith("Manual control lost, returning") for t in texts(c))
    c.set_mode(Mode.HOLD)                        # a mode change ends it: not again
    f.run(1.0)
    assert c.mode == Mode.HOLD
    c.rtl()
    f.sticks = CENTRE
    f.run(1.0)
    assert c.mode == Mode.RTL                    # Return stays until a mode change
    assert any("Manual control regained" in t for t in texts(c))


@pytest.mark.parametrize("act, want", [(1, Mode.HOLD), (3, Mode.LAND)])
def test_hold_and_land_clear_when_the_sticks_return(act, want):
    c, f = in_posctl(rc_loss_action=act, rc_loss_timeout_s=1.0)
    f.sticks = None
    f.run(1.5)
    assert c.mode == want and c.failsafe == "manual"
    f.sticks = CENTRE
    f.run(0.3)
    assert c.mode == Mode.POSCTL and isinstance(c.source, ManualSource)


def test_no_failsafe_when_sticks_were_lost_at_arming_until_they_come():
    c = make_commander()
    f = StickFlight(c)
    assert c.arm()[0].value == "accepted"      # no sticks: manual control optional
    c.takeoff(10.0)
    f.run(20.0)
    assert c.mode == Mode.HOLD and not any("Manual control" in t for t in texts(c))
    f.sticks = CENTRE                           # sticks come: from now on they count
    f.run(1.0)
    f.sticks = None
    f.run(1.0)
    assert c.mode == Mode.RTL


def test_a_loss_on_the_ground_acts_once_the_vehicle_is_in_the_air():
    # as MAVSDK's manual_control.py: one stick sample, arm, take off, no sticks for 5 s
    c = make_commander()
    f = StickFlight(c)
    f.sticks = CENTRE
    f.run(0.1)
    assert c.arm()[0].value == "accepted"
    f.sticks = None
    f.run(1.0)                                  # lost on the ground: announced only
    assert c.mode == Mode.HOLD and "Manual control lost" in texts(c)
    c.takeoff(10.0)
    assert c.mode == Mode.TAKEOFF
    while f.on_ground and f.t < 10.0:
        f.run(BLOCK * 0.01)
    f.run(2 * BLOCK * 0.01)
    assert c.mode == Mode.RTL, "the loss did not act after liftoff"
    assert "Manual control lost, returning" in texts(c)


def test_rc_loss_exceptions_and_stick_input_disabled():
    c, f = in_posctl(rc_loss_except=2)          # bit 1: Hold
    c.set_mode(Mode.HOLD)
    f.sticks = None
    f.run(2.0)
    assert c.mode == Mode.HOLD                  # excepted: announced only
    assert "Manual control lost" in texts(c)
    c, f = in_posctl()
    disabled = dataclasses.replace(c._fs(), rc_in_mode=4)
    c.failsafe_settings = lambda: disabled
    f.sticks = None
    f.run(2.0)
    assert c.mode == Mode.POSCTL and not c.manual_control_ok()   # COM_RC_IN_MODE 4


def test_monitor_acts_when_the_condition_starts_and_maps_nav_rcl_act():
    m = ManualControlMonitor()
    assert m.update(0.0, False, True, False, 2, 1) is None       # never seen: nothing
    assert m.update(0.1, True, False, False, 2, 1) is None       # sticks while disarmed
    assert m.update(0.2, True, True, False, 2, 1) is None        # armed with sticks
    d = m.update(0.3, False, True, True, 2, 1)                   # lost in an excepted mode
    assert d.action == Action.NONE and d.text == "Manual control lost"
    d = m.update(0.4, False, True, False, 2, 1)                  # the mode is left: acts now
    assert d.action == Action.RTL and d.reason == "manual"
    assert m.update(0.5, False, True, False, 2, 1) is None       # once
    d = m.update(1.5, True, True, False, 2, 1)
    assert d.clears and d.text == "Manual control regained after 1.2 s"
    # once per loss: not again when the ground contact flickers at liftoff
    m = ManualControlMonitor()
    m.update(0.0, True, True, False, 2, 1)
    assert m.update(1.0, False, True, False, 2, 1, flying=False).action == Action.NONE
    assert m.update(1.1, False, True, False, 2, 1).action == Action.RTL
    assert m.update(1.2, False, True, False, 2, 1, flying=False) is None
    assert m.update(1.3, False, True, False, 2, 1) is None
    for act, want in ((1, Action.HOLD), (3, Action.LAND), (5, Action.TERMINATE),
                      (6, Action.DISARM)):
        m = ManualControlMonitor()
        m.update(0.0, True, True, False, act, 1)
        assert m.update(1.0, False, True, False, act, 1).action == want


# --- 6. telemetry ---------------------------------------------------------------------------
def test_heartbeat_flags_and_sys_status_rc_bit_follow_px4():
    for mode, manual, guided in (("posctl", True, True), ("altctl", True, False),
                                 ("hold", False, True)):
        tel = Telemetry(mode=mode, manual_control_ok=manual)
        ep = MavlinkEndpoint([], 1, None, None, lambda t=tel: t, lambda *a: None, {})
        hb = ep._msg("HEARTBEAT", tel)
        assert bool(hb.base_mode & mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED) == manual
        assert bool(hb.base_mode & mavlink.MAV_MODE_FLAG_GUIDED_ENABLED) == guided
        assert (hb.custom_mode >> 16) & 0xFF == {"posctl": 3, "altctl": 2, "hold": 4}[mode]
        ss = ep._msg("SYS_STATUS", tel)
        rc = mavlink.MAV_SYS_STATUS_SENSOR_RC_RECEIVER
        assert bool(ss.onboard_control_sensors_present & rc) == manual
        assert bool(ss.onboard_control_sensors_health & rc) == manual
