"""The report's plots (matplotlib, Agg, no pyplot state), NED metres from home shown as east /
north / altitude, time axes in vehicle-clock seconds since the first arming:

* ``top_view.png``: plan and flown track seen from above (east right, north up) with heading
  ticks, geocentric targets, start and end;
* ``view_3d.png``: the same in 3D (east, north, altitude above home);
* ``altitude.png``: altitude above home over time, desired (S_d) against flown;
* ``tracking_error.png``: flown minus desired position per axis (N, E, D) over time;
* ``speed.png``: flown speed against desired speed (3D, m/s);
* ``attitude.png``: theta_d and phi_d (ATTITUDE_TARGET) against actual theta and phi (ATTITUDE).

A missing stream leaves its panel with a "no data" note instead of failing.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from .flightlog import FlightLog  # noqa: E402
from .metrics import Evaluation, PlannedPath  # noqa: E402
from .series import step_at  # noqa: E402

__all__ = ["REPORT_PNGS", "write_plots", "time_reference"]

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


def time_reference(log: FlightLog) -> float:
    """The plots' t = 0: the first arming (vehicle clock, s), else the log's first sample."""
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


#: Margins of every figure (inches): room for the tick labels and axis label on the left and
#: below, and for a two-line title above. Fixed margins instead of a layout engine: the
#: constrained layout draws each figure twice and made a report 2.5 times slower.
MARGIN_LEFT_IN, MARGIN_RIGHT_IN, MARGIN_BOTTOM_IN, MARGIN_TOP_IN = 0.85, 0.25, 0.6, 0.75
PANEL_GAP = 0.12                  # between stacked panels (fraction of a panel's height)


def _figure(width_in: float, height_in: float, *, tight_box: bool = False) -> Figure:
    """A figure of ``width_in`` x ``height_in`` inches with the report's fixed margins
    (``tight_box``: the smaller margins of a 3D axes, which draws its own labels inside)."""
    fig = Figure(figsize=(width_in, height_in))
    if tight_box:
        fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=1 - 0.65 / height_in)
    else:
        fig.subplots_adjust(left=MARGIN_LEFT_IN / width_in, right=1 - MARGIN_RIGHT_IN / width_in,
                            bottom=MARGIN_BOTTOM_IN / height_in, top=1 - MARGIN_TOP_IN / height_in,
                            hspace=PANEL_GAP)
    return fig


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
    fig = _figure(8, 7.5)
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
        ax.plot(_masked(p[:, 1], armed), _masked(p[:, 0], armed), color=C_FLOWN, lw=1.3,
                label=_flown_label(ev))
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
    fig = _figure(8, 7, tight_box=True)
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


def _flown_label(ev: Evaluation) -> str:
    return "flown (ground truth)" if ev.truth == "ground_truth" else "flown (estimate)"


def _plot_desired_vs_flown(log: FlightLog, ev: Evaluation, plan: PlannedPath | None,
                           path: Path, t_ref: float, desired: np.ndarray, desired_label: str,
                           flown: np.ndarray, flown_lw: float, ylabel: str, title: str,
                           no_data: str, estimate: np.ndarray | None = None) -> Path:
    """One panel over time: ``desired`` (on ``log.sd_t_s``) dashed against ``flown`` (on
    ``ev.t_s``), and ``estimate`` (on ``log.est_t_s``) if given with ground truth."""
    fig = _figure(10, 4.8)
    ax = fig.add_subplot()
    any_data = False
    if log.sd_t_s.size:
        ax.plot(log.sd_t_s - t_ref, desired, color=C_SD, ls="--", lw=1.3, label=desired_label)
        any_data = True
    if ev.t_s.size:
        ax.plot(ev.t_s - t_ref, flown, color=C_FLOWN, lw=flown_lw, label=_flown_label(ev))
        any_data = True
        if estimate is not None and ev.truth == "ground_truth" and log.est_t_s.size:
            ax.plot(log.est_t_s - t_ref, estimate, color=C_EST, lw=0.9, alpha=0.8,
                    label="estimate")
    if any_data:
        ax.legend(loc="best", fontsize=8)
        _segment_marks(ax, ev, t_ref, plan)
    else:
        _no_data(ax, no_data)
    ax.set_xlabel("time since arming (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    return _save(fig, path)


def _plot_altitude(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                   title: str, t_ref: float) -> Path:
    return _plot_desired_vs_flown(
        log, ev, plan, path, t_ref, -log.sd_pos_ned[:, 2], "desired $S_d$",
        -ev.true_pos_ned[:, 2], 1.2, "altitude above home (m)",
        f"Altitude: desired vs flown\n{title}", "no altitude stream",
        estimate=-log.est_pos_ned[:, 2])


def _plot_tracking(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                   title: str, t_ref: float) -> Path:
    fig = _figure(10, 7.5)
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
            _no_data(ax, f"needs position and {log.stream_names['sd']}")
        ax.set_ylabel(f"{name} error (m)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time since arming (s)")
    src = "ground truth" if ev.truth == "ground_truth" else "estimate"
    axes[0].set_title(f"Tracking error per axis ({src} - $S_d$, NED, armed and airborne)"
                      f"\n{title}")
    return _save(fig, path)


def _plot_speed(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                title: str, t_ref: float) -> Path:
    return _plot_desired_vs_flown(
        log, ev, plan, path, t_ref, np.linalg.norm(log.sd_vel_ned, axis=1), "desired $|v_d|$",
        np.linalg.norm(ev.true_vel_ned, axis=1), 1.1, "speed (m/s, 3D)",
        f"Speed: desired vs flown\n{title}", "no velocity stream")


def _plot_attitude(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, path: Path,
                   title: str, t_ref: float) -> Path:
    fig = _figure(10, 6.5)
    axes = fig.subplots(2, 1, sharex=True)
    att, target = log.stream_names["att"], log.stream_names["att_target"]
    for ax, i, sym, name in ((axes[0], 1, "theta", "pitch"), (axes[1], 0, "phi", "roll")):
        any_data = False
        if log.att_target_t_s.size:
            ax.plot(log.att_target_t_s - t_ref, np.degrees(log.att_target_euler[:, i]),
                    color=C_SD, ls="--", lw=1.2, label=f"desired $\\{sym}_d$ ({target})")
            any_data = True
        if log.att_t_s.size:
            ax.plot(log.att_t_s - t_ref, np.degrees(log.euler[:, i]), color=C_FLOWN, lw=1.0,
                    label=f"actual $\\{sym}$ ({att})")
            any_data = True
        if any_data:
            ax.legend(loc="best", fontsize=8, framealpha=0.85)
            _segment_marks(ax, ev, t_ref, plan)
        if not log.att_target_t_s.size:
            ax.text(0.01, 0.04, f"no {target} in the log", transform=ax.transAxes,
                    color="0.4", fontsize=9,
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})
        if not any_data:
            _no_data(ax, f"no {att} / {target}")
        ax.set_ylabel(f"{name} $\\{sym}$ (deg)")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time since arming (s)")
    axes[0].set_title(f"Attitude: controller's $\\theta_d$, $\\phi_d$ vs actual\n{title}")
    return _save(fig, path)


def write_plots(log: FlightLog, ev: Evaluation, plan: PlannedPath | None, out: Path,
                title: str) -> list[Path]:
    """Write ``REPORT_PNGS`` into ``out`` and return their paths."""
    t_ref = time_reference(log)
    return [
        _plot_top_view(log, ev, plan, out / "top_view.png", title),
        _plot_3d(log, ev, plan, out / "view_3d.png", title),
        _plot_altitude(log, ev, plan, out / "altitude.png", title, t_ref),
        _plot_tracking(log, ev, plan, out / "tracking_error.png", title, t_ref),
        _plot_speed(log, ev, plan, out / "speed.png", title, t_ref),
        _plot_attitude(log, ev, plan, out / "attitude.png", title, t_ref),
    ]
