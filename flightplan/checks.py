"""Value checks shared by the trajectory generator, the vehicle's models and the ground station.

Each check returns the checked value and raises ``ValueError("name: what was wrong (got X)")``,
so a bad setting is reported by the field that holds it. ``strict=True`` accepts only real
numbers (``int``/``float``, not ``bool`` nor numeric strings): it is for values read from files,
where ``"5"`` or ``true`` is a mistake in the file, not a number.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np


def fmt_number(v: float) -> str:
    """Compact form of a number for messages (``%g``)."""
    return f"{v:g}"


def finite(name: str, value: Any, *, strict: bool = False) -> float:
    """A finite float; ``strict`` refuses anything that is not a real number (bools too)."""
    if strict:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
            raise ValueError(f"{name}: must be a number (got {value!r})")
        v = float(value)
    else:
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: must be a number (got {value!r})") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite (got {v})")
    return v


def positive(name: str, value: Any, *, strict: bool = False) -> float:
    """A finite float > 0."""
    v = finite(name, value, strict=strict)
    if not v > 0.0:
        raise ValueError(f"{name}: must be > 0 (got {fmt_number(v)})")
    return v


def non_negative(name: str, value: Any, *, strict: bool = False) -> float:
    """A finite float >= 0."""
    v = finite(name, value, strict=strict)
    if v < 0.0:
        raise ValueError(f"{name}: must be >= 0 (got {fmt_number(v)})")
    return v


def speed_upto(name: str, value: Any, v_max_mps: float) -> float:
    """A speed in [0, v_max_mps]; values above it by a relative 1e-9 (rounding) are clamped."""
    v = non_negative(name, value)
    if v > v_max_mps:
        if v <= v_max_mps * (1.0 + 1e-9):
            return v_max_mps
        raise ValueError(f"{name}: must be <= v_cr_mps = {v_max_mps} (got {v})")
    return v


def vector(name: str, value: Sequence[float], n: int) -> np.ndarray:
    """A copy of ``value`` as a float array of exactly ``n`` finite elements."""
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a sequence of {n} numbers (got {value!r})") from None
    if arr.shape != (n,):
        raise ValueError(f"{name}: must have {n} elements (got {arr.size})")
    if np.any(np.isnan(arr)):
        raise ValueError(f"{name}: contains NaN")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains a non-finite value")
    return arr.copy()


def direction(name: str, value: Any) -> int:
    """A turn direction: +1 (clockwise seen from above) or -1 (counter-clockwise)."""
    if (isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real)
            or value not in (1, -1)):
        raise ValueError(
            f"{name}: must be +1 (clockwise) or -1 (counter-clockwise) (got {value!r})")
    return int(value)


def choice(name: str, value: Any, choices: Sequence[str], what: str) -> str:
    """One of the strings ``choices`` (e.g. a ramp of ``trajectory.RAMP_TYPES``); ``what``
    names the kind in the message: "ramp: unknown ramp 'foo' (one of jump, x, ...)"."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name}: unknown {what} {value!r} (one of {', '.join(choices)})")
    return value
