"""A seeded generator of hostile MAVLink datagrams for the vehicle's input (issue 10, "Bad
input"); the fuzz tests and ``benchmarks/bench_fuzz.py`` use it.

Each datagram is one of these kinds (``KINDS``), drawn with the weights given:

* ``random``: random bytes, 0-280 of them;
* ``bad_magic``, ``bad_crc``, ``incompat`` (unknown incompat flags, or the signed flag without a
  signature), ``length`` (payload length 0, 255, or one off), ``truncated``: a valid frame of a
  message the vehicle handles, broken in that one way;
* ``unknown_id``: a frame of a message id no dialect knows, with a CRC computed over it;
* ``mavlink1``: a valid message in MAVLink 1 framing;
* ``hostile``: a valid frame of a message the vehicle handles, its fields drawn from NaN, ±Inf,
  ±FLT_MAX, |lat| > 90, absurd altitudes, unknown frames, commands and type masks, mission
  counts 0 and 65535, sequence gaps, from many system ids;
* ``mixed``: two to four frames of the kinds above in one datagram.

PARAM_REQUEST_LIST is left out of the mix: it is a valid request whose answer is the whole
param table, a load test rather than bad input. Mission items go to the mission type or to an
invalid type, never to the fence or rally, so that the mission upload checked after a campaign
is judged on its own.
"""

from __future__ import annotations

import math
import random
import struct
from collections.abc import Iterator
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from vehicle_sim.params.table import PARAM_DEFS  # noqa: E402

__all__ = ["FLT_MAX", "HOSTILE_FLOATS", "KINDS", "Fuzzer", "FuzzDatagram"]

M = mavlink
FLT_MAX = 3.4028234663852886e38
HOSTILE_FLOATS = (math.nan, math.inf, -math.inf, FLT_MAX, -FLT_MAX, 0.0, -0.0, 1e-45, 1.0,
                  -1.0, 90.000001, -91.0, 181.0, -181.0, 1e7, -1e7, 1e30, -1e30, 65535.0,
                  2.0**31, 1e5, -5e4)
#: int32 lat/lon (degE7) and other int edges: |lat| > 90, |lon| > 180, INT32 extremes
HOSTILE_INT32 = (0, 1, -1, 900000001, -900000001, 1800000001, -1800000001, 2**31 - 1, -2**31)
#: absurd altitudes (m)
HOSTILE_ALT_M = (math.nan, math.inf, -math.inf, FLT_MAX, -FLT_MAX, 1e7, -1e7, 1e30, -1e5, 0.0)
INT_RANGES = {
    "uint8_t": (0, 2**8 - 1), "int8_t": (-2**7, 2**7 - 1), "uint16_t": (0, 2**16 - 1),
    "int16_t": (-2**15, 2**15 - 1), "uint32_t": (0, 2**32 - 1), "int32_t": (-2**31, 2**31 - 1),
    "uint64_t": (0, 2**64 - 1), "int64_t": (-2**63, 2**63 - 1),
}
#: the messages the vehicle reads (``MavlinkEndpoint._on_*``), but PARAM_REQUEST_LIST
TARGETS = tuple(getattr(M, f"MAVLink_{name}_message") for name in (
    "command_long", "command_int", "heartbeat", "timesync", "file_transfer_protocol",
    "mission_count", "mission_item_int", "mission_item", "mission_request_list",
    "mission_request_int", "mission_request", "mission_ack", "mission_clear_all",
    "mission_set_current", "set_position_target_local_ned", "set_position_target_global_int",
    "set_attitude_target", "param_request_read", "param_set"))
#: commands the vehicle handles (and a few it does not)
COMMANDS = (
    M.MAV_CMD_COMPONENT_ARM_DISARM, M.MAV_CMD_NAV_TAKEOFF, M.MAV_CMD_NAV_LAND,
    M.MAV_CMD_NAV_RETURN_TO_LAUNCH, M.MAV_CMD_DO_SET_MODE, M.MAV_CMD_MISSION_START,
    M.MAV_CMD_DO_SET_MISSION_CURRENT, M.MAV_CMD_DO_REPOSITION, M.MAV_CMD_DO_CHANGE_SPEED,
    M.MAV_CMD_DO_ORBIT, M.MAV_CMD_DO_SET_ROI_LOCATION, M.MAV_CMD_DO_SET_ROI_NONE,
    M.MAV_CMD_REQUEST_MESSAGE, M.MAV_CMD_SET_MESSAGE_INTERVAL,
    M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, M.MAV_CMD_GET_HOME_POSITION, M.MAV_CMD_DO_SET_HOME,
    M.MAV_CMD_DO_DIGICAM_CONTROL, M.MAV_CMD_IMAGE_START_CAPTURE, M.MAV_CMD_DO_MOUNT_CONTROL,
    M.MAV_CMD_NAV_WAYPOINT, M.MAV_CMD_NAV_LOITER_UNLIM, M.MAV_CMD_DO_JUMP, 31999, 0, 65535)
