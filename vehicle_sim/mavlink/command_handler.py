"""MAVLink commands to the vehicle (COMMAND_LONG, COMMAND_INT): each becomes a ``Commander``
call and its result a COMMAND_ACK (MAV_RESULT), with PX4's handling of frames and NaN ("not
set") params. Each command runs exactly once however a link loses, duplicates or reorders its
transmissions: a resend or a duplicated frame of an ACCEPTED command gets the ACK again without
running again (``commands.Retransmissions``; stricter than PX4, which runs every copy). Part of
``MavlinkEndpoint``."""

from __future__ import annotations

import math
import time

from pymavlink.dialects.v20 import common as mavlink

from flightplan.component_metadata import MSG_ID_COMPONENT_METADATA
from vehicle_sim.commander.orbit import OrbitLimits
from vehicle_sim.commander.types import CommandResult, Mode
from vehicle_sim.mavlink.commands import GLOBAL_RELATIVE_FRAMES, decode_command_int
from vehicle_sim.mavlink.fields import all_finite, alt_in_range
from vehicle_sim.mavlink.link import Link, Peer
from vehicle_sim.mavlink.modes import MODE_OF_PX4
from vehicle_sim.mavlink.streams import DEFAULT_RATES_HZ, STREAM_NAMES

M = mavlink
RESULT_CODE = {
    CommandResult.ACCEPTED: M.MAV_RESULT_ACCEPTED,
    CommandResult.TEMPORARILY_REJECTED: M.MAV_RESULT_TEMPORARILY_REJECTED,
    CommandResult.DENIED: M.MAV_RESULT_DENIED,
    CommandResult.UNSUPPORTED: M.MAV_RESULT_UNSUPPORTED,
    CommandResult.FAILED: M.MAV_RESULT_FAILED,
}
CAPABILITIES = (M.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | M.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                | M.MAV_PROTOCOL_CAPABILITY_MISSION_INT | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | M.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
                | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
                | M.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
                | M.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY | M.MAV_PROTOCOL_CAPABILITY_FTP)
#: PX4 v1.15.0, official release (major, minor, patch, FIRMWARE_VERSION_TYPE bytes)
FLIGHT_SW_VERSION = (1 << 24) | (15 << 16) | (0 << 8) | M.FIRMWARE_VERSION_TYPE_OFFICIAL
VENDOR_ID, PRODUCT_ID = 0x26AC, 0x11                          # as PX4 SITL reports them
FORCE_ARM_MAGIC = 21196       # ARM_DISARM param2: arm/disarm without checks (PX4, MAVLink spec)
MAX_STREAM_RATE_HZ = 250.0    # SET_MESSAGE_INTERVAL faster than this is clamped


