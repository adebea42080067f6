"""Feasibility check of a mission against the vehicle's physical limits.

``check(mission, limits) -> Report`` examines the trajectory the vehicle will fly
(``Mission.trajectory``, i.e. ``legs_preview`` of the mission items), segment by segment:

* tilt needed for a horizontal acceleration a is atan(a / g) (hover thrust tilted so its
  horizontal part gives a):

  - turns (circles, arcs, fly-through corners): a = v^2 / r with v the horizontal speed
    actually flown there (the vehicle slows curves to sqrt(2.5 m/s^2 * r), see
    ``flightplan.mission``).  For circles and arcs the speed the plan asks for (the
    segment's v_cr) is checked too: if it needs more than ``alpha_max_deg`` the plan is
    refused ("segment 4 (circle r=3 m at 8 m/s): needs 65.3° tilt, limit 30°"), and if the
    vehicle has to fly slower than asked it is a warning (the timing changes);
  - velocity ramps: peak acceleration delta_v * max r'(s) / t_alter (the ramp time actually
    used; shortened on short paths), its horizontal part; the "jump" ramp is a velocity step
    (infinite acceleration, discontinuous as in the paper): a warning;
  - ramp and turn combined, from the sampled desired acceleration: atan2(|a_h|, g - a_down)
    (20 Hz; a mission longer than 2.8 h is sampled more coarsely, with a warning);

* every item the vehicle would refuse (its mission validation: unsupported frames such as the
  terrain frames, NaN altitudes, ...) is an error naming the item and the MAV_MISSION_RESULT;
* items after a mid-mission NAV_LAND / NAV_RETURN_TO_LAUNCH are a warning (never flown);
* every item with a position must be at or above the ground (home's altitude; the land
  item's altitude is ignored, as the vehicle ignores it): "item 5 (NAV_WAYPOINT): 3.0 m
  below the ground";
* climb and sink rates (m/s, from the sampled desired velocity) against ``climb_max_mps`` /
  ``sink_max_mps``, and the 3D speed against ``v_max_mps``;
* totals: path length (m), duration (s), largest tilt (deg), speed, climb and sink (m/s).

Frames: NED (x north, y east, z down), m, s; angles in degrees in messages and fields.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np

from flightplan import trajectory
from flightplan.mission import (
    MAV_CMD_DO_JUMP,
    MAV_CMD_NAV_LAND,
    MAV_CMD_NAV_RETURN_TO_LAUNCH,
    MAV_CMD_NAV_TAKEOFF,
    MissionResult,
    alt_above_home_m,
    validate_mission,
)
from flightplan.mission.preview import PreviewTooLong
from flightplan.physics import GRAVITY_MPS2

from .items import cmd_name, item_has_position, previewable_items
from .mission import Mission
from .path import sample_rate_hz
from .segments import Arc, Circle, GeocentricCircle, Line

__all__ = ["G_MPS2", "Limits", "Finding", "SegmentCheck", "Report", "check", "ramp_peak_slope"]

G_MPS2 = GRAVITY_MPS2          # the same g the vehicle flies with
_SAMPLE_HZ = 20.0
_MAX_SAMPLES = 200_000         # 2.8 h at 20 Hz; longer missions are sampled more coarsely
_TOL_DEG = 0.05
_TOL_MPS = 1e-6
_GROUND_TOL_M = 0.01


@dataclass(frozen=True)
class Limits:
    """Vehicle limits: ``alpha_max_deg`` largest tilt (deg, as MPC_TILTMAX_AIR),
    ``climb_max_mps`` / ``sink_max_mps`` vertical rates and ``v_max_mps`` speed (m/s)."""

    alpha_max_deg: float = 30.0
    climb_max_mps: float = 5.0
    sink_max_mps: float = 3.0
    v_max_mps: float = 15.0


@dataclass
class Finding:
    """One problem: ``segment`` (model index, -1 the automatic takeoff, None the whole
    mission), ``severity`` "error" / "warning", ``kind`` (tilt, corner, turn, ramp, climb,
    sink, speed, slowdown, preview, ground, sampling; refused: an item the vehicle would
    refuse; unreachable: items after a mid-mission landing), the ``value`` that broke the
    ``limit`` (deg or m/s; NaN where none) and the ``message``."""

    segment: int | None
    severity: str
    kind: str
    value: float
    limit: float
    message: str


@dataclass
class SegmentCheck:
    """Per-segment figures: path length (m), duration (s), largest tilt needed (deg),
    largest speed, climb and sink (m/s)."""

    index: int
    type: str
    length_m: float
    duration_s: float
    max_tilt_deg: float
    max_speed_mps: float
    max_climb_mps: float
    max_sink_mps: float


@dataclass
class Report:
    """Result of ``check``: ``findings``, ``segments`` and ``totals`` (length_m, duration_s,
    max_tilt_deg, max_speed_mps, max_climb_mps, max_sink_mps, segments)."""

    findings: list[Finding] = field(default_factory=list)
    segments: list[SegmentCheck] = field(default_factory=list)
    totals: dict[str, Any] = field(default_factory=dict)

    @property
    def errors(self) -> list[str]:
        """Messages of the errors (the mission must not be flown as planned)."""
        return [f.message for f in self.findings if f.severity == "error"]

    @property
    def warnings(self) -> list[str]:
        """Messages of the warnings."""
        return [f.message for f in self.findings if f.severity == "warning"]

    @property
    def ok(self) -> bool:
        """True when there are no errors."""
        return not self.errors


@cache
def ramp_peak_slope(name: str) -> float:
    """max over s in [0, 1] of r'(s) for a ramp of ``trajectory.RAMP_TYPES`` (inf for the
    jump ramp)."""
    r = trajectory.get_ramp(name)
    if r.is_step:
        return math.inf
    s = np.linspace(0.0, 1.0, 20001)
    return float(np.max(np.abs(r.dr(s))))


def _tilt_deg(a_h: float) -> float:
    return math.degrees(math.atan(a_h / G_MPS2))


def _label(mission: Mission, i: int, speed: float | None = None, radius: float | None = None
           ) -> str:
    if i < 0:
        return "automatic takeoff"
    typ = mission.segments[i].TYPE
    if radius is not None and speed is not None:
        return f"segment {i} ({typ} r={radius:g} m at {speed:g} m/s)"
    return f"segment {i} ({typ})"


def _below_ground(mission: Mission, rep: Report) -> None:
    """Flag every item with a position below the ground (home altitude)."""
    home = mission.flight_home or mission.home
    seg_of = mission.segment_of_item()
    for it in mission.to_items():
        if it.command == MAV_CMD_NAV_LAND or not (
                item_has_position(it) or it.command == MAV_CMD_NAV_TAKEOFF):
            continue
        alt = alt_above_home_m(it, home[2])
        if alt is None or alt >= -_GROUND_TOL_M:
            continue
        rep.findings.append(Finding(
            seg_of.get(it.seq), "error", "ground", alt, 0.0,
            f"item {it.seq} ({cmd_name(it.command)}): {-alt:.1f} m below the ground "
            f"(altitude {alt:.1f} m above home, home at {home[2]:g} m AMSL)"))


def _refused_items(mission: Mission, rep: Report) -> bool:
    """One error per item the vehicle would refuse at upload (its mission validation, on the
    items the preview flies), naming the item, the MAV_MISSION_RESULT and why; True if any."""
    items, _ = previewable_items(mission.to_items())
    issues = validate_mission(items)
    if not issues:
        return False
    seg_of = mission.segment_of_item()
    src = mission.source
    alts = src.altitudes if (src is not None and not mission.edited) else {}
    for i in issues:
        cmd = items[i.seq].command if 0 <= i.seq < len(items) else None
        if src is not None and not mission.edited and 0 <= i.seq < len(src.items):
            cmd = src.items[i.seq].command
        alt = alts.get(i.seq)
        hint = ""
        if alt is not None and alt.above_terrain and \
                i.reason == MissionResult.INVALID_PARAM7:
            hint = (f" ({alt.describe()}: QGroundControl had no terrain data to compute its "
                    "AMSL altitude; open the plan in QGroundControl with terrain data and "
                    "save it again)")
        what = f"item {i.seq} ({cmd_name(cmd)})" if cmd is not None else f"item {i.seq}"
        rep.findings.append(Finding(
            seg_of.get(i.seq), "error", "refused", math.nan, math.nan,
            f"{what}: the vehicle would refuse it: {i.reason.mavlink_name}: {i.message}{hint}"))
    return True


def _after_the_end(mission: Mission, rep: Report) -> None:
    """A warning for items after a mid-mission NAV_LAND / NAV_RETURN_TO_LAUNCH: the vehicle
    lands there (the mission ends on the ground) and never flies them, unless a DO_JUMP
    before leads past it."""
    items = mission.to_items()
    for k, it in enumerate(items):
        if it.command not in (MAV_CMD_NAV_LAND, MAV_CMD_NAV_RETURN_TO_LAUNCH):
            continue
        rest = items[k + 1:]
        jumped = any(j.command == MAV_CMD_DO_JUMP and j.param1 > k for j in items[:k])
        if rest and not jumped:
            names = ", ".join(dict.fromkeys(cmd_name(r.command) for r in rest))
            rep.findings.append(Finding(
                mission.segment_of_item().get(k), "warning", "unreachable", float(len(rest)),
                0.0, f"items {k + 1} to {len(items) - 1} ({names}) follow item {k} "
                f"({cmd_name(it.command)}): the vehicle lands there and never flies them"))
        return


def check(mission: Mission, limits: Limits = Limits()) -> Report:
    """Check ``mission`` against ``limits``; see the module docstring."""
    rep = Report()
    alpha = float(limits.alpha_max_deg)
    try:
        refused = bool(mission.segments) and _refused_items(mission, rep)
        _after_the_end(mission, rep)
    except ValueError:
        refused = False           # the model itself is broken: the preview below says how
    if refused:
        return rep
    try:
        traj = mission.trajectory()
    except PreviewTooLong as e:
        rep.findings.append(Finding(None, "error", "preview", math.nan, math.nan,
                                    f"mission: cannot be checked: {e}"))
        return rep
    except ValueError as e:
        rep.findings.append(Finding(None, "error", "preview", math.nan, math.nan,
                                    f"mission: the vehicle would refuse it: {e}"))
        return rep
    _below_ground(mission, rep)
    groups = mission.trajectory_segments_by_model(traj)
    rate_hz = sample_rate_hz(traj.duration_s, _SAMPLE_HZ, _MAX_SAMPLES)
    if rate_hz < _SAMPLE_HZ:
        rep.findings.append(Finding(
            None, "warning", "sampling", rate_hz, _SAMPLE_HZ,
            f"mission: lasts {traj.duration_s:.3g} s: speeds and tilts sampled at "
            f"{rate_hz:.3g} Hz only (turns and ramps are still checked per segment)"))
    st = traj.sample_at_rate(rate_hz)
    model_idx = mission.model_index_of_segments(traj)[st.segment]
    a_h = np.hypot(st.acc_ned[:, 0], st.acc_ned[:, 1])
    tilt_all = np.degrees(np.arctan2(a_h, G_MPS2 - st.acc_ned[:, 2]))
    speed_all = np.linalg.norm(st.vel_ned, axis=1)

    def add(i: int | None, sev: str, kind: str, value: float, limit: float, msg: str) -> None:
        rep.findings.append(Finding(i, sev, kind, float(value), float(limit), msg))

    for i in sorted(groups):
        segs = groups[i]
        eff = mission.settings if i < 0 else mission.effective(i)
        model_seg = None if i < 0 else mission.segments[i]
        lab = _label(mission, i)
        tilt_flagged = False
        max_tilt = 0.0

        # requested speed on circles and arcs
        arcs = [s for s in segs if isinstance(s, trajectory.Arc)]
        if isinstance(model_seg, (Circle, GeocentricCircle, Arc)) and arcs:
            a = arcs[-1]
            r = a.radius_m
            v_req = eff.v_cr_mps
            need = _tilt_deg(v_req**2 / r)
            v_flown = a.profile.v_peak_mps * a.horizontal_fraction
            lab_r = _label(mission, i, v_req, round(r, 1))
            if need > alpha + _TOL_DEG:
                v_ok = math.sqrt(G_MPS2 * math.tan(math.radians(alpha)) * r)
                add(i, "error", "tilt", need, alpha,
                    f"{lab_r}: needs {need:.1f}° tilt, limit {alpha:g}° (at most "
                    f"{v_ok:.1f} m/s on this radius; the vehicle would slow to "
                    f"{v_flown:.1f} m/s)")
                tilt_flagged = True
            elif v_flown < v_req - 1e-3 and a.duration_s > 0:
                late = a.length_m / v_flown - a.length_m / v_req
                add(i, "warning", "slowdown", v_flown, v_req,
                    f"{lab_r}: the vehicle flies it at {v_flown:.2f} m/s (lateral "
                    f"acceleration limit {eff.corner_lat_acc_mps2:g} m/s²), about {late:.4g} s "
                    "later than planned")

        # turns as flown
        for a in arcs:
            v_h = a.profile.v_peak_mps * a.horizontal_fraction
            need = _tilt_deg(v_h**2 / a.radius_m)
            max_tilt = max(max_tilt, need)
            if need > alpha + _TOL_DEG and not tilt_flagged:
                kind = "corner" if isinstance(model_seg, Line) else "turn"
                add(i, "error", "tilt", need, alpha,
                    f"{lab}: {kind} r={a.radius_m:.1f} m at {v_h:.1f} m/s needs {need:.1f}° "
                    f"tilt, limit {alpha:g}°")
                tilt_flagged = True

        # ramps
        jump_warned = False
        for s in segs:
            prof = getattr(s, "profile", None)
            if prof is None or s.duration_s <= 0.0:
                continue
            h = float(getattr(s, "horizontal_fraction", getattr(s, "_h", 1.0)))
            dv = max(prof.v_peak_mps - prof.v_start_mps, prof.v_peak_mps - prof.v_end_mps)
            if prof.ramp.is_step:
                if dv > _TOL_MPS and not jump_warned:
                    add(i, "warning", "ramp", math.inf, alpha,
                        f"{lab}: ramp 'jump' steps the speed by {dv:.1f} m/s (infinite "
                        "acceleration: the paper's discontinuous ramp)")
                    jump_warned = True
                continue
            slope = ramp_peak_slope(prof.ramp.name)
            acc = 0.0
            if prof.t_up_s > 0:
                acc = max(acc, (prof.v_peak_mps - prof.v_start_mps) * slope / prof.t_up_s)
            if prof.t_down_s > 0:
                acc = max(acc, (prof.v_peak_mps - prof.v_end_mps) * slope / prof.t_down_s)
            need = _tilt_deg(acc * h)
            max_tilt = max(max_tilt, need)
            if need > alpha + _TOL_DEG and not tilt_flagged:
                add(i, "error", "ramp", need, alpha,
                    f"{lab}: ramp {prof.ramp.name!r} peak acceleration {acc * h:.2f} m/s² "
                    f"(Δv {max(prof.v_peak_mps - prof.v_start_mps, 0):.1f} m/s in "
                    f"{max(prof.t_up_s, prof.t_down_s):.2f} s) needs {need:.1f}° tilt, "
                    f"limit {alpha:g}°")
                tilt_flagged = True

        # sampled: combined tilt, speeds
        m = model_idx == i
        if np.any(m):
            comb = float(np.max(tilt_all[m]))
            v_max = float(np.max(speed_all[m]))
            climb = float(max(0.0, np.max(-st.vel_ned[m, 2])))
            sink = float(max(0.0, np.max(st.vel_ned[m, 2])))
        else:
            comb = v_max = climb = sink = 0.0
        max_tilt = max(max_tilt, comb)
        if comb > alpha + _TOL_DEG and not tilt_flagged:
            add(i, "error", "tilt", comb, alpha,
                f"{lab}: ramp and turn together need {comb:.1f}° tilt, limit {alpha:g}°")
        if climb > limits.climb_max_mps + _TOL_MPS:
            add(i, "error", "climb", climb, limits.climb_max_mps,
                f"{lab}: climbs at {climb:.2f} m/s, limit {limits.climb_max_mps:g} m/s")
        if sink > limits.sink_max_mps + _TOL_MPS:
            add(i, "error", "sink", sink, limits.sink_max_mps,
                f"{lab}: sinks at {sink:.2f} m/s, limit {limits.sink_max_mps:g} m/s")
        if v_max > limits.v_max_mps + _TOL_MPS:
            add(i, "error", "speed", v_max, limits.v_max_mps,
                f"{lab}: flies at {v_max:.2f} m/s, limit {limits.v_max_mps:g} m/s")
        rep.segments.append(SegmentCheck(
            i, "takeoff (automatic)" if model_seg is None else model_seg.TYPE,
            float(sum(getattr(s, "length_m", 0.0) for s in segs)),
            float(sum(s.duration_s for s in segs)), max_tilt, v_max, climb, sink))

    rep.totals = {
        "length_m": float(sum(s.length_m for s in rep.segments)),
        "duration_s": float(traj.duration_s),
        "max_tilt_deg": max((s.max_tilt_deg for s in rep.segments), default=0.0),
        "max_speed_mps": max((s.max_speed_mps for s in rep.segments), default=0.0),
        "max_climb_mps": max((s.max_climb_mps for s in rep.segments), default=0.0),
        "max_sink_mps": max((s.max_sink_mps for s in rep.segments), default=0.0),
        "segments": len(mission.segments),
    }
    return rep
