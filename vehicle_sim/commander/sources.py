"""Setpoint sources: each provides the desired state S_d of one mode, sampled at the block's
controller times (s). Positions NED m in the local frame, yaw compass rad."""

from __future__ import annotations

import numpy as np

from flightplan import trajectory
from flightplan.angles import wrap_angle
from flightplan.settings import NavigatorSettings
from flightplan.speed_change import change_trajectory_speed
from vehicle_sim.commander.types import OffboardSetpoint, VehicleStatus
from vehicle_sim.plant.params import GRAVITY_MPS2

OFFBOARD_EXTRAPOLATE_S = 0.5  # a position setpoint is carried forward along its velocity this long
CARROT_LEASH_M = 3.0          # a velocity-driven carrot never runs further from the vehicle
CARROT_DT_S = 0.01            # the carrot's integration step per S_d sample (s)
DESCEND_KV_PER_S = 2.0        # Descend: vertical speed error -> upward acceleration (1/s)
DESCEND_ACC_MAX_MPS2 = 3.0    # Descend: limit of that acceleration (m/s^2)
ORBIT_ENDLESS_S = 1.0e6       # an orbit's circle lasts at least this long (s): "forever"


class Source:
    """A provider of S_d for one mode."""

    def sample(self, t: np.ndarray, status: VehicleStatus) -> trajectory.DesiredState:
        raise NotImplementedError

    def done(self, t_s: float) -> bool:
        return False


class TrajectorySource(Source):
    def __init__(self, traj: trajectory.Trajectory, t0_s: float) -> None:
        self.traj = traj
        self.t0_s = t0_s

    def sample(self, t: np.ndarray, status: VehicleStatus) -> trajectory.DesiredState:
        return self.traj.sample(t - self.t0_s)

    def done(self, t_s: float) -> bool:
        return t_s - self.t0_s >= self.traj.duration_s


class OrbitSource(Source):
    """An endless circle (DO_ORBIT): ramped up from rest, then flown at ``speed_mps``;
    ``dir_`` +1 clockwise seen from above. ``yaw_behaviour``: the MAVLink
    ORBIT_YAW_BEHAVIOUR it flies (set by the caller)."""

    yaw_behaviour: int = 0

    def __init__(self, centre_ne: np.ndarray, radius_m: float, speed_mps: float, dir_: int,
                 down_m: float, start_bearing: float, t0_s: float, yaw_mode: str,
                 ramp: str, t_alter_s: float, yaw_rad: float | None = None) -> None:
        # one ramped-up first turn then steady turns: a circle of enough turns to last
        # ORBIT_ENDLESS_S at the speed flown
        turns = max(1000.0, ORBIT_ENDLESS_S * speed_mps / (2.0 * np.pi * radius_m))
        self.circle = trajectory.Circle(tuple(centre_ne), radius_m, turns, dir_, start_bearing,
                                        down_m,
                                v_cr_mps=speed_mps, ramp=ramp, t_alter_up_s=t_alter_s,
                                t_alter_down_s=t_alter_s, yaw_mode=yaw_mode, yaw_rad=yaw_rad)
        self.traj = trajectory.Trajectory([self.circle])
        self.t0_s = t0_s

    def sample(self, t: np.ndarray, status: VehicleStatus) -> trajectory.DesiredState:
        return self.traj.sample(t - self.t0_s)

    def change_speed(self, t_s: float, speed_mps: float, s: NavigatorSettings) -> bool:
        """Ramp to the tangential speed ``speed_mps`` from ``t_s`` on (the circle stays)."""
        new = change_trajectory_speed(self.traj, max(t_s - self.t0_s, 0.0), speed_mps,
                                      s.climb_rate_mps, s.sink_rate_mps, s.ramp, s.t_alter_s)
        if new is not None:
            self.traj = new
        return new is not None


def _axes3(v: np.ndarray | None) -> np.ndarray:
    """A setpoint vector as 3 floats, NaN for an axis not set (all NaN for None)."""
    return np.full(3, np.nan) if v is None else np.asarray(v, dtype=float).reshape(3)


