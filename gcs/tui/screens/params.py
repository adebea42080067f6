"""The params view: the vehicle's params with search, edit (type and range checked) and
refresh."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen, Screen
from textual.widgets import DataTable, Input, Label, Static

from ..widgets.fit_footer import FitFooter
from ..widgets.link_status import LinkStatus
from ..widgets.params.param_table import ParamTable, check_value, describe


class ParamEdit(ModalScreen[int | float | None]):
    """One param's new value, checked as typed; Enter sets it, Escape cancels."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, name: str, value: int | float, meta=None) -> None:
        super().__init__()
        self.pname, self.value, self.meta = name, value, meta

    def compose(self):
        with Vertical(classes="dialog"):
            yield Label(f"{self.pname} = {self.value}   {describe(self.pname, self.meta)}")
            yield Input(str(self.value), id="value")
            yield Static("", id="error", classes="error")

    def on_input_changed(self, event: Input.Changed) -> None:
        try:
            check_value(self.pname, self.value, event.value, self.meta)
            self.query_one("#error", Static).update("")
        except ValueError as e:
            self.query_one("#error", Static).update(str(e))

    def on_input_submitted(self, event: Input.Submitted) -> None:
        try:
            v = check_value(self.pname, self.value, event.value, self.meta)
        except ValueError as e:
            self.query_one("#error", Static).update(str(e))
            self.notify(str(e), title="refused", severity="error")
            return
        self.dismiss(v)

    def action_cancel(self) -> None:
        self.dismiss(None)


class ParamsScreen(Screen):
    """The param list."""

    BINDINGS = [
        Binding("slash", "search", "Search", key_display="/"),
        Binding("e", "edit", "Edit"),
        Binding("f5", "app.refresh_params", "Refresh"),
        Binding("escape", "to_table", "Table", show=False),
    ]

    def compose(self) -> ComposeResult:
        yield LinkStatus(id="link")
        yield Input(placeholder="search (/)", id="search")
        yield Static("", id="params-info")
        yield ParamTable(id="params")
        yield FitFooter()

    _ready = False

    def on_mount(self) -> None:
        self._ready = True
        self._shown = None
        self.query_one(ParamTable).focus()
        if not self.app.params and self.app.session.link is not None:
            self.app.action_refresh_params()
        self.refresh_view()

    def refresh_view(self, slow: bool = True) -> None:
        if not self._ready:
            return
        app = self.app
        self.query_one(LinkStatus).show(app.session, app.transfer)
        search = self.query_one("#search", Input).value
        key = (app.params_version, search)
        if key == self._shown:
            return
        self._shown = key
        self.query_one(ParamTable).show(app.params, search, app.param_meta)
        self.query_one("#params-info", Static).update(app.params_info)

    def on_input_changed(self, event: Input.Changed) -> None:
        self.refresh_view()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.query_one(ParamTable).focus()

    def on_data_table_row_selected(self, event: DataTable.RowSelected) -> None:
        self.action_edit()

    def action_search(self) -> None:
        self.query_one("#search", Input).focus()

    def action_to_table(self) -> None:
        self.query_one(ParamTable).focus()

    def action_edit(self) -> None:
        name = self.query_one(ParamTable).selected_name
        if name is None:
            return
        old = self.app.params[name]

        def done(v: int | float | None) -> None:
            if v is not None:
                self.app.set_param(name, v)
        self.app.push_screen(ParamEdit(name, old, self.app.param_meta), done)
