"""Shared pieces of the TUI tests: waiting in a pilot on a condition, a replay of a flight."""

from __future__ import annotations

import math
from pathlib import Path

from gcs.link import VehicleState
from gcs.tui.library import load
from gcs.tui.session import Extras, ReplaySession
from gcs.tui.tracking import Reference

ROOT = Path(__file__).resolve().parents[2]
CIRCLE = ROOT / "missions" / "geocentric_circle_25m.toml"


async def wait_for(pilot, cond, timeout_s: float = 20.0, step_s: float = 0.1) -> bool:
    """Let the app run until ``cond()``; False after ``timeout_s`` (wall)."""
    n = int(timeout_s / step_s)
    for _ in range(n):
        if cond():
            return True
        await pilot.pause(step_s)
    return bool(cond())


def replay_session(t_end_s: float = 120.0, rate_hz: float = 2.0) -> ReplaySession:
    """A fixed, deterministic replay of the 25 m geocentric circle: snapshots made from the
    plan's own S_d with a small steady offset (as a vehicle lagging its setpoint), up to
    mission time ``t_end_s``; the texts a real flight sends."""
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
