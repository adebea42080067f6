"""The README's and the docs' screenshots of the terminal ground station (SVG, Textual's own
screenshot): the fly view during the paper's 25 m geocentric circle, flown by vehicle-sim at
--speed 10 and started from the TUI (``f``), and the plan view of the same mission.

    .venv/bin/python benchmarks/tui_screenshots.py [OUT_DIR]     # default docs/
"""

from __future__ import annotations

import asyncio
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
from gcs.tui.app import GcsApp  # noqa: E402
from gcs.tui.screens.dialogs import ConfirmScreen  # noqa: E402
from gcs.tui.session import LiveSession, rel_ned  # noqa: E402
from vehicle_sim.harness import vehicle_process  # noqa: E402

MISSION = ROOT / "missions" / "geocentric_circle_25m.toml"
SIZE = (100, 32)
# the fly view is taken three quarters round the circle (clockwise from its south point:
# west, north, then the east side, 25 m east of the centre 50 m north of home)
EAST_SIDE_M = 20.0


async def _until(pilot, cond, timeout_s: float) -> None:
    t_end = time.monotonic() + timeout_s
    while not cond():
        if time.monotonic() > t_end:
            raise SystemExit("tui_screenshots: timed out")
        await pilot.pause(0.1)


async def shoot(url: str, tlog: str, out: Path) -> list[Path]:
    ses = LiveSession(url, None, tlog)
    app = GcsApp(ses, str(MISSION))
    paths = []
    async with app.run_test(size=SIZE) as pilot:
        await _until(pilot, lambda: ses.link_status()[0] == "ok", 30)
        await pilot.pause(0.5)
        app.clear_notifications()
        await pilot.press("down", "down")
        await pilot.pause(0.5)
        paths.append(Path(app.save_screenshot("tui-plan.svg", str(out))))
        await _until(pilot, lambda: ses.state.prearm_ok, 60)
        await pilot.press("f1", "f")
        await _until(pilot, lambda: isinstance(app.screen, ConfirmScreen), 5)
        await pilot.press("y")
        await _until(pilot, lambda: rel_ned(ses.state)[1] > EAST_SIDE_M, 120)
        app.clear_notifications()
        await pilot.pause(0.5)
        paths.append(Path(app.save_screenshot("tui-fly.svg", str(out))))
        await pilot.press("l", "y")
        await pilot.pause(0.5)
    return paths


def main(argv: list[str]) -> int:
    out = Path(argv[0]) if argv else ROOT / "docs"
    out.mkdir(parents=True, exist_ok=True)
    with vehicle_process(speed=10.0, seed=1) as (_, ports), \
            tempfile.TemporaryDirectory() as tmp:
        for p in asyncio.run(shoot(f"udpin:127.0.0.1:{ports[0]}", str(Path(tmp) / "s.tlog"),
                                   out)):
            print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
