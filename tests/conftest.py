"""Test layout and the ``loopback`` marker.

``tests/unit/<package>/``: fast tests of one package's modules; they start no process and send
no datagram (a test may bind a local port to check how the code treats a busy or free one).
``tests/loopback/<package>/`` and ``tests/loopback/interop/`` (MAVSDK, MAVProxy): everything
that starts a process (vehicle-sim, the gcs CLI, MAVProxy, MAVSDK's server) or talks MAVLink
over loopback UDP. Every test under ``tests/loopback/`` is marked ``loopback`` here, by its
folder; ``pytest -m "not loopback"`` runs the fast part alone.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import flightplan  # noqa: F401  (sets MAVLINK20 before a test module loads pymavlink's mavutil)

LOOPBACK_DIR = Path(__file__).resolve().parent / "loopback"


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "loopback: starts processes or talks MAVLink over "
                                       "loopback UDP (deselect with -m 'not loopback'); given "
                                       "to every test under tests/loopback/")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if LOOPBACK_DIR in Path(item.path).resolve().parents:
            item.add_marker(pytest.mark.loopback)


def pytest_ignore_collect(collection_path: Path, config: pytest.Config) -> bool | None:
    """With ``-m "not loopback"`` nothing under tests/loopback/ can run: skip importing it (its
    modules load the whole simulator process and the interop tools), so the fast part starts
    sooner. Any other mark expression collects everything as usual."""
    if " ".join(config.getoption("markexpr", "").split()) != "not loopback":
        return None
    path = collection_path.resolve()
    return True if path == LOOPBACK_DIR or LOOPBACK_DIR in path.parents else None
