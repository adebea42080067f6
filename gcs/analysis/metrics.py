"""Flight figures from a ``FlightLog``: the ``--summary-json`` object.

Frames and units as in ``gcs.analysis.flightlog``: local NED metres relative to home, vehicle-clock
seconds, compass angles (0 = north, clockwise positive).  The figures:

* ``tracking_error_m``: |p_true - p_d|, true position (ground truth from HIL_STATE_QUATERNION
  if logged, else the estimate LOCAL_POSITION_NED) against the desired state S_d the vehicle
  reported (POSITION_TARGET_LOCAL_NED, interpolated onto the true position's samples);
* ``path_deviation_m``: 3D distance of the true position to the planned geometry (the
  polyline through ``PlannedPath.pos_ned``, which is sampled densely);
* ``heading_error_deg``: |yaw - bearing(vehicle -> target)| over the segments that have a
  target (geocentric circles, nose-on-target lines), samples within 1 m of the target left out;
* ``estimation_error_m``: |p_est - p_true|, only with ground truth.

Every figure is taken over the samples where the vehicle is armed and airborne
(EXTENDED_SYS_STATE IN_AIR / TAKEOFF / LANDING, or more than 0.5 m above home if that stream
is missing), leaving out those where S_d lies below home altitude (the landing descent aims
under the ground, which no vehicle can track).  A figure that cannot be computed (missing
stream, no plan, no samples) is ``None`` (JSON null).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pymavlink.dialects.v20 import common as mavlink

from flightplan.angles import wrap_angle
from flightplan.path_error import distance_to_path
from flightplan.px4 import px4_mode_name

from ..plan.path import PlannedPath
from .flightlog import FlightLog
from .series import interp, interp_angle, step_at

__all__ = [
    "PlannedPath",
    "Evaluation",
    "evaluate",
    "summarize",
    "default_completed",
    "distance_to_path",
    "MODES",
]

MODES = ("mission", "offboard")
AIRBORNE_FALLBACK_HEIGHT_M = 0.5
HEADING_MIN_DISTANCE_M = 1.0
MAX_GAP_S = 1.0
#: EXTENDED_SYS_STATE landed states of a vehicle in the air
AIRBORNE_STATES = (mavlink.MAV_LANDED_STATE_IN_AIR, mavlink.MAV_LANDED_STATE_TAKEOFF,
                   mavlink.MAV_LANDED_STATE_LANDING)


# ----------------------------------------------------------------------------------------
# evaluation on one time base
# ----------------------------------------------------------------------------------------
@dataclass
class Evaluation:
    """Per-sample figures on the true position's time base ``t_s`` (vehicle clock, s).

    ``truth``: "ground_truth", "estimate" or None (no position stream).  ``valid``: armed,
    airborne and S_d trackable.  Vectors are NaN where a stream is missing.  ``segment`` is
    the planned segment of each sample (-1: none).  ``t0_s``: start of the plan's clock in
    vehicle time (mission start / first offboard setpoint) or None.
    """

    t_s: np.ndarray
    truth: str | None
    true_pos_ned: np.ndarray
    true_vel_ned: np.ndarray
    yaw: np.ndarray
    sd_pos_ned: np.ndarray
    sd_vel_ned: np.ndarray
    valid: np.ndarray
    segment: np.ndarray
    tracking_err_ned: np.ndarray
    tracking_err_m: np.ndarray
    path_dev_m: np.ndarray
    heading_err_deg: np.ndarray
    est_err_m: np.ndarray
    t0_s: float | None


def _plan_clock_start(log: FlightLog, mode: str) -> float | None:
    """Vehicle time (s) at which the plan's clock starts (mode = "mission" / "offboard")."""
    if mode == "offboard":
        if log.offboard_setpoints:
            return float(log.offboard_setpoints[0].t_s)
        name = "OFFBOARD"
    else:
        name = "AUTO.MISSION"
    for t, m in zip(log.hb_t_s, log.mode, strict=True):
        if px4_mode_name(int(m)) == name:
            return float(t)
    return None


