"""Record the snapshot tests' telemetry replay: vehicle-sim at --speed 10 flies the 25 m
geocentric circle started from the TUI (``f``); the vehicle's state snapshots (and GPS /
attitude extras) are kept at 2 per vehicle second, with the flight's tracking reference, in
``tests/data/tui/circle_replay.json``. Not a test; run it to re-record:

    .venv/bin/python tests/tui/record_replay.py
"""

from __future__ import annotations

import asyncio
import dataclasses
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[4]))   # the checkout, for tests.*
from gcs.tui.app import GcsApp  # noqa: E402
from gcs.tui.screens.dialogs import ConfirmScreen  # noqa: E402
from gcs.tui.session import LiveSession  # noqa: E402
from tests.unit.gcs.tui.helpers import CIRCLE, REPLAY  # noqa: E402
from vehicle_sim.harness import vehicle_process  # noqa: E402

EVERY_VEHICLE_S = 0.5
UNTIL_EAST_M = 20.0          # three quarters round the circle (as the README's screenshot)


def _rounded(x):
    """Floats to 4 decimals (7 for latitude / longitude), for a small file."""
    if isinstance(x, float):
        return round(x, 4)
    if isinstance(x, (list, tuple)):
        return [_rounded(v) for v in x]
    return x


def _json_state(s) -> dict:
    d = {k: _rounded(v) for k, v in dataclasses.asdict(s).items()}
    d["reached"] = sorted(s.reached)
    d["lat_deg"], d["lon_deg"] = round(s.lat_deg, 7), round(s.lon_deg, 7)
    if s.home is not None:
        d["home"] = [round(s.home[0], 7), round(s.home[1], 7), round(s.home[2], 3)]
    return d


async def record(url: str, tlog: str) -> dict:
    ses = LiveSession(url, None, tlog)
    app = GcsApp(ses, str(CIRCLE))
    frames, extras = [], []
    async with app.run_test(size=(80, 24)) as pilot:
        while not ses.state.prearm_ok:
            await pilot.pause(0.1)
        await pilot.press("f")
        while not isinstance(app.screen, ConfirmScreen):
            await pilot.pause(0.05)
        await pilot.press("y")
        while ses.reference is None:
            await pilot.pause(0.05)
        t_next = 0.0
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            s = ses.state
            if s.vehicle_time_s >= t_next:
                frames.append(_json_state(s))
                extras.append(dataclasses.asdict(ses.extras(s.sysid)))
                t_next = s.vehicle_time_s + EVERY_VEHICLE_S
            n, e = s.local_ned[0] - s.home_local_ned[0], s.local_ned[1] - s.home_local_ned[1]
            if e > UNTIL_EAST_M and n > 30.0:
                break
            await pilot.pause(0.02)
        ref = ses.reference
        placed = app.flown_mission
        out = {"frames": frames, "extras": extras, "t0_vehicle_s": ref.t0_vehicle_s,
               "home": list(placed.home), "start_pos_ned": [0.0, 0.0, 0.0]}
        await pilot.press("l", "y")
    return out


def main() -> int:
    with vehicle_process(speed=10.0, seed=1) as (_, ports):
        data = asyncio.run(record(f"udpin:127.0.0.1:{ports[0]}", "/tmp/record_replay.tlog"))
    REPLAY.parent.mkdir(parents=True, exist_ok=True)
    REPLAY.write_text(json.dumps(data, separators=(",", ":")))
    print(f"wrote {REPLAY}: {len(data['frames'])} snapshots")
    return 0


if __name__ == "__main__":
    sys.exit(main())
