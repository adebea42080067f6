"""Wire codecs both sides share: MISSION_ITEM_INT position scaling and PARAM_* value bit-casts.

* MISSION_ITEM_INT x/y: degrees * 1e7 in the global frames, metres * 1e4 in MAV_FRAME_LOCAL_NED
  (MAVLink spec), and plain numbers (param5/param6 of a DO_*/CONDITION_* item) in
  MAV_FRAME_MISSION: PX4 (and this project's vehicle) does not scale MISSION-frame x/y, unlike
  the spec's general "x * 1e7" rule.
* PARAM_VALUE / PARAM_SET param_value: a REAL32 travels as the float, an INT32 bit-for-bit in
  the float's four bytes (pack '<i', unpack '<f'), as PX4 does (MAVLink's "bytewise"
  encoding).
"""

from __future__ import annotations

import math
import numbers
import struct
from typing import Any

from pymavlink.dialects.v20 import common as mavlink

from .nav_params import INT32, REAL32

__all__ = [
    "PARAM_TYPES", "MAV_PARAM_TYPE", "mission_xy_scale", "encode_mission_xy",
    "decode_mission_xy", "encode_value", "decode_value", "encode_bytes", "decode_bytes",
]

Number = int | float

PARAM_TYPES: tuple[str, ...] = (REAL32, INT32)
#: MAVLink MAV_PARAM_TYPE enum values of the two types.
MAV_PARAM_TYPE: dict[str, int] = {
    INT32: mavlink.MAV_PARAM_TYPE_INT32, REAL32: mavlink.MAV_PARAM_TYPE_REAL32,
}
_TYPE_FROM_MAV: dict[int, str] = {v: k for k, v in MAV_PARAM_TYPE.items()}


# Mission protocol timeouts (MAVLink devguide, services/mission), the same on both sides: the
# time to wait for a reply, for the next item request, and how often a step is retried.
MISSION_DEFAULT_TIMEOUT_S = 1.5
MISSION_ITEM_TIMEOUT_S = 0.25
MISSION_MAX_RETRIES = 5
#: a mission transfer is given up after this long without progress (PX4's
#: MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT on the vehicle; the ground station's time budget)
MISSION_PROTOCOL_TIMEOUT_S = 5.0
MISSION_PROGRESS_BUDGET_S = 10.0
#: the shortest retry timeout an RTT estimate may give (``flightplan.retry``), s
MISSION_MIN_RETRY_S = 0.01

#: MISSION_ITEM_INT x/y units: 1e-7 degree in the global frames, 1e-4 m (0.1 mm) in LOCAL_NED
GLOBAL_XY_SCALE = 1e7
LOCAL_NED_XY_SCALE = 1e4


def mission_xy_scale(frame: int) -> float:
    """The factor MISSION_ITEM_INT x/y carry for ``frame`` (MAV_FRAME): 1e4 LOCAL_NED (m),
    1 MISSION (plain param5/param6, as PX4), else 1e7 (degrees)."""
    if frame == mavlink.MAV_FRAME_LOCAL_NED:
        return LOCAL_NED_XY_SCALE
    if frame == mavlink.MAV_FRAME_MISSION:
        return 1.0
    return GLOBAL_XY_SCALE


def encode_mission_xy(frame: int, x: float, y: float) -> tuple[int, int]:
    """MISSION_ITEM_INT x/y (int32) of an item's x/y (deg, m or plain); NaN/inf -> 0."""
    scale = mission_xy_scale(frame)
    return (int(round(x * scale)) if math.isfinite(x) else 0,
            int(round(y * scale)) if math.isfinite(y) else 0)


def decode_mission_xy(frame: int, x: int, y: int) -> tuple[float, float]:
    """Inverse of ``encode_mission_xy``: the item's x/y from MISSION_ITEM_INT x/y."""
    scale = mission_xy_scale(frame)
    return x / scale, y / scale


def _type_name(param_type: str | int) -> str:
    if isinstance(param_type, str) and param_type in PARAM_TYPES:
        return param_type
    if isinstance(param_type, int) and not isinstance(param_type, bool):
        if param_type in _TYPE_FROM_MAV:
            return _TYPE_FROM_MAV[param_type]
    raise ValueError(f"param_type: expected 'REAL32', 'INT32', {mavlink.MAV_PARAM_TYPE_INT32} or "
                     f"{mavlink.MAV_PARAM_TYPE_REAL32} (got {param_type!r})")


def _as_int32(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"value: INT32 needs an integer (got {value!r})")
    if not isinstance(value, numbers.Integral):
        if not math.isfinite(value) or value != math.floor(value):
            raise ValueError(f"value: INT32 needs an integer (got {value!r})")
    iv = int(value)
    if not -(2**31) <= iv < 2**31:
        raise ValueError(f"value: {iv} does not fit in INT32")
    return iv


def encode_bytes(param_type: str | int, value: Number) -> bytes:
    """The 4 little-endian bytes of PARAM_VALUE/PARAM_SET.param_value for ``value``."""
    if _type_name(param_type) == INT32:
        return struct.pack("<i", _as_int32(value))
    try:
        return struct.pack("<f", float(value))
    except OverflowError as exc:
        raise ValueError(f"value: {value!r} does not fit in REAL32") from exc


def decode_bytes(param_type: str | int, raw: bytes) -> Number:
    """Inverse of ``encode_bytes``: the value carried by 4 little-endian bytes."""
    if len(raw) != 4:
        raise ValueError(f"raw: expected 4 bytes (got {len(raw)})")
    if _type_name(param_type) == INT32:
        return struct.unpack("<i", raw)[0]
    return struct.unpack("<f", raw)[0]


def encode_value(param_type: str | int, value: Number) -> float:
    """The float to put in param_value: REAL32 as a float, INT32 bit-for-bit (pack '<i', unpack
    '<f'), as PX4 does. ``param_type`` is ``"REAL32"``/``"INT32"`` or MAV_PARAM_TYPE 9/6.

    Raises ValueError if ``value`` does not fit the type, or if the INT32's bits form a
    *signalling* NaN (0x7F800001-0x7FBFFFFF, 0xFF800001-0xFFBFFFFF) and this interpreter
    quiets it on conversion to float (CPython < 3.14 on common hardware does): the value could
    then not travel in a Python float; use ``encode_bytes``. Quiet-NaN patterns (e.g. -1)
    round-trip.
    """
    raw = encode_bytes(param_type, value)
    wire = struct.unpack("<f", raw)[0]
    if _type_name(param_type) == INT32 and struct.pack("<f", wire) != raw:
        raise ValueError(f"value: INT32 {int(value)} (0x{int.from_bytes(raw, 'little'):08X}) is "
                         "a signalling-NaN bit pattern that a Python float cannot carry here; "
                         "use encode_bytes")
    return float(value) if _type_name(param_type) == REAL32 else wire


def decode_value(param_type: str | int, wire_float: float) -> Number:
    """Inverse of ``encode_value``: an int for INT32 (pack '<f', unpack '<i'), for REAL32 the
    float rounded to float32 (what the wire can carry)."""
    try:
        raw = struct.pack("<f", float(wire_float))
    except OverflowError as exc:
        raise ValueError(f"wire_float: {wire_float!r} does not fit in a float32") from exc
    return decode_bytes(param_type, raw)
