"""Velocity ramp shapes of the paper's Fig. 5 (Puls & Hein, IROS 2010, section VI.C).

A ramp is a normalized shape r(s), s in [0, 1] -> [0, 1], with its derivative and integral in
closed form; ``SpeedProfile`` scales it to a speed change over a ramp time.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

RAMP_TYPES: tuple[str, ...] = ("jump", "x", "x2", "-x2", "x3", "cos", "jerk")
#: the ramp and ramp time (t_alter, s) a segment gets unless told otherwise
DEFAULT_RAMP: str = "cos"
DEFAULT_T_ALTER_S: float = 6.0

ArrayFn = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Ramp:
    """Normalized velocity ramp shape r(s), s in [0, 1] -> [0, 1] (dimensionless).

    ``r``: shape, ``dr``: derivative dr/ds, ``integral``: R(s) = int_0^s r(u) du.
    ``is_step`` is True only for "jump" (instantaneous velocity change, ramp duration 0).
    The functions are only meaningful for s in [0, 1]; callers clip.
    """

    name: str
    r: ArrayFn
    dr: ArrayFn
    integral: ArrayFn
    is_step: bool = False

    @property
    def integral_1(self) -> float:
        """R(1): area under the ramp; the ramp distance is R(1) * v * t_alter."""
        return float(self.integral(np.array([1.0]))[0])


def _poly(coeffs: Sequence[float]) -> tuple[ArrayFn, ArrayFn, ArrayFn]:
    """r, r', R for r(s) = sum_k coeffs[k] s^k."""
    c = np.asarray(coeffs, dtype=float)
    p = np.polynomial.Polynomial(c)
    dp, ip = p.deriv(), p.integ()
    return (
        lambda s: p(np.asarray(s, dtype=float)),
        lambda s: dp(np.asarray(s, dtype=float)),
        lambda s: ip(np.asarray(s, dtype=float)),
    )


def _make_ramps() -> dict[str, Ramp]:
    ramps: dict[str, Ramp] = {}
    one = lambda s: np.ones_like(np.asarray(s, dtype=float))  # noqa: E731
    zero = lambda s: np.zeros_like(np.asarray(s, dtype=float))  # noqa: E731
    ramps["jump"] = Ramp("jump", one, zero, lambda s: np.asarray(s, dtype=float), is_step=True)
    ramps["x"] = Ramp("x", *_poly([0.0, 1.0]))
    ramps["x2"] = Ramp("x2", *_poly([0.0, 0.0, 1.0]))
    # -x2: 1 - (1 - s)^2 = 2s - s^2
    ramps["-x2"] = Ramp("-x2", *_poly([0.0, 2.0, -1.0]))
    # x3: the smoothstep cubic 3s^2 - 2s^3 (acceleration continuous at both ends)
    ramps["x3"] = Ramp("x3", *_poly([0.0, 0.0, 3.0, -2.0]))
    ramps["cos"] = Ramp(
        "cos",
        lambda s: 0.5 * (1.0 - np.cos(np.pi * np.asarray(s, dtype=float))),
        lambda s: 0.5 * np.pi * np.sin(np.pi * np.asarray(s, dtype=float)),
        lambda s: (
            0.5 * np.asarray(s, dtype=float)
            - np.sin(np.pi * np.asarray(s, dtype=float)) / (2.0 * np.pi)
        ),
    )
    # jerk: minimum-jerk quintic 10s^3 - 15s^4 + 6s^5 (acceleration and jerk continuous)
    ramps["jerk"] = Ramp("jerk", *_poly([0.0, 0.0, 0.0, 10.0, -15.0, 6.0]))
    return ramps


_RAMPS = _make_ramps()


def get_ramp(name: str) -> Ramp:
    """Return the ramp shape called ``name`` (one of ``RAMP_TYPES``).

    Shapes (s in [0, 1]):

    * ``jump``: r = 1 (velocity step; t_alter ignored, ramp duration 0)
    * ``x``: r = s
    * ``x2``: r = s^2 (acceleration jumps at the end of the ramp)
    * ``-x2``: r = 1 - (1 - s)^2 (acceleration jumps at the start of the ramp)
    * ``x3``: r = 3s^2 - 2s^3.  The paper names "x^3" as one of the continuous ramps; a
      bare s^3 would have r'(1) = 3 (acceleration step into cruise), so we use the cubic
      that is continuous in acceleration at both ends.
    * ``cos``: r = (1 - cos(pi s)) / 2
    * ``jerk``: r = 10s^3 - 15s^4 + 6s^5 (minimum-jerk; acceleration and jerk continuous)
    """
    if isinstance(name, str) and name in _RAMPS:
        return _RAMPS[name]
    raise ValueError(f"ramp: unknown ramp type {name!r}; expected one of {', '.join(RAMP_TYPES)}")


def as_ramp(ramp: str | Ramp) -> Ramp:
    """``ramp`` itself, or the ramp shape it names (``get_ramp``)."""
    if isinstance(ramp, Ramp):
        return ramp
    return get_ramp(ramp)
