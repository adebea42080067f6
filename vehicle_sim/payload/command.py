"""What the simulated payload components (``camera``, ``gimbal``) share."""

from __future__ import annotations

import math
from collections.abc import Sequence


def command_params(params: Sequence[object], n: int = 7) -> list[float | None]:
    """A command's (or mission item's) ``n`` params as floats, None where a param is missing or
    not a finite number (NaN means "unset" in MAVLink)."""
    out: list[float | None] = []
    for v in (tuple(params) + (None,) * n)[:n]:
        try:
            f = float(v)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            out.append(None)
            continue
        out.append(f if math.isfinite(f) else None)
    return out
