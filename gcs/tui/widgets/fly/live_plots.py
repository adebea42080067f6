"""Small live plots of the last minute: altitude, speed against desired speed, tracking
error."""

from __future__ import annotations

import math

from textual.containers import Horizontal
from textual_plotext import PlotextPlot

from ...session import History

WINDOW_S = 60.0


def _tick(v: float) -> str:
    return "0" if abs(v) < 5e-3 else f"{v:.2g}"


class LivePlots(Horizontal):
    """Three plots side by side."""

    def compose(self):
        yield PlotextPlot(id="plot-alt")
        yield PlotextPlot(id="plot-speed")
        yield PlotextPlot(id="plot-err")

    def show(self, history: History) -> None:
        smp = list(history.samples)
        t_end = smp[-1].t_s if smp else 0.0
        smp = [s for s in smp if s.t_s >= t_end - WINDOW_S]
        t = [s.t_s - t_end for s in smp]
        self._one("#plot-alt", "alt m", t, [[s.alt_m for s in smp]], ["green"], 2.0)
        self._one("#plot-speed", "speed/desired", t, [[s.speed_mps for s in smp],
                                                      [s.desired_mps for s in smp]],
                  ["green", "blue"], 1.0)
        self._one("#plot-err", "error m", t, [[s.error_m for s in smp]], ["red"], 0.5)

    def _one(self, sel: str, title: str, t: list[float], series: list[list[float]],
             colors: list[str], min_span: float) -> None:
        w = self.query_one(sel, PlotextPlot)
        plt = w.plt
        plt.clear_data()
        plt.title(title)
        plt.xticks([])
        for ys, c in zip(series, colors, strict=True):
            pts = [(a, b) for a, b in zip(t, ys, strict=True) if math.isfinite(b)]
            if pts:
                plt.plot([p[0] for p in pts], [p[1] for p in pts], color=c, marker="braille")
        plt.xlim(-WINDOW_S, 0.0)
        ys = [y for row in series for y in row if math.isfinite(y)]
        lo, hi = (min(ys), max(ys)) if ys else (0.0, min_span)
        if hi - lo < min_span:
            mid = (hi + lo) / 2
            lo, hi = mid - min_span / 2, mid + min_span / 2
        if title != "alt m" and lo < 0.0:          # speeds and distances
            lo, hi = 0.0, hi - lo
        plt.ylim(lo, hi)
        plt.yticks([lo, hi], [_tick(lo), _tick(hi)])
        w.refresh()
