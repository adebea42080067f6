"""Flight report: the plots a user would otherwise make by hand, and ``summary.md``.

``write_report(log, summary, out_dir, plan)`` writes (matplotlib, Agg, no pyplot state):

* ``top_view.png``: plan and flown track seen from above (east right, north up) with heading
  ticks, geocentric targets, start and end;
* ``view_3d.png``: the same in 3D (east, north, altitude above home);
* ``altitude.png``: altitude above home over time, desired (S_d) against flown;
* ``tracking_error.png``: flown minus desired position per axis (N, E, D) over time;
* ``speed.png``: flown speed against desired speed (3D, m/s);
* ``attitude.png``: theta_d and phi_d (ATTITUDE_TARGET) against actual theta and phi (ATTITUDE);
* ``summary.md``: the summary as Markdown tables, overall and per segment.

Time axes are vehicle-clock seconds since the first arming (since the log's first sample if
it never armed).  A missing stream leaves its panel with a "no data" note instead of failing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .flightlog import FlightLog, step_at  # noqa: E402
from .metrics import MODES, Evaluation, PlannedPath, evaluate  # noqa: E402

__all__ = ["REPORT_PNGS", "write_report", "summary_markdown"]

REPORT_PNGS = (
    "top_view.png",
    "view_3d.png",
    "altitude.png",
    "tracking_error.png",
    "speed.png",
    "attitude.png",
)
DPI = 120
C_PLAN, C_SD, C_FLOWN, C_EST = "0.55", "tab:blue", "tab:red", "tab:green"


# ----------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------
def _no_data(ax: Axes, what: str) -> None:
    ax.text(0.5, 0.5, f"no data: {what}", ha="center", va="center", transform=ax.transAxes,
            color="0.4", fontsize=11)


def _masked(x: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Copy of ``x`` with NaN where ``m`` is False (gaps in the plotted line)."""
    y = np.array(x, dtype=float, copy=True)
    y[~m] = np.nan
    return y


def _t_ref(log: FlightLog) -> float:
    iv = log.armed_intervals()
    if iv:
        return iv[0][0]
    rng = log.time_range()
    return rng[0] if rng is not None else 0.0


def _segment_marks(ax: Axes, ev: Evaluation, t_ref: float, plan: PlannedPath | None) -> None:
    """Dotted lines where the attributed plan segment changes, labelled with its index."""
    if plan is None or ev.segment.size == 0:
        return
    seg = np.where(ev.valid, ev.segment, -1)
    change = np.flatnonzero(np.diff(seg) != 0) + 1
    starts = [0, *change.tolist()] if seg[0] >= 0 else change.tolist()
    y_top = ax.get_ylim()[1]
    for i in starts:
        if seg[i] < 0:
            continue
        x = ev.t_s[i] - t_ref
        ax.axvline(x, color="0.7", lw=0.8, ls=":", zorder=0)
        ax.text(x, y_top, f" seg {seg[i]}", va="top", ha="left", fontsize=7, color="0.4")


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=DPI)
    return path


def _equal_limits(ax: Axes, xs: Sequence[np.ndarray], ys: Sequence[np.ndarray]) -> float:
    """Square data limits around everything plotted; returns the span (m)."""
    x = np.concatenate([np.asarray(a, dtype=float).ravel() for a in xs] or [np.zeros(1)])
    y = np.concatenate([np.asarray(a, dtype=float).ravel() for a in ys] or [np.zeros(1)])
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    if x.size == 0 or y.size == 0:
        return 1.0
    cx, cy = 0.5 * (x.min() + x.max()), 0.5 * (y.min() + y.max())
    span = max(x.max() - x.min(), y.max() - y.min(), 2.0) * 1.1
    ax.set_xlim(cx - span / 2, cx + span / 2)
    ax.set_ylim(cy - span / 2, cy + span / 2)
    return span