TYPE_MASKS = (0, 0x0FF8, 0x0DFC, 0x09F8, 0x0DC7, 0x0C38, 0x01FF, 0x0FFF, 0xFFFF, 0x0007, 0x0E3F,
              0x0200)
MISSION_TYPES = (M.MAV_MISSION_TYPE_MISSION, M.MAV_MISSION_TYPE_ALL, 3, 254)
MISSION_COUNTS = (0, 1, 2, 65535, 65534, 1000)
PARAM_NAMES = tuple(d.name for d in PARAM_DEFS)
KINDS: dict[str, float] = {
    "random": 1.0, "bad_magic": 1.0, "bad_crc": 1.0, "incompat": 1.0, "length": 1.0,
    "truncated": 1.0, "unknown_id": 1.0, "mavlink1": 0.5, "hostile": 4.0, "mixed": 1.0,
}
MAX_SYSID = 255


@dataclass(frozen=True)
class FuzzDatagram:
    """One datagram to send: its bytes, its kind and how many frames (or attempts at one) it
    holds."""

    data: bytes
    kind: str
    frames: int


def _x25(data: bytes | bytearray) -> int:
    crc = 0xFFFF
    for b in data:
        tmp = b ^ (crc & 0xFF)
        tmp = (tmp ^ (tmp << 4)) & 0xFF
        crc = ((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)) & 0xFFFF
    return crc


