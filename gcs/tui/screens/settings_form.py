"""The mission-wide settings form (v_cr, climb / sink rate, ramp, t_alter, corner radius,
takeoff altitude, land speed), validated as you type with the plan's feasibility verdict."""

from __future__ import annotations

import dataclasses

from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.widgets import Input, Label

from flightplan import checks
from gcs.plan import Mission, NavigatorSettings
from gcs.plan.settings import PLAN_KEYS

from ..points import format_value
from .form_base import ValidatedForm, form_footer

HINTS = {"ramp": "jump | x | x2 | -x2 | x3 | cos | jerk"}


def build_settings(values: dict[str, str], base: NavigatorSettings) -> NavigatorSettings:
    """``base`` with the plan settings (``PLAN_KEYS``) from the form's texts, checked
    (ValueError naming the field)."""
    kw: dict[str, object] = {}
    for key in PLAN_KEYS:
        text = values.get(key, "").strip()
        if key == "ramp":
            kw[key] = text
            continue
        kw[key] = checks.finite(key, text)
    return base._replace(**kw).checked()


class SettingsForm(ValidatedForm):
    """Edit ``mission``'s settings; ctrl+s / Enter accept a valid plan, Escape cancels."""

    def __init__(self, mission: Mission) -> None:
        super().__init__()
        self.mission = mission

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog form"):
            yield Label("mission settings (every segment's unless it overrides them)")
            with VerticalScroll(id="fields"):
                for key in PLAN_KEYS:
                    yield Horizontal(Label(key, classes="field-name"),
                                     Input(format_value(getattr(self.mission.settings, key)),
                                           placeholder=HINTS.get(key, ""),
                                           id=f"f-{key}"), classes="field")
            yield from form_footer()

    def on_mount(self) -> None:
        self.validate_form()

    def candidate(self) -> tuple[NavigatorSettings, Mission]:
        settings = build_settings(self.values(), self.mission.settings)
        return settings, dataclasses.replace(self.mission, settings=settings)
