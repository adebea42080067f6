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
from flightplan.angles import wrap_angle
from flightplan.geodesy import geodetic_to_ned, ned_to_geodetic
from flightplan.mission import LAND_BELOW_GROUND_M
from flightplan.settings import NavigatorSettings
from vehicle_sim.commander.failsafe import (
    ACTION_WORDS,
    Action,
    BatteryMonitor,
    DataLinkMonitor,
    Decision,
    ManualControlMonitor,
    PositionMonitor,
    geofence_action,
    offboard_land_due,
    offboard_loss_action,
)
from vehicle_sim.commander.geofence import fence_violation
from vehicle_sim.commander.land_detector import detect_landing
from vehicle_sim.commander.manoeuvres import Manoeuvres
from vehicle_sim.commander.manual import MANUAL_MODES, ManualModes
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
    MissionState,
    Mode,
    OffboardSetpoint,
    VehicleStatus,
)
from vehicle_sim.plant.battery import charge_state

OFFBOARD_WALL_GRACE_S = 0.25
RTL_LANDING_HEIGHT_M = 5.0   # an RTL below this height (m) and descending is landing
RTL_DESCENDING_MPS = 0.1     # (down speed m/s)
RATE_TARGET_TILT_MAX_RAD = math.radians(45.0)  # body-rate offboard: roll/pitch target limit
HOLD_BRAKE_DECEL_MPS2 = 2.5  # without a brake, a hold stops where this deceleration would
SD_NEAR_M = 1.0              # a brake starts from the current S_d when it is this close to the
SD_NEAR_MPS = 1.0            # vehicle's estimate (position m, velocity m/s), else from the estimate


