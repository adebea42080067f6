"""Position and Altitude mode: MANUAL_CONTROL sticks become the S_d the trajectory controller
flies, built as PX4's flight tasks build their setpoints (docs/px4-manual-control.md has every
PX4 fact used here with its file). Positions NED m in the local frame, yaw compass rad.

* Sticks (PX4 src/lib/sticks/Sticks.hpp): a deadzone ``MAN_DEADZONE`` around the centre, then
  PX4's expo curve with the fixed 0.6 (``expo_deadzone``); the horizontal stick is limited to
  the unit circle and turned into the heading frame (pitch forward, roll right).
* POSCTL (``MPC_POS_MODE`` 4, tasks/Utility/StickAccelerationXY.cpp): the stick commands a
  horizontal acceleration of 2 ``MPC_ACC_HOR`` (jerk limited by ``MPC_JERK_MAX``) against a
  virtual drag that makes full stick settle at ``MPC_VEL_MANUAL``; with the stick centred the
  drag is boosted (to max(2, sqrt(MPC_VEL_MANUAL)), filtered over 0.8 s) and grows like a square
  root below 1 m/s, so the velocity setpoint reaches zero. While the velocity setpoint is not
  zero PX4 holds no position (velocity control): S_d's position is the estimate's. Then the
  position is locked where the vehicle is; PX4 locks at once, here the lock waits until the
  vehicle itself is slower than ``HOLD_LOCK_MPS`` (at most ``HOLD_LOCK_WAIT_S``), so that the
  trajectory controller, a position loop, does not pull it back from its braking overshoot.
* ALTCTL (tasks/ManualAltitude/FlightTaskManualAltitude.cpp): the raw stick (no deadzone, no
  expo) commands a horizontal acceleration of g tan(``MPC_MAN_TILT_MAX``), i.e. a tilt; no
  horizontal position or velocity is held: S_d follows the estimate and asks for the
  acceleration the vehicle gets from that tilt and its own drag, so centred sticks level the
  vehicle and it coasts to a stop on drag (and drifts with the wind).
* Vertical, both modes (FlightTaskManualAltitude[SmoothVel]): the throttle stick commands a
  climb rate up to ``MPC_Z_VEL_MAX_UP`` / a descent rate up to ``MPC_Z_VEL_MAX_DN``, reached
  with the acceleration limits ``MPC_ACC_UP_MAX`` / ``MPC_ACC_DOWN_MAX`` and the jerk limit;
  centred, the climb rate goes to zero and the altitude is held. On the ground the vehicle
  stays down until the stick is above 65 % (``_checkTakeoff``: throttle > 0.3).
* Yaw (tasks/Utility/StickYaw.cpp): a yaw rate up to ``MPC_MAN_Y_MAX``, filtered with
  ``MPC_MAN_Y_TAU`` (0.08 s); while it turns, the yaw setpoint runs ahead of the vehicle's own
  heading (never of an earlier setpoint: a vehicle slower than the stick does not wind up);
  centred, the heading it has is held.

``ManualSource`` is the setpoint source of both modes; the modes themselves are
``commander.modes.manual``; the commander selects the stick input (``COM_RC_IN_MODE``, PX4's
selector keeps the first MAVLink channel) and judges its loss (``COM_RC_LOSS_T``, the failsafe
decided by ``failsafe.ManualControlMonitor``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from flightplan import trajectory
from flightplan.angles import wrap_angle
from vehicle_sim.commander.settings import ManualSettings
from vehicle_sim.commander.sources import CARROT_LEASH_M, Source
from vehicle_sim.commander.types import ManualInput, Mode, VehicleStatus
from vehicle_sim.plant.params import DEFAULT_VEHICLE, GRAVITY_MPS2

__all__ = ["STICK_EXPO", "expo", "deadzone", "expo_deadzone", "ManualSource", "MANUAL_MODES"]

STICK_EXPO = 0.6            # PX4 Sticks.hpp: getPitchExpo() etc. with expo = .6f
YAW_RATE_TAU_S = 0.08       # PX4 MPC_MAN_Y_TAU default: the yaw-rate input filter
YAW_INPUT_RADPS = 0.001     # FlightTaskManualAltitude::_isYawInput: below, the heading locks
BRAKE_BOOST_TAU_S = 0.8     # StickAccelerationXY::calculateDrag: brake boost filter
TAKEOFF_THROTTLE = 0.3      # FlightTaskManualAltitude::_checkTakeoff: stick above 65 %
STEP_S = 0.01               # integration step (s): the trajectory controller's period
SD_NEAR_M = 1.0             # a mode starts from the current S_d when this close to the
SD_NEAR_MPS = 1.0           # vehicle's estimate (m, m/s), else from the estimate
HOLD_LOCK_MPS = 0.3         # POSCTL: the position locks once the vehicle is this slow (m/s)
HOLD_LOCK_WAIT_S = 2.0      # ... or this long after the velocity setpoint reached zero (s)
#: the modes whose setpoints come from the sticks
MANUAL_MODES = (Mode.POSCTL, Mode.ALTCTL)


# ----------------------------------------------------------------------------- stick curves
def deadzone(x: float, dz: float) -> float:
    """PX4 math::deadzone: 0 within +-dz of the centre, linear from there to +-1."""
    x = min(1.0, max(-1.0, x))
    dz = min(0.99, max(0.0, dz))
    if abs(x) <= dz:
        return 0.0
    return (x - math.copysign(dz, x)) / (1.0 - dz)


def expo(x: float, e: float) -> float:
    """PX4 math::expo: (1 - e) x + e x^3 on the stick clamped to -1..1."""
    x = min(1.0, max(-1.0, x))
    e = min(1.0, max(0.0, e))
    return (1.0 - e) * x + e * x * x * x


def expo_deadzone(x: float, e: float, dz: float) -> float:
    """PX4 math::expo_deadzone: the deadzone first, then the expo curve."""
    return expo(deadzone(x, dz), e)


def _sqrt_linear(x: float) -> float:
    """PX4 math::sqrt_linear: sqrt below 1, linear above (0 for negatives)."""
    if x < 0.0:
        return 0.0
    return math.sqrt(x) if x < 1.0 else x


def _heading_frame(forward: float, right: float, yaw_rad: float) -> np.ndarray:
    """(forward, right) in the heading frame -> (north, east)."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array([c * forward - s * right, s * forward + c * right])


