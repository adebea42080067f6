"""The ground station: library (``link``, ``plan``, ``formats``, ``fly``, ``analysis``), the
headless CLI ``gcs`` and the Textual TUI."""

import flightplan  # noqa: F401  (sets MAVLINK20 before any module loads pymavlink's mavutil)