class Fuzzer:
    """Seeded hostile datagrams (``datagram``, ``datagrams``); ``target_sysid`` is the vehicle's
    system id (most messages are addressed to it, the rest to 0 or another system)."""

    def __init__(self, seed: int = 0, target_sysid: int = 1) -> None:
        self.rng = random.Random(seed)
        self.target = target_sysid
        self.mav = M.MAVLink(None, srcSystem=MAX_SYSID, srcComponent=190)
        self._kinds = tuple(KINDS)
        self._weights = tuple(KINDS.values())
        self._mission_seq = 0

    # ------------------------------------------------------------------ fields
    def _float(self) -> float:
        r = self.rng
        return r.choice(HOSTILE_FLOATS) if r.random() < 0.6 else r.uniform(-1e3, 1e3)

    def _int(self, ftype: str) -> int:
        lo, hi = INT_RANGES[ftype]
        r = self.rng
        if r.random() < 0.5:
            return r.choice((lo, hi, 0, 1, min(hi, lo + 1), hi - 1))
        return r.randint(lo, hi)

    def _field(self, ftype: str, length: int):
        r = self.rng
        if ftype == "char":
            if r.random() < 0.5:
                return r.choice(PARAM_NAMES).encode()[:length]
            return bytes(r.randrange(1, 128) for _ in range(r.randint(0, length)))
        if length:
            return [self._float() if ftype in ("float", "double") else self._int(ftype)
                    for _ in range(length)]
        return self._float() if ftype in ("float", "double") else self._int(ftype)

    def _values(self, cls) -> dict:
        lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths, strict=True))
        vals = {name: self._field(ftype, lengths[name])
                for name, ftype in zip(cls.fieldnames, cls.fieldtypes, strict=True)}
        self._targeted(cls, vals)
        return vals

    def _targeted(self, cls, v: dict) -> None:
        """The fields the vehicle acts on, set to the values a fuzz campaign must cover."""
        r = self.rng
        if "target_system" in v:
            v["target_system"] = r.choices((self.target, 0, r.randrange(256)), (8, 1, 1))[0]
        if "target_component" in v:
            v["target_component"] = r.choices((1, 0, r.randrange(256)), (8, 1, 1))[0]
        if "command" in v:
            v["command"] = r.choice(COMMANDS) if r.random() < 0.8 else r.randrange(65536)
        if "confirmation" in v:
            v["confirmation"] = r.choice((0, 0, 1, 2, 3, 255))
        if "type_mask" in v:
            narrow = cls.id == M.MAVLINK_MSG_ID_SET_ATTITUDE_TARGET      # a uint8 mask
            v["type_mask"] = r.choice(TYPE_MASKS) & (0xFF if narrow else 0xFFFF)
        if "coordinate_frame" in v or "frame" in v:
            key = "coordinate_frame" if "coordinate_frame" in v else "frame"
            v[key] = r.choice((0, 1, 3, 5, 6, 7, 8, 9, 10, 11, 21, 2, r.randrange(256)))
        for key in ("x", "y", "lat_int", "lon_int"):
            if key in v and isinstance(v[key], int):
                v[key] = r.choice(HOSTILE_INT32) if r.random() < 0.7 else r.randint(
                    -900000000, 900000000)
        for key in ("z", "alt", "param7"):
            if key in v and r.random() < 0.5:
                v[key] = r.choice(HOSTILE_ALT_M)
        if "mission_type" in v:
            v["mission_type"] = r.choices(MISSION_TYPES, (6, 1, 1, 1))[0]
        if "count" in v:
            v["count"] = r.choice(MISSION_COUNTS) if r.random() < 0.7 else r.randrange(65536)
        if "seq" in v:
            # sequence gaps: mostly the next one, sometimes a jump back or ahead
            self._mission_seq = r.choice((self._mission_seq + 1, 0, self._mission_seq + 5,
                                          max(0, self._mission_seq - 3), 65535))
            v["seq"] = self._mission_seq % 65536
        if "param_id" in v and r.random() < 0.7:
            v["param_id"] = r.choice(PARAM_NAMES).encode()
        if "param_type" in v:
            v["param_type"] = r.choice((M.MAV_PARAM_TYPE_REAL32, M.MAV_PARAM_TYPE_INT32, 0, 11,
                                        255))
        if cls is M.MAVLink_heartbeat_message:
            v["type"] = r.choice((M.MAV_TYPE_GCS, M.MAV_TYPE_QUADROTOR, r.randrange(256)))

    # ------------------------------------------------------------------ frames
    def _message(self):
        cls = self.rng.choice(TARGETS)
        for _ in range(4):
            try:
                return cls(**self._values(cls))
            except (struct.error, TypeError, ValueError, OverflowError):
                continue
        return M.MAVLink_heartbeat_message(M.MAV_TYPE_GCS, M.MAV_AUTOPILOT_INVALID, 0, 0, 0, 3)

    def _frame(self, mavlink1: bool = False) -> bytearray:
        """A valid frame of a hostile message from a random system and component."""
        r = self.rng
        mav = self.mav
        mav.srcSystem = r.randint(1, MAX_SYSID) if r.random() < 0.5 else r.choice((255, 254, 2))
        mav.srcComponent = r.randrange(256)
        mav.seq = r.randrange(256)
        msg = self._message()
        try:
            return bytearray(msg.pack(mav, force_mavlink1=mavlink1))
        except (struct.error, TypeError, ValueError, OverflowError):
            return bytearray(M.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3).pack(mav))

    def _broken(self, kind: str) -> bytes:
        r = self.rng
        if kind == "random":
            return bytes(r.randrange(256) for _ in range(r.randint(0, 280)))
        if kind == "mavlink1":
            return bytes(self._frame(mavlink1=True))
        if kind == "hostile":
            return bytes(self._frame())
        f = self._frame()
        if kind == "bad_magic":
            f[0] = r.choice([b for b in range(256) if b not in (0xFD, 0xFE)])
        elif kind == "bad_crc":
            f[-1 - r.randrange(2)] ^= 1 << r.randrange(8)
        elif kind == "incompat":
            f[2] = r.choice((0x01, 0x02, 0x80, 0xFF, r.randrange(2, 256)))
        elif kind == "length":
            f[1] = r.choice((0, 255, (f[1] + 1) % 256, (f[1] - 1) % 256))
        elif kind == "truncated":
            f = f[:r.randrange(1, len(f))]
        elif kind == "unknown_id":
            f = self._unknown_id_frame(f)
        return bytes(f)

    def _unknown_id_frame(self, f: bytearray) -> bytearray:
        """The frame with a message id no dialect defines and a CRC over it (with an arbitrary
        CRC_EXTRA, since none is known)."""
        r = self.rng
        msgid = r.choice((0x999999, 0xFFFFFF, 0x010000 + r.randrange(0xFE0000)))
        while msgid in M.mavlink_map:
            msgid = r.randrange(0x010000, 0x1000000)
        f[7:10] = msgid.to_bytes(3, "little")
        body = f[1:-2] + bytes([r.randrange(256)])
        f[-2:] = _x25(body).to_bytes(2, "little")
        return f

    def datagram(self) -> FuzzDatagram:
        """The next hostile datagram."""
        kind = self.rng.choices(self._kinds, self._weights)[0]
        if kind != "mixed":
            return FuzzDatagram(self._broken(kind), kind, 1)
        parts = [self.rng.choices(self._kinds[:-1], self._weights[:-1])[0]
                 for _ in range(self.rng.randint(2, 4))]
        return FuzzDatagram(b"".join(self._broken(k) for k in parts), kind, len(parts))

    def datagrams(self, frames: int) -> Iterator[FuzzDatagram]:
        """Datagrams until they hold ``frames`` frames (or attempts at one) in all."""
        n = 0
        while n < frames:
            d = self.datagram()
            n += d.frames
            yield d