def evaluate(log: FlightLog, plan: PlannedPath | None = None, mode: str = "mission") -> Evaluation:
    """Compute the per-sample figures (see the module docstring) for ``log`` against its
    reported S_d and, if given, ``plan``.  ``mode`` is "mission" or "offboard" (how samples
    are attributed to plan segments)."""
    if mode not in MODES:
        raise ValueError(f"mode: must be one of {', '.join(MODES)} (got {mode!r})")
    if log.has_ground_truth:
        truth: str | None = "ground_truth"
        t = log.true_t_s
        pos = log.true_pos_ned
        vel = log.true_vel_ned
        yaw = log.true_yaw
    elif log.est_t_s.size:
        truth = "estimate"
        t = log.est_t_s
        pos = log.est_pos_ned
        vel = log.est_vel_ned
        yaw = interp_angle(log.att_t_s, log.euler[:, 2], t, MAX_GAP_S)
    else:
        truth = None
        t = np.zeros(0)
        pos = vel = np.zeros((0, 3))
        yaw = np.zeros(0)
    n = t.size
    sd = interp(log.sd_t_s, log.sd_pos_ned, t, MAX_GAP_S)
    sd_vel = interp(log.sd_t_s, log.sd_vel_ned, t, MAX_GAP_S)
    armed = step_at(log.hb_t_s, log.armed, t, False).astype(bool)
    if log.landed_t_s.size:
        ls = step_at(log.landed_t_s, log.landed_state, t, 0)
        airborne = np.isin(ls, AIRBORNE_STATES)
    else:
        airborne = -pos[:, 2] > AIRBORNE_FALLBACK_HEIGHT_M
    below_ground = np.where(np.isfinite(sd[:, 2]), sd[:, 2] > 0.0, False)
    valid = armed & airborne & ~below_ground

    err_ned = pos - sd
    track = np.linalg.norm(err_ned, axis=1)

    segment = np.full(n, -1, dtype=int)
    t0 = _plan_clock_start(log, mode) if plan is not None else None
    path_dev = np.full(n, np.nan)
    heading = np.full(n, np.nan)
    if plan is not None and n:
        path_dev = distance_to_path(pos, plan.pos_ned)
        if mode == "mission" and log.mission_t_s.size:
            seq = step_at(log.mission_t_s, log.mission_seq, t, -1)
            lut = plan.item_to_segment
            segment = np.array([lut.get(int(s), -1) for s in seq], dtype=int)
        elif t0 is not None and plan.t_s.size:
            tau = t - t0
            i = np.searchsorted(plan.t_s, tau, side="right") - 1
            inside = (tau >= plan.t_s[0]) & (tau <= plan.t_s[-1])
            segment = np.where(inside, plan.segment[np.clip(i, 0, plan.t_s.size - 1)], -1)
        for k in range(plan.n_segments):
            tgt = plan.segment_target(k)
            m = segment == k
            if tgt is None or not m.any():
                continue
            dn = tgt[0] - pos[m, 0]
            de = tgt[1] - pos[m, 1]
            e = np.degrees(np.abs(wrap_angle(yaw[m] - np.arctan2(de, dn))))
            e[np.hypot(dn, de) < HEADING_MIN_DISTANCE_M] = np.nan
            heading[m] = e
    est_err = np.full(n, np.nan)
    if truth == "ground_truth":
        est = interp(log.est_t_s, log.est_pos_ned, t, MAX_GAP_S)
        est_err = np.linalg.norm(est - pos, axis=1)
    return Evaluation(t_s=t, truth=truth, true_pos_ned=pos, true_vel_ned=vel, yaw=yaw,
                      sd_pos_ned=sd, sd_vel_ned=sd_vel, valid=valid, segment=segment,
                      tracking_err_ned=err_ned, tracking_err_m=track, path_dev_m=path_dev,
                      heading_err_deg=heading, est_err_m=est_err, t0_s=t0)