def offboard_setpoint_valid(pos: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> bool:
    """PX4's PositionControl::_inputValid: every axis has a position, velocity or
    acceleration setpoint, and x and y come in pairs for each kind (NaN = not set)."""
    f = [np.isfinite(pos), np.isfinite(vel), np.isfinite(acc)]
    return bool(np.all(f[0] | f[1] | f[2])) and all(k[0] == k[1] for k in f)


class OffboardSource(Source):
    """Offboard setpoints become S_d, axis by axis as PX4's position controller takes them
    (a NaN axis is not controlled by that kind of setpoint): a position axis is flown
    (carried forward along its velocity and acceleration for OFFBOARD_EXTRAPOLATE_S); a
    velocity-only axis drives a carrot position; an acceleration-only axis integrates. A
    setpoint PX4 would refuse (an axis with nothing, x without y) holds where the carrot is,
    as PX4's position-control failsafe holds."""

    def __init__(self, status: VehicleStatus) -> None:
        self.carrot = status.pos_ned.copy()
        self.carrot_vel = np.zeros(3)
        self.yaw = status.yaw_rad
        self.last_t = status.t_s
        self.sp: OffboardSetpoint | None = None

    def sample(self, t: np.ndarray, status: VehicleStatus) -> trajectory.DesiredState:
        st = trajectory.DesiredState.empty(t.size)
        st.t_s = t.copy()
        sp = self.sp
        dt = CARROT_DT_S
        if sp is None:
            pos = vel = acc = _axes3(None)
        else:
            pos, vel, acc = _axes3(sp.pos), _axes3(sp.vel), _axes3(sp.acc)
        has_p, has_v, has_a = np.isfinite(pos), np.isfinite(vel), np.isfinite(acc)
        valid = sp is not None and offboard_setpoint_valid(pos, vel, acc)
        v0 = np.where(has_v, vel, 0.0)
        a0 = np.where(has_a, acc, 0.0)
        for i in range(t.size):
            if sp is not None:
                if sp.yaw is not None:
                    self.yaw = sp.yaw
                elif sp.yaw_rate is not None:
                    self.yaw = wrap_angle(self.yaw + sp.yaw_rate * dt)
            if not valid:
                self.carrot_vel = np.zeros(3)
                held = np.ones(3, dtype=bool)
            else:
                # a position axis is carried forward from when it arrived along its velocity
                # (and acceleration), for at most OFFBOARD_EXTRAPOLATE_S: the vehicle keeps to
                # the streamed trajectory between setpoints that arrive with jitter
                age = min(max(float(t[i]) - sp.t_s, 0.0), OFFBOARD_EXTRAPOLATE_S)
                fwd = np.where(has_v, 1.0, 0.0)
                p_ax = pos + fwd * (v0 * age + 0.5 * a0 * age * age)
                v_ax = v0 + fwd * a0 * age
                vel_ax = has_v & ~has_p
                acc_ax = has_a & ~has_p & ~has_v
                cv = self.carrot_vel.copy()
                cv[has_p] = v_ax[has_p]
                cv[vel_ax] = vel[vel_ax]
                cv[acc_ax] = cv[acc_ax] + acc[acc_ax] * dt
                cv[~(has_p | has_v | has_a)] = 0.0
                self.carrot_vel = cv
                c = self.carrot + cv * dt
                c[has_p] = p_ax[has_p]
                self.carrot = c
                held = ~has_p
            # the carrot never runs away from the vehicle on the axes no position holds (no
            # wind-up of the position error)
            off = np.where(held, self.carrot - status.pos_ned, 0.0)
            n = float(np.linalg.norm(off))
            if n > CARROT_LEASH_M:
                self.carrot = np.where(held, status.pos_ned + off * (CARROT_LEASH_M / n),
                                       self.carrot)
            st.pos_ned[i] = self.carrot
            st.vel_ned[i] = self.carrot_vel
            st.acc_ned[i] = a0 if valid else 0.0
            st.yaw_rad[i] = self.yaw
            # a yaw rate is flown as such without a yaw, and fed forward with one
            st.yaw_rate_radps[i] = (sp.yaw_rate if (sp is not None and sp.yaw_rate is not None)
                                    else 0.0)
        return st


class ChainSource(Source):
    def __init__(self, first: Source, second: Source, t_switch_s: float) -> None:
        self.first, self.second, self.t_switch_s = first, second, t_switch_s

    def sample(self, t: np.ndarray, status: VehicleStatus) -> trajectory.DesiredState:
        a = self.first.sample(t, status)
        m = t >= self.t_switch_s
        if np.any(m):
            b = self.second.sample(t[m], status)
            a.pos_ned[m], a.vel_ned[m], a.acc_ned[m] = b.pos_ned, b.vel_ned, b.acc_ned
            a.yaw_rad[m], a.yaw_rate_radps[m] = b.yaw_rad, b.yaw_rate_radps
        return a


class MissionSource(Source):
    def __init__(self, navigator) -> None:
        self.navigator = navigator
        self._events: list = []

    def sample(self, t: np.ndarray, status: VehicleStatus) -> trajectory.DesiredState:
        sd, events = self.navigator.sample(t, status.pos_ned)
        self._events.extend(events)
        return sd

    def drain_events(self) -> list:
        ev, self._events = self._events, []
        return ev


class DescendSource(Source):
    """PX4's Descend, a landing without a horizontal position (FlightTaskDescend): no
    horizontal control at all, the attitude level and the heading held (``attitude``), the
    thrust holding a sink of ``sink_mps`` on the barometric vertical speed. ``sample`` gives
    the S_d reported meanwhile: the estimate's horizontal position, sinking from the height
    where it began to ``floor_down_m``."""

    def __init__(self, status: VehicleStatus, sink_mps: float, floor_down_m: float) -> None:
        self.t0_s = status.t_s
        self.z0_m = float(status.pos_ned[2])
        self.sink_mps = sink_mps
        self.floor_down_m = floor_down_m
        self.yaw = status.yaw_rad

    def sample(self, t: np.ndarray, status: VehicleStatus) -> trajectory.DesiredState:
        st = trajectory.DesiredState.empty(t.size)
        st.t_s = t.copy()
        st.pos_ned[:, :2] = status.pos_ned[:2]
        st.vel_ned[:] = 0.0
        z = self.z0_m + self.sink_mps * (t - self.t0_s)
        st.pos_ned[:, 2] = np.minimum(z, self.floor_down_m)
        st.vel_ned[:, 2] = np.where(z < self.floor_down_m, self.sink_mps, 0.0)
        st.acc_ned[:] = 0.0
        st.yaw_rad[:] = self.yaw
        st.yaw_rate_radps[:] = 0.0
        return st

    def attitude(self, status: VehicleStatus) -> tuple[float, float, float, float]:
        """(roll, pitch, yaw rad, thrust on SET_ATTITUDE_TARGET's scale, 0.5 = hover): level,
        the heading held, the vertical speed pulled to the sink rate."""
        a_up_mps2 = DESCEND_KV_PER_S * (float(status.vel_ned[2]) - self.sink_mps)
        a_up_mps2 = min(max(a_up_mps2, -DESCEND_ACC_MAX_MPS2), DESCEND_ACC_MAX_MPS2)
        return 0.0, 0.0, self.yaw, 0.5 * (1.0 + a_up_mps2 / GRAVITY_MPS2)
