"""What the TUI asks of the vehicle that takes more than one message: upload a plan where the
vehicle is, download one, fly the loaded plan, stream it as offboard setpoints. Each runs in a
worker thread (never the UI's event loop) on the blocking ``VehicleLink``, reports progress
through a callback and stops on its ``CancelToken``."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from gcs.link import CancelToken, CommandError, LinkError, M, VehicleLink

from .library import (
    Mission,
    OffboardStreamer,
    apply_params,
    check_feasibility,
    first_waypoint_limit,
    place_plan,
    vehicle_home,
)
from .tracking import Reference

Progress = Callable[[str, int, int], None]      # (what, done, total)


class Refused(RuntimeError):
    """The plan must not be uploaded or flown as it is (why, in the message)."""


@dataclass
class Uploaded:
    """An uploaded plan: the placed ``mission``, its item counts and the notes."""

    mission: Mission
    n_items: int
    n_fence: int
    n_rally: int
    notes: list[str] = field(default_factory=list)
    home_local_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)


def upload_plan(link: VehicleLink, mission: Mission, progress: Progress | None = None,
                cancel: CancelToken | None = None, keep_home: bool = False) -> Uploaded:
    """Place the plan at the vehicle's home (``place_plan``), check it there, set its params
    and upload mission, fence and rally with progress; Refused if it must not be flown."""
    home = vehicle_home(link)
    home_local = link.state.home_local_ned
    limit, note = first_waypoint_limit(link)
    placement = place_plan(mission, home, keep_home=keep_home, max_first_wp_m=limit)
    notes = ([note] if note else []) + placement.notes
    if placement.error:
        raise Refused(placement.error)
    placed = placement.mission
    report = check_feasibility(placed)
    if not report.ok:
        raise Refused("not feasible: " + "; ".join(report.errors))
    notes += [n for n in apply_params(link, placed.vehicle_params()) if not n.startswith("param")]
    items = placed.to_items()
    fence, rally = placed.fence_items(), placed.rally_items()

    def step(what: str) -> Callable[[int, int], None]:
        return lambda done, total: progress(what, done, total) if progress else None

    link.upload(items, M.MAV_MISSION_TYPE_MISSION, progress=step("mission"), cancel=cancel)
    if fence:
        link.upload(fence, M.MAV_MISSION_TYPE_FENCE, progress=step("fence"), cancel=cancel)
    if rally:
        link.upload(rally, M.MAV_MISSION_TYPE_RALLY, progress=step("rally"), cancel=cancel)
    return Uploaded(placed, len(items), len(fence), len(rally), notes, home_local)


def download_plan(link: VehicleLink, progress: Progress | None = None,
                  cancel: CancelToken | None = None) -> Mission:
    """The vehicle's mission, fence and rally as a plan (its items kept, item for item)."""
    home = vehicle_home(link)

    def step(what: str) -> Callable[[int, int], None]:
        return lambda done, total: progress(what, done, total) if progress else None

    items = link.download(M.MAV_MISSION_TYPE_MISSION, progress=step("mission"), cancel=cancel)
    if not items:
        raise Refused("the vehicle has no mission")
    fence = link.download(M.MAV_MISSION_TYPE_FENCE, progress=step("fence"), cancel=cancel)
    rally = link.download(M.MAV_MISSION_TYPE_RALLY, progress=step("rally"), cancel=cancel)
    return Mission.from_items(items, home, name="downloaded",
                              fence=Mission.fence_from_items(fence),
                              rally=Mission.rally_from_items(rally), keep_items=True)


def start_position(link: VehicleLink) -> tuple[float, float, float]:
    """Where the vehicle stands, NED m from home (on the ground: down 0)."""
    s = link.state
    hn, he, _ = s.home_local_ned
    n, e = s.local_ned[0] - hn, s.local_ned[1] - he
    if not (math.isfinite(n) and math.isfinite(e)) or math.hypot(n, e) < 1.0:
        return (0.0, 0.0, 0.0)
    return (round(n, 2), round(e, 2), 0.0)


READY_TIMEOUT_S = 60.0


