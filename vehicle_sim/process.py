"""The vehicle process: the flight stack (``autopilot.core.FlightCore``), the commander, the
parameter table, the battery and the MAVLink endpoint, paced against the wall clock at ``--speed``.

Every timestamp the vehicle sends is simulated time. The loop advances the simulation in 100 Hz
controller cycles up to ``speed * wall time``, hands each block its S_d from the commander,
reads the sockets between blocks and sends the streams that are due.
"""

from __future__ import annotations

import json
import math
import select
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan.fence import GeoCircle, fence_from_items
from flightplan.geodesy import PX4_SITL_HOME
from flightplan.mission import MissionItem
from flightplan.settings import NavigatorSettings
from vehicle_sim.autopilot.core import CONTROL_DT_S, FlightCore, sd_rows
from vehicle_sim.autopilot.estimation import euler_to_quat
from vehicle_sim.autopilot.geo import ned_to_geodetic_fast
from vehicle_sim.commander.commander import Commander
from vehicle_sim.commander.mission_checks import FeasibilitySettings, check_mission
from vehicle_sim.commander.settings import FailsafeSettings, ManualSettings
from vehicle_sim.commander.types import Event, LandedState, Mode, VehicleStatus
from vehicle_sim.mavlink.endpoint import MavlinkEndpoint
from vehicle_sim.mavlink.failure_injection import (
    InjectedFailures,
    battery_reading,
    inject_failure,
)
from vehicle_sim.mavlink.link import Link
from vehicle_sim.mavlink.signing import VehicleSigning
from vehicle_sim.mavlink.telemetry import SIM_GPS_HDOP, SIM_GPS_VDOP, Telemetry
from vehicle_sim.params.store import ParamStore
from vehicle_sim.payload.camera import MAV_CMD_IMAGE_STOP_CAPTURE, Camera
from vehicle_sim.payload.gimbal import Gimbal
from vehicle_sim.persist import read_with_fallback, write_atomic
from vehicle_sim.plant.battery import Battery, charge_state, rotor_power_w
from vehicle_sim.plant.params import GRAVITY_MPS2, WindParams

PX4_GCS_LOCAL_PORT = 18570       # PX4 SITL instance 0: GCS link local port (remote 14550)
PX4_API_LOCAL_PORT = 14580       # PX4 SITL instance 0: API/offboard link (remote 14540)
GPS_FIX_STALE_S = 1.0            # no fix for this long: GPS_RAW_INT reports no fix (PX4)
#: PX4 SITL's default home (PX4_HOME_LAT/LON/ALT: Zurich), WGS84 deg, deg, m AMSL


@dataclass
class ProcessConfig:
    """Everything the command line sets."""

    udp_out: list[tuple[str, int]] = field(default_factory=list)
    speed: float = 1.0
    home: tuple[float, float, float] = PX4_SITL_HOME   # the local frame's origin
    wind_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gust_sigma_mps: float = 0.0
    seed: int = 0
    sysid: int | None = None             # None: the MAV_SYS_ID param
    instance: int = 0
    state_dir: str | None = None
    controller: str | None = None
    sensing: str = "full"
    duration_s: float | None = None      # stop after this much simulated time (tests)
    quiet: bool = False
    param_file: str | None = None        # params to set at start (QGroundControl/MAVProxy file)
    signing_key: bytes | None = None     # --signing-key-file's key (None: stored or none)
    log_dir: str | None = None           # ULog per flight here (None: <state_dir>/log, if any)

    def links(self) -> list[tuple[str, tuple[str, int], int]]:
        """(name, remote, local bind port) of every link: PX4 SITL's for instance n (the API
        link to 14540 + n, every instance's ground-station link to 14550)."""
        n = self.instance
        if self.udp_out:
            return [(f"udp-out {h}:{p}", (h, p), 0) for h, p in self.udp_out]
        return [("api", ("127.0.0.1", 14540 + n), PX4_API_LOCAL_PORT + n),
                ("gcs", ("127.0.0.1", 14550), PX4_GCS_LOCAL_PORT + n)]


