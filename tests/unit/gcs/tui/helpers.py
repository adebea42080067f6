"""Shared pieces of the TUI tests: waiting in a pilot on a condition, a replay of a flight."""

from __future__ import annotations

import json
import math
from pathlib import Path

from gcs.formats import load
from gcs.link import VehicleState
from gcs.tui.session import Extras, ReplaySession
from gcs.tui.tracking import Reference

ROOT = Path(__file__).resolve().parents[4]
CIRCLE = ROOT / "missions" / "geocentric_circle_25m.toml"
REPLAY = ROOT / "tests" / "data" / "tui" / "circle_replay.json"


async def wait_for(pilot, cond, timeout_s: float = 20.0, step_s: float = 0.1) -> bool:
    """Let the app run until ``cond()``; False after ``timeout_s`` (wall)."""
    n = int(timeout_s / step_s)
    for _ in range(n):
        if cond():
            return True
        await pilot.pause(step_s)
    return bool(cond())


TUPLES = ("local_ned", "local_vel", "sd_ned", "home", "home_local_ned", "texts")


def recorded_session() -> ReplaySession:
    """The recorded replay (``record_replay.py``): a real flight of the 25 m geocentric circle
    by vehicle-sim, started from the TUI, to three quarters round the circle; its tracking
    reference is the plan placed at the vehicle's home, as the flight had it."""
    data = json.loads(REPLAY.read_text())
    frames = []
    for d in data["frames"]:
        d = dict(d)
        for k in TUPLES:
            if d[k] is not None:
                d[k] = tuple(d[k])
        d["reached"] = frozenset(d["reached"])
        frames.append(VehicleState(**d))
    extras = Extras(**data["extras"][-1])
    path = load(CIRCLE).moved_to(data["home"]).planned_path(
        rate_hz=10.0, start_pos_ned=data["start_pos_ned"])
    return ReplaySession(frames, {frames[-1].sysid: extras},
                         Reference(path, data["t0_vehicle_s"]))


def replay_session(t_end_s: float = 120.0, rate_hz: float = 2.0) -> ReplaySession:
    """A synthetic replay of the 25 m geocentric circle (for exact expectations): snapshots
    made from the plan's own S_d with a small steady offset (as a vehicle lagging its
    setpoint), up to mission time ``t_end_s``; the texts a real flight sends."""
    m = load(CIRCLE)
    path = m.planned_path(rate_hz=10.0)
    frames = []
    texts: tuple[str, ...] = ()
    events = {0.0: "Armed by external command", 0.5: "Mission started at item 0",
              2.0: "Takeoff detected"}
    n = int(t_end_s * rate_hz)
    for k in range(n + 1):
        t = k / rate_hz
        i = min(int(t * 10), len(path.t_s) - 1)
        p, v = path.pos_ned[i], path.vel_ned[i]
        for te, txt in events.items():
            if abs(te - t) < 0.5 / rate_hz:
                texts = texts + (txt,)
        lag = 0.3 if math.hypot(v[0], v[1]) > 0.1 else 0.0
        pos = (float(p[0]) - lag * 0.6, float(p[1]) + lag * 0.8, float(p[2]))
        heading = math.degrees(path.yaw_rad[i]) % 360.0
        frames.append(VehicleState(
            sysid=1, seq=k + 1, last_heartbeat_wall=1000.0 + t, armed=True,
            custom_mode=(4 << 16) | (4 << 24), base_mode=0x81 | 0x08, autopilot=12,
            vehicle_type=2, vehicle_time_s=100.0 + t, vehicle_time_wall=1000.0 + t,
            lat_deg=m.home[0], lon_deg=m.home[1], alt_amsl_m=m.home[2] - pos[2],
            rel_alt_m=-pos[2], local_ned=pos, local_vel=tuple(float(x) for x in v),
            heading_deg=heading, sd_ned=tuple(float(x) for x in p), landed_state=2,
            health_ok=True, prearm_ok=True, battery_remaining=0.93, mission_seq=3,
            mission_total=6, home=m.home, texts=texts, speed_factor=1.0, clock_known=True))
    return ReplaySession(frames, {1: Extras(3, 12, 0.03, -0.05)}, Reference(path, 100.0))