# ----------------------------------------------------------------------------------------
# the plots
# ----------------------------------------------------------------------------------------
def _plot_top_view(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                   title: str) -> Path:
    fig = Figure(figsize=(8, 7.5), layout="constrained")
    ax = fig.add_subplot()
    xs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    if plan is not None and plan.t_s.size:
        ax.plot(plan.pos_ned[:, 1], plan.pos_ned[:, 0], color="0.2", ls="--", lw=1.1,
                label="plan", zorder=3)
        xs.append(plan.pos_ned[:, 1])
        ys.append(plan.pos_ned[:, 0])
        tg = [plan.segment_target(k) for k in range(plan.n_segments)]
        tg = np.array([t for t in tg if t is not None])
        if tg.size:
            ax.plot(tg[:, 1], tg[:, 0], "kx", ms=9, mew=2, label="heading target")
            xs.append(tg[:, 1])
            ys.append(tg[:, 0])
    elif log.sd_t_s.size:
        ax.plot(log.sd_pos_ned[:, 1], log.sd_pos_ned[:, 0], color=C_SD, ls="--", lw=1.2,
                label="desired $S_d$")
        xs.append(log.sd_pos_ned[:, 1])
        ys.append(log.sd_pos_ned[:, 0])
    if ev.t_s.size:
        armed = ev.valid | _armed(log, ev.t_s)
        p = ev.true_pos_ned
        lbl = "flown (ground truth)" if ev.truth == "ground_truth" else "flown (estimate)"
        ax.plot(_masked(p[:, 1], armed), _masked(p[:, 0], armed), color=C_FLOWN, lw=1.3,
                label=lbl)
        xs.append(p[armed, 1])
        ys.append(p[armed, 0])
    span = _equal_limits(ax, xs, ys)
    if ev.t_s.size and np.any(np.isfinite(ev.yaw)):
        # heading ticks: one per ~2 s of armed flight, length 4 % of the plot
        idx = np.flatnonzero(ev.valid & np.isfinite(ev.yaw))
        if idx.size:
            dt = np.median(np.diff(ev.t_s)) if ev.t_s.size > 1 else 1.0
            idx = idx[:: max(1, int(round(2.0 / max(dt, 1e-3))))]
            p, yaw = ev.true_pos_ned[idx], ev.yaw[idx]
            ln = 0.045 * span
            ax.quiver(p[:, 1], p[:, 0], ln * np.sin(yaw), ln * np.cos(yaw), angles="xy",
                      scale_units="xy", scale=1.0, color="tab:purple", width=0.0035,
                      headwidth=3.5, headlength=4.0, headaxislength=3.5, zorder=4,
                      label="heading (every 2 s)")
        a = np.flatnonzero(_armed(log, ev.t_s))
        if a.size:
            p0, p1 = ev.true_pos_ned[a[0]], ev.true_pos_ned[a[-1]]
            ax.plot(p0[1], p0[0], "o", color="tab:green", ms=7, label="start")
            ax.plot(p1[1], p1[0], "s", color="tab:orange", ms=7, label="end", mfc="none",
                    mew=2)
    if not xs:
        _no_data(ax, "no position stream")
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("east of home (m)")
    ax.set_ylabel("north of home (m)")
    ax.set_title(f"Top view: plan and flown track\n{title}")
    ax.grid(True, alpha=0.3)
    if xs:
        ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def _armed(log: FlightLog, t: np.ndarray) -> np.ndarray:
    """Armed (HEARTBEAT, zero-order held) at vehicle times ``t`` (s)."""
    return step_at(log.hb_t_s, log.armed, t, False).astype(bool)


