"""The fly view: link and vehicle status, flight figures, the map, live plots and the
STATUSTEXT log; the vehicle commands' keys."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen

from ..widgets.fit_footer import FitFooter
from ..widgets.fly.flight_numbers import FlightNumbers
from ..widgets.fly.live_plots import LivePlots
from ..widgets.fly.map_view import MapLayers, MapView, plan_layers
from ..widgets.fly.status_log import StatusLog
from ..widgets.fly.vehicle_status import VehicleStatus
from ..widgets.link_status import LinkStatus

TRACK_POINTS = 1500          # the last 2.5 minutes at 10 Hz ...
TRACK_DRAWN = 300            # ... drawn with at most this many points
PLOTS_EVERY = 2              # the plots on every 2nd other tick (2.5 Hz): never in one tick
                             # with the map, so no tick carries both redraws


class FlyScreen(Screen):
    """QGroundControl's fly view, keyboard first."""

    BINDINGS = [
        Binding("f", "app.fly_plan", "Fly plan"),
        Binding("a", "app.arm", "Arm"),
        Binding("d", "app.disarm", "Disarm"),
        Binding("t", "app.takeoff", "Takeoff"),
        Binding("m", "app.start_mission", "Start mission"),
        Binding("p", "app.pause", "Pause/go"),
        Binding("h", "app.hold", "Hold"),
        Binding("l", "app.land", "Land"),
        Binding("r", "app.rtl", "RTL"),
        Binding("o", "app.offboard", "Offboard"),
        Binding("c", "app.change_mode", "Change mode"),
        Binding("v", "app.next_vehicle", "Next vehicle"),
        Binding("plus,equals_sign", "zoom(1.5)", "Zoom in", key_display="+"),
        Binding("minus", "zoom(0.6667)", "Zoom out", key_display="-"),
        Binding("up", "pan(1, 0)", "Pan N", show=False),
        Binding("down", "pan(-1, 0)", "Pan S", show=False),
        Binding("left", "pan(0, -1)", "Pan W", show=False),
        Binding("right", "pan(0, 1)", "Pan E", show=False),
        Binding("0", "fit", "Fit map", show=False),
        Binding("escape", "app.cancel_transfer", "Cancel transfer", show=False),
    ]

    def compose(self) -> ComposeResult:
        yield LinkStatus(id="link")
        with Horizontal(id="fly-body"):
            with Vertical(id="fly-left"):
                yield VehicleStatus(id="status")
                yield FlightNumbers(id="numbers")
            with Vertical(id="fly-right"):
                yield MapView(id="map")
                yield LivePlots(id="plots")
                yield StatusLog(id="log")
        yield FitFooter()

    _ready = False

    def on_mount(self) -> None:
        self._ready = True
        self._plan_version = None
        self._odd = 0
        self._plotted = None
        self._base = MapLayers()
        self.refresh_view()

    def action_zoom(self, factor: float) -> None:
        self.query_one(MapView).zoom(factor)

    def action_pan(self, dn: float, de: float) -> None:
        self.query_one(MapView).pan(dn, de)

    def action_fit(self) -> None:
        self.query_one(MapView).fit()

    def refresh_view(self, slow: bool = True) -> None:
        """Redraw from the session's snapshot (the app's ~10 Hz tick): the figures always,
        the map on ``slow`` ticks, the plots on every ``PLOTS_EVERY``-th other tick."""
        if not self._ready:
            return
        app = self.app
        ses = app.session
        s = ses.state
        x = ses.extras(s.sysid)
        self.query_one(LinkStatus).show(ses, app.transfer)
        self.query_one(VehicleStatus).show(s, x, ses.link_quality())
        self.query_one(FlightNumbers).show(s, x, ses.error_now_m, ses.history().mean_error.mean)
        self.query_one(StatusLog).catch_up(app.messages)
        hist = ses.history()
        if not slow:
            self._odd += 1
            if self._odd % PLOTS_EVERY == 1 and hist.last_seq != self._plotted:
                self._plotted = hist.last_seq
                self.query_one(LivePlots).show(hist)
            return
        mission = app.flown_mission or app.doc.mission
        key = (id(mission), app.doc.version)
        if key != self._plan_version:
            self._plan_version = key
            self._base = plan_layers(mission, MapLayers())
        recent = list(hist.samples)[-TRACK_POINTS:]
        stride = max(1, len(recent) // TRACK_DRAWN)
        track = [(smp.ned[0], smp.ned[1]) for smp in recent[::-1][::stride][::-1]]
        lay = MapLayers(**{**self._base.__dict__, "track": track})
        if track:
            lay.vehicle = track[-1]
            lay.heading_deg = s.heading_deg
        if ses.sd_ned is not None:
            lay.sd = (ses.sd_ned[0], ses.sd_ned[1])
        lay.others = [(h.samples[-1].ned[0], h.samples[-1].ned[1])
                      for sid, h in ses.histories.items() if sid != s.sysid and h.samples]
        self.query_one(MapView).show(lay)
