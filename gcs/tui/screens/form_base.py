"""The plan forms' common part: inputs validated as you type against the whole plan, the
error under them, the plan's feasibility verdict, OK only while valid."""

from __future__ import annotations

from textual.binding import Binding
from textual.containers import Horizontal
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Static

from gcs.plan import Mission
from gcs.plan.feasibility import check as check_feasibility


def verdict(m: Mission) -> tuple[bool, str]:
    """(feasible, text) of the plan."""
    if not m.segments:
        return True, "empty plan"
    rep = check_feasibility(m)
    t = rep.totals
    if not rep.ok:
        return False, "INFEASIBLE: " + "; ".join(rep.errors)
    head = (f"feasible: {t.get('length_m', 0):.0f} m, {t.get('duration_s', 0):.0f} s, "
            f"max tilt {t.get('max_tilt_deg', 0):.1f}°")
    return True, head + ("".join(f"\nwarning: {w}" for w in rep.warnings[:2]))


def form_footer():
    """The error line, the verdict and the buttons (yield them from ``compose``)."""
    yield Static("", id="form-error", classes="error")
    yield Static("", id="verdict")
    with Horizontal(classes="buttons"):
        yield Button("OK (ctrl+s)", variant="primary", id="ok")
        yield Button("Cancel (esc)", id="cancel")


class ValidatedForm(ModalScreen):
    """Subclasses give ``candidate()``: (the value the form makes, the plan with it), raising
    ValueError naming the field. Ctrl+S / Enter accept a valid form, Escape cancels."""

    BINDINGS = [Binding("escape", "cancel", "Cancel"),
                Binding("ctrl+s,ctrl+enter", "accept", "OK", priority=True)]

    result: object = None
    error_text = ""

    def candidate(self) -> tuple[object, Mission]:
        raise NotImplementedError

    def values(self) -> dict[str, str]:
        """The inputs' texts by field name (input ids are ``f-<field>``)."""
        return {w.id[2:]: w.value for w in self.query("#fields Input").results(Input)}

    def validate_form(self) -> bool:
        err = self.query_one("#form-error", Static)
        ver = self.query_one("#verdict", Static)
        try:
            self.result, m = self.candidate()
        except ValueError as e:
            self.result, self.error_text = None, str(e)
            err.update(self.error_text)
            ver.update("")
            self.query_one("#ok", Button).disabled = True
            return False
        self.error_text = ""
        err.update("")
        ok, text = verdict(m)
        ver.update(text)
        ver.set_class(not ok, "error")
        self.query_one("#ok", Button).disabled = False
        return True

    def on_input_changed(self, event: Input.Changed) -> None:
        self.validate_form()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.action_accept()

    def on_button_pressed(self, event: Button.Pressed) -> None:
        if event.button.id == "ok":
            self.action_accept()
        else:
            self.action_cancel()

    def action_accept(self) -> None:
        if not self.validate_form():
            self.notify(self.error_text or "invalid", title="refused", severity="error")
            return
        self.dismiss(self.result)

    def action_cancel(self) -> None:
        self.dismiss(None)
