"""The mission-wide settings form (v_cr, climb / sink rate, ramp, t_alter, corner radius,
takeoff altitude, land speed), validated as you type with the plan's feasibility verdict."""

from __future__ import annotations

import dataclasses

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Static

from ..library import Mission, MissionSettings
from ..points import format_value
from .segment_form import verdict

HINTS = {"ramp": "jump | x | x2 | -x2 | x3 | cos | jerk"}


def build_settings(values: dict[str, str]) -> MissionSettings:
    """Settings from the form's texts (ValueError naming the field)."""
    kw: dict[str, object] = {}
    for f in dataclasses.fields(MissionSettings):
        text = values.get(f.name, "").strip()
        if f.name == "ramp":
            kw[f.name] = text
            continue
        try:
            kw[f.name] = float(text)
        except ValueError:
            raise ValueError(f"{f.name}: not a number: {text!r}") from None
    return MissionSettings(**kw).check()


class SettingsForm(ModalScreen[MissionSettings | None]):
    """Edit ``mission``'s settings; ctrl+s / Enter accept a valid plan, Escape cancels."""

    BINDINGS = [Binding("escape", "cancel", "Cancel"),
                Binding("ctrl+s", "accept", "OK", priority=True)]

    def __init__(self, mission: Mission) -> None:
        super().__init__()
        self.mission = mission
        self.result: MissionSettings | None = None
        self.error_text = ""

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog form"):
            yield Label("mission settings (every segment's unless it overrides them)")
            with VerticalScroll(id="fields"):
                for f in dataclasses.fields(MissionSettings):
                    yield Horizontal(Label(f.name, classes="field-name"),
                                     Input(format_value(getattr(self.mission.settings, f.name)),
                                           placeholder=HINTS.get(f.name, ""),
                                           id=f"f-{f.name}"), classes="field")
            yield Static("", id="form-error", classes="error")
            yield Static("", id="verdict")
            with Horizontal(classes="buttons"):
                yield Button("OK (ctrl+s)", variant="primary", id="ok")
                yield Button("Cancel (esc)", id="cancel")

    def on_mount(self) -> None:
        self.validate_form()

    def values(self) -> dict[str, str]:
        return {w.id[2:]: w.value for w in self.query("#fields Input").results(Input)}

    def validate_form(self) -> bool:
        try:
            s = build_settings(self.values())
            m = dataclasses.replace(self.mission, settings=s)
        except ValueError as e:
            self.result, self.error_text = None, str(e)
            self.query_one("#form-error", Static).update(self.error_text)
            self.query_one("#verdict", Static).update("")
            self.query_one("#ok", Button).disabled = True
            return False
        self.result, self.error_text = s, ""
        self.query_one("#form-error", Static).update("")
        ok, text = verdict(m)
        self.query_one("#verdict", Static).update(text)
        self.query_one("#verdict", Static).set_class(not ok, "error")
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
