"""Plots of a sweep: each figure against each varied parameter, as the paper's Figs. 7 and 9
(the error per ramp type, the error against t_alter).

A parameter with few distinct values (a grid, a choice) gets the mean per value with the
spread of its runs (min to max) and the runs as dots; a drawn number gets its runs as dots
and the mean over ten bins.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from vehicle_sim.sweep.spec import SweepSpec

__all__ = ["PLOTTED", "write_sweep_plots"]

PLOTTED = (("tracking_err_mean_m", "mean tracking error (m)"),
           ("path_err_mean_m", "mean path error (m)"))
FEW_VALUES = 12
DPI = 110


def _values(rows: list[dict[str, Any]], key: str) -> list:
    return [r.get(key) for r in rows]


def _levels(xs: list) -> list:
    levels = list(dict.fromkeys(xs))          # in first-seen order (grid order)
    if all(isinstance(v, int | float) for v in levels):
        levels = sorted(levels)
    return levels


def _label(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _panel(ax, xs: list, ys: np.ndarray, key: str, label: str, few: bool,
           series: tuple[str, list] | None = None) -> None:
    """``series``: (name, value per run) of another grid parameter: one line per value."""
    ok = np.isfinite(ys)
    if few:
        levels = _levels(xs)
        pos = {v: i for i, v in enumerate(levels)}
        xi = np.array([pos[v] for v in xs], dtype=float)
        ax.plot(xi[ok], ys[ok], ".", color="0.65", ms=3, zorder=1, label="runs")
        groups = [("", np.ones(len(xs), dtype=bool))]
        if series is not None:
            name, sv = series
            groups = [(f"{name} = {_label(v)}", np.array([s == v for s in sv]))
                      for v in _levels(sv)]
        for text, sel in groups:
            stats = []
            for i in range(len(levels)):
                y = ys[ok & sel & (xi == i)]
                stats.append((np.mean(y), np.min(y), np.max(y)) if y.size else
                             (math.nan, math.nan, math.nan))
            m, lo, hi = (np.array(c) for c in zip(*stats, strict=True))
            err = np.clip([m - lo, hi - m], 0.0, None)
            ax.errorbar(range(len(levels)), m, yerr=err, fmt="o-", capsize=3, zorder=2,
                        ms=4, label=text or "mean (min-max)")
        ax.set_xticks(range(len(levels)), [_label(v) for v in levels])
    else:
        x = np.array(xs, dtype=float)
        ax.plot(x[ok], ys[ok], ".", color="0.55", ms=3, label="runs")
        if np.count_nonzero(ok) >= 10:
            edges = np.linspace(np.min(x[ok]), np.max(x[ok]), 11)
            mid = 0.5 * (edges[1:] + edges[:-1])
            b = np.clip(np.digitize(x[ok], edges) - 1, 0, 9)
            mean = [np.mean(ys[ok][b == k]) if np.any(b == k) else math.nan
                    for k in range(10)]
            ax.plot(mid, mean, "o-", color="tab:blue", label="mean per bin")
    ax.set_xlabel(key)
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7, ncol=2 if series is not None else 1)


def write_sweep_plots(spec: SweepSpec, rows: list[dict[str, Any]], out: Path) -> list[Path]:
    """One PNG per varied parameter in ``out``: every ``PLOTTED`` figure against it."""
    out.mkdir(parents=True, exist_ok=True)
    rows = sorted(rows, key=lambda r: r["run"])
    written = []
    for key in spec.varied:
        xs = _values(rows, key)
        few = key in spec.grid or len(set(xs)) <= FEW_VALUES \
            or not all(isinstance(v, int | float) for v in xs)
        fig = Figure(figsize=(9, 3.2 * len(PLOTTED)))
        fig.subplots_adjust(left=0.1, right=0.97, bottom=0.1, top=0.92, hspace=0.35)
        axes = fig.subplots(len(PLOTTED), 1)
        others = [k for k in spec.grid if k != key]
        series = (others[0], _values(rows, others[0])) if key in spec.grid and others else None
        for ax, (fig_key, label) in zip(np.atleast_1d(axes), PLOTTED, strict=True):
            ys = np.array([float(r.get(fig_key, math.nan)) for r in rows])
            _panel(ax, xs, ys, key, label, few, series)
        fig.suptitle(f"{spec.name}: {len(rows)} runs, figures against {key}")
        path = out / f"{key.replace('.', '_')}.png"
        fig.savefig(path, dpi=DPI)
        written.append(path)
    return written