class Commander(Manoeuvres, ManualModes):
    """Modes, arming, failsafes and the S_d they produce.

    ``settings``, ``failsafe_settings`` and ``manual_settings`` are called whenever fresh
    settings are needed (so param changes apply to the next leg); without the last two the
    defaults apply.
    ``navigator_factory(items, home, settings)`` builds the mission navigator.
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
        self.fence_breached = False
        self.fence_circles: list[tuple[np.ndarray, float, bool]] = []   # (centre NE, r, incl.)
        self.fence_polygons: list[tuple[np.ndarray, bool]] = []
        self.rally_points: list = []
        self.status: VehicleStatus | None = None
        self.failsafe: str | None = None
        self._rate_target: list[float] | None = None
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
        self._of_fallback_since_s: float | None = None   # when the offboard hold fallback began
        # (reason, action, mode before, mode the failsafe set) of the failsafe that may clear
        self._fs_resume: tuple[str, Action, Mode, Mode] | None = None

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
        self.failsafe = None
        self._fs_resume = None
        self.took_off = False
        self.fence_breached = False
        if st is not None:
            f = self._fs()
            self.battery_monitor.armed(charge_state(st.battery_remaining, f.bat_low_thr,
                                                    f.bat_crit_thr, f.bat_emergen_thr))
        self._say("Armed by external command")
        if self.mode in MANUAL_MODES and self.manual_control_ok():
            self._start_manual()
        elif self.mode in (Mode.HOLD, Mode.POSCTL, Mode.LAND, Mode.RTL):
            if self.mode in (Mode.LAND, Mode.RTL):
                self.mode = Mode.HOLD
            self._hold_here()
        elif self.mode == Mode.MISSION:
            self._start_mission_navigation()
        elif self.mode == Mode.OFFBOARD and st is not None:
            # armed again in OFFBOARD (e.g. after an auto-disarm there): fly the setpoints
            self.source = OffboardSource(st)
            self.source.sp = self.offboard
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
        if self.mode in (Mode.LAND, Mode.RTL, Mode.TAKEOFF, Mode.ORBIT):
            self.mode = Mode.HOLD
        if self.mode == Mode.MISSION and self.mission_state == MissionState.COMPLETE:
            self.mode = Mode.HOLD
        self.source = None

    # ------------------------------------------------------------------ modes
    def set_mode(self, mode: Mode) -> tuple[CommandResult, str]:
        refused = None if mode in (Mode.LAND, self.mode) else \
            self._no_position(f"Mode {mode.value}")
        if refused:
            return refused           # refused: not a mode change (the failsafe stays)
        self._fs_resume = None       # a mode command ends a failsafe that could clear
        st = self.status
        if mode == self.mode:
            return CommandResult.ACCEPTED, ""
        if mode == Mode.OFFBOARD:
            if not self._offboard_fresh():
                return CommandResult.TEMPORARILY_REJECTED, "Offboard: no setpoints arriving"
            self.mode = Mode.OFFBOARD
            if st is not None:
                self.source = OffboardSource(st)
                self.source.sp = self.offboard
            self._say("Switched to offboard")
            return CommandResult.ACCEPTED, ""
        if mode == Mode.MISSION:
            if not self.mission_items:
                return CommandResult.TEMPORARILY_REJECTED, "Mission: no mission stored"
            errors = self.mission_feasibility()
            if errors:
                return CommandResult.DENIED, errors[0]
            self.mode = Mode.MISSION
            if self.armed:
                self._start_mission_navigation()
            return CommandResult.ACCEPTED, ""
        if mode == Mode.TAKEOFF:
            return self.takeoff(None)
        if mode == Mode.LAND:
            return self.land()
        if mode == Mode.RTL:
            return self.rtl()
        if mode == Mode.ORBIT:
            return CommandResult.TEMPORARILY_REJECTED, "Orbit needs DO_ORBIT"
        if mode in MANUAL_MODES:
            return self._set_manual_mode(mode)
        # HOLD
        self.mode = mode
        if self.armed:
            self._hold_here()
        return CommandResult.ACCEPTED, ""

    # ------------------------------------------------------------------ offboard
    def offboard_setpoint(self, sp: OffboardSetpoint) -> None:
        self.offboard = sp
        self.offboard_last_t = sp.t_s
        if isinstance(self.source, OffboardSource):
            self.source.sp = sp

    def attitude_override(self) -> tuple[float, float, float, float] | None:
        """The attitude setpoint (roll, pitch, yaw rad, thrust 0..1) to fly instead of S_d, if
        one is active: offboard attitude or body rates, or a Descend's level attitude.
        Body-rate setpoints are integrated into an attitude target (small-angle: body rates
        taken as Euler rates), roll and pitch kept within 45 deg."""
        sp = self.offboard
        if self.armed and isinstance(self.source, DescendSource) and self.status is not None:
            self._rate_target = None
            return self.source.attitude(self.status)
        if self.mode != Mode.OFFBOARD or not self.armed:
            self._rate_target = None
            return None
        if sp.attitude is not None:
            self._rate_target = None
            return sp.attitude
        if sp.attitude_rates is not None and self.status is not None:
            t = self.status.t_s
            if getattr(self, "_rate_target", None) is None:
                self._rate_target = [0.0, 0.0, self.status.yaw_rad, t]
            roll, pitch, yaw, t_last = self._rate_target
            dt = max(0.0, t - t_last)
            lim = RATE_TARGET_TILT_MAX_RAD
            roll = max(-lim, min(lim, roll + sp.attitude_rates[0] * dt))
            pitch = max(-lim, min(lim, pitch + sp.attitude_rates[1] * dt))
            yaw = float(wrap_angle(yaw + sp.attitude_rates[2] * dt))
            self._rate_target = [roll, pitch, yaw, t]
            return roll, pitch, yaw, sp.attitude_rates[3]
        return None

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
            self._start_mission_navigation()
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

    def _start_mission_navigation(self) -> None:
        st = self.status
        if self.navigator_factory is None or st is None:
            return
        if self.mission_state == MissionState.COMPLETE:
            self.mission_current = 0
        brake, start, yaw = self._lead_in(st.pos_ned)   # from the old source, before it goes
        self.navigator = self.navigator_factory(self.mission_items, self.home, self._nav())
        self.navigator.start(self.mission_current, start, yaw, st.t_s, st.on_ground,
                             lead_in=transition.with_lead_in(brake, []))
        self.source = MissionSource(self.navigator)
        self.mission_state = MissionState.ACTIVE
        if st.on_ground:
            self.landed_state = LandedState.TAKEOFF
        self._say(f"Mission started at item {self.mission_current}")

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
        """Take the vehicle's state at the start of a block; run detectors and failsafes."""
        self.status = status
        self._update_home(status)
        t = status.t_s
        self._nav()                    # as PX4, a commanded speed ends with its mode
        s = self._fs()
        # GCS link: announced armed or not, acted on when flying
        dl = self.datalink.update(t, status.wall_s, status.gcs_heartbeat_t_s,
                                  status.gcs_heartbeat_wall_s, s.dl_loss_timeout_s,
                                  s.dl_loss_action, self.mode == Mode.LAND)
        if dl is not None and not (self.armed and not status.on_ground):
            self._say(dl.text, dl.severity)
            dl = None
        # land detector and auto-disarm
        if not self.armed:
            self.ground_since_s = None
            return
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
            return
        # mode completions
        if self.mode == Mode.TAKEOFF and self.source is not None and self.source.done(t):
            self.landed_state = LandedState.IN_AIR
            self.mode = Mode.HOLD
            self._say("Takeoff complete: holding")
        if self.mode == Mode.MISSION and self.navigator is not None:
            if getattr(self.navigator, "landing", False) and not status.on_ground and \
                    self.landed_state != LandedState.ON_GROUND:
                self.landed_state = LandedState.LANDING
        if self.mode in (Mode.LAND, Mode.RTL) and not status.on_ground:
            if isinstance(self.source, TrajectorySource) and \
                    -status.pos_ned[2] < RTL_LANDING_HEIGHT_M and self.mode == Mode.RTL and \
                    status.vel_ned[2] > RTL_DESCENDING_MPS:
                self.landed_state = LandedState.LANDING
        # offboard loss: a mode fallback, undone when setpoints arrive again (as PX4); a hold
        # fallback that lasts QT_OBL_LAND_T (> 0; off by default, as PX4) lands
        fs = self._fs_resume
        if self.mode == Mode.OFFBOARD and not self._offboard_fresh():
            act = offboard_loss_action(s.of_loss_action)
            self._apply_failsafe(Decision(act, "offboard", "Failsafe: offboard setpoints lost, "
                                          + ACTION_WORDS.get(act, "")))
            self._of_fallback_since_s = t
        elif fs is not None and fs[0] == "offboard" and self._offboard_fresh():
            self._resume(Mode.OFFBOARD, "Offboard setpoints regained")
        elif fs is not None and fs[0] == "offboard" and self.mode == fs[3] and \
                self.mode in (Mode.HOLD, Mode.POSCTL) and \
                offboard_land_due(t, self._of_fallback_since_s, s.of_loss_land_s):
            self._apply_failsafe(Decision(Action.LAND, "offboard_land", "Failsafe: offboard "
                                          "setpoints still lost, landing"))
        if self._fs_resume is None or self._fs_resume[0] != "offboard":
            self._of_fallback_since_s = None
        # position estimate lost: Land (PX4's mode fallback; Descend is reported as LAND),
        # back to the mode it interrupted when the estimate returns
        pd = self.position_monitor.update(status.position_aided, status.position_eph_m,
                                          s.pos_fs_eph_m)
        if pd is not None and not status.on_ground:
            if pd.clears:
                self._say(pd.text, pd.severity)
                fs = self._fs_resume
                if fs is not None and fs[0] == "position":
                    self._resume(fs[2], "")
            else:
                self._apply_failsafe(pd)
        elif pd is not None:
            self._say(pd.text, pd.severity)
        if dl is not None:
            if dl.clears:
                self._say(dl.text, dl.severity)
                fs = self._fs_resume
                if fs is not None and fs[0] == "datalink" and fs[1] in (Action.HOLD, Action.LAND):
                    # PX4 v1.14/v1.15: Hold and Land clear when the link returns
                    self._resume(fs[2], "")
            else:
                self._apply_failsafe(dl)
        self._manual_update(status)    # sticks and their loss (NAV_RCL_ACT)
        if not self.armed or status.on_ground:
            return
        # battery
        s_chg = charge_state(status.battery_remaining, s.bat_low_thr, s.bat_crit_thr,
                             s.bat_emergen_thr)
        d = self.battery_monitor.update(s_chg, s.low_bat_action)
        if d is not None:
            self._apply_failsafe(d)
        # geofence
        why = self._fence_violated(status.pos_ned)
        if why and not self.fence_breached:
            self.fence_breached = True
            if s.gf_action == 0:      # PX4: no geofence checks at all with GF_ACTION 0
                return
            self._apply_failsafe(Decision(geofence_action(s.gf_action), "geofence",
                                          f"Geofence breached: {why}",
                                          mavlink.MAV_SEVERITY_CRITICAL))
        elif not why:
            self.fence_breached = False

    def _apply_failsafe(self, d: Decision) -> None:
        """Carry out a failsafe decision (announce it; switch mode as it says). In Land, only
        Terminate and Disarm act (nothing else is more severe)."""
        self._say(d.text, d.severity)
        act = d.action
        if act in (Action.NONE, Action.WARN) or not self.armed:
            return
        if self.mode == Mode.LAND and act not in (Action.TERMINATE, Action.DISARM):
            return
        before = self.mode
        if act in (Action.HOLD, Action.POSCTL):
            self.mode = Mode.HOLD if act == Action.HOLD else Mode.POSCTL
            self._hold_here()
        elif act == Action.RTL:
            self.rtl()
        elif act == Action.LAND and d.reason == "position":
            self._descend()
        elif act == Action.LAND:
            self.land()
        elif act == Action.TERMINATE:
            self._disarm("Flight termination: motors off")
        else:
            self._disarm("Disarmed by failsafe")
        self.failsafe = d.reason
        self._fs_resume = (d.reason, act, before, self.mode) if self.armed else None

    def _descend(self) -> None:
        """PX4's Descend (Land without a horizontal position; reported as AUTO.LAND): level,
        sinking at MPC_LAND_SPEED on the barometric height (``DescendSource``)."""
        st = self.status
        self.mode = Mode.LAND
        if st is None:
            return
        self.source = DescendSource(st, self._nav().land_speed_mps, LAND_BELOW_GROUND_M)
        self.landed_state = LandedState.LANDING

    def _resume(self, mode: Mode, text: str) -> None:
        """Undo the failsafe that may clear: back to ``mode`` if the vehicle is still in the
        mode the failsafe set (no mode change since)."""
        fs, self._fs_resume = self._fs_resume, None
        self.failsafe = None
        if fs is None or not self.armed or self.mode != fs[3]:
            return
        if text:
            self._say(text)
        if mode in (Mode.HOLD, Mode.POSCTL, Mode.ALTCTL, Mode.MISSION, Mode.OFFBOARD, Mode.RTL):
            self.set_mode(mode)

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