class CommandHandling:
    """The command handlers (mixin of ``MavlinkEndpoint``)."""

    def _on_command_long(self, link: Link, msg, peer: Peer) -> None:
        p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
        self._command(link, peer, msg.command, p, msg.confirmation, msg.get_seq())

    def _on_command_int(self, link: Link, msg, peer: Peer) -> None:
        """As PX4 v1.14-v1.16: the frame is ignored, z is AMSL (``commands``); with
        ``QT_CMDINT_STRICT`` = 1 only GLOBAL_INT, as PX4 main."""
        d = decode_command_int(msg.command, msg.frame,
                               (msg.param1, msg.param2, msg.param3, msg.param4),
                               msg.x, msg.y, msg.z,
                               strict=int(self.params.get("QT_CMDINT_STRICT")) == 1)
        if d.error:
            self.statustext(d.error, M.MAV_SEVERITY_WARNING)
            self._ack(link, peer, msg.command, d.result)
            return
        # COMMAND_INT has no confirmation field: every one is a fresh command
        self._command(link, peer, msg.command, d.params, 0)

    def _ack(self, link: Link, peer: Peer, command: int, result: int) -> bytes:
        """Send a COMMAND_ACK; returns its frame."""
        data = self._pack(self.mav.command_ack_encode(command, result, 0, 0, peer.sysid,
                                                      peer.compid), link) or b""
        if data:
            link.send(data)
        return data

    def _command(self, link: Link, peer: Peer, command: int, p: tuple, confirmation: int,
                 seq: int | None = None) -> None:
        """Run one command and ACK it. A repeat (a resend, ``confirmation`` > 0, or the same
        frame duplicated: ``commands.Retransmissions``) of a command that was just executed and
        ACCEPTED is only ACKed again; everything else runs (PX4 runs every command, so a fresh
        repeat of ARM while armed is simply ACCEPTED again)."""
        src = (peer.sysid, peer.compid)
        now = time.monotonic()
        if command != M.MAV_CMD_REQUEST_MESSAGE and self.retransmissions.is_resend(
                src, command, confirmation, p, now, seq):
            self.command_repeats += 1
            again = self.retransmissions.ack_frame(src, command)
            if again:                  # the very ACK frame the command got when it ran
                link.send(again)
            else:
                again = self._ack(link, peer, command, M.MAV_RESULT_ACCEPTED)
            self.retransmissions.answered(src, command, confirmation, p, True, now, seq, again)
            return
        try:
            result, text = self._execute(link, peer, command, p)
        except (ValueError, TypeError, OverflowError) as exc:
            result, text = M.MAV_RESULT_DENIED, f"command {command} rejected: {exc}"
            self.log(text)
        except Exception as exc:  # noqa: BLE001 - answer every command, even on a bug
            result, text = M.MAV_RESULT_FAILED, f"command {command} failed: {exc}"
            self.log(text)
        if text:
            self.statustext(text, M.MAV_SEVERITY_WARNING if result != M.MAV_RESULT_ACCEPTED
                            else M.MAV_SEVERITY_INFO)
        ack = self._ack(link, peer, command, result)
        self.retransmissions.answered(src, command, confirmation, p,
                                      result == M.MAV_RESULT_ACCEPTED, now, seq, ack)

    def _alt_to_ned_down(self, alt: float, frame: int | None = None) -> float:
        """Local down (m) of an altitude: above home in the relative frames (of
        SET_POSITION_TARGET_GLOBAL_INT), else AMSL (every command's param 7, as PX4).
        ValueError for an absurd altitude (``fields.alt_in_range``)."""
        tel = self.telemetry()
        if frame in GLOBAL_RELATIVE_FRAMES:
            if not alt_in_range(alt + tel.home_alt_m):
                raise ValueError("altitude out of range")
            return float(tel.home_ned_m[2]) - alt
        if not alt_in_range(alt):
            raise ValueError("altitude out of range")
        return -(alt - tel.origin_alt_m)

    def _position_param(self, p: tuple, keep_alt: bool = True):
        """NED of (lat p5, lon p6, alt p7 AMSL); NaN lat/lon keep the current position."""
        tel = self.telemetry()
        lat, lon, alt = p[4], p[5], p[6]
        cur = tel.pos_ned_m
        if all_finite(lat, lon) and not (lat == 0 and lon == 0):
            if not (-90 <= lat <= 90 and -180 <= lon <= 180):
                raise ValueError("latitude/longitude out of range")
            ned = self.commander.ned_of(lat, lon, tel.origin_alt_m)
        else:
            ned = cur.copy()
        ned = ned.copy()
        if all_finite(alt):
            ned[2] = self._alt_to_ned_down(alt)
        elif keep_alt:
            ned[2] = cur[2]
        return ned

    def _execute(self, link: Link, peer: Peer, command: int, p: tuple) -> tuple[int, str]:
        c = self.commander
        R = RESULT_CODE
        if command == M.MAV_CMD_COMPONENT_ARM_DISARM:
            if not all_finite(p[0]):
                return M.MAV_RESULT_DENIED, "arm: param1 must be 0 or 1"
            force = all_finite(p[1]) and int(p[1]) == FORCE_ARM_MAGIC
            res, text = c.arm(force) if p[0] >= 0.5 else c.disarm(force)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_NAV_TAKEOFF:
            alt = p[6]                       # AMSL (PX4; a COMMAND_INT's frame is ignored)
            rel = None
            if all_finite(alt):
                if not alt_in_range(alt):
                    return M.MAV_RESULT_DENIED, "Takeoff: altitude out of range"
                rel = alt - self.telemetry().home_alt_m
                if rel <= 0:
                    rel = None
            res, text = c.takeoff(rel)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_NAV_LAND:
            res, text = c.land()
            return R[res], ""
        if command == M.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            res, text = c.rtl()
            return R[res], ""
        if command == M.MAV_CMD_DO_SET_MODE:
            if not all_finite(p[1], p[2]):
                return M.MAV_RESULT_DENIED, "set mode: invalid custom mode"
            main, sub = int(p[1]), int(p[2])
            mode = MODE_OF_PX4.get((main, sub))
            if mode is None:
                return M.MAV_RESULT_UNSUPPORTED, f"mode {main}/{sub} not supported"
            res, text = c.set_mode(mode)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_MISSION_START:
            first = int(p[0]) if all_finite(p[0]) and p[0] > 0 else None
            res, text = c.start_mission(first)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_DO_SET_MISSION_CURRENT:
            ok = all_finite(p[0]) and c.set_mission_current(int(p[0]))
            return (M.MAV_RESULT_ACCEPTED if ok else M.MAV_RESULT_DENIED), ""
        if command == M.MAV_CMD_DO_REPOSITION:
            ned = self._position_param(p)
            yaw = p[3] if all_finite(p[3]) else None
            if all_finite(p[1]) and int(p[1]) & 1 and c.mode not in (Mode.HOLD, Mode.POSCTL):
                c.set_mode(Mode.HOLD)
            res, text = c.reposition(ned, yaw)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_DO_CHANGE_SPEED:
            # always ACCEPTED, as PX4; the speed flown is at most MPC_XY_VEL_MAX, as PX4's
            # auto flight tasks limit their cruise speed
            nan = float("nan")
            v = min(p[1], float(self.params.get("MPC_XY_VEL_MAX"))) if all_finite(p[1]) \
                else nan
            res, text = c.change_speed(p[0] if all_finite(p[0]) else nan, v)
            return R[res], text if res != CommandResult.ACCEPTED else ""
        if command == M.MAV_CMD_DO_ORBIT:
            return self._orbit(p)
        if command == M.MAV_CMD_DO_SET_ROI_LOCATION:
            roi = self._position_param(p)
            res, _ = c.set_roi(roi)
            if self.gimbal is not None:          # the gimbal points there too, as PX4's
                self.gimbal.set_roi(roi)
            return R[res], ""
        if command == M.MAV_CMD_DO_SET_ROI_NONE:
            res, _ = c.set_roi(None)
            if self.gimbal is not None:
                self.gimbal.set_roi(None)
            return R[res], ""
        if command == M.MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE:
            # -2 in a sysid/compid pair means "the sender" (gimbal protocol v2)
            ids = (peer.sysid, peer.compid, peer.sysid, peer.compid)
            p = tuple(ids[i] if i < 4 and all_finite(v) and v == -2 else v
                      for i, v in enumerate(p))
        if command == M.MAV_CMD_REQUEST_MESSAGE:
            return self._request_message(link, p), ""
        if command == M.MAV_CMD_SET_MESSAGE_INTERVAL:
            return self._set_interval(link, p), ""
        if command == M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            self._send(link, self._autopilot_version())
            return M.MAV_RESULT_ACCEPTED, ""
        if command == M.MAV_CMD_GET_HOME_POSITION:
            return self._request_message(link, (float(M.MAVLINK_MSG_ID_HOME_POSITION),)), ""
        if command == M.MAV_CMD_DO_SET_HOME:
            return self._set_home(p)
        if command == M.MAV_CMD_INJECT_FAILURE:
            return self._inject_failure(p)
        if self.payload_command is not None and self.payload_command(command, p):
            return M.MAV_RESULT_ACCEPTED, ""
        return M.MAV_RESULT_UNSUPPORTED, ""

    def _orbit(self, p: tuple) -> tuple[int, str]:
        """DO_ORBIT (34), as PX4's multicopter orbit: p1 radius, p2 speed, p3 yaw behaviour,
        p5/p6 centre lat/lon, p7 centre altitude AMSL; NaN keeps each (``commander.orbit``);
        p4 is ignored, as PX4 does. Limits from MC_ORBIT_RAD_MAX, MPC_XY_VEL_MAX and
        MC_ORBIT_YAW_MOD."""
        c = self.commander
        lat, lon, alt = p[4], p[5], p[6]
        centre_ne = None
        if all_finite(lat, lon) and not (lat == 0 and lon == 0):
            if not (-90 <= lat <= 90 and -180 <= lon <= 180):
                return M.MAV_RESULT_DENIED, "Orbit: latitude/longitude out of range"
            centre_ne = c.ned_of(lat, lon, self.telemetry().origin_alt_m)[:2]
        down = self._alt_to_ned_down(alt) if all_finite(alt) else None
        nan = float("nan")
        limits = OrbitLimits(float(self.params.get("MC_ORBIT_RAD_MAX")),
                             float(self.params.get("MPC_XY_VEL_MAX")),
                             int(self.params.get("MC_ORBIT_YAW_MOD")))
        res, text = c.orbit(*(v if all_finite(v) else nan for v in p[:3]), centre_ne, down,
                            limits)
        return RESULT_CODE[res], text if res != CommandResult.ACCEPTED else ""

    def _set_home(self, p: tuple) -> tuple[int, str]:
        """DO_SET_HOME (179), as PX4: p1 = 1 the current position, else p5/p6/p7 (lat, lon,
        alt) must all be finite; p4 yaw (deg, NaN keeps it). No armed or landed check. p7 is
        AMSL whatever the COMMAND_INT frame: PX4 ignores the frame here, and MAVSDK's
        ``action.set_home`` relies on that (it sends frame 3 with an AMSL altitude)."""
        c = self.commander
        yaw = math.radians(p[3]) if all_finite(p[3]) else None
        if all_finite(p[0]) and p[0] > 0.5:
            res, text = c.set_home(None)
            if res == CommandResult.ACCEPTED and yaw is not None:
                c.home_yaw_rad = yaw
        else:
            lat, lon, alt = p[4], p[5], p[6]
            if not all_finite(lat, lon, alt):
                return M.MAV_RESULT_DENIED, "Set home: latitude, longitude and altitude needed"
            if not (-90 <= lat <= 90 and -180 <= lon <= 180):
                return M.MAV_RESULT_DENIED, "Set home: latitude/longitude out of range"
            if not alt_in_range(alt):
                return M.MAV_RESULT_DENIED, "Set home: altitude out of range"
            ned = c.ned_of(lat, lon, alt)
            res, text = c.set_home(ned, yaw)
        return RESULT_CODE[res], text if res != CommandResult.ACCEPTED else ""

    def _inject_failure(self, p: tuple) -> tuple[int, str]:
        """MAV_CMD_INJECT_FAILURE (420): p1 unit, p2 type, p3 instance, handed to the
        vehicle's ``inject_failure(unit, type, instance) -> MAV_RESULT`` (set by the vehicle
        process; ``vehicle_sim.mavlink.failure_injection``); UNSUPPORTED without one."""
        inject = getattr(self, "inject_failure", None)
        if inject is None:
            return M.MAV_RESULT_UNSUPPORTED, ""
        if not all_finite(p[0], p[1], p[2]):
            return M.MAV_RESULT_DENIED, "inject failure: unit, type and instance needed"
        return inject(round(p[0]), round(p[1]), round(p[2])), ""

    def _request_message(self, link: Link, p: tuple) -> int:
        if not all_finite(p[0]):
            return M.MAV_RESULT_DENIED
        mid = int(p[0])
        if mid == M.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            self._send(link, self._autopilot_version())
            return M.MAV_RESULT_ACCEPTED
        if mid == MSG_ID_COMPONENT_METADATA:
            self._send(link, self._component_metadata())
            return M.MAV_RESULT_ACCEPTED
        name = STREAM_NAMES.get(mid)
        if name is None:
            return M.MAV_RESULT_UNSUPPORTED
        msg = self._msg(name, self.telemetry())
        if msg is None:
            return M.MAV_RESULT_FAILED
        self._send(link, msg)
        return M.MAV_RESULT_ACCEPTED

    def _set_interval(self, link: Link, p: tuple) -> int:
        """SET_MESSAGE_INTERVAL: -1 stops a stream, 0 restores its default rate. The HEARTBEAT
        rate is not configurable (PX4's ``set_message_interval`` fails for it), so no command
        can silence the vehicle's heartbeat."""
        if not all_finite(p[0], p[1]):
            return M.MAV_RESULT_DENIED
        if int(p[0]) == M.MAVLINK_MSG_ID_HEARTBEAT:
            return M.MAV_RESULT_FAILED
        name = STREAM_NAMES.get(int(p[0]))
        if name is None:
            return M.MAV_RESULT_UNSUPPORTED
        interval_us = p[1]
        if interval_us == -1:
            link.rates_hz[name] = 0.0
        elif interval_us == 0:
            link.rates_hz[name] = DEFAULT_RATES_HZ[name]
        elif interval_us > 0:
            link.rates_hz[name] = min(MAX_STREAM_RATE_HZ, 1e6 / interval_us)
        else:
            return M.MAV_RESULT_DENIED
        link.next_due_s[name] = 0.0
        return M.MAV_RESULT_ACCEPTED

    def _autopilot_version(self):
        return self.mav.autopilot_version_encode(
            CAPABILITIES, FLIGHT_SW_VERSION, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, VENDOR_ID,
            PRODUCT_ID, self.uid)
