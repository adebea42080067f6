"""The vehicle's params, filtered by a search text; value checks for editing."""

from __future__ import annotations

import math
from collections.abc import Mapping

from textual.widgets import DataTable

from flightplan import checks
from flightplan.component_metadata import ParamMeta
from flightplan.nav_params import NAV_PARAM_BY_NAME

#: the vehicle's own param metadata (``VehicleLink.param_metadata``), by name
Meta = Mapping[str, ParamMeta]


def param_range(name: str, meta: Meta | None = None
                ) -> tuple[float | None, float | None, str, str]:
    """(min, max, units, description) of param ``name``: the vehicle's metadata where it
    has the param, else the navigation params' table; (None, None, "", "") if neither knows."""
    m = (meta or {}).get(name)
    if m is not None:
        return _bound(m.min), _bound(m.max), m.units, m.description
    d = NAV_PARAM_BY_NAME.get(name)
    if d is not None:
        return _bound(d.min), _bound(d.max), d.unit, d.description
    return None, None, "", ""


def _bound(v: float | int | None) -> float | None:
    """A bound as a float; None where there is none (not given, or infinite)."""
    return None if v is None or not math.isfinite(v) else float(v)


def describe(name: str, meta: Meta | None = None) -> str:
    lo, hi, units, text = param_range(name, meta)
    if lo is None and hi is None:
        return text
    return f"{text} [{'' if lo is None else f'{lo:g}'}, {'' if hi is None else f'{hi:g}'}] {units}"


def check_value(name: str, old: int | float, text: str, meta: Meta | None = None) -> int | float:
    """The new value of param ``name`` from ``text``: an integer for an integer param (as the
    vehicle reports it), within the range the vehicle's metadata (else the navigation params'
    table) gives; ValueError saying why not."""
    t = text.strip()
    if isinstance(old, int):
        try:
            v: int | float = int(t)
        except ValueError:
            raise ValueError(f"{name} is an integer param: {t!r} is not an integer") from None
    else:
        v = checks.finite(name, t)
    lo, hi, units, _ = param_range(name, meta)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise ValueError(f"{name}: {v:g} is outside [{'' if lo is None else f'{lo:g}'}, "
                         f"{'' if hi is None else f'{hi:g}'}] {units}")
    return v


class ParamTable(DataTable):
    """name, value, type, meaning."""

    def on_mount(self) -> None:
        self.cursor_type = "row"
        self.zebra_stripes = True
        self.add_columns("name", "value", "type", "meaning")

    def show(self, params: dict[str, int | float], search: str = "",
             meta: Meta | None = None) -> None:
        key = search.strip().upper()
        self.clear()
        for name in sorted(params):
            if key and key not in name:
                continue
            v = params[name]
            self.add_row(name, f"{v:g}" if isinstance(v, float) else str(v),
                         "int" if isinstance(v, int) else "float", describe(name, meta),
                         key=name)

    @property
    def selected_name(self) -> str | None:
        if not self.row_count:
            return None
        return self.coordinate_to_cell_key((self.cursor_row, 0)).row_key.value
