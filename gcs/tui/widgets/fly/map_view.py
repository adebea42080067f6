"""The top-down map (east right, north up, metres from home) drawn with textual-plotext:
planned path (blue), flown track (green), the vehicle (@) with its heading, S_d now (x), the
geocentric target (+), home (H), fence (red) and rally points (R), the other vehicles (o).
``+``/``-`` zoom, arrows pan, ``0`` fits."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from textual_plotext import PlotextPlot

from flightplan.geodesy import geodetic_to_ned
from gcs.plan import FenceCircle, Mission


@dataclass
class MapLayers:
    """What the map shows; every point (north, east) m from home."""

    planned: list[tuple[float, float]] = field(default_factory=list)
    track: list[tuple[float, float]] = field(default_factory=list)
    vehicle: tuple[float, float] | None = None
    heading_deg: float = math.nan
    target: tuple[float, float] | None = None
    sd: tuple[float, float] | None = None
    fence: list[list[tuple[float, float]]] = field(default_factory=list)
    rally: list[tuple[float, float]] = field(default_factory=list)
    others: list[tuple[float, float]] = field(default_factory=list)
    selected_segment: list[tuple[float, float]] = field(default_factory=list)


def _ne(m: Mission, p) -> tuple[float, float]:
    lat, lon, _ = m.point_position(p)
    n, e, _ = geodetic_to_ned(lat, lon, 0.0, m.home[0], m.home[1], 0.0)
    return float(n), float(e)


def plan_layers(m: Mission | None, layers: MapLayers, max_points: int = 300,
                segment: int | None = None) -> MapLayers:
    """Add the mission's planned path (its S_d), targets, fence and rally to ``layers``."""
    if m is None or not m.segments:
        return layers
    try:
        path = m.planned_path(rate_hz=5.0)
    except ValueError:
        return layers
    pos = path.pos_ned[::max(1, len(path.pos_ned) // max_points)]
    layers.planned = [(float(a), float(b)) for a, b in pos[:, :2]]
    if segment is not None:
        sel = path.pos_ned[path.segment == segment]
        sel = sel[::max(1, len(sel) // max_points)]
        layers.selected_segment = [(float(a), float(b)) for a, b in sel[:, :2]]
    tg = path.target_ne[np.all(np.isfinite(path.target_ne), axis=1)]
    if len(tg):
        layers.target = (float(tg[0][0]), float(tg[0][1]))
    for f in m.fence:
        if isinstance(f, FenceCircle):
            cn, ce = _ne(m, f.centre)
            a = np.linspace(0.0, 2 * math.pi, 73)
            layers.fence.append(list(zip((cn + f.radius_m * np.cos(a)).tolist(),
                                         (ce + f.radius_m * np.sin(a)).tolist(), strict=True)))
        else:
            pts = [_ne(m, v) for v in f.vertices]
            layers.fence.append(pts + pts[:1])
    layers.rally = [_ne(m, p) for p in m.rally]
    return layers


class MapView(PlotextPlot):
    """The map. ``view``: centre (north, east) and half-width (m); None fits the content."""

    ZOOM = 1.5

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.centre: tuple[float, float] | None = None
        self.half_m: float | None = None
        self.map_layers = MapLayers()

    # ------------------------------------------------------------------ view
    def _fit(self) -> tuple[tuple[float, float], float]:
        pts = self.map_layers.planned + self.map_layers.track + [
            p for p in (self.map_layers.vehicle, self.map_layers.target) if p] + [(0.0, 0.0)]
        for f in self.map_layers.fence:
            pts += f
        ns = [p[0] for p in pts]
        es = [p[1] for p in pts]
        c = ((max(ns) + min(ns)) / 2, (max(es) + min(es)) / 2)
        half = max(max(ns) - min(ns), max(es) - min(es)) / 2 * 1.15
        return c, max(half, 10.0)

    def view(self) -> tuple[tuple[float, float], float]:
        c, half = self._fit()
        return (self.centre or c), (self.half_m or half)

    def zoom(self, factor: float) -> None:
        c, half = self.view()
        self.centre, self.half_m = c, max(1.0, half / factor)
        self.redraw()

    def pan(self, dn: float, de: float) -> None:
        c, half = self.view()
        self.centre, self.half_m = (c[0] + dn * half * 0.25, c[1] + de * half * 0.25), half
        self.redraw()

    def fit(self) -> None:
        self.centre = self.half_m = None
        self.redraw()

    # ------------------------------------------------------------------ drawing
    def show(self, layers: MapLayers) -> None:
        self.map_layers = layers
        self.redraw()

    def redraw(self) -> None:
        plt = self.plt
        plt.clear_data()
        lay = self.map_layers
        (cn, ce), half = self.view()
        # a terminal cell is about twice as tall as wide: keep metres square
        w, h = max(self.size.width, 10), max(self.size.height, 5)
        half_e = half * max(1.0, (w / 2.0) / h)
        half_n = half * max(1.0, h / (w / 2.0))
        plt.xlim(ce - half_e, ce + half_e)
        plt.ylim(cn - half_n, cn + half_n)
        plt.xticks([])
        plt.yticks([])
        plt.title(f"map  {2 * half_e:.0f} m wide")
        for f in lay.fence:
            plt.plot([p[1] for p in f], [p[0] for p in f], color="red", marker="braille")
        if lay.planned:
            plt.plot([p[1] for p in lay.planned], [p[0] for p in lay.planned],
                     color="blue", marker="braille")
        if lay.selected_segment:
            plt.plot([p[1] for p in lay.selected_segment], [p[0] for p in lay.selected_segment],
                     color="yellow", marker="braille")
        if lay.track:
            plt.plot([p[1] for p in lay.track], [p[0] for p in lay.track], color="green",
                     marker="braille")
        plt.scatter([0.0], [0.0], color="white", marker="H")
        if lay.rally:
            plt.scatter([p[1] for p in lay.rally], [p[0] for p in lay.rally], color="cyan",
                        marker="R")
        if lay.sd:
            plt.scatter([lay.sd[1]], [lay.sd[0]], color="blue", marker="x")
        if lay.target:
            plt.scatter([lay.target[1]], [lay.target[0]], color="magenta", marker="+")
        if lay.others:
            plt.scatter([p[1] for p in lay.others], [p[0] for p in lay.others], color="orange",
                        marker="o")
        if lay.vehicle:
            vn, ve = lay.vehicle
            if math.isfinite(lay.heading_deg):
                r = half * 0.12
                hd = math.radians(lay.heading_deg)
                plt.plot([ve, ve + r * math.sin(hd)], [vn, vn + r * math.cos(hd)],
                         color="yellow", marker="braille")
            plt.scatter([ve], [vn], color="yellow", marker="@")
        self.refresh()

    def on_resize(self) -> None:
        self.redraw()