def _plot_3d(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
             title: str) -> Path:
    fig = Figure(figsize=(8, 7), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    any_data = False
    if plan is not None and plan.t_s.size:
        ax.plot(plan.pos_ned[:, 1], plan.pos_ned[:, 0], -plan.pos_ned[:, 2], color=C_PLAN,
                ls="--", lw=1.5, label="plan")
        any_data = True
    elif log.sd_t_s.size:
        ax.plot(log.sd_pos_ned[:, 1], log.sd_pos_ned[:, 0], -log.sd_pos_ned[:, 2], color=C_SD,
                ls="--", lw=1.2, label="desired $S_d$")
        any_data = True
    if ev.t_s.size:
        m = _armed(log, ev.t_s)
        p = ev.true_pos_ned
        ax.plot(_masked(p[:, 1], m), _masked(p[:, 0], m), _masked(-p[:, 2], m), color=C_FLOWN,
                lw=1.3, label="flown")
        any_data = True
    if not any_data:
        ax.text2D(0.5, 0.5, "no data: no position stream", transform=ax.transAxes,
                  ha="center", color="0.4")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_zlabel("altitude above home (m)")
    ax.set_title(f"3D view\n{title}")
    if any_data:
        ax.legend(loc="upper left", fontsize=8)
    return _save(fig, path)


def _plot_altitude(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                   title: str, t_ref: float) -> Path:
    fig = Figure(figsize=(10, 4.8), layout="constrained")
    ax = fig.add_subplot()
    any_data = False
    if log.sd_t_s.size:
        ax.plot(log.sd_t_s - t_ref, -log.sd_pos_ned[:, 2], color=C_SD, ls="--", lw=1.3,
                label="desired $S_d$")
        any_data = True
    if ev.t_s.size:
        lbl = "flown (ground truth)" if ev.truth == "ground_truth" else "flown (estimate)"
        ax.plot(ev.t_s - t_ref, -ev.true_pos_ned[:, 2], color=C_FLOWN, lw=1.2, label=lbl)
        any_data = True
        if ev.truth == "ground_truth" and log.est_t_s.size:
            ax.plot(log.est_t_s - t_ref, -log.est_pos_ned[:, 2], color=C_EST, lw=0.9,
                    alpha=0.8, label="estimate")
    if not any_data:
        _no_data(ax, "no altitude stream")
    else:
        ax.legend(loc="best", fontsize=8)
    _segment_marks(ax, ev, t_ref, plan)
    ax.set_xlabel("time since arming (s)")
    ax.set_ylabel("altitude above home (m)")
    ax.set_title(f"Altitude: desired vs flown\n{title}")
    ax.grid(True, alpha=0.3)
    return _save(fig, path)


def _plot_tracking(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                   title: str, t_ref: float) -> Path:
    fig = Figure(figsize=(10, 7.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    ok = ev.t_s.size > 0 and np.any(ev.valid & np.isfinite(ev.tracking_err_m))
    for i, (ax, name) in enumerate(zip(axes, ("north", "east", "down"), strict=True)):
        if ok:
            e = _masked(ev.tracking_err_ned[:, i], ev.valid)
            ax.plot(ev.t_s - t_ref, e, color=("tab:blue", "tab:orange", "tab:green")[i],
                    lw=1.0, label=f"$e_{name[0].upper()}$ = flown - desired")
            ax.axhline(0.0, color="0.3", lw=0.6)
            ax.legend(loc="best", fontsize=8, framealpha=0.85)
            _segment_marks(ax, ev, t_ref, plan)
        else:
            _no_data(ax, "needs position and POSITION_TARGET_LOCAL_NED")
        ax.set_ylabel(f"{name} error (m)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time since arming (s)")
    src = "ground truth" if ev.truth == "ground_truth" else "estimate"
    axes[0].set_title(f"Tracking error per axis ({src} - $S_d$, NED, armed and airborne)"
                      f"\n{title}")
    return _save(fig, path)


def _plot_speed(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                title: str, t_ref: float) -> Path:
    fig = Figure(figsize=(10, 4.8), layout="constrained")
    ax = fig.add_subplot()
    any_data = False
    if log.sd_t_s.size:
        ax.plot(log.sd_t_s - t_ref, np.linalg.norm(log.sd_vel_ned, axis=1), color=C_SD,
                ls="--", lw=1.3, label="desired $|v_d|$")
        any_data = True
    if ev.t_s.size:
        lbl = "flown (ground truth)" if ev.truth == "ground_truth" else "flown (estimate)"
        ax.plot(ev.t_s - t_ref, np.linalg.norm(ev.true_vel_ned, axis=1), color=C_FLOWN,
                lw=1.1, label=lbl)
        any_data = True
    if any_data:
        ax.legend(loc="best", fontsize=8)
        _segment_marks(ax, ev, t_ref, plan)
    else:
        _no_data(ax, "no velocity stream")
    ax.set_xlabel("time since arming (s)")
    ax.set_ylabel("speed (m/s, 3D)")
    ax.set_title(f"Speed: desired vs flown\n{title}")
    ax.grid(True, alpha=0.3)
    return _save(fig, path)


def _plot_attitude(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                   title: str, t_ref: float) -> Path:
    fig = Figure(figsize=(10, 6.5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, i, sym, name in ((axes[0], 1, "theta", "pitch"), (axes[1], 0, "phi", "roll")):
        any_data = False
        if log.att_target_t_s.size:
            ax.plot(log.att_target_t_s - t_ref, np.degrees(log.att_target_euler[:, i]),
                    color=C_SD, ls="--", lw=1.2, label=f"desired $\\{sym}_d$ (ATTITUDE_TARGET)")
            any_data = True
        if log.att_t_s.size:
            ax.plot(log.att_t_s - t_ref, np.degrees(log.euler[:, i]), color=C_FLOWN, lw=1.0,
                    label=f"actual $\\{sym}$ (ATTITUDE)")
            any_data = True
        if any_data:
            ax.legend(loc="best", fontsize=8, framealpha=0.85)
            _segment_marks(ax, ev, t_ref, plan)
        if not log.att_target_t_s.size:
            ax.text(0.01, 0.04, "no ATTITUDE_TARGET in the log", transform=ax.transAxes,
                    color="0.4", fontsize=9,
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})
        if not any_data:
            _no_data(ax, "no ATTITUDE / ATTITUDE_TARGET")
        ax.set_ylabel(f"{name} $\\{sym}$ (deg)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time since arming (s)")
    axes[0].set_title(f"Attitude: controller's $\\theta_d$, $\\phi_d$ vs actual\n{title}")
    return _save(fig, path)


# ----------------------------------------------------------------------------------------
# summary.md
# ----------------------------------------------------------------------------------------
def _f(x, digits: int = 3) -> str:
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float) and not math.isfinite(x):
        return "n/a"
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    return str(x)


def _g(d: dict | None, key: str, digits: int = 3) -> str:
    return _f(None if d is None else d.get(key), digits)


def _truncated(s: dict) -> str:
    """"no", or "yes" with how: cut mid-record, and/or ended before the vehicle disarmed."""
    why = [w for w, on in (("cut mid-record", s.get("truncated")),
                           ("ended before the vehicle disarmed", s.get("ended_armed"))) if on]
    return f"yes: {'; '.join(why)}" if why else "no"


def summary_markdown(summary: dict) -> str:
    """The summary (``gcs.analysis.metrics.summarize``) as Markdown: facts, overall figures and one
    row per planned segment.  Missing figures are "n/a"."""
    s = summary
    lines = ["# Flight summary", ""]
    lines += ["| item | value |", "|---|---|"]
    lines += [f"| tlog | `{s.get('tlog')}` |" if s.get("tlog") else "| tlog | n/a |"]
    lines += [
        f"| mode | {_f(s.get('mode'))} |",
        f"| completed | {_f(s.get('completed'))} |",
        (f"| duration (s, first arming to the log's end: it ended before the vehicle "
         f"disarmed) | {_f(s.get('duration_s'), 1)} |" if s.get("ended_armed") else
         f"| duration (s, first arming to disarm) | {_f(s.get('duration_s'), 1)} |"),
        f"| position source | {_f(s.get('truth'))} |",
        f"| samples evaluated (armed, airborne) | {_f(s.get('samples'))} |",
        f"| log truncated | {_truncated(s)} |",
        "",
        "## Overall",
        "",
        "| figure | mean | rms | max |",
        "|---|---:|---:|---:|",
    ]
    te, pd = s.get("tracking_error_m"), s.get("path_deviation_m")
    he, ee = s.get("heading_error_deg"), s.get("estimation_error_m")
    lines += [
        f"| tracking error (m) | {_g(te, 'mean')} | {_g(te, 'rms')} | {_g(te, 'max')} |",
        f"| path deviation (m) | {_g(pd, 'mean')} | {_g(pd, 'rms')} | {_g(pd, 'max')} |",
        f"| heading error (deg) | {_g(he, 'mean', 2)} | n/a | {_g(he, 'max', 2)} |",
        f"| estimation error (m) | n/a | {_g(ee, 'rms')} | n/a |",
        "",
        "## Per segment",
        "",
    ]
    segs = s.get("segments")
    if not segs:
        lines += ["No plan given: no per-segment figures.", ""]
    else:
        lines += [
            "| # | type | samples | duration (s) | tracking mean (m) | tracking rms (m) "
            "| tracking max (m) | path dev. mean (m) | path dev. max (m) "
            "| heading mean (deg) | heading max (deg) | estimation rms (m) |",
            "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for g in segs:
            te, pd = g.get("tracking_error_m"), g.get("path_deviation_m")
            he, ee = g.get("heading_error_deg"), g.get("estimation_error_m")
            lines.append(
                f"| {g.get('index')} | {g.get('type')} | {_f(g.get('samples'))} "
                f"| {_f(g.get('duration_s'), 1)} | {_g(te, 'mean')} | {_g(te, 'rms')} "
                f"| {_g(te, 'max')} | {_g(pd, 'mean')} | {_g(pd, 'max')} "
                f"| {_g(he, 'mean', 2)} | {_g(he, 'max', 2)} | {_g(ee, 'rms')} |")
        lines.append("")
    lines += ["Tracking error: true position against the S_d the vehicle reported "
              "(POSITION_TARGET_LOCAL_NED); path deviation: 3D distance to the planned path; "
              "heading error: yaw against the bearing to the segment's target (geocentric "
              "segments only); estimation error: estimate against ground truth.", ""]
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------
# entry point
# ----------------------------------------------------------------------------------------
def write_report(
    log: FlightLog,
    summary: dict,
    out_dir: str | Path,
    plan: PlannedPath | None = None,
    evaluation: Evaluation | None = None,
) -> list[Path]:
    """Write ``REPORT_PNGS`` and ``summary.md`` into ``out_dir`` (created if needed) and
    return their paths.  ``summary`` is ``gcs.analysis.metrics.summarize``'s dict (its ``mode``
    decides how samples map to ``plan``'s segments); ``evaluation`` may be passed to avoid
    recomputing it."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mode = summary.get("mode", "mission")
    mode = mode if mode in MODES else "mission"
    ev = evaluation if evaluation is not None else evaluate(log, plan, mode)
    t_ref = _t_ref(log)
    name = Path(log.path).name if log.path is not None else "(no log file)"
    title = f"{name}, {mode}"
    paths = [
        _plot_top_view(log, ev, plan, out / "top_view.png", title),
        _plot_3d(log, ev, plan, out / "view_3d.png", title),
        _plot_altitude(log, ev, plan, out / "altitude.png", title, t_ref),
        _plot_tracking(log, ev, plan, out / "tracking_error.png", title, t_ref),
        _plot_speed(log, ev, plan, out / "speed.png", title, t_ref),
        _plot_attitude(log, ev, plan, out / "attitude.png", title, t_ref),
    ]
    md = out / "summary.md"
    md.write_text(summary_markdown(summary), encoding="utf-8")
    paths.append(md)
    return paths