def armable(mode: str) -> Callable[[object], bool]:
    """Armed already, or ready to arm in ``mode``: pre-arm checks passed, or (in MISSION or
    OFFBOARD, whose pre-arm state waits for the mission just uploaded or the setpoints just
    started) sensors healthy and home set."""
    def ready(s) -> bool:
        return s.armed or s.prearm_ok or (s.health_ok and s.home is not None
                                          and s.mode == mode)
    return ready


def start_mission(link: VehicleLink, mission: Mission | None = None,
                  cancel: CancelToken | None = None) -> Reference | None:
    """From the first item: MISSION mode, arm if disarmed (once the vehicle is armable; a
    vehicle just started needs some seconds). With ``mission`` (the uploaded plan) the planned
    path from where the vehicle stands is the tracking reference."""
    path = None
    if mission is not None and mission.segments and not link.state.armed:
        path = mission.planned_path(start_pos_ned=start_position(link))
    link.clear_reached()
    link.set_current(0)
    link.set_mode("MISSION")
    if not link.state.armed:
        link.wait_until(armable("MISSION"), wall_s=READY_TIMEOUT_S, cancel=cancel,
                        what="the vehicle to be armable (pre-arm checks)")
        link.arm()
    link.wait_until(lambda s: s.armed, wall_s=10.0, what="the vehicle to arm")
    return Reference(path, link.vehicle_now()) if path is not None else None


def fly_plan(link: VehicleLink, mission: Mission, progress: Progress | None = None,
             cancel: CancelToken | None = None) -> tuple[Uploaded, Reference | None]:
    """The one-key flight: upload the plan, MISSION, arm."""
    up = upload_plan(link, mission, progress, cancel)
    return up, start_mission(link, up.mission, cancel)


class Offboard:
    """Offboard streaming of the plan's trajectory (the library's ``OffboardStreamer``):
    setpoints flow first, then OFFBOARD and arm; ``stop`` switches to HOLD while the stream
    still flows, then ends it."""

    def __init__(self, link: VehicleLink, mission: Mission) -> None:
        self.link = link
        self.mission = mission
        self.streamer: OffboardStreamer | None = None

    @property
    def running(self) -> bool:
        return self.streamer is not None

    def start(self, cancel: CancelToken | None = None) -> Reference:
        link = self.link
        home = vehicle_home(link)
        placement = place_plan(self.mission, home, max_first_wp_m=first_waypoint_limit(link)[0])
        if placement.error:
            raise Refused(placement.error)
        mission = placement.mission
        on_ground = not link.state.armed
        traj = mission.trajectory(start_pos_ned=start_position(link), on_ground=on_ground)
        link.wait_until(lambda s: s.clock_known, wall_s=5.0, what="the vehicle's clock rate",
                        cancel=cancel)
        streamer = OffboardStreamer(link, traj, 50.0, link.state.home_local_ned)
        streamer.start()
        self.streamer = streamer
        try:
            link.wait_until(lambda s: streamer.sent >= 5, wall_s=5.0, what="the setpoint stream",
                            cancel=cancel)
            link.set_mode("OFFBOARD")
            if not link.state.armed:
                link.wait_until(armable("OFFBOARD"), wall_s=READY_TIMEOUT_S, cancel=cancel,
                                what="the vehicle to be armable (pre-arm checks)")
                link.arm()
            link.wait_until(lambda s: s.armed, wall_s=10.0, what="the vehicle to arm",
                            cancel=cancel)
        except BaseException:
            self.streamer = None
            streamer.stop()
            raise
        streamer.begin()
        path = mission.planned_path(start_pos_ned=start_position(link), on_ground=on_ground)
        return Reference(path, streamer.t0_vehicle or link.vehicle_now())

    def stop(self) -> str:
        streamer, self.streamer = self.streamer, None
        if streamer is None:
            return "offboard: not streaming"
        try:
            if self.link.state.armed:
                self.link.hold()
                self.link.wait_until(lambda s: s.mode == "HOLD", wall_s=5.0,
                                     what="the vehicle to switch to HOLD")
            return "offboard stream stopped: the vehicle holds"
        except (CommandError, LinkError) as exc:
            return f"offboard stream stopped ({exc})"
        finally:
            streamer.stop()
