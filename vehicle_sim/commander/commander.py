"""Flight modes, arming and failsafes: the commander of the simulated vehicle.

It decides *what* the vehicle should fly and hands the trajectory controller its desired state
S_d, block by block (``Commander.sample``). It knows nothing of MAVLink: the endpoint maps
MAVLink commands to these calls and ``CommandResult`` values to MAV_RESULT codes, and the PX4
custom modes to ``Mode``. Positions are NED metres in the local frame, yaw compass radians.

Local origin and home, as PX4 keeps them: ``home`` (the constructor's lat, lon, alt) is the
origin of the local NED frame (PX4's EKF origin), fixed for the life of the process, so moving
home never moves the vehicle. The *home position* (RTL target, HOME_POSITION, altitudes
"above home") is ``home_ned``, a point in that frame: unset (None) until the position estimate
first becomes valid, then set automatically on the ground while disarmed (again when the
vehicle has moved away from it) and at arming, unless a DO_SET_HOME with coordinates made it
manual; it then sticks until DO_SET_HOME "use current position" (PX4 HomePosition.cpp).

Modes, as PX4 names them: HOLD (AUTO.LOITER), POSCTL and ALTCTL (MANUAL_CONTROL sticks,
``vehicle_sim.commander.manual``; POSCTL without sticks, as a failsafe fallback, holds
position), TAKEOFF, MISSION, RTL, LAND, OFFBOARD, ORBIT (a geocentric circle on command).
Failsafes (decided by ``vehicle_sim.commander.failsafe``, applied here, PX4's parameters and
numbering): offboard setpoint loss (``COM_OF_LOSS_T``, ``COM_OBL_RC_ACT``, then
``QT_OBL_LAND_T``), low battery (``COM_LOW_BAT_ACT``), geofence (``GF_*``), GCS data-link
loss (``NAV_DLL_ACT``, ``COM_DL_LOSS_T``), manual control loss (``NAV_RCL_ACT``,
``COM_RC_LOSS_T``), loss of the position estimate (``EKF2_NOAID_TOUT``, ``COM_POS_FS_EPH``:
Descend, and no other mode runs meanwhile), and auto-disarm after a
landing in any mode (``COM_DISARM_LAND``) or when no takeoff follows arming
(``COM_DISARM_PRFLT``).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan import trajectory, transition
from flightplan.geodesy import geodetic_to_ned, ned_to_geodetic
from flightplan.settings import NavigatorSettings
from flightplan.speed_change import change_trajectory_speed
from vehicle_sim.commander.failsafe import (
    Action,
    BatteryMonitor,
    DataLinkMonitor,
    Decision,
    FailsafeArbiter,
    GeofenceMonitor,
    ManualControlMonitor,
    PositionMonitor,
    offboard_check,
)
from vehicle_sim.commander.geofence import fence_violation
from vehicle_sim.commander.land_detector import detect_landing
from vehicle_sim.commander.manual import MANUAL_MODES, ManualSource
from vehicle_sim.commander.modes import build_modes
from vehicle_sim.commander.orbit import OrbitLimits
from vehicle_sim.commander.settings import FailsafeSettings, ManualSettings
from vehicle_sim.commander.sources import (
    DescendSource,
    MissionSource,
    OffboardSource,
    Source,
    TrajectorySource,
)
from vehicle_sim.commander.types import (
    CommandResult,
    Event,
    LandedState,
    ManualInput,
    MissionState,
    Mode,
    OffboardSetpoint,
    VehicleStatus,
)
from vehicle_sim.plant.battery import charge_state

OFFBOARD_WALL_GRACE_S = 0.25
HOLD_BRAKE_DECEL_MPS2 = 2.5  # without a brake, a hold stops where this deceleration would
SD_NEAR_M = 1.0              # a brake starts from the current S_d when it is this close to the
SD_NEAR_MPS = 1.0            # vehicle's estimate (position m, velocity m/s), else from the estimate


class Commander:
    """Modes, arming, failsafes and the S_d they produce.

    ``settings``, ``failsafe_settings`` and ``manual_settings`` are called whenever fresh
    settings are needed (so param changes apply to the next leg); without the last two the
    defaults apply.
    ``navigator_factory(items, home, settings)`` builds the mission navigator. Each mode's
    checks and S_d source live in its own builder (``self.modes``, ``commander.modes``); the
    failsafes are decided by the detectors and the arbiter of ``commander.failsafe``.
    """

    def __init__(self, home: tuple[float, float, float],
                 settings: Callable[[], NavigatorSettings],
                 navigator_factory: Callable | None = None,
                 failsafe_settings: Callable[[], FailsafeSettings] | None = None,
                 manual_settings: Callable[[], ManualSettings] | None = None) -> None:
        self.home = home
        self.settings = settings
        self.failsafe_settings = failsafe_settings or FailsafeSettings
        self.manual_settings = manual_settings or ManualSettings
        self.manual = None                    # the latest stick input (ManualInput) or None
        self.manual_monitor = ManualControlMonitor()
        self.navigator_factory = navigator_factory
        self.armed = False
        self.mode = Mode.HOLD
        self.landed_state = LandedState.ON_GROUND
        self.events: deque[Event] = deque(maxlen=200)
        self.source: Source | None = None
        self.offboard = OffboardSetpoint()
        self.offboard_last_t: float | None = None
        self.mission_items: list = []
        self.mission_current = 0
        self.mission_state = MissionState.NO_MISSION
        self.navigator = None
        self.roi_ne: np.ndarray | None = None
        self.speed_override_mps: float | None = None   # DO_CHANGE_SPEED's cruise speed
        self.ground_since_s: float | None = None
        self.armed_since_s: float | None = None
        self.geofence_monitor = GeofenceMonitor()
        self.fence_circles: list[tuple[np.ndarray, float, bool]] = []   # (centre NE, r, incl.)
        self.fence_polygons: list[tuple[np.ndarray, bool]] = []
        self.rally_points: list = []
        self.status: VehicleStatus | None = None
        self.home_ned: np.ndarray | None = None      # home in the local frame; None = unset
        self.home_yaw_rad = 0.0
        self.home_manual = False
        # mission feasibility (mission_checks.check_mission, set by the vehicle):
        # (items, status, fence) -> the reasons the mission cannot be flown ([] = feasible)
        self.mission_checker: Callable[[list, VehicleStatus | None, Callable | None],
                                       list[str]] | None = None
        self.took_off = False                  # a takeoff since arming (for COM_DISARM_LAND)
        self.speed_mode: Mode | None = None    # the mode a commanded speed belongs to
        self.orbit_state = None                # the DO_ORBIT flown (orbit.OrbitState)
        self.datalink = DataLinkMonitor()
        self.battery_monitor = BatteryMonitor()
        self.position_monitor = PositionMonitor()
        self.failsafes = FailsafeArbiter()      # which failsafe acts, holds and clears
        self.modes = build_modes()              # one S_d builder per mode

    @property
    def failsafe(self) -> str | None:
        """The reason of the last failsafe carried out ("datalink", "offboard", ...), None
        when none (since arming, or since it cleared)."""
        return self.failsafes.reason

    # ------------------------------------------------------------------ helpers
    def _say(self, text: str, severity: int = mavlink.MAV_SEVERITY_INFO) -> None:
        self.events.append(Event("text", text=text, severity=severity))

    def _nav(self) -> NavigatorSettings:
        """The navigator settings with the commanded speeds (DO_CHANGE_SPEED) applied."""
        s = self.settings()
        if self.speed_mode is not None and self.speed_mode != self.mode:
            # as PX4: a commanded speed lasts while its mode stays active
            self.speed_override_mps = None
            self.speed_mode = None
        if self.speed_override_mps is not None:
            s = s._replace(v_cr_mps=self.speed_override_mps)
        return s

    def _fs(self) -> FailsafeSettings:
        return self.failsafe_settings()

    def _now(self) -> float:
        return self.status.t_s if self.status is not None else 0.0

    def _builder(self, start: np.ndarray, yaw: float, s: NavigatorSettings,
                 climb: float | None = None, sink: float | None = None,
                 ) -> trajectory.TrajectoryBuilder:
        return trajectory.TrajectoryBuilder(tuple(start), yaw_rad=yaw, v_cr_mps=s.v_cr_mps,
                                    climb_rate_mps=climb or s.climb_rate_mps,
                                    sink_rate_mps=sink or s.sink_rate_mps, ramp=s.ramp,
                                    t_alter_s=s.t_alter_s)

    def _hold_here(self) -> None:
        """Hold where the vehicle will stop (braking distance along its velocity)."""
        st = self.status
        if st is None:
            return
        brake = self._brake_here()
        if brake is not None:
            stop = brake.end_position_ned.copy()
            yaw = self._roi_yaw(stop, brake.end_yaw_rad)
            self.source = TrajectorySource(self._lead(brake, trajectory.Trajectory([trajectory.Hold(
                stop, 0.0, yaw)])), st.t_s)
            return
        v = st.vel_ned.copy()
        stop = st.pos_ned + v * (np.linalg.norm(v) / (2.0 * HOLD_BRAKE_DECEL_MPS2))
        if st.on_ground:
            stop = st.pos_ned.copy()
            stop[2] = 0.0                      # on the ground: rest there
        yaw = self._roi_yaw(stop, st.yaw_rad)
        self.source = TrajectorySource(trajectory.Trajectory([trajectory.Hold(stop, 0.0, yaw)]),
                                       st.t_s)

    def _brake_here(self) -> transition.Brake | None:
        """The lead-in of every trajectory started in flight: a brake from the current S_d
        state (position, velocity, acceleration, yaw, yaw rate) to rest within the ramp's
        limits (``transition.plan_brake``), after which the new trajectory starts from rest.
        The state is the current S_d where it is close to the vehicle (``SD_NEAR_M``,
        ``SD_NEAR_MPS``), else the estimate; offboard S_d is never used (stale at a loss).
        None on the ground or at rest: the new trajectory then starts as it always did."""
        st = self.status
        if st is None or st.on_ground or not self.armed:
            return None
        pos, vel, acc, yaw, rate = st.pos_ned, st.vel_ned, np.zeros(3), st.yaw_rad, 0.0
        if self.source is not None and not isinstance(self.source, OffboardSource):
            sd = self.source.sample(np.array([st.t_s]), st)
            if isinstance(self.source, MissionSource):
                for ev in self.source.drain_events():
                    self._mission_event(ev)
            p, v = sd.pos_ned[0], sd.vel_ned[0]
            if np.linalg.norm(p - st.pos_ned) < SD_NEAR_M and \
                    np.linalg.norm(v - st.vel_ned) < SD_NEAR_MPS and np.all(np.isfinite(
                        sd.acc_ned[0])) and math.isfinite(sd.yaw_rate_radps[0]):
                pos, vel, acc = p, v, sd.acc_ned[0]
                yaw, rate = float(sd.yaw_rad[0]), float(sd.yaw_rate_radps[0])
        s = self._nav()
        try:
            return transition.plan_brake(pos, vel, acc, yaw, rate, s.ramp, s.v_cr_mps, s.t_alter_s)
        except ValueError:          # a non-finite state: start as before, from the estimate
            return None

    @staticmethod
    def _lead(brake: transition.Brake | None, traj: trajectory.Trajectory) -> trajectory.Trajectory:
        """``traj`` preceded by ``brake`` (if any)."""
        if brake is None:
            return traj
        return trajectory.Trajectory(transition.with_lead_in(brake, traj.segments))

    def _lead_in(self, default_start: np.ndarray) -> tuple[transition.Brake | None, np.ndarray,
                                                           float]:
        """The brake leading into a new trajectory (``_brake_here``), the position (NED m, a
        copy) where it ends and its yaw (rad); without a brake ``default_start`` and the
        vehicle's yaw. Needs a status."""
        brake = self._brake_here()
        if brake is None:
            return None, np.array(default_start, dtype=float), self.status.yaw_rad
        return brake, brake.end_position_ned.copy(), brake.end_yaw_rad

    def _roi_yaw(self, pos: np.ndarray, default: float) -> float:
        if self.roi_ne is None:
            return default
        d = self.roi_ne - pos[:2]
        if math.hypot(d[0], d[1]) < 1.0:
            return default
        return math.atan2(d[1], d[0])

    def ned_of(self, lat_deg: float, lon_deg: float, alt_amsl_m: float) -> np.ndarray:
        return np.array(geodetic_to_ned(lat_deg, lon_deg, alt_amsl_m, *self.home))

    def geodetic_of(self, pos_ned: np.ndarray) -> tuple[float, float, float]:
        return ned_to_geodetic(float(pos_ned[0]), float(pos_ned[1]), float(pos_ned[2]),
                               *self.home)

    # ------------------------------------------------------------------ home
    def home_point(self) -> np.ndarray:
        """Home in the local NED frame (m); the local origin while home is unset."""
        return self.home_ned.copy() if self.home_ned is not None else np.zeros(3)

    def set_home(self, pos_ned: np.ndarray | None, yaw_rad: float | None = None
                 ) -> tuple[CommandResult, str]:
        """DO_SET_HOME: ``pos_ned`` None = the current position estimate (clears a manual home),
        else that point (NED m), which then sticks as a manual home."""
        st = self.status
        if pos_ned is None:
            if st is None or not st.estimator_ok:
                return CommandResult.TEMPORARILY_REJECTED, "Set home: no valid position"
            self.home_manual = False
            self._set_home(st.pos_ned, st.yaw_rad)
            return CommandResult.ACCEPTED, ""
        pos = np.asarray(pos_ned, dtype=float)
        if pos.shape != (3,) or not np.all(np.isfinite(pos)):
            return CommandResult.DENIED, "Set home: invalid position"
        self.home_manual = True
        self._set_home(pos, self.home_yaw_rad if yaw_rad is None else yaw_rad)
        return CommandResult.ACCEPTED, ""

    def _set_home(self, pos_ned: np.ndarray, yaw_rad: float) -> None:
        self.home_ned = np.array(pos_ned, dtype=float)
        self.home_yaw_rad = float(yaw_rad)
        self.events.append(Event("home"))

    def _update_home(self, st: VehicleStatus) -> None:
        """Automatic home while disarmed on the ground (PX4: when a valid position first
        exists, and again after moving > 1 m horizontally or > 1.5 m vertically from it)."""
        if self.armed or self.home_manual or not st.estimator_ok or not st.on_ground:
            return
        h = self.home_ned
        if h is None or math.hypot(st.pos_ned[0] - h[0], st.pos_ned[1] - h[1]) > 1.0 \
                or abs(st.pos_ned[2] - h[2]) > 1.5:
            self._set_home(st.pos_ned, st.yaw_rad)

    # ------------------------------------------------------------------ arming
    def prearm_failure(self) -> str:
        """Why a (not forced) arm would be denied now; "" when it would succeed. The
        endpoint's SYS_STATUS health bits follow the same checks."""
        st = self.status
        if st is None or not st.estimator_ok:
            return "Arming denied: estimator not converged"
        if st.battery_remaining < self._fs().bat_crit_thr:
            return "Arming denied: battery critically low"
        if self.mode == Mode.OFFBOARD and not self._offboard_fresh():
            return "Arming denied: no offboard setpoints"
        return self._manual_arm_failure() or self._arm_mission_check()

    def arm(self, force: bool = False) -> tuple[CommandResult, str]:
        st = self.status
        if self.armed:
            return CommandResult.ACCEPTED, "already armed"
        why = "" if force else self.prearm_failure()
        if why:
            return CommandResult.DENIED, why
        self.armed = True
        if not self.home_manual and st is not None and st.estimator_ok:
            self._set_home(st.pos_ned, st.yaw_rad)       # PX4 sets home at arming
        self.armed_since_s = self._now()
        self.failsafes.reset()
        self.took_off = False
        self.geofence_monitor.breached = False
        if st is not None:
            f = self._fs()
            self.battery_monitor.armed(charge_state(st.battery_remaining, f.bat_low_thr,
                                                    f.bat_crit_thr, f.bat_emergen_thr))
        self._say("Armed by external command")
        self.modes[self.mode].on_arm(self)
        return CommandResult.ACCEPTED, ""

    def _arm_mission_check(self) -> str:
        """PX4 refuses to arm in Mission mode while the mission is infeasible."""
        if self.mode != Mode.MISSION:
            return ""
        errors = self.mission_feasibility()
        return errors[0] if errors else ""

    def disarm(self, force: bool = False) -> tuple[CommandResult, str]:
        if not self.armed:
            return CommandResult.ACCEPTED, "already disarmed"
        st = self.status
        if not force and st is not None and not st.on_ground:
            return CommandResult.DENIED, "Disarming denied: not landed"
        self._disarm("Disarmed by external command")
        return CommandResult.ACCEPTED, ""

    def _disarm(self, text: str) -> None:
        self.armed = False
        self.armed_since_s = None
        self.landed_state = LandedState.ON_GROUND
        self._say(text)
        self.mode = self.modes[self.mode].on_disarm(self)
        self.source = None

    # ------------------------------------------------------------------ modes
    def set_mode(self, mode: Mode) -> tuple[CommandResult, str]:
        refused = None if mode == self.mode or not self.modes[mode].needs_position else \
            self._no_position(f"Mode {mode.value}")
        if refused:
            return refused           # refused: not a mode change (the failsafe stays)
        self.failsafes.takeover()    # a mode command ends the failsafe in force
        if mode == self.mode:
            return CommandResult.ACCEPTED, ""
        return self.modes[mode].activate(self)

    # ------------------------------------------------------------------ offboard
    def offboard_setpoint(self, sp: OffboardSetpoint) -> None:
        self.offboard = sp
        self.offboard_last_t = sp.t_s
        if isinstance(self.source, OffboardSource):
            self.source.sp = sp

    def attitude_override(self) -> tuple[float, float, float, float] | None:
        """The attitude setpoint (roll, pitch, yaw rad, thrust 0..1) to fly instead of S_d, if
        one is active: offboard attitude or body rates (``modes.offboard``), or a Descend's
        level attitude."""
        off = self.modes[Mode.OFFBOARD]
        if self.armed and isinstance(self.source, DescendSource) and self.status is not None:
            off.rate_target = None
            return self.source.attitude(self.status)
        if self.mode != Mode.OFFBOARD or not self.armed:
            off.rate_target = None
            return None
        return off.attitude(self)

    def _offboard_fresh(self) -> bool:
        """Setpoints count as arriving while the last one is younger than COM_OF_LOSS_T of
        simulated time, or younger than OFFBOARD_WALL_GRACE_S of wall time: clients stream on
        their wall clock, and at a high --speed a hiccup of theirs must not be a failsafe."""
        if self.offboard_last_t is None:
            return False
        if self._now() - self.offboard_last_t <= self._fs().of_loss_timeout_s:
            return True
        st = self.status
        return st is not None and st.wall_s - self.offboard.wall_s <= OFFBOARD_WALL_GRACE_S

    # ------------------------------------------------------------------ mission
    def set_mission(self, items: list) -> None:
        """Replace the stored mission (after a complete upload)."""
        self.mission_items = list(items)
        self.mission_current = 0
        self.mission_state = MissionState.NOT_STARTED if items else MissionState.NO_MISSION
        if self.mode == Mode.MISSION:
            self.navigator = None
            if self.armed:
                self.mode = Mode.HOLD
                self._hold_here()
        self.events.append(Event("mission_current", seq=0))
        for why in self.mission_feasibility():        # as PX4: stored, but reported
            self._say(why, mavlink.MAV_SEVERITY_CRITICAL)

    def mission_feasibility(self) -> list[str]:
        """Why the stored mission cannot be flown from where the vehicle is ([]: it can, or
        no ``mission_checker``); checked at upload and before Mission mode starts, as PX4."""
        if self.mission_checker is None or not self.mission_items:
            return []
        fence = self._fence_violated if self._fs().gf_action != 0 else None
        return self.mission_checker(self.mission_items, self.status, fence)

    def set_mission_current(self, seq: int) -> bool:
        if not (0 <= seq < max(1, len(self.mission_items))):
            return False
        self.mission_current = seq
        if self.mission_state == MissionState.COMPLETE:
            self.mission_state = MissionState.NOT_STARTED
        if self.mode == Mode.MISSION and self.armed:
            self.modes[Mode.MISSION].start(self)
        self.events.append(Event("mission_current", seq=seq))
        return True

    def start_mission(self, first: int | None = None) -> tuple[CommandResult, str]:
        if not self.mission_items:
            return CommandResult.DENIED, "Mission: no mission stored"
        errors = self.mission_feasibility()
        if errors:
            return CommandResult.DENIED, errors[0]
        if first is not None and 0 <= first < len(self.mission_items):
            self.mission_current = first
        elif self.mission_state == MissionState.COMPLETE:
            self.mission_current = 0
        self.mission_state = MissionState.NOT_STARTED
        self.navigator = None
        self.mode = Mode.HOLD          # force a fresh start
        return self.set_mode(Mode.MISSION)

    # ------------------------------------------------------------------ fence
    def set_fence(self, circles: list, polygons: list) -> None:
        self.fence_circles = circles
        self.fence_polygons = polygons

    def _fence_violated(self, pos: np.ndarray) -> str | None:
        """Which fence the NED point ``pos`` (m) breaks, in words, or None."""
        f = self._fs()
        return fence_violation(pos, self.home_point(), f.gf_max_hor_dist_m, f.gf_max_ver_dist_m,
                               self.fence_circles, self.fence_polygons)

    # ------------------------------------------------------------------ the loop
    def update_status(self, status: VehicleStatus) -> None:
        """Take the vehicle's state at the start of a block; run the land detector, the
        active mode and the failsafe checks."""
        self.status = status
        self._update_home(status)
        self._nav()                    # as PX4, a commanded speed ends with its mode
        dl = self._datalink_check(status)
        if not self.armed:
            self.ground_since_s = None
            return
        if self._land_detector(status):
            return                     # disarmed
        self._mode_on_active(status)
        self._failsafe_checks(status, dl)

    def _datalink_check(self, status: VehicleStatus) -> Decision | None:
        """The GCS link: announced armed or not, a decision to act on only when flying."""
        s = self._fs()
        dl = self.datalink.update(status.t_s, status.wall_s, status.gcs_heartbeat_t_s,
                                  status.gcs_heartbeat_wall_s, s.dl_loss_timeout_s,
                                  s.dl_loss_action, self.mode == Mode.LAND)
        if dl is not None and not (self.armed and not status.on_ground):
            self._say(dl.text, dl.severity)
            return None
        return dl

    def _land_detector(self, status: VehicleStatus) -> bool:
        """The land detector's verdict applied (landed state, texts, the navigator told of a
        touchdown); True when it disarmed the vehicle."""
        t = status.t_s
        s = self._fs()
        ld = detect_landing(t, status.on_ground, -float(status.pos_ned[2]), self.landed_state,
                            self.ground_since_s, self.took_off, self.armed_since_s,
                            self.mode == Mode.TAKEOFF, s.disarm_land_s, s.disarm_preflight_s)
        self.ground_since_s, self.took_off = ld.ground_since_s, ld.took_off
        for text in ld.texts:
            self._say(text)
        self.landed_state = ld.landed_state
        if ld.landed_now and self.navigator is not None and getattr(self.navigator, "landing",
                                                                     False):
            self.navigator.notify_landed(t)
        if ld.disarm:
            self._disarm(ld.disarm)
            return True
        return False

    def _mode_on_active(self, status: VehicleStatus) -> None:
        """Each block, the active mode's own work (completions, the landed state)."""
        self.modes[self.mode].on_active(self, status)

    def _failsafe_checks(self, status: VehicleStatus, dl: Decision | None) -> None:
        """The failsafe detectors in turn; the arbiter decides what acts."""
        t = status.t_s
        s = self._fs()
        # offboard loss: a mode fallback, undone when setpoints arrive again (as PX4); a hold
        # fallback that lasts QT_OBL_LAND_T (> 0; off by default, as PX4) lands
        self._failsafe(offboard_check(t, self.mode, self._offboard_fresh(),
                                      self.failsafes.in_force, s.of_loss_action,
                                      s.of_loss_land_s))
        # position estimate lost: Land (PX4's mode fallback; Descend is reported as LAND),
        # back to the mode it interrupted when the estimate returns; on the ground only told
        pd = self.position_monitor.update(status.position_aided, status.position_eph_m,
                                          s.pos_fs_eph_m)
        if pd is not None and status.on_ground:
            self._say(pd.text, pd.severity)
        else:
            self._failsafe(pd)
        self._failsafe(dl)
        self._manual_update(status)    # sticks and their loss (NAV_RCL_ACT)
        if not self.armed or status.on_ground:
            return
        s_chg = charge_state(status.battery_remaining, s.bat_low_thr, s.bat_crit_thr,
                             s.bat_emergen_thr)
        self._failsafe(self.battery_monitor.update(s_chg, s.low_bat_action))
        self._failsafe(self.geofence_monitor.update(self._fence_violated(status.pos_ned),
                                                    s.gf_action))
        due = self.failsafes.due(t, self.armed)      # a delayed action whose hold is over
        if due is not None:
            self._say(due.text, due.severity)
            self._carry_out(due)

    def _failsafe(self, d: Decision | None) -> None:
        """A detector's decision through the arbiter: announced, and carried out (or the
        interrupted mode resumed) as the arbiter says."""
        if d is None:
            return
        self._say(d.text, d.severity)
        if d.clears:
            then = self.failsafes.clears(d.reason, self.mode, self.armed)
            if isinstance(then, Decision):
                self._say(then.text, then.severity)
                self._carry_out(then)
            elif then is not None and self.modes[then].resumable:
                self.set_mode(then)
            return
        act = self.failsafes.trigger(d, self.mode, self.armed, self._now())
        if act is not None:
            if act.text != d.text:                # another failsafe, or a hold delay
                self._say(act.text, act.severity)
            self._carry_out(act)

    def _carry_out(self, d: Decision) -> None:
        """Switch mode as the failsafe decision ``d`` says and record it with the arbiter."""
        act = d.action
        before = self.mode
        if act in (Action.HOLD, Action.POSCTL):
            self.mode = Mode.HOLD if act == Action.HOLD else Mode.POSCTL
            self._hold_here()
        elif act == Action.RTL:
            self.rtl()
        elif act == Action.LAND and d.reason == "position":
            self.modes[Mode.LAND].descend(self)
        elif act == Action.LAND:
            self.land()
        elif act == Action.TERMINATE:
            self._disarm("Flight termination: motors off")
        else:
            self._disarm("Disarmed by failsafe")
        self.failsafes.engage(d, before, self.mode, self.armed, self._now())

    # ------------------------------------------------------------------ commands
    def _no_position(self, what: str) -> tuple[CommandResult, str] | None:
        """PX4 refuses a mode that cannot run: while the horizontal position estimate is
        lost in flight only Descend can (TEMPORARILY_REJECTED with the reason); else None."""
        if self.armed and self.position_monitor.lost:
            return CommandResult.TEMPORARILY_REJECTED, f"{what}: no position estimate"
        return None

    def _enter(self, mode: Mode) -> VehicleStatus | None:
        """Start of a LAND or RTL command: it ends a failsafe that could clear and switches to
        ``mode``; the status, or None (and no switch) while there is none."""
        self.failsafes.takeover()
        st = self.status
        if st is not None:
            self.mode = mode
        return st

    def _not_flying(self, what: str) -> tuple[CommandResult, str] | None:
        """A command that needs the vehicle in the air with a position estimate: the refusal
        (TEMPORARILY_REJECTED with the reason), or None."""
        st = self.status
        if not self.armed or st is None or st.on_ground:
            return CommandResult.TEMPORARILY_REJECTED, f"{what}: not flying"
        return self._no_position(what)

    def takeoff(self, alt_above_home_m: float | None) -> tuple[CommandResult, str]:
        """NAV_TAKEOFF (``modes.takeoff``): ``alt_above_home_m`` None, NaN or <= 0 takes
        MIS_TAKEOFF_ALT."""
        return self.modes[Mode.TAKEOFF].command(self, alt_above_home_m)

    def land(self) -> tuple[CommandResult, str]:
        """NAV_LAND here (``modes.land``)."""
        return self.modes[Mode.LAND].command(self)

    def rtl(self) -> tuple[CommandResult, str]:
        """NAV_RETURN_TO_LAUNCH (``modes.rtl``)."""
        return self.modes[Mode.RTL].command(self)

    def reposition(self, pos_ned: np.ndarray, yaw_rad: float | None) -> tuple[CommandResult, str]:
        """DO_REPOSITION to ``pos_ned`` (NED m) in Hold (``modes.hold``)."""
        return self.modes[Mode.HOLD].reposition(self, pos_ned, yaw_rad)

    def orbit(self, radius_m: float, speed_mps: float, yaw_behaviour: float,
              centre_ne: np.ndarray | None, centre_down_m: float | None,
              limits: OrbitLimits | None = None) -> tuple[CommandResult, str]:
        """DO_ORBIT (``modes.orbit``)."""
        return self.modes[Mode.ORBIT].command(self, radius_m, speed_mps, yaw_behaviour,
                                              centre_ne, centre_down_m, limits)

    def change_speed(self, speed_type: float, value_mps: float) -> tuple[CommandResult, str]:
        """MAV_CMD_DO_CHANGE_SPEED as a command, as PX4 (px4-semantics.md §3): always
        ACCEPTED. PX4's navigator ignores p1 (``speed_type``) for storing: ``value_mps`` > 0
        becomes the horizontal cruise speed of the current mode, <= 0 or NaN (the spec's -1
        "no change" and -2 "default" alike) goes back to MPC_XY_CRUISE
        (``navigator_main.cpp``). It acts at once only with p1 = 1 (ground speed) and a speed
        > 0 (``FlightModeManager.cpp`` handleCommand): the leg under way in MISSION, the goto
        under way in HOLD, ramped over t_alter; otherwise from the next leg or goto on.
        ORBIT ignores it (PX4's orbit speed comes from DO_ORBIT p2 only). The speed lasts
        while the mode stays, as PX4's navigator resets it on every mode's activation."""
        value = value_mps if math.isfinite(value_mps) and value_mps > 0 else None
        self._nav()                    # drops a speed left from another mode
        self.speed_override_mps = value
        self.speed_mode = self.mode if value is not None else None
        st = self.status
        immediate = value is not None and math.isfinite(speed_type) and \
            round(speed_type) == mavlink.SPEED_TYPE_GROUNDSPEED
        s = self._nav()
        if self.mode == Mode.MISSION and self.navigator is not None and \
                hasattr(self.navigator, "change_speed"):
            self.navigator.change_speed(s, st.t_s if st is not None else 0.0,
                                        immediate and self.armed)
        elif immediate and self.armed and st is not None and \
                self.mode in (Mode.HOLD, Mode.POSCTL) and \
                isinstance(self.source, TrajectorySource):
            src = self.source
            new = change_trajectory_speed(src.traj, st.t_s - src.t0_s, s.v_cr_mps,
                                          s.climb_rate_mps, s.sink_rate_mps, s.ramp,
                                          s.t_alter_s)
            if new is not None:
                src.traj = new
        return CommandResult.ACCEPTED, ""

    def set_roi(self, roi_ned: np.ndarray | None) -> tuple[CommandResult, str]:
        self.roi_ne = None if roi_ned is None else np.array(roi_ned[:2], dtype=float)
        if self.armed and self.mode in (Mode.HOLD, Mode.POSCTL) and self.status is not None \
                and not self.status.on_ground:
            self._hold_at_current_sd()
        return CommandResult.ACCEPTED, ""

    def _hold_at_current_sd(self) -> None:
        st = self.status
        brake = self._brake_here()
        pos = self._current_sd_position(st) if brake is None else brake.end_position_ned
        yaw = st.yaw_rad if brake is None else brake.end_yaw_rad
        self.source = TrajectorySource(
            self._lead(brake, trajectory.Trajectory(
                [trajectory.Hold(pos, 0.0, self._roi_yaw(pos, yaw))])), st.t_s)

    def _current_sd_position(self, st: VehicleStatus) -> np.ndarray:
        if self.source is not None:
            return self.source.sample(np.array([st.t_s]), st).pos_ned[0].copy()
        return st.pos_ned.copy()

    # ------------------------------------------------------------------ sticks
    def manual_control_input(self, inp: ManualInput) -> None:
        """A MANUAL_CONTROL sample (``vehicle_sim.mavlink.manual_control``), selected as PX4's
        ManualControlSelector does: ignored with ``COM_RC_IN_MODE`` 0 (RC only; the simulator
        has no RC) and 4 (stick input disabled); with 1-3 the first link that sends sticks is
        kept while its input is fresh."""
        if self._fs().rc_in_mode in (0, 4):
            return
        cur = self.manual
        if cur is not None and cur.source != inp.source and self.manual_control_ok():
            return
        self.manual = inp
        if isinstance(self.source, ManualSource):
            self.source.sticks = inp

    def manual_control_ok(self) -> bool:
        """Whether stick input is present: the last sample is younger than ``COM_RC_LOSS_T``
        of simulated time, or of wall time (PX4 SITL's rcS multiplies COM_RC_LOSS_T by the
        speed factor: joysticks send on their own clock)."""
        m = self.manual
        if m is None:
            return False
        f = self._fs()
        if f.rc_in_mode in (0, 4):
            return False
        st = self.status
        t_s, wall_s = (st.t_s, st.wall_s) if st is not None else (m.t_s, m.wall_s)
        limit = f.rc_loss_timeout_s
        return t_s - m.t_s <= limit or wall_s - m.wall_s <= limit

    def _manual_settings(self) -> ManualSettings:
        return self.manual_settings()

    def free_horizontal(self) -> bool:
        """Whether the horizontal channel holds no position: Altitude mode, and Position mode
        while the sticks fly a velocity (until the position locks). The flight core then
        keeps the horizontal integrals at zero: they are a position loop's, and what they
        gather at speed (drag the feedforward misses) would push on after the stop."""
        src = self.source
        return self.armed and isinstance(src, ManualSource) and (src.altitude
                                                                  or not src.xy_locked)

    def _manual_arm_failure(self) -> str:
        """PX4 refuses to arm in a mode that needs sticks while there are none."""
        if self.mode in MANUAL_MODES and not self.manual_control_ok():
            return "Arming denied: no manual control input"
        return ""

    def _manual_update(self, status: VehicleStatus) -> None:
        """Each block: sticks that time out are centred (PX4's Sticks), a stick mode entered
        without sticks (a failsafe fallback) takes them once they come, and the loss detector
        runs (its decision is applied here; it acts only in the air)."""
        fresh = self.manual_control_ok()
        if isinstance(self.source, ManualSource):
            self.source.sticks = self.manual if fresh else None
        elif fresh and self.armed and self.mode in MANUAL_MODES:
            self.modes[self.mode].start(self)
        f = self._fs()
        bits = f.rc_loss_except
        excepted = (self.mode == Mode.MISSION and bits & 1) or \
            (self.mode in (Mode.HOLD, Mode.TAKEOFF) and bits & 2) or \
            (self.mode == Mode.OFFBOARD and bits & 4)
        d = self.manual_monitor.update(status.t_s, fresh, self.armed, bool(excepted),
                                       f.rc_loss_action, f.rc_in_mode, not status.on_ground)
        self._failsafe(d)          # Hold and Land clear as the data-link's (PX4 v1.14/1.15)

    def sample(self, t: np.ndarray) -> tuple[trajectory.DesiredState, bool]:
        """S_d for the block's controller times ``t`` (s); plus whether the integrators must
        be held at zero (armed but resting on the ground waiting for a climb)."""
        st = self.status
        if self.source is None or not self.armed:
            pos = st.pos_ned.copy() if st is not None else np.zeros(3)
            if st is not None and st.on_ground:
                pos[2] = 0.0
            hold = trajectory.Hold(pos, 0.0, st.yaw_rad if st else 0.0)
            src = TrajectorySource(trajectory.Trajectory([hold]), 0.0)
            return src.sample(t, st), True
        sd = self.source.sample(t, st)
        if isinstance(self.source, MissionSource):
            for ev in self.source.drain_events():
                self._mission_event(ev)
        resting = bool(st.on_ground and sd.pos_ned[-1, 2] > -0.05)
        return sd, resting

    def _mission_event(self, ev) -> None:
        kind = getattr(ev, "kind", "")
        seq = int(getattr(ev, "seq", -1))
        if kind == "current":
            self.mission_current = seq
            self.events.append(Event("mission_current", seq=seq))
        elif kind == "reached":
            self.events.append(Event("mission_reached", seq=seq))
        elif kind == "finished":
            self.mission_state = MissionState.COMPLETE
            self.events.append(Event("mission_finished", seq=seq))
            self._say("Mission finished")