def _unit_circle(v: np.ndarray) -> np.ndarray:
    """Sticks::limitStickUnitLengthXY: a square gimbal's corner limited to length 1."""
    n = float(np.linalg.norm(v))
    return v / n if n > 1.0 else v


# ------------------------------------------------------------------------------ the source
class ManualSource(Source):
    """S_d of POSCTL (``altitude=False``) or ALTCTL (``altitude=True``) from the latest sticks.

    ``sticks`` is the latest ``ManualInput`` (the commander sets it; None = no input, all
    sticks centred, as PX4's Sticks on a timeout). The state starts at ``start`` = (position,
    velocity, acceleration NED, yaw, yaw rate) and is integrated in ``STEP_S`` steps up to each
    sample time; a sample at or before the last time integrated returns that state.
    ``settings`` is called once per ``sample``, so param changes act at once."""

    def __init__(self, status: VehicleStatus, settings: Callable[[], ManualSettings],
                 altitude: bool, start: tuple[np.ndarray, np.ndarray, np.ndarray, float, float]
                 ) -> None:
        pos, vel, acc, yaw, yaw_rate = start
        self.settings = settings
        self.altitude = altitude
        self.sticks: ManualInput | None = None
        self.t_s = status.t_s
        self.pos = np.array(pos, dtype=float)
        self.vel = np.array(vel, dtype=float)
        self.acc = np.array(acc, dtype=float)
        self.acc_stick = self.acc[:2].copy()      # the jerk-limited stick acceleration (N, E)
        self.yaw = float(yaw)
        self.yaw_rate = float(yaw_rate)
        self.boost = 1.0                          # StickAccelerationXY's brake boost filter
        self._anchor_t: float | None = None       # the status time last anchored to
        self.xy_locked = not np.any(self.vel[:2])  # POSCTL: the horizontal position is held
        self._stopped_s: float | None = None      # when the velocity setpoint reached zero
        self.yaw_locked = abs(self.yaw_rate) <= YAW_INPUT_RADPS

    # ---- stick values
    def _stick_axes(self, s: ManualSettings) -> tuple[float, float, float, float, float, float]:
        """(pitch, roll) with deadzone and expo, (pitch, roll) raw, yaw and throttle with
        deadzone and expo; all 0 without input."""
        st = self.sticks
        if st is None:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        dz = s.deadzone
        return (expo_deadzone(st.pitch, STICK_EXPO, dz), expo_deadzone(st.roll, STICK_EXPO, dz),
                st.pitch, st.roll, expo_deadzone(st.yaw, STICK_EXPO, dz),
                expo_deadzone(st.throttle, STICK_EXPO, dz))

    # ---- one integration step
    def _step(self, dt: float, s: ManualSettings, status: VehicleStatus) -> None:
        pitch, roll, pitch_raw, roll_raw, yaw_in, climb = self._stick_axes(s)
        # yaw (StickYaw): a filtered rate; the heading holds once the rate has died away
        target = yaw_in * s.yaw_rate_max_radps
        self.yaw_rate += dt / (YAW_RATE_TAU_S + dt) * (target - self.yaw_rate)
        if abs(self.yaw_rate) <= YAW_INPUT_RADPS and target == 0.0:
            self.yaw_rate = 0.0
            if not self.yaw_locked:               # hold the heading the vehicle has now
                self.yaw_locked = True
                self.yaw = float(status.yaw_rad)
        else:
            self.yaw_locked = False
        self.yaw = float(wrap_angle(self.yaw + self.yaw_rate * dt))
        self._vertical(dt, s, climb, status)
        if self.altitude:
            self._tilt_xy(dt, s, pitch_raw, roll_raw)
        else:
            self._acceleration_xy(dt, s, pitch, roll, status)

    def _vertical(self, dt: float, s: ManualSettings, climb: float,
                  status: VehicleStatus) -> None:
        """Climb rate from the throttle stick, jerk- and acceleration-limited; held altitude
        when centred; resting on the ground until the stick asks for a takeoff."""
        st = self.sticks
        if status.on_ground and not (st is not None and st.throttle > TAKEOFF_THROTTLE) \
                and self.vel[2] >= 0.0:
            self.pos[2], self.vel[2], self.acc[2] = 0.0, 0.0, 0.0   # rests (land detector)
            return
        vz_target = -climb * (s.z_vel_max_up_mps if climb > 0 else s.z_vel_max_dn_mps)
        dv = vz_target - self.vel[2]
        a_lim = s.acc_up_max_mps2 if dv < 0 else s.acc_down_max_mps2
        # the largest acceleration from which the jerk limit still lands on the target rate
        a_want = math.copysign(min(a_lim, math.sqrt(2.0 * s.jerk_max_mps3 * abs(dv))), dv)
        da = a_want - self.acc[2]
        self.acc[2] += max(-s.jerk_max_mps3 * dt, min(s.jerk_max_mps3 * dt, da))
        vz = self.vel[2] + self.acc[2] * dt
        if (vz - vz_target) * (self.vel[2] - vz_target) <= 0.0:
            vz, self.acc[2] = vz_target, 0.0          # arrived: no overshoot by the step
        self.pos[2] += 0.5 * (self.vel[2] + vz) * dt
        self.vel[2] = vz

    def _acceleration_xy(self, dt: float, s: ManualSettings, pitch: float, roll: float,
                         status: VehicleStatus) -> None:
        """POSCTL's horizontal setpoints (StickAccelerationXY::generateSetpoints)."""
        stick = _unit_circle(np.array([pitch, roll]))
        scale = 2.0 * s.acc_hor_mps2           # "because of drag the average acceleration is half"
        target = _heading_frame(stick[0], stick[1], self.yaw) * scale
        step = target - self.acc_stick          # jerk limit on the stick acceleration
        n = float(np.linalg.norm(step))
        if n > s.jerk_max_mps3 * dt:
            step *= s.jerk_max_mps3 * dt / n
        self.acc_stick = self.acc_stick + step
        centred = float(np.dot(stick, stick)) < 1e-12
        boost_to = max(2.0, math.sqrt(s.vel_manual_mps)) if centred else 1.0
        self.boost += dt / (BRAKE_BOOST_TAU_S + dt) * (boost_to - self.boost)
        v = self.vel[:2].copy()
        speed = float(np.linalg.norm(v))
        drag = np.zeros(2) if speed == 0.0 else \
            scale / s.vel_manual_mps * self.boost * _sqrt_linear(speed) * v / speed
        acc = self.acc_stick.copy()
        if float(np.dot(acc, acc)) < 1e-12 and speed < float(np.linalg.norm(drag)) * dt:
            drag[:], v[:] = 0.0, 0.0            # stopped: the position is held from here on
        acc = acc - drag
        a_max = math.tan(s.tilt_max_air_rad) * GRAVITY_MPS2
        na = float(np.linalg.norm(acc))
        if na > a_max:
            acc *= a_max / na
        v_new = v + acc * dt
        self.pos[:2] += 0.5 * (v + v_new) * dt
        self.vel[:2], self.acc[:2] = v_new, acc
        if np.any(v_new):
            self.xy_locked, self._stopped_s = False, None
        elif not self.xy_locked:
            if self._stopped_s is None:
                self._stopped_s = self.t_s
            if math.hypot(status.vel_ned[0], status.vel_ned[1]) < HOLD_LOCK_MPS or \
                    self.t_s - self._stopped_s >= HOLD_LOCK_WAIT_S:
                self.xy_locked = True             # held from here on
        # a held point never runs away from the vehicle (nothing winds up behind an obstacle)
        off = self.pos[:2] - status.pos_ned[:2]
        d = float(np.linalg.norm(off))
        if d > CARROT_LEASH_M:
            self.pos[:2] = status.pos_ned[:2] + off * (CARROT_LEASH_M / d)

    def _tilt_xy(self, dt: float, s: ManualSettings, pitch: float, roll: float) -> None:
        """ALTCTL's horizontal channel: the acceleration of the commanded tilt, less the drag
        the vehicle meets (which the feedforward controller adds back), from the estimate."""
        stick = _unit_circle(np.array([pitch, roll]))
        a_tilt = _heading_frame(stick[0], stick[1], self.yaw) \
            * (math.tan(s.tilt_max_man_rad) * GRAVITY_MPS2)
        v = self.vel[:2]
        vp = DEFAULT_VEHICLE
        drag = np.array([vp.c_d1 * v[0] * abs(v[0]), vp.c_d2 * v[1] * abs(v[1])]) / vp.mass_kg
        acc = a_tilt - drag
        v_new = v + acc * dt
        self.pos[:2] += 0.5 * (v + v_new) * dt
        self.vel[:2], self.acc[:2] = v_new, acc

    # ---- Source
    def sample(self, t: np.ndarray, status: VehicleStatus) -> trajectory.DesiredState:
        s = self.settings()
        if status is not None and self._anchor_t != status.t_s:
            self._anchor_t = status.t_s
            if self.altitude:      # no horizontal hold: every block starts from the vehicle
                self.pos[:2], self.vel[:2] = status.pos_ned[:2], status.vel_ned[:2]
                self.t_s = max(self.t_s, status.t_s)
            elif not self.xy_locked:   # velocity control: no position error builds up
                self.pos[:2] = status.pos_ned[:2]
            if not self.yaw_locked:    # turning: the yaw setpoint leads the vehicle's heading
                self.yaw = float(status.yaw_rad)
        out = trajectory.DesiredState.empty(t.size)
        out.t_s = t.copy()
        for i, ti in enumerate(t):
            while ti > self.t_s + 1e-9:
                dt = min(STEP_S, float(ti) - self.t_s)
                self._step(dt, s, status)
                self.t_s += dt
            out.pos_ned[i], out.vel_ned[i], out.acc_ned[i] = self.pos, self.vel, self.acc
            out.yaw_rad[i], out.yaw_rate_radps[i] = self.yaw, self.yaw_rate
        return out