class VehicleProcess:
    """One simulated vehicle on the network."""

    def _load_param_file(self, path: str) -> None:
        """Set every param of a param file (``vehicle-sim tune`` writes one, so does
        QGroundControl from a PX4 vehicle) that this vehicle has; the others are listed in
        one warning line and skipped, as QGroundControl skips params a vehicle lacks.
        ValueError naming the file and the param at the first value out of range. Each set is
        stored like a PARAM_SET (in --state-dir when given)."""
        from flightplan.param_file import read_param_file, split_known

        known, unknown = split_known(read_param_file(path), set(self.params.names()))
        if unknown:        # one line, on stderr even with --quiet
            print(f"vehicle-sim: warning: --param-file {path}: {len(unknown)} params this "
                  f"vehicle does not have, skipped: {' '.join(unknown)}", file=sys.stderr,
                  flush=True)
        try:
            self.params.set_many({e.name: e.value for e in known})
        except ValueError as exc:
            raise ValueError(f"--param-file {path}: {exc}") from exc
        self.log(f"params: {len(known)} set from {path}")

    def __init__(self, cfg: ProcessConfig) -> None:
        self.cfg = cfg
        self.sysid = (cfg.sysid or 1) + cfg.instance       # final once the params are read
        self.state_dir = Path(cfg.state_dir) if cfg.state_dir else None
        if self.state_dir is not None:
            self.state_dir.mkdir(parents=True, exist_ok=True)
        self.params = ParamStore(self.state_dir)
        self._nav_cache: NavigatorSettings | None = None
        self._fs_cache: FailsafeSettings | None = None
        self._man_cache: ManualSettings | None = None
        for w in self.params.warnings:
            self.log(f"params: {w}")
        # the system id: --sysid if given, else MAV_SYS_ID as stored (read once at start, as
        # PX4 reads it at boot: a change applies at the next start), plus --instance
        base = cfg.sysid if cfg.sysid is not None else int(self.params.get("MAV_SYS_ID"))
        if not 1 <= base + cfg.instance <= 254:
            raise ValueError(f"system id {base} + --instance {cfg.instance} must be in 1..254 "
                             "(MAV_SYS_ID or --sysid)")
        self.sysid = base + cfg.instance
        if cfg.param_file:
            self._load_param_file(cfg.param_file)
        if cfg.controller is not None:
            self.params.set("TRJ_CTRL_MODE", 0 if cfg.controller == "paper" else 1)
        wind = WindParams(steady_n_mps=cfg.wind_ned_mps[0], steady_e_mps=cfg.wind_ned_mps[1],
                          steady_d_mps=cfg.wind_ned_mps[2], gust_sigma_mps=cfg.gust_sigma_mps)
        self.core = FlightCore((0.0, 0.0, 0.0), 0.0, controller=self.params.controller_mode(),
                               sensing=cfg.sensing, gains=self.params.controller_gains(),
                               sensors=self.params.sensor_params(),
                               estimator=self.params.estimator_params(), wind=wind,
                               seed=cfg.seed, home=cfg.home)
        self.battery = Battery(**self.params.battery_settings())
        self.commander = Commander(cfg.home, self.nav_settings, self._make_navigator,
                                   self.failsafe_settings, self.manual_settings)
        self.commander.mission_checker = self._check_mission
        self.camera = Camera()
        self.gimbal = Gimbal()
        self.missions: dict[int, list[MissionItem]] = {0: [], 1: [], 2: []}
        self._load_missions()
        self.params.on_change(self._param_changed)
        links = [Link(name, remote, port) for name, remote, port in cfg.links()]
        signing = VehicleSigning(cfg.signing_key, self.state_dir, log=self.log)
        self.endpoint = MavlinkEndpoint(links, self.sysid, self.commander, self.params,
                                        self.telemetry, self._store_mission, self.missions,
                                        log=self.log, signing=signing)
        self.endpoint.payload_command = self._payload_params
        self.endpoint.gimbal = self.gimbal
        self.failures = InjectedFailures()
        self.endpoint.inject_failure = self._inject_failure
        self._apply_missions()
        self.flight_log = self._flight_logger()
        self.last_sd = np.zeros(11)
        self._tel: Telemetry | None = None
        self._tel_step = -1
        self.running = True
        self.wall0 = time.monotonic()

    def _flight_logger(self):
        """The onboard ULog logger (``vehicle_sim.ulog``), if a log folder is known."""
        log_dir = self.cfg.log_dir or (self.state_dir / "log" if self.state_dir else None)
        if log_dir is None:
            return None
        from importlib.metadata import version

        from vehicle_sim.mavlink.modes import PX4_MODES
        from vehicle_sim.ulog import FlightLogger

        fl = FlightLogger(log_dir, self.cfg.home, self.sysid,
                          lambda mode: PX4_MODES[Mode(mode)], self.params,
                          {"ver_sw": version("quad-trajectory")}, warn=self.log)
        self.endpoint.on_statustext = fl.text
        return fl

    # ------------------------------------------------------------------ settings
    def log(self, text: str) -> None:
        if not self.cfg.quiet:
            print(f"[vehicle-sim {self.sysid}] {text}", flush=True)

    def nav_settings(self) -> NavigatorSettings:
        """The navigator settings from the params (cached until a param changes)."""
        if self._nav_cache is None:
            self._nav_cache = NavigatorSettings(**self.params.nav_settings())
        return self._nav_cache

    def failsafe_settings(self) -> FailsafeSettings:
        """The failsafe settings from the params (cached until a param changes)."""
        if self._fs_cache is None:
            self._fs_cache = FailsafeSettings.from_params(self.params.get)
        return self._fs_cache

    def manual_settings(self) -> ManualSettings:
        """The stick-to-setpoint settings from the params (cached until a param changes)."""
        if self._man_cache is None:
            self._man_cache = ManualSettings.from_params(self.params.get)
        return self._man_cache

    def _make_navigator(self, items, home, settings: NavigatorSettings):
        from vehicle_sim.commander.navigator import MissionNavigator

        return MissionNavigator(items, home[0], home[1], home[2], settings)

    def _check_mission(self, items: list, status: VehicleStatus | None, fence) -> list[str]:
        """Mission feasibility (``mission_checks``) with the current params and home."""
        g = self.params.get
        s = FeasibilitySettings(dist_1wp_m=float(g("MIS_DIST_1WP")),
                                acceptance_radius_m=float(g("NAV_ACC_RAD")),
                                takeoff_alt_m=float(g("MIS_TAKEOFF_ALT")))
        pos = status.pos_ned if status is not None else None
        landed = status.on_ground if status is not None else True
        res = check_mission(items, tuple(self.commander.home), s, pos, landed, fence)
        for w in res.warnings:         # said (with the errors' STATUSTEXTs); still feasible
            self.commander.events.append(Event("text", text=w,
                                               severity=mavlink.MAV_SEVERITY_WARNING))
        return res.errors

    def _param_changed(self, name: str, value) -> None:
        self._nav_cache = self._fs_cache = self._man_cache = None
        self.core.gains = self.params.controller_gains()
        self.core.estimator = self.params.estimator_params()
        self.core.kf.ep = self.core.estimator
        self.core.set_controller(self.params.controller_mode())
        if name == "QT_GPS_DELAY":
            self.core.set_gps_latency(self.params.sensor_params().gps_latency_s)
        if name == "QT_GPS_JUMP" and hasattr(self, "failures"):
            self._apply_failures()
        if name == "MAV_SYS_ID" and hasattr(self, "endpoint"):
            self.endpoint.statustext(f"MAV_SYS_ID {value}: applies at the next start")

    # ------------------------------------------------------------------ missions
    def _missions_path(self) -> Path | None:
        return self.state_dir / "missions.json" if self.state_dir is not None else None

    def _load_missions(self) -> None:
        """The stored missions (``missions.json``, else its previous good copy)."""
        path = self._missions_path()
        if path is None:
            return
        stored, warnings = read_with_fallback(path, parse_missions)
        for w in warnings:
            self.log(f"stored missions: {w}")
        if stored is not None:
            self.missions.update(stored)
        elif warnings:
            self.log("stored missions: none usable; starting without")

    def _store_mission(self, mission_type: int, items: list) -> None:
        self.missions[mission_type] = list(items)
        self._apply_missions()
        path = self._missions_path()
        if path is None:
            return
        try:
            write_atomic(path, dump_missions(self.missions))
        except OSError as exc:
            self.log(f"could not store the missions: {exc}")

    def _apply_missions(self) -> None:
        c = self.commander
        if c.mission_items != self.missions[0]:
            c.set_mission(self.missions[0])
        circles, polys = [], []
        alt0 = self.cfg.home[2]
        for f in fence_from_items(self.missions.get(1, []), strict=False):
            if isinstance(f, GeoCircle):
                centre = c.ned_of(f.lat_deg, f.lon_deg, alt0)
                circles.append((centre[:2], f.radius_m, f.inclusion))
            else:
                verts = [c.ned_of(lat, lon, alt0)[:2] for lat, lon in f.vertices]
                polys.append((np.array(verts), f.inclusion))
        c.set_fence(circles, polys)
        c.rally_points = list(self.missions.get(2, []))

    # ------------------------------------------------------------------ faults
    def _inject_failure(self, unit: int, failure_type: int, instance: int) -> int:
        """MAV_CMD_INJECT_FAILURE: update the fault flags and hand them to the plant."""
        was_off = self.failures.battery_off
        result = inject_failure(self.failures, unit, failure_type, instance,
                                int(self.params.get("SYS_FAILURE_EN")) == 1)
        self._apply_failures()
        if self.failures.battery_off != was_off:
            if self.failures.battery_off:
                self.endpoint.statustext("Battery disconnected", mavlink.MAV_SEVERITY_WARNING)
            else:
                self.endpoint.statustext("Battery connected", mavlink.MAV_SEVERITY_INFO)
        return result

    def _apply_failures(self) -> None:
        """The injected faults as plain data for the GPS receiver (the battery reading is
        ``_battery_remaining``)."""
        gps = self.core.gps
        gps.off = self.failures.gps_off
        jump = float(self.params.get("QT_GPS_JUMP")) if self.failures.gps_wrong else 0.0
        gps.offset_ned_m = np.array([jump, 0.0, 0.0])

    def _battery_remaining(self) -> float:
        """The state of charge the pack reports (0..1), an injected battery fault applied (a
        disconnected pack reports nothing to act on: full)."""
        if self.failures.battery_off:
            return 1.0
        f = self.failsafe_settings()
        return battery_reading(self.battery.remaining, self.failures,
                               int(self.params.get("QT_FAIL_BAT_LVL")), f.bat_low_thr,
                               f.bat_crit_thr, f.bat_emergen_thr)

    # ------------------------------------------------------------------ the loop
    def status(self) -> VehicleStatus:
        core = self.core
        ep = self.endpoint
        return VehicleStatus(t_s=core.t_s, pos_ned=core.position_ned(),
                             vel_ned=core.velocity_ned(), yaw_rad=float(core.euler()[2]),
                             on_ground=core.on_ground(), estimator_ok=core.estimator_converged(),
                             battery_remaining=self._battery_remaining(),
                             wall_s=time.monotonic(), gcs_heartbeat_t_s=ep.gcs_heartbeat_t_s,
                             gcs_heartbeat_wall_s=ep.gcs_heartbeat_wall_s,
                             position_aided=core.position_valid(),
                             position_eph_m=core.position_eph_m())

    def step_block(self, n_cycles: int) -> None:
        """Fly ``n_cycles`` controller cycles with the commander's S_d."""
        core, c = self.core, self.commander
        c.update_status(self.status())
        t = (core.cycle + np.arange(n_cycles)) * CONTROL_DT_S
        sd, resting = c.sample(t)
        rows = sd_rows(sd.pos_ned, sd.vel_ned, sd.acc_ned, sd.yaw_rad, sd.yaw_rate_radps)
        if not np.all(np.isfinite(rows)):
            self.log("non-finite S_d from the commander: holding")
            c.set_mode(Mode.HOLD)
            rows = sd_rows(np.tile(core.position_ned(), (n_cycles, 1)), np.zeros((n_cycles, 3)),
                           np.zeros((n_cycles, 3)), np.full(n_cycles, core.euler()[2]),
                           np.zeros(n_cycles))
        att = c.attitude_override()
        att_sp = None
        if att is not None:
            thr = min(att[3] * self._full_thrust_n(), core.gains.thr_max_n)
            att_sp = np.array([att[0], att[1], att[2], thr])
        core.advance(rows, armed=c.armed, reset_integrators=resting, attitude_sp=att_sp,
                     free_xy=c.free_horizontal())
        if not np.all(np.isfinite(core.x)):
            raise FloatingPointError("vehicle state became non-finite")
        power = 5.0
        if c.armed:
            power = rotor_power_w(core.rotor_speeds(), core.vehicle.k_thrust_n_per_rad2s2)
            self.battery.update(n_cycles * CONTROL_DT_S, power)
        elif self.battery.remaining < 1.0 and core.on_ground():
            # as PX4 SITL's simulated battery: a fresh pack whenever it is disarmed on the ground
            self.battery = Battery(**self.params.battery_settings())
            self.commander.battery_monitor.reset()
        self.last_sd = rows[-1]
        c.status = self.status()          # commands between blocks see the state after it
        self._update_payload()
        self._forward_events()
        self._announce_state_change()

    def _full_thrust_n(self) -> float:
        """The thrust (N) that SET_ATTITUDE_TARGET's thrust 1.0 asks for (0.5 = hover: twice
        the weight); ATTITUDE_TARGET reports thrust on the same scale."""
        return 2.0 * self.core.vehicle.mass_kg * GRAVITY_MPS2

    def _announce_state_change(self) -> None:
        """A HEARTBEAT right away when armed state or mode changed (PX4 shows it promptly)."""
        key = (self.commander.armed, self.commander.mode)
        if key != getattr(self, "_last_state_key", None):
            self._last_state_key = key
            self.endpoint.send_now("HEARTBEAT")
            self._payload_on_mode(self.commander.mode == Mode.MISSION)

    def _payload_on_mode(self, in_mission: bool) -> None:
        """As PX4's mission on (in)activation: leaving Mission mode pauses the camera
        trigger, stops interval capture and centres the gimbal; entering it resumes the
        trigger."""
        if in_mission == getattr(self, "_payload_in_mission", False):
            return
        self._payload_in_mission = in_mission
        self.camera.paused = not in_mission
        if not in_mission:
            self.camera.command(MAV_CMD_IMAGE_STOP_CAPTURE, (), self.core.t_s)
            self.gimbal.centre()

    def _forward_events(self) -> None:
        ep = self.endpoint
        while self.commander.events:
            ev: Event = self.commander.events.popleft()
            if ev.kind == "text":
                ep.statustext(ev.text, ev.severity)
                self.log(ev.text)
            elif ev.kind == "mission_reached":
                ep.broadcast(ep.mav.mission_item_reached_encode(ev.seq))
                if self.flight_log is not None:
                    self.flight_log.reached(ev.seq)
                self._payload_item(self.commander.mission_items, ev.seq)
            elif ev.kind in ("mission_current", "mission_finished"):
                ep.send_mission_current()
            elif ev.kind == "home":
                self._tel = None                  # the snapshot's home is stale
                ep.send_now("HOME_POSITION")

    def _payload_item(self, items: list, seq: int) -> None:
        """Hand a reached camera / gimbal mission item to the simulated camera or gimbal."""
        if not 0 <= seq < len(items):
            return
        it = items[seq]
        self._payload_params(it.command, (it.param1, it.param2, it.param3, it.param4,
                                          it.lat_deg, it.lon_deg, it.alt_m))

    def _payload_params(self, cmd: int, p: tuple) -> bool:
        """A camera / gimbal command (params 1..7) now; False if it is neither."""
        t = self.core.t_s
        return self.camera.command(cmd, p, t) or self.gimbal.command(cmd, p, t)

    def _update_payload(self) -> None:
        """Advance camera and gimbal to the end of the block; send the shots taken."""
        core = self.core
        self.gimbal.update(core.t_s, float(core.euler()[2]), core.position_ned())
        shots = self.camera.update(core.t_s, core.position_ned(), tuple(core.quaternion()))
        h = core.home_rad
        for sh in shots:
            lat, lon, alt = ned_to_geodetic_fast(sh.pos_ned[0], sh.pos_ned[1], sh.pos_ned[2],
                                                 h[0], h[1], h[2])
            self.endpoint.camera_shot(sh.t_s, math.degrees(lat), math.degrees(lon), alt,
                                      -float(sh.pos_ned[2]), sh.q, sh.index)

    def telemetry(self) -> Telemetry:
        """The snapshot the endpoint formats; rebuilt at most once per simulation step."""
        core = self.core
        if self._tel is not None and self._tel_step == core.step:
            return self._tel
        c = self.commander
        pos = core.position_ned()
        h = core.home_rad                          # the local frame's origin
        lat, lon, alt = ned_to_geodetic_fast(pos[0], pos[1], pos[2], h[0], h[1], h[2])
        hp = c.home_point()
        hlat, hlon, halt = ned_to_geodetic_fast(hp[0], hp[1], hp[2], h[0], h[1], h[2])
        tpos = core.true_position_ned()
        tlat, tlon, talt = ned_to_geodetic_fast(tpos[0], tpos[1], tpos[2], h[0], h[1], h[2])
        lat, lon, tlat, tlon, hlat, hlon = (math.degrees(v)
                                            for v in (lat, lon, tlat, tlon, hlat, hlon))
        full_thrust_n = self._full_thrust_n()
        fix = core.last_fix
        tel = Telemetry(
            time_s=core.t_s, armed=c.armed, mode=c.mode.value,
            landed_state=int(c.landed_state.value), lat_deg=lat, lon_deg=lon, alt_amsl_m=alt,
            pos_ned_m=pos, vel_ned_mps=core.velocity_ned(), euler_rad=core.euler(),
            rates_radps=core.estimated_body_rates(), quaternion=core.quaternion(),
            true_lat_deg=tlat, true_lon_deg=tlon, true_alt_amsl_m=talt,
            true_vel_ned_mps=core.true_velocity_ned(), true_quaternion=core.true_quaternion(),
            true_rates_radps=core.body_rates(),
            sd_pos_ned_m=self.last_sd[0:3].copy(), sd_vel_ned_mps=self.last_sd[3:6].copy(),
            sd_acc_ned_mps2=self.last_sd[6:9].copy(), sd_yaw_rad=float(self.last_sd[9]),
            sd_yaw_rate_radps=float(self.last_sd[10]),
            att_sp_rad=core.attitude_setpoint(),
            att_sp_q=euler_to_quat(*core.attitude_setpoint()),
            thrust_sp=min(1.0, core.thrust_n() / full_thrust_n) if c.armed else 0.0,
            battery_voltage_v=self.battery.voltage_v, battery_current_a=self.battery.current_a,
            battery_remaining=self._battery_remaining(),
            battery_consumed_mah=self.battery.consumed_mah, n_cells=self.battery.n_cells,
            battery_charge_state=self._charge_state(),
            estimator_ok=core.estimator_converged(), prearm_ok=not c.prearm_failure(),
            battery_ok=self._battery_remaining() >= self.failsafe_settings().bat_crit_thr
            and not self.failures.battery_off,
            battery_connected=not self.failures.battery_off,
            manual_control_ok=c.manual_control_ok(),
            throttle=min(1.0, core.thrust_n() / core.gains.thr_max_n) if c.armed else 0.0,
            origin_alt_m=self.cfg.home[2], home_valid=c.home_ned is not None,
            home_lat_deg=hlat, home_lon_deg=hlon, home_alt_m=halt, home_ned_m=hp,
            home_yaw_rad=c.home_yaw_rad, alt_above_home_m=float(hp[2] - pos[2]),
            mission_seq=c.mission_current, mission_total=len(self.missions[0]),
            mission_state=int(c.mission_state))
        tel.gimbal_q = self.gimbal.attitude_q()
        tel.gimbal_rates_radps = self.gimbal.rates_radps.copy()
        tel.gimbal_yaw_lock = self.gimbal.yaw_lock
        tel.gimbal_primary_control = self.gimbal.primary_control
        tel.gimbal_secondary_control = self.gimbal.secondary_control
        if fix is not None and core.gps_fix_age_s() < GPS_FIX_STALE_S:
            tel.gps_lat_deg, tel.gps_lon_deg, tel.gps_alt_m = fix.lat_deg, fix.lon_deg, fix.alt_m
            tel.gps_vel_ned_mps = fix.vel_ned_mps
            tel.gps_fix_type, tel.gps_satellites = 3, 12
            tel.gps_eph_m = tel.gps_epv_m = core.sensors.gps_pos_noise_m
            tel.gps_vel_acc_mps = core.sensors.gps_vel_noise_mps
            tel.gps_hdop, tel.gps_vdop = SIM_GPS_HDOP, SIM_GPS_VDOP
        elif core.sensing == "ideal":
            tel.gps_lat_deg, tel.gps_lon_deg, tel.gps_alt_m = lat, lon, alt
            tel.gps_vel_ned_mps = tel.vel_ned_mps
            tel.gps_fix_type, tel.gps_satellites = 3, 12
            tel.gps_hdop, tel.gps_vdop = SIM_GPS_HDOP, SIM_GPS_VDOP
        if c.landed_state == LandedState.ON_GROUND and not c.armed:
            tel.landed_state = LandedState.ON_GROUND.value
        self._tel, self._tel_step = tel, core.step
        return tel

    def _charge_state(self) -> int:
        """MAV_BATTERY_CHARGE_STATE of the pack from BAT_LOW_THR/BAT_CRIT_THR/BAT_EMERGEN_THR."""
        f = self.failsafe_settings()
        return charge_state(self._battery_remaining(), f.bat_low_thr, f.bat_crit_thr,
                            f.bat_emergen_thr)

    def run(self) -> int:
        """Run until SIGINT/SIGTERM (or ``duration_s``); returns the exit code."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._stop)
        for ln in self.endpoint.links:
            port = ln.sock.getsockname()[1]
            self.log(f"link {ln.name}: udp 0.0.0.0:{port} -> {ln.remote[0]}:{ln.remote[1]}")
        self.log(f"vehicle up: sysid {self.sysid}, home {self.cfg.home[0]:.6f},"
                 f"{self.cfg.home[1]:.6f},{self.cfg.home[2]:.1f}, speed {self.cfg.speed:g}x, "
                 f"controller {self.core.controller}, sensing {self.cfg.sensing}")
        speed = self.cfg.speed
        by_speed = max(2, min(10, int(math.ceil(speed))))      # 20 ms of simulation at least
        socks = self.endpoint.fileno_list()
        self.wall0 = time.monotonic()
        sim0 = self.core.t_s
        try:
            while self.running:
                # a block never spans more than one period of the fastest stream
                fastest = max((r for ln in self.endpoint.links for r in ln.rates_hz.values()),
                              default=1.0)
                max_block = max(1, min(by_speed, int(1.0 / (fastest * CONTROL_DT_S) + 1e-9)))
                target = sim0 + (time.monotonic() - self.wall0) * speed
                due = int((target - self.core.t_s) / CONTROL_DT_S + 1e-9)
                if due >= max_block or (due > 0 and self.endpoint.transfers):
                    n = min(due, max_block)
                    self.step_block(n)
                    self.endpoint.send_streams(self.core.t_s)
                    fl = self.flight_log
                    if fl is not None and fl.due(self.core.t_s, self.commander.armed):
                        fl.update(self.telemetry(), self.core.true_position_ned())
                    self.endpoint.service_transfers()
                    if due > 50 * max_block:      # far behind (paused machine): do not sprint
                        self.wall0 = time.monotonic()
                        sim0 = self.core.t_s
                    timeout = 0.0
                else:
                    # sleep until a whole block is due (or a datagram arrives)
                    ahead = self.core.t_s + max_block * CONTROL_DT_S - target
                    timeout = max(0.0, ahead / speed)
                readable, _, _ = select.select(socks, [], [], min(timeout, 0.02))
                if readable:
                    self.endpoint.poll(readable)
                if self.cfg.duration_s is not None and self.core.t_s >= self.cfg.duration_s:
                    break
        finally:
            if self.flight_log is not None:
                self.flight_log.close()
            self.endpoint.close()
            try:
                self.params.save()
            except OSError as exc:
                self.log(f"could not save params: {exc}")
            self.log("stopped")
        return 0

    def _stop(self, signum, frame) -> None:
        self.running = False


def dump_missions(missions: dict[int, list[MissionItem]]) -> bytes:
    """The stored form of the missions by mission type (JSON)."""
    return json.dumps({str(k): [it.__dict__ for it in v] for k, v in missions.items()}
                      ).encode("utf-8")


def parse_missions(data: bytes) -> dict[int, list[MissionItem]]:
    """The missions of ``dump_missions``' bytes; ValueError, TypeError or KeyError if bad."""
    parsed = json.loads(data.decode("utf-8"))
    if not isinstance(parsed, dict):
        raise ValueError("not a JSON object")
    out = {}
    for key, items in parsed.items():
        if int(key) not in (0, 1, 2) or not isinstance(items, list):
            raise ValueError(f"mission type {key!r}: not a list of items")
        out[int(key)] = [MissionItem(**it) for it in items]
    return out


def parse_triplet(
text: str, name: str) -> tuple[float, float, float]:
    parts = text.split(",")
    if len(parts) != 3:
        raise ValueError(f"{name}: expected three comma-separated numbers (got {text!r})")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError as exc:
        raise ValueError(f"{name}: not a number in {text!r}") from exc
    if not all(math.isfinite(v) for v in vals):
        raise ValueError(f"{name}: values must be finite (got {text!r})")
    return vals  # type: ignore[return-value]


def parse_hostport(text: str) -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not host:
        raise ValueError(f"--udp-out: expected HOST:PORT (got {text!r})")
    try:
        p = int(port)
    except ValueError as exc:
        raise ValueError(f"--udp-out: port must be a number (got {port!r})") from exc
    if not 0 < p < 65536:
        raise ValueError(f"--udp-out: port out of range (got {p})")
    return host, p


def main_process(cfg: ProcessConfig) -> int:
    try:
        proc = VehicleProcess(cfg)
    except (OSError, ValueError) as exc:
        print(f"vehicle-sim: error: {exc}", file=sys.stderr)
        return 2
    return proc.run()
