"""Moving a plan to and from the vehicle: the params it needs, then mission, fence and rally
uploaded (``upload_plan``, ``upload_items``); the vehicle's mission, fence and rally downloaded
into a plan, item for item (``download_plan``). Progress is ``(what, done, total)`` with
``what`` one of "mission", "fence", "rally"; every transfer stops on its ``CancelToken`` (a
cancelled upload leaves the vehicle its previous mission)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from flightplan.mission import MissionItem

from ..link.cancel import CancelToken
from ..link.constants import M
from ..link.errors import ParamError
from ..link.vehicle import VehicleLink
from ..plan import Mission
from .placement import Placement, vehicle_home

Progress = Callable[[str, int, int], None]      # (what, done, total)


def apply_params(link: VehicleLink, params: dict[str, float]) -> list[str]:
    """Set the vehicle params the plan needs; returns one note per param: what it was set to
    (and from what), or why it was not (a PX4-like vehicle without it flies its own)."""
    notes = []
    for name, value in params.items():
        try:
            old, ptype = link.param_get(name)
            got = link.param_set(name, value, param_type=ptype)
        except ParamError as exc:
            notes.append(f"{name} not set ({exc}); the vehicle flies its own setting")
            continue
        same = math.isclose(float(old), float(got), rel_tol=1e-6, abs_tol=1e-6)
        notes.append(f"param {name} = {got:g}" + (" (unchanged)" if same else
                                                  f" (was {old:g})"))
    return notes


def _step(progress: Progress | None, what: str) -> Callable[[int, int], None] | None:
    if progress is None:
        return None
    return lambda done, total: progress(what, done, total)


def upload_items(link: VehicleLink, items: list[MissionItem],
                 fence: list[MissionItem] | None = None, rally: list[MissionItem] | None = None,
                 params: dict[str, float] | None = None, progress: Progress | None = None,
                 cancel: CancelToken | None = None) -> list[str]:
    """Set ``params`` (``apply_params``), then upload the mission, and the fence and rally
    points when there are any; returns the params' notes."""
    notes = apply_params(link, params or {})
    link.upload(items, M.MAV_MISSION_TYPE_MISSION, progress=_step(progress, "mission"),
                cancel=cancel)
    if fence:
        link.upload(fence, M.MAV_MISSION_TYPE_FENCE, progress=_step(progress, "fence"),
                    cancel=cancel)
    if rally:
        link.upload(rally, M.MAV_MISSION_TYPE_RALLY, progress=_step(progress, "rally"),
                    cancel=cancel)
    return notes


@dataclass
class Uploaded:
    """An uploaded plan: the placed ``mission``, its item counts, the params' notes, what its
    items cannot express (``dropped``) and the vehicle's home in its local NED frame when the
    plan was placed."""

    mission: Mission
    n_items: int
    n_fence: int
    n_rally: int
    notes: list[str] = field(default_factory=list)
    dropped: list[str] = field(default_factory=list)
    home_local_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)


def upload_plan(link: VehicleLink, placement: Placement, progress: Progress | None = None,
                cancel: CancelToken | None = None) -> Uploaded:
    """Upload the placed plan (``placement.mission``: its params, mission, fence, rally)."""
    m = placement.mission
    items, fence, rally = m.to_items(), m.fence_items(), m.rally_items()
    notes = upload_items(link, items, fence, rally, m.vehicle_params(), progress, cancel)
    return Uploaded(m, len(items), len(fence), len(rally), notes, list(m.dropped_for_items()),
                    placement.vehicle_home_local_ned)


@dataclass
class Downloaded:
    """The vehicle's plan (``mission``, its items kept) and how many items of each kind."""

    mission: Mission
    n_items: int
    n_fence: int
    n_rally: int


def download_plan(link: VehicleLink, progress: Progress | None = None,
                  cancel: CancelToken | None = None, name: str = "downloaded") -> Downloaded:
    """The vehicle's mission, fence and rally as a plan at its home, item for item;
    ValueError if its mission cannot be expressed as a plan."""
    home = vehicle_home(link)
    items = link.download(M.MAV_MISSION_TYPE_MISSION, progress=_step(progress, "mission"),
                          cancel=cancel)
    fence = link.download(M.MAV_MISSION_TYPE_FENCE, progress=_step(progress, "fence"),
                          cancel=cancel)
    rally = link.download(M.MAV_MISSION_TYPE_RALLY, progress=_step(progress, "rally"),
                          cancel=cancel)
    try:
        mission = Mission.from_items(items, home, name=name,
                                     fence=Mission.fence_from_items(fence),
                                     rally=Mission.rally_from_items(rally), keep_items=True)
    except ValueError as exc:
        raise ValueError(f"the vehicle's mission cannot be expressed as a plan: {exc}") \
            from exc
    return Downloaded(mission, len(items), len(fence), len(rally))
