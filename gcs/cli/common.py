"""What every ``gcs`` subcommand shares: exit codes, the bad-input error, reading a plan file,
checking its feasibility, numbers from the command line and plain-text tables."""

from __future__ import annotations

import math
import os

from flightplan import checks

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_VEHICLE = 0, 1, 2, 3


class InputError(Exception):
    """Bad file or argument (exit 2)."""


def load_plan(path: str, home: tuple[float, float, float] | None = None):
    """The plan in ``path`` (any format ``gcs.formats`` reads), else InputError (exit 2);
    ``home`` (lat, lon, alt AMSL: ``--home``) stands in for a home the file does not give."""
    from ..formats import load

    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    try:
        return load(path, home)
    except (ValueError, KeyError, TypeError, OSError) as exc:
        raise InputError(str(exc)) from exc


def home_arg(text: str | None) -> tuple[float, float, float] | None:
    """``--home LAT,LON,ALT`` (deg, deg, m AMSL) as a tuple (None if not given), else
    InputError naming what is wrong."""
    if text is None:
        return None
    parts = [t.strip() for t in text.split(",")]
    if len(parts) != 3:
        raise InputError(f"--home: expected LAT,LON,ALT (deg, deg, m AMSL) (got {text!r})")
    lat, lon, alt = (number(t, f"--home {w}") for t, w in zip(parts, ("lat", "lon", "alt"),
                                                               strict=True))
    if abs(lat) > 90.0 or abs(lon) > 180.0 or (lat == 0.0 and lon == 0.0):
        raise InputError(f"--home: lat must be in [-90, 90], lon in [-180, 180], not 0, 0 "
                         f"(got {text!r})")
    return (lat, lon, alt)


def feasibility(mission):
    """The feasibility report of ``mission`` (``gcs.plan.feasibility.check``)."""
    from ..plan.feasibility import check

    return check(mission)


def number(text: str, what: str) -> float:
    """A finite number from the command line, else InputError naming ``what``."""
    try:
        return checks.finite(what, text)
    except ValueError as exc:
        raise InputError(str(exc)) from None


def print_table(rows: list[dict], cols: list[tuple[str, str, str]]) -> None:
    """Print ``rows`` as an aligned table; ``cols``: (key, header, format spec) per column."""
    cells = [[h for _, h, _ in cols]]
    for r in rows:
        line = []
        for key, _, fmt in cols:
            v = r.get(key, "")
            if isinstance(v, float) and not math.isfinite(v):
                v = "-"
            line.append(format(v, fmt) if (fmt and isinstance(v, int | float)) else str(v))
        cells.append(line)
    widths = [max(len(c[i]) for c in cells) for i in range(len(cols))]
    for i, c in enumerate(cells):
        print("  ".join(x.rjust(w) if j else x.ljust(w) for j, (x, w) in
                        enumerate(zip(c, widths, strict=True))))
        if i == 0:
            print("  ".join("-" * w for w in widths))
