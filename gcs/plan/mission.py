"""The plan: a ``Mission`` of home, mission-wide settings, segments, fence and rally points.

A ``Mission`` is a home position (lat deg, lon deg, alt m AMSL), mission-wide settings (the
one navigator-settings type, ``flightplan.settings.NavigatorSettings``; defaults:
``gcs.plan.settings.PLAN_DEFAULTS``, the navigation params' with a 10 m take-off) and a
list of segments (``gcs.plan.segments``).

Missions read from item files (.plan, WPL; ``Mission.from_items(..., keep_items=True)``)
keep the file's items (``ItemSource``): ``to_items`` gives them back item for item while the
segments are not edited; items the segment types cannot say (DO_JUMP, camera items, unknown
commands, ...) make the mission of raw ``Items`` segments, sent as they are.

Conventions
-----------
* Local frame: NED metres relative to home (x north, y east, z down; altitude up = -z),
  converted from WGS84 with ``flightplan.geodesy`` (pymap3d tangent plane at home).
* Point altitudes (``alt_m``, ``up_m``) are metres above home, as the items'
  GLOBAL_RELATIVE_ALT frame.
* Speeds m/s (``v_cr_mps`` horizontal, climb / sink vertical), times s, angles deg in the
  model (compass style: 0 = north, clockwise positive).
* Segment indices count from 0 (as in ``segment_table`` and every error message).
* The "previous" point of segment 0 is home on the ground if segment 0 is a ``Takeoff``,
  else home at ``takeoff_alt_m`` (the vehicle inserts a takeoff when a mission starts on
  the ground).

The vehicle flies what ``to_items`` produces (``flightplan.mission`` semantics), and
``trajectory`` is exactly that flight's nominal desired state S_d (``legs_preview``), so the
ground station's offboard stream and the vehicle's own mission agree.  What standard items
cannot say (per-segment ramp and t_alter) is listed by ``dropped_for_items``; the
mission-wide ramp, t_alter, speeds and takeoff altitude travel as vehicle parameters
(``vehicle_params``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from flightplan import trajectory
from flightplan.geodesy import DEFAULT_HOME
from flightplan.mission import MissionItem, legs_preview
from flightplan.settings import NavigatorSettings

from . import fence as plan_fence
from .fence import FenceCircle, FencePolygon
from .from_items import mission_from_items
from .items import ItemSource, copy_item, diff_items, items_same, previewable_items
from .path import PlannedPath, sample_rate_hz
from .points import GeoPoint, Offset, Point, check_home
from .segments import (
    POINT_FIELDS,
    SEGMENT_TYPES,
    Land,
    ReturnToLaunch,
    Segment,
    starts_on_takeoff,
)
from .settings import PLAN_DEFAULTS, vehicle_params
from .table import segment_table
from .to_items import Geo, Resolver, build_items, point_position

__all__ = ["Mission"]


@dataclass
class Mission:
    """A mission: ``name``, ``home`` (lat deg, lon deg, alt m AMSL), ``settings``,
    ``segments``, ``fence`` (``FenceCircle`` / ``FencePolygon``), ``rally`` points.

    Validated on construction (``validate``): ValueError whose message names the segment
    index and type and the field, e.g. "segment 3 (circle): radius_m: must be > 0 (got 0)".
    ``notes`` (not compared) holds what ``from_items`` had to ignore."""

    name: str
    home: tuple[float, float, float] = DEFAULT_HOME
    settings: NavigatorSettings = PLAN_DEFAULTS
    segments: list[Segment] = field(default_factory=list)
    fence: list[FenceCircle | FencePolygon] = field(default_factory=list)
    rally: list[Point] = field(default_factory=list)
    notes: list[str] = field(default_factory=list, compare=False, repr=False)
    #: the items of the .plan / WPL file this mission was read from (None: made here)
    source: ItemSource | None = field(default=None, compare=False, repr=False)
    #: the vehicle's home (lat, lon, alt AMSL) when it differs from ``home`` and the items
    #: keep their absolute positions: the trajectory is planned from it (NED at its home)
    flight_home: tuple[float, float, float] | None = field(default=None, compare=False,
                                                          repr=False)

    def __post_init__(self) -> None:
        self.validate()

    # ------------------------------------------------------------------ validation
    def validate(self) -> None:
        """Check everything (normalising numbers to float in place); raises ValueError."""
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"name: must be a non-empty string (got {self.name!r})")
        self.home = check_home(self.home)
        if not isinstance(self.settings, NavigatorSettings):
            raise ValueError(f"settings: must be a NavigatorSettings (got {self.settings!r})")
        try:
            self.settings = self.settings.checked()
        except ValueError as e:
            raise ValueError(f"settings: {e}") from None
        self.segments = list(self.segments)
        for i, seg in enumerate(self.segments):
            if not isinstance(seg, Segment) or type(seg) not in SEGMENT_TYPES.values():
                raise ValueError(f"segment {i}: not a segment (got {seg!r})")
            try:
                seg.check()
            except ValueError as e:
                raise ValueError(f"segment {i} ({seg.TYPE}): {e}") from None
            if i > 0 and isinstance(self.segments[i - 1], (Land, ReturnToLaunch)):
                raise ValueError(
                    f"segment {i} ({seg.TYPE}): follows segment {i - 1} "
                    f"({self.segments[i - 1].TYPE}), after which the vehicle is on the ground"
                )
        self.resolved_geometry()
        self.fence = plan_fence.checked_fence(self.fence)
        self.rally = plan_fence.checked_rally(self.rally)

    def check(self, bounds: Mapping[str, tuple[float, float]] | None = None) -> None:
        """``validate``, then the settings and every segment's settings in force against
        the navigation params' bounds: ``bounds`` (param name -> (min, max), e.g. the
        connected vehicle's own param metadata) or the table of ``flightplan.nav_params``.
        Raises ValueError naming the settings or the segment and the param."""
        self.validate()
        try:
            self.settings = self.settings.checked(bounds)
        except ValueError as e:
            raise ValueError(f"settings: {e}") from None
        for i, seg in enumerate(self.segments):
            try:
                self.effective(i).checked(bounds)
            except ValueError as e:
                raise ValueError(f"segment {i} ({seg.TYPE}): {e}") from None

    def resolved_geometry(self) -> list[Geo]:
        """The resolved geometry of each segment (``to_items.Geo``, NED m at home)."""
        res = Resolver(self.home, self.settings.takeoff_alt_m,
                       self.segments[0] if self.segments else None)
        out = []
        for i, seg in enumerate(self.segments):
            try:
                out.append(res.step(seg))
            except ValueError as e:
                raise ValueError(f"segment {i} ({seg.TYPE}): {e}") from None
        return out

    def effective(self, i: int) -> NavigatorSettings:
        """Settings in force on segment ``i``: the mission's with the segment's overrides."""
        return self.settings._replace(**self.segments[i].overrides())

    def geometry(self) -> list[dict[str, Any]]:
        """Resolved geometry per segment (NED m): start, end and, for arcs / circles, centre,
        entry (circle entry point) and target (geocentric nose target)."""
        return [
            {k: (None if v is None else np.asarray(v).copy())
             for k, v in (("start", g.start), ("end", g.end), ("centre", g.centre),
                          ("entry", g.entry), ("target", g.target))}
            for g in self.resolved_geometry()
        ]

    # ------------------------------------------------------------------ items
    def point_position(self, p: Point) -> tuple[float, float, float]:
        """lat, lon (deg) and alt (m above home) of a point given from home (fence, rally)."""
        return point_position(self.home, p)

    def fence_items(self) -> list[MissionItem]:
        """The geofence as MAVLink fence items (mission_type FENCE, ``flightplan.fence``)."""
        return plan_fence.fence_items(self.home, self.fence)

    def rally_items(self) -> list[MissionItem]:
        """Rally points as MAVLink RALLY_POINT items (frame GLOBAL_RELATIVE_ALT)."""
        return plan_fence.rally_items(self.home, self.rally)

    fence_from_items = staticmethod(plan_fence.fence_from_items)
    rally_from_items = staticmethod(plan_fence.rally_from_items)

    def to_items(self) -> list[MissionItem]:
        """The mission as MAVLink mission items (seq from 0): positions in frame
        GLOBAL_RELATIVE_ALT (3, alt m above home), DO items in frame MISSION (2); NaN yaw
        (param4) = keep the yaw.

        Takeoff -> NAV_TAKEOFF; Line -> NAV_WAYPOINT (param3 = corner radius when a line
        follows); Arc -> NAV_ARC_WAYPOINT (param1 = dir * angle deg, position = exit);
        Circle -> NAV_LOITER_TURNS (param1 turns, param3 = dir * radius); GeocentricCircle
        -> DO_SET_ROI_LOCATION (centre at ground level, or the target) + NAV_LOITER_TURNS +
        DO_SET_ROI_NONE; Loiter -> NAV_LOITER_TIME (param3 0: hold at the point); Land ->
        NAV_LAND; ReturnToLaunch -> NAV_RETURN_TO_LAUNCH.  Speed / climb / sink overrides:
        DO_CHANGE_SPEED (param1 1 / 2 / 3, param2 m/s) before the segment whenever the value
        in force changes, and back to the mission's value after the last segment that
        overrides it (consecutive segments with the same override share one item).
        ``Items`` segments give their items as they are.

        A mission read from a .plan / WPL file and not edited since gives the file's items,
        item for item (``source``)."""
        built = build_items(self)[0]
        src = self.source
        if src is not None and items_same(built, src.model_items):
            return [copy_item(it, k) for k, it in enumerate(src.items)]
        return built

    @property
    def edited(self) -> bool:
        """True if the mission came from a .plan / WPL file and its segments no longer give
        that file's items (False for missions made here)."""
        src = self.source
        return src is not None and not items_same(build_items(self)[0], src.model_items)

    def model_items(self) -> list[MissionItem]:
        """The items of the segment model (``to_items`` without the file's own items)."""
        return build_items(self)[0]

    def normalisation(self) -> list[str]:
        """What writing this file-read mission through the segment model (TOML) changes in
        its items, one line per change (empty if nothing, or if not read from a file)."""
        if self.source is None:
            return []
        return diff_items(self.source.items, build_items(self)[0])

    def moved_to(self, home: Sequence[float]) -> Mission:
        """A copy placed at ``home`` (lat, lon, alt m AMSL): every point keeps its offset (m)
        from home (a plan defined in metres from its home), absolute points become offsets
        from home; altitudes stay metres above home.  The file's items (``source``) are not
        carried over."""
        h = (float(home[0]), float(home[1]), float(home[2]))
        old = Resolver(self.home, self.settings.takeoff_alt_m, None)

        def conv(p: Point | None) -> Point | None:
            if p is None:
                return None
            if isinstance(p, GeoPoint):
                ned = old.ned(p, "p")
                return Offset(round(float(ned[0]), 6), round(float(ned[1]), 6), p.alt_m,
                              "home")
            return p

        segs = []
        for seg in self.segments:
            kw = {f.name: getattr(seg, f.name) for f in fields(seg)}
            for k in POINT_FIELDS:
                if k in kw:
                    kw[k] = conv(kw[k])
            segs.append(type(seg)(**kw))
        fence: list[FenceCircle | FencePolygon] = []
        for f in self.fence:
            if isinstance(f, FenceCircle):
                fence.append(FenceCircle(conv(f.centre), f.radius_m, f.inclusion))
            else:
                fence.append(FencePolygon([conv(v) for v in f.vertices], f.inclusion))
        return Mission(self.name, h, self.settings, segs, fence, [conv(p) for p in self.rally])

    def dropped_for_items(self) -> list[str]:
        """Human-readable list of what ``to_items`` cannot express (per-segment ramp /
        t_alter, unused corner radii)."""
        return build_items(self)[2]

    def segment_of_item(self) -> dict[int, int]:
        """Mission item seq (of ``to_items``) -> model segment index (DO items belong to
        their segment)."""
        built, owner, _ = build_items(self)
        src = self.source
        if src is not None and items_same(built, src.model_items):
            return dict(enumerate(src.owner))
        return dict(enumerate(owner))

    def vehicle_params(self) -> dict[str, int | float]:
        """The mission-wide settings as vehicle params (``gcs.plan.settings.vehicle_params``:
        TRJ_RAMP, TRJ_T_ALTER, MPC_XY_CRUISE, MPC_Z_V_AUTO_UP, MPC_Z_V_AUTO_DN,
        MPC_LAND_SPEED, MIS_TAKEOFF_ALT)."""
        return vehicle_params(self.settings)

    def navigator_settings(self) -> NavigatorSettings:
        """The vehicle navigator's settings this mission assumes: its ``settings`` (whose
        RTL altitude, acceptance radius and lateral acceleration limit are the vehicle's
        defaults unless set)."""
        return self.settings

    # ------------------------------------------------------------------ trajectory
    def trajectory(self, start_pos_ned: Sequence[float] = (0.0, 0.0, 0.0),
                   on_ground: bool = True) -> trajectory.Trajectory:
        """The trajectory the vehicle flies (``legs_preview`` of ``to_items`` with
        ``navigator_settings``) from ``start_pos_ned`` (NED m); time 0 = mission start.
        Carries ``segment_item_seq`` (item seq of each trajectory segment, -1 for the
        inserted automatic takeoff)."""
        if not self.segments:
            raise ValueError("segments: the mission has no segments")
        items, _ = previewable_items(self.to_items())
        return legs_preview(items, self.flight_home or self.home, self.navigator_settings(),
                            start_pos_ned, on_ground=on_ground)

    def planned_path(self, rate_hz: float = 10.0,
                     start_pos_ned: Sequence[float] = (0.0, 0.0, 0.0),
                     on_ground: bool = True) -> PlannedPath:
        """``trajectory`` sampled at ``rate_hz`` (Hz; more coarsely past
        ``path.MAX_SAMPLES`` samples) with the model segment index and, on
        geocentric segments, the nose target (north, east m) per sample."""
        traj = self.trajectory(start_pos_ned, on_ground)
        st = traj.sample_at_rate(sample_rate_hz(traj.duration_s, rate_hz))
        seqs = np.asarray(traj.segment_item_seq, dtype=int)[st.segment]
        model = self.model_index_of_segments(traj, on_ground)[st.segment]
        target = np.full((len(st), 2), np.nan)
        geo = self.resolved_geometry()
        for i, g in enumerate(geo):
            if g.target is not None:
                target[model == i] = g.target[:2]
        return PlannedPath(st.t_s, st.pos_ned, model, [seg.TYPE for seg in self.segments],
                           target, self.segment_of_item(), vel_ned=st.vel_ned,
                           acc_ned=st.acc_ned, yaw_rad=st.yaw_rad,
                           yaw_rate_radps=st.yaw_rate_radps, item_seq=seqs)

    def trajectory_segments_by_model(
        self, traj: trajectory.Trajectory | None = None, on_ground: bool = True
    ) -> dict[int, list[trajectory.Segment]]:
        """Trajectory segments grouped by model segment index (-1: automatic takeoff);
        ``traj`` defaults to ``trajectory()`` (``on_ground`` must match how it was made)."""
        traj = self.trajectory() if traj is None else traj
        idx = self.model_index_of_segments(traj, on_ground)
        out: dict[int, list[trajectory.Segment]] = {}
        for seg, i in zip(traj.segments, idx, strict=True):
            out.setdefault(int(i), []).append(seg)
        return out

    def model_index_of_segments(self, traj: trajectory.Trajectory, on_ground: bool = True
                                ) -> np.ndarray:
        """Model segment index of each of ``traj``'s segments (-1: the automatic takeoff the
        vehicle inserts when starting on the ground without a ``Takeoff`` first; its
        trajectory segment carries the start item's seq in ``segment_item_seq``, so it is
        recognised here as the first trajectory segment)."""
        seg_of = self.segment_of_item()
        idx = np.array([seg_of.get(int(q), -1) for q in traj.segment_item_seq], dtype=int)
        if on_ground and self.segments and not starts_on_takeoff(self.segments[0]):
            idx[0] = -1
        return idx

    def segment_table(self) -> list[dict[str, Any]]:
        """One row per segment for ``gcs plan`` (``gcs.plan.table.segment_table``)."""
        return segment_table(self)

    # ------------------------------------------------------------------ import
    from_items = classmethod(mission_from_items)
