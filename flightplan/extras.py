"""The package's optional extras (pyproject.toml's ``[project.optional-dependencies]``) and
whether each is installed, found without importing anything.

``pip install quad-trajectory`` gives ``flightplan`` and ``gcs``; the simulator (``[sim]``), its
sweeps (``[sweep]``) and the TUI's browser face (``[web]``) need their extra. A command that
needs one calls :func:`missing_extra` first and prints its line instead of a traceback.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Iterable

DIST_NAME = "quad-trajectory"

# extra -> the top-level modules its distributions install (one import name per distribution:
# numba, filterpy, scipy; dask[distributed] gives dask and distributed; pyarrow; textual-serve)
EXTRA_MODULES: dict[str, tuple[str, ...]] = {
    "sim": ("numba", "filterpy", "scipy"),
    "sweep": ("dask", "distributed", "pyarrow"),
    "web": ("textual_serve",),
}


def missing_modules(modules: Iterable[str]) -> list[str]:
    """Those of ``modules`` (top-level import names) that cannot be imported here."""
    out = []
    for name in modules:
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            out.append(name)
    return out


def missing_extra(extra: str, modules: Iterable[str] | None = None) -> str | None:
    """None when ``extra``'s modules (or the given subset of them) are installed; else one line
    naming what is missing and the extra to install."""
    wanted = EXTRA_MODULES[extra] if modules is None else tuple(modules)
    unknown = set(wanted) - set(EXTRA_MODULES[extra])
    if unknown:
        raise ValueError(f"extra {extra!r} has no module {sorted(unknown)[0]!r}")
    absent = missing_modules(wanted)
    if not absent:
        return None
    verb = "is" if len(absent) == 1 else "are"
    return (f"needs the [{extra}] extra ({', '.join(absent)} {verb} not installed): "
            f"pip install '{DIST_NAME}[{extra}]'")
