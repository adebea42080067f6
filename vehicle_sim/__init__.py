"""Quadrocopter simulator after Puls & Hein, "3D Trajectory Control for Quadrocopter" (2010).

Importing the package points numba's on-disk cache at a directory named after a hash of the
compiled modules' sources. Numba keys its cache on each function's own file only, so a changed
controller would otherwise stay hidden behind a stale compiled scheduler that inlined it.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import flightplan  # noqa: F401  (sets MAVLINK20 before any module loads pymavlink's mavutil)

_COMPILED_MODULES = (
    "autopilot/control", "autopilot/core", "autopilot/estimation", "autopilot/geo",
    "plant/dynamics", "plant/params", "plant/sensors",
)


def _set_numba_cache_dir() -> None:
    if "NUMBA_CACHE_DIR" in os.environ:
        return
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for name in _COMPILED_MODULES:
        try:
            digest.update((here / f"{name}.py").read_bytes())
        except OSError:
            return
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    target = base / "quad-trajectory" / "numba" / digest.hexdigest()[:16]
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError:
        return                      # numba falls back to its default location
    os.environ["NUMBA_CACHE_DIR"] = str(target)


_set_numba_cache_dir()
