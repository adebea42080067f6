"""The navigator settings: one type for the vehicle's navigator and the ground station's plans.

The vehicle builds them from its navigation params (``flightplan.nav_params``); a mission plan
holds them as its mission-wide values. ``checked`` validates a set against the params' bounds,
the table's by default or the connected vehicle's own (its PARAM metadata) when given.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import NamedTuple

from . import checks
from .nav_params import NAV_PARAMS, NavParam
from .trajectory import RAMP_TYPES

__all__ = ["NavigatorSettings", "SETTING_PARAM"]

#: defaults of the navigation params by navigator-settings key
_NAV_DEFAULTS: dict[str, float] = {p.nav_key: p.default for p in NAV_PARAMS if p.nav_key}

#: navigator-settings key -> the navigation param that carries it to the vehicle
SETTING_PARAM: dict[str, NavParam] = {p.nav_key: p for p in NAV_PARAMS if p.nav_key}

#: keys that may be 0 (no ramp; return at the current altitude); the others must be > 0 even
#: where their param's minimum is 0
_ZERO_ALLOWED = frozenset({"t_alter_s", "rtl_return_alt_m", "corner_radius_m"})


class NavigatorSettings(NamedTuple):
    """Navigator settings: speeds m/s (``v_cr_mps`` horizontal cruise), ramp name and ramp
    time ``t_alter_s`` (s), altitudes m above home, acceptance radius m, corner / circle
    lateral acceleration limit m/s^2, and ``corner_radius_m``: the radius (m) on which a
    plan flies line-line corners through (0: stop at corners; it reaches the vehicle as the
    waypoints' param3). Defaults: the navigation params' defaults."""

    v_cr_mps: float = _NAV_DEFAULTS["v_cr_mps"]
    climb_rate_mps: float = _NAV_DEFAULTS["climb_rate_mps"]
    sink_rate_mps: float = _NAV_DEFAULTS["sink_rate_mps"]
    land_speed_mps: float = _NAV_DEFAULTS["land_speed_mps"]
    ramp: str = RAMP_TYPES[int(_NAV_DEFAULTS["ramp"])]
    t_alter_s: float = _NAV_DEFAULTS["t_alter_s"]
    takeoff_alt_m: float = _NAV_DEFAULTS["takeoff_alt_m"]
    rtl_return_alt_m: float = _NAV_DEFAULTS["rtl_return_alt_m"]
    acceptance_radius_m: float = _NAV_DEFAULTS["acceptance_radius_m"]
    corner_lat_acc_mps2: float = 2.5
    corner_radius_m: float = 0.0

    def checked(self, bounds: Mapping[str, tuple[float, float]] | None = None
                ) -> NavigatorSettings:
        """Validated copy (numbers as float); raises ValueError naming the field.

        A value that becomes a vehicle param must lie in that param's range: ``bounds`` maps
        param names to (min, max), e.g. from the connected vehicle's metadata, and overrides
        the table of ``flightplan.nav_params`` for the params it names."""
        vals: dict[str, float | str] = {}
        for key, value in self._asdict().items():
            if key == "ramp":
                vals[key] = checks.choice(key, value, RAMP_TYPES, "ramp")
                continue
            x = checks.non_negative(key, value, strict=True)
            if key == "corner_lat_acc_mps2":
                x = checks.positive(key, x)
            p = SETTING_PARAM.get(key)
            if p is not None:
                lo, hi = (float(v) for v in (bounds or {}).get(p.name, (p.min, p.max)))
                open_low = key not in _ZERO_ALLOWED and lo <= 0.0
                if not ((x > 0.0 if open_low else x >= lo) and x <= hi):
                    low = "0" if open_low else checks.fmt_number(lo)
                    if math.isinf(hi):          # no upper bound (none in PX4's metadata)
                        rng = f"{'>' if open_low else '>='} {low}"
                    else:
                        rng = (f"in ({low}, " if open_low else f"in [{low}, ") + \
                            f"{checks.fmt_number(hi)}]"
                    raise ValueError(f"{key}: must be {rng} {p.unit} (vehicle param "
                                     f"{p.name}) (got {checks.fmt_number(x)})")
            vals[key] = x
        return NavigatorSettings(**vals)  # type: ignore[arg-type]
