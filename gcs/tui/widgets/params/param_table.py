"""The vehicle's params, filtered by a search text; value checks for editing."""

from __future__ import annotations

import math

from textual.widgets import DataTable

from flightplan.nav_params import NAV_PARAM_BY_NAME


def describe(name: str) -> str:
    d = NAV_PARAM_BY_NAME.get(name)
    return f"{d.description} [{d.min:g}, {d.max:g}] {d.unit}" if d else ""


def check_value(name: str, old: int | float, text: str) -> int | float:
    """The new value of param ``name`` from ``text``: an integer for an integer param (as the
    vehicle reports it), within the known range; ValueError saying why not."""
    t = text.strip()
    if isinstance(old, int):
        try:
            v: int | float = int(t)
        except ValueError:
            raise ValueError(f"{name} is an integer param: {t!r} is not an integer") from None
    else:
        try:
            v = float(t)
        except ValueError:
            raise ValueError(f"{name}: {t!r} is not a number") from None
        if not math.isfinite(v):
            raise ValueError(f"{name}: {t!r} is not a finite number")
    d = NAV_PARAM_BY_NAME.get(name)
    if d is not None and not float(d.min) <= v <= float(d.max):
        raise ValueError(f"{name}: {v:g} is outside [{d.min:g}, {d.max:g}] {d.unit}")
    return v


class ParamTable(DataTable):
    """name, value, type, meaning."""

    def on_mount(self) -> None:
        self.cursor_type = "row"
        self.zebra_stripes = True
        self.add_columns("name", "value", "type", "meaning")

    def show(self, params: dict[str, int | float], search: str = "") -> None:
        key = search.strip().upper()
        self.clear()
        for name in sorted(params):
            if key and key not in name:
                continue
            v = params[name]
            self.add_row(name, f"{v:g}" if isinstance(v, float) else str(v),
                         "int" if isinstance(v, int) else "float", describe(name), key=name)

    @property
    def selected_name(self) -> str | None:
        if not self.row_count:
            return None
        return self.coordinate_to_cell_key((self.cursor_row, 0)).row_key.value
