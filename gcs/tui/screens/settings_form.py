"""The mission-wide settings form (v_cr, climb / sink rate, ramp, t_alter, corner radius,
takeoff altitude, land speed), validated as you type with the plan's feasibility verdict."""

from __future__ import annotations

import dataclasses

from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.widgets import Input, Label

from ..library import Mission, MissionSettings
from ..points import format_value
from .form_base import ValidatedForm, form_footer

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


class SettingsForm(ValidatedForm):
    """Edit ``mission``'s settings; ctrl+s / Enter accept a valid plan, Escape cancels."""

    def __init__(self, mission: Mission) -> None:
        super().__init__()
        self.mission = mission

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog form"):
            yield Label("mission settings (every segment's unless it overrides them)")
            with VerticalScroll(id="fields"):
                for f in dataclasses.fields(MissionSettings):
                    yield Horizontal(Label(f.name, classes="field-name"),
                                     Input(format_value(getattr(self.mission.settings, f.name)),
                                           placeholder=HINTS.get(f.name, ""),
                                           id=f"f-{f.name}"), classes="field")
            yield from form_footer()

    def on_mount(self) -> None:
        self.validate_form()

    def candidate(self) -> tuple[MissionSettings, Mission]:
        settings = build_settings(self.values())
        return settings, dataclasses.replace(self.mission, settings=settings)