# ----------------------------------------------------------------------------------------
# summary
# ----------------------------------------------------------------------------------------
def _num(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _stats(x: np.ndarray, keys: Sequence[str] = ("mean", "rms", "max")) -> dict | None:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return None
    vals = {"mean": np.mean(x), "rms": np.sqrt(np.mean(x * x)), "max": np.max(x)}
    return {k: _num(vals[k]) for k in keys}


def _figures(ev: Evaluation, m: np.ndarray) -> dict:
    return {
        "tracking_error_m": _stats(ev.tracking_err_m[m]),
        "path_deviation_m": _stats(ev.path_dev_m[m]),
        "heading_error_deg": _stats(ev.heading_err_deg[m], ("mean", "max")),
        "estimation_error_m": _stats(ev.est_err_m[m], ("rms",)),
    }


def _duration(log: FlightLog) -> float | None:
    iv = log.armed_intervals()
    if not iv:
        return None
    start = iv[0][0]
    end = iv[-1][1]
    if end is None:
        rng = log.time_range()
        end = rng[1] if rng is not None else start
    return _num(end - start)


def _last_seq(log: FlightLog, plan: PlannedPath | None) -> int | None:
    totals = log.mission_total[log.mission_total > 0]
    if totals.size:
        return int(totals[-1]) - 1
    if log.uploaded_items:
        return len(log.uploaded_items) - 1
    if plan is not None and plan.item_to_segment:
        return max(plan.item_to_segment)
    return None


def default_completed(
    log: FlightLog, mode: str = "mission", plan: PlannedPath | None = None
) -> bool:
    """Did the flight finish?  Armed at some point, disarmed and (if EXTENDED_SYS_STATE was
    sent) on the ground at the end, and: the mission complete (MISSION_CURRENT state COMPLETE
    or the last item reached) in mission mode, offboard setpoints sent in offboard mode."""
    if not log.armed.any() or log.armed[-1]:
        return False
    if log.landed_state.size and log.landed_state[-1] != mavlink.MAV_LANDED_STATE_ON_GROUND:
        return False
    if mode == "offboard":
        return bool(log.offboard_setpoints)
    if np.any(log.mission_state == mavlink.MISSION_STATE_COMPLETE):
        return True
    last = _last_seq(log, plan)
    return last is not None and bool(np.any(log.reached_seq == last))


def summarize(
    log: FlightLog,
    plan: PlannedPath | None = None,
    mode: str = "mission",
    completed: bool | None = None,
    evaluation: Evaluation | None = None,
) -> dict:
    """The ``--summary-json`` object of a flight (plain JSON types; null where a figure
    cannot be computed).  ``completed`` overrides the default (``default_completed``).

    Keys: ``completed``, ``mode``, ``duration_s`` (first arming -> last disarm, s),
    ``tracking_error_m`` / ``path_deviation_m`` {mean, rms, max} (m), ``heading_error_deg``
    {mean, max} (deg), ``estimation_error_m`` {rms} (m), ``segments`` (per planned segment:
    ``index``, ``type``, ``samples``, ``duration_s`` and the same figures; null without a
    plan), ``tlog`` (path), ``truth`` ("ground_truth" / "estimate" / null), ``truncated``,
    ``samples`` (samples the figures are taken over), ``ended_armed`` (the log ends before the
    vehicle disarmed; ``duration_s`` then runs to the log's end), ``clock_restarts`` (times
    the autopilot's clock restarted in the log: reboots; the times go on across them)."""
    ev = evaluation if evaluation is not None else evaluate(log, plan, mode)
    if completed is None:
        completed = default_completed(log, mode, plan)
    out: dict = {
        "completed": bool(completed),
        "mode": mode,
        "duration_s": _duration(log),
        **_figures(ev, ev.valid),
        "segments": None,
        "tlog": None if log.path is None else str(Path(log.path)),
        "truth": ev.truth,
        "truncated": bool(log.truncated),
        "samples": int(np.count_nonzero(ev.valid)),
        # added: the log ends with the vehicle still armed (duration_s then runs to the end)
        "ended_armed": log.ended_armed,
        # added: autopilot reboots within the log (its times continue on the receive clock)
        "clock_restarts": len(log.clock_restarts_t_s),
    }
    if plan is not None:
        dt = np.diff(ev.t_s, append=ev.t_s[-1]) if ev.t_s.size else np.zeros(0)
        dt = np.minimum(dt, MAX_GAP_S)  # a gap in the stream is not flight time
        segs = []
        for k, typ in enumerate(plan.segment_types):
            m = ev.valid & (ev.segment == k)
            segs.append({
                "index": k,
                "type": typ,
                "samples": int(np.count_nonzero(m)),
                "duration_s": _num(np.sum(dt[m])) if m.any() else None,
                **_figures(ev, m),
            })
        out["segments"] = segs
    return out
