"""The plan as a table for people: one row per segment as the vehicle flies it (``gcs plan``),
with remarks on corners, slowed turns, landings and raw items.  Positions NED m at home.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from flightplan import trajectory
from flightplan.checks import fmt_number as fmt
from flightplan.settings import NavigatorSettings

from .items import cmd_name
from .segments import Arc, Circle, GeocentricCircle, Items, Land, Line, ReturnToLaunch, Segment

if TYPE_CHECKING:
    from .mission import Mission

__all__ = ["segment_notes", "segment_table"]


def segment_table(m: Mission) -> list[dict[str, Any]]:
    """One row per segment for ``gcs plan`` (plus index -1 for an automatic takeoff):
    index, type, start_ned / end_ned (NED m, as flown), length_m (path length), duration_s,
    v_cr_mps, ramp, t_alter_s, climb_rate_mps, sink_rate_mps, notes (remarks joined by
    "; ", empty if none); no rows for a mission without segments."""
    if not m.segments:
        return []
    traj = m.trajectory()
    groups = m.trajectory_segments_by_model(traj)
    rows = []
    dropped = m.dropped_for_items()
    for i in sorted(groups):
        segs = groups[i]
        notes: list[str] = []
        if i < 0:
            typ = "takeoff (automatic)"
            eff = m.settings
            notes.append(f"inserted by the vehicle: climb to {fmt(eff.takeoff_alt_m)} m")
        else:
            seg = m.segments[i]
            typ = seg.TYPE
            eff = m.effective(i)
            notes += [d.split(": ", 1)[1] for d in dropped
                      if d.startswith(f"segment {i} (")]
            notes += segment_notes(seg, segs, eff)
        rows.append({
            "index": i,
            "type": typ,
            "start_ned": tuple(float(x) for x in segs[0].start_position_ned),
            "end_ned": tuple(float(x) for x in segs[-1].end_position_ned),
            "length_m": float(sum(getattr(s, "length_m", 0.0) for s in segs)),
            "duration_s": float(sum(s.duration_s for s in segs)),
            "v_cr_mps": eff.v_cr_mps,
            "ramp": eff.ramp,
            "t_alter_s": eff.t_alter_s,
            "climb_rate_mps": eff.climb_rate_mps,
            "sink_rate_mps": eff.sink_rate_mps,
            "notes": "; ".join(notes),
        })
    return rows



def segment_notes(seg: Segment, segs: list[trajectory.Segment],
                  eff: NavigatorSettings) -> list[str]:
    """Human-readable remarks on how the vehicle flies model segment ``seg`` (its
    trajectory segments ``segs``, the settings ``eff`` in force on it)."""
    notes: list[str] = []
    for ts in segs:
        if isinstance(ts, trajectory.Arc) and (isinstance(seg, Line) or ts.profile.v_start_mps > 0):
            v = ts.profile.v_peak_mps * ts.horizontal_fraction
            notes.append(f"fly-through corner r={ts.radius_m:.1f} m at {v:.1f} m/s")
    if isinstance(seg, (Circle, GeocentricCircle, Arc)):
        arcs = [ts for ts in segs if isinstance(ts, trajectory.Arc)]
        lines = [ts for ts in segs if isinstance(ts, trajectory.Line) and ts.length_m > 1e-6]
        if lines:
            notes.append(f"line of {lines[0].length_m:.1f} m to the circle first")
        for a in arcs:
            v = a.profile.v_peak_mps * a.horizontal_fraction
            if v < eff.v_cr_mps - 1e-6:
                notes.append(f"flown at {v:.2f} m/s, not {fmt(eff.v_cr_mps)} m/s "
                             f"(r={a.radius_m:.1f} m, vehicle lateral limit "
                             f"{eff.corner_lat_acc_mps2:g} m/s^2)")
    if isinstance(seg, GeocentricCircle):
        notes.append("nose on the centre" if seg.target is None else "nose on the target")
    if isinstance(seg, (Land, ReturnToLaunch)):
        notes.append(f"descent at {fmt(eff.land_speed_mps)} m/s to touchdown")
    if isinstance(seg, Items):
        names = [cmd_name(it.command) for it in seg.items]
        notes.append(f"raw items {seg.items[0].seq}-{seg.items[-1].seq}: " + ", ".join(names))
    return notes

