"""Test markers: ``loopback`` marks the tests that start processes (vehicle-sim, the gcs CLI,
MAVProxy, MAVSDK's server) or talk MAVLink over loopback UDP; ``pytest -m "not loopback"`` runs
the fast unit tests alone."""

from __future__ import annotations

import pytest

# modules whose every test flies or talks over loopback
LOOPBACK_MODULES = {
    "test_gcs_cancel", "test_gcs_client", "test_gcs_fly", "test_gcs_fly_offboard",
    "test_gcs_link_concurrency",
    "test_mavproxy", "test_mavsdk", "test_vehicle_camera", "test_vehicle_commands",
    "test_vehicle_failsafes", "test_vehicle_flight", "test_vehicle_mavlink",
    "test_vehicle_offboard_frames", "test_vehicle_transitions",
}
# fixtures that start a vehicle or run a CLI process
LOOPBACK_FIXTURES = {"px4_home_vehicle", "json_report", "vehicle2"}


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "loopback: starts processes or talks MAVLink over "
                                       "loopback UDP (deselect with -m 'not loopback')")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        module = item.module.__name__.rsplit(".", 1)[-1] if item.module else ""
        if module in LOOPBACK_MODULES or LOOPBACK_FIXTURES & set(
                getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.loopback)
