"""Field helpers of the vehicle's MAVLink messages: finiteness, integer scaling, text."""

from __future__ import annotations

import math

#: UINT16_MAX: MAVLink's "unknown" for uint16 fields such as GPS_RAW_INT eph/epv/vel/cog
UINT16_UNKNOWN = 65535
#: altitudes (m AMSL) a command may name: below the Dead Sea shore by a margin up to well above
#: any multicopter's reach; anything beyond is refused as absurd (and would overflow the int32
#: millimetres of HOME_POSITION / GLOBAL_POSITION_INT long before it was reached)
ALT_AMSL_MIN_M, ALT_AMSL_MAX_M = -1000.0, 50000.0


def all_finite(*vals: float) -> bool:
    """Whether every value is an int or float and finite (a NaN param is "not set")."""
    return all(isinstance(v, int | float) and math.isfinite(v) for v in vals)


def alt_in_range(alt_amsl_m: float) -> bool:
    """Whether an altitude (m AMSL) is finite and within [ALT_AMSL_MIN_M, ALT_AMSL_MAX_M]."""
    return all_finite(alt_amsl_m) and ALT_AMSL_MIN_M <= alt_amsl_m <= ALT_AMSL_MAX_M


def e7(deg: float) -> int:
    """Degrees as MAVLink degE7, rounded (truncation would bias positions by up to 1 cm)."""
    return int(round(deg * 1e7))


def scaled(value: float, scale: float) -> int:
    """A value in MAVLink's integer units (mm, cm/s, ...), rounded."""
    return int(round(value * scale))


def dop_x100(dop: float) -> int:
    """HDOP/VDOP as GPS_RAW_INT eph/epv (x100); UINT16_MAX when unknown."""
    return min(UINT16_UNKNOWN, int(round(dop * 100))) if math.isfinite(dop) else UINT16_UNKNOWN


def text_field(b: bytes | str) -> str:
    """A char[] field as text, up to its first NUL."""
    if isinstance(b, bytes):
        b = b.decode("ascii", "replace")
    return b.split("\x00", 1)[0]
