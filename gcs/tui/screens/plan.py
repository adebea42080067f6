"""The plan view: the mission as a table of segments with their settings, the feasibility
verdict, a preview on the map, upload / download progress."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import DataTable, ProgressBar, Static

from ..widgets.fit_footer import FitFooter
from ..widgets.fly.map_view import MapLayers, MapView, plan_layers
from ..widgets.link_status import LinkStatus
from ..widgets.plan.segment_table import SegmentTable

WIDE = 110          # columns from which the map preview is shown beside the table


class PlanScreen(Screen):
    """QGroundControl's plan view, keyboard first. Below ``WIDE`` columns the table takes the
    whole width and ``v`` shows the map preview instead."""

    BINDINGS = [
        Binding("f", "app.fly_plan", "Fly plan"),
        Binding("a,insert", "add", "Add"),
        Binding("e", "edit", "Edit"),
        Binding("delete,x", "delete", "Delete"),
        Binding("s", "app.edit_settings", "Settings"),
        Binding("pageup", "move(-1)", "Move up", key_display="PgUp", priority=True),
        Binding("pagedown", "move(1)", "Move down", key_display="PgDn", priority=True),
        Binding("v", "toggle_preview", "Map"),
        Binding("escape", "app.cancel_transfer", "Cancel transfer", show=False),
        Binding("plus,equals_sign", "zoom(1.5)", "Zoom in", key_display="+", show=False),
        Binding("minus", "zoom(0.6667)", "Zoom out", key_display="-", show=False),
    ]

    def compose(self) -> ComposeResult:
        yield LinkStatus(id="link")
        yield Static("", id="plan-title")
        with Horizontal(id="plan-body"):
            with Vertical(id="plan-left"):
                yield SegmentTable(id="segments")
                yield Static("", id="plan-verdict")
                yield ProgressBar(id="transfer", show_eta=False)
            yield MapView(id="preview")
        yield FitFooter()

    _ready = False

    def on_mount(self) -> None:
        self._ready = True
        self._shown = None
        self.query_one("#transfer").display = False
        self.query_one(SegmentTable).focus()
        self.refresh_view()

    @property
    def table(self) -> SegmentTable:
        return self.query_one(SegmentTable)

    def refresh_view(self, slow: bool = True) -> None:
        if not self._ready:
            return
        app = self.app
        self.query_one(LinkStatus).show(app.session, app.transfer)
        doc = app.doc
        tr = app.transfer
        bar = self.query_one("#transfer", ProgressBar)
        bar.display = tr is not None
        if tr is not None:
            bar.update(total=max(tr[2], 1), progress=tr[1])
        if self._shown == (doc.version, self.table.cursor_row):
            return
        first = self._shown is None or self._shown[0] != doc.version
        self._shown = (doc.version, self.table.cursor_row)
        m = doc.mission
        if first:
            self.table.show(m)
            src = doc.shown_path
            state = " (edited)" if doc.dirty else ""
            items = ""
            if m.source is not None:
                items = ("  items: the file's, item for item" if not m.edited
                         else "  items: rebuilt from the segments")
            self.query_one("#plan-title", Static).update(
                f"[b]{m.name}[/]  {src}{state}  home {m.home[0]:.6f}, {m.home[1]:.6f}, "
                f"{m.home[2]:g} m{items}")
            self.query_one("#plan-verdict", Static).update(app.verdict_text())
        self.query_one("#preview", MapView).show(
            plan_layers(m, MapLayers(), segment=self.table.selected))

    _preview: bool | None = None           # None: by the terminal's width

    def on_resize(self) -> None:
        self._layout_preview()

    def _layout_preview(self) -> None:
        wide = self.size.width >= WIDE
        show = wide if self._preview is None else self._preview
        self.query_one("#preview").display = show
        self.query_one("#plan-left").display = wide or not show

    def action_toggle_preview(self) -> None:
        shown = self.query_one("#preview").display
        self._preview = not shown
        self._layout_preview()

    def on_data_table_row_highlighted(self, event: DataTable.RowHighlighted) -> None:
        self.refresh_view()

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        self.action_edit()

    def action_add(self) -> None:
        self.app.edit_segment(self.table.insert_index, insert=True)

    def action_edit(self) -> None:
        if self.table.selected is not None:
            self.app.edit_segment(self.table.selected)

    def action_delete(self) -> None:
        if self.table.selected is not None:
            self.app.delete_segment(self.table.selected)

    def action_move(self, delta: int) -> None:
        i = self.table.selected
        if i is not None:
            j = self.app.move_segment(i, delta)
            self.table.select(j)

    def action_zoom(self, factor: float) -> None:
        self.query_one("#preview", MapView).zoom(factor)
