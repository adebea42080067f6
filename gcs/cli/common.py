"""What every ``gcs`` subcommand shares: exit codes, the bad-input error, reading a plan file,
checking its feasibility, numbers from the command line and plain-text tables."""

from __future__ import annotations

import math
import os

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_VEHICLE = 0, 1, 2, 3


class InputError(Exception):
    """Bad file or argument (exit 2)."""


def load_plan(path: str):
    """The plan in ``path`` (any format ``gcs.formats`` reads), else InputError (exit 2)."""
    from ..formats import load

    if not os.path.exists(path):
        raise InputError(f"{path}: no such file")
    try:
        return load(path)
    except (ValueError, KeyError, TypeError, OSError) as exc:
        raise InputError(str(exc)) from exc


def feasibility(mission):
    """The feasibility report of ``mission`` (``gcs.plan.feasibility.check``)."""
    from ..plan.feasibility import check

    return check(mission)


def number(text: str, what: str) -> float:
    """A finite number from the command line, else InputError naming ``what``."""
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{what} must be a number (got {text!r})") from None
    if not math.isfinite(value):
        raise InputError(f"{what} must be a finite number (got {text!r})")
    return value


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
