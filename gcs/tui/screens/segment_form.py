"""The segment form: the fields of one segment and its overrides, validated as you type
against the whole plan, with the feasibility verdict of the plan as it would be."""

from __future__ import annotations

import dataclasses
from typing import Any

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, Select, Static

from ..library import OVERRIDE_FIELDS, SEGMENT_TYPES, Mission, Segment, check_feasibility
from ..plan_doc import with_segments
from ..points import format_point, format_value, parse_number, parse_point

POINT_FIELDS = ("to", "exit", "centre", "target", "at")
INT_FIELDS = ("dir",)
STR_FIELDS = ("ramp",)
EDITABLE = [t for t in SEGMENT_TYPES if t != "items"]
HINTS = {f: "north, east, up [, previous] | @lat, lon, alt" for f in POINT_FIELDS}
HINTS.update({"dir": "+1 clockwise, -1 counter-clockwise",
              "ramp": "jump | x | x2 | -x2 | x3 | cos | jerk"})
# defaults for a new segment of each type (required fields)
NEW_VALUES: dict[str, dict[str, Any]] = {
    "line": {"to": "20, 0, 10, previous"},
    "arc": {"angle_deg": "90", "centre": "0, 20, 10, previous"},
    "circle": {"centre": "20, 0, 10, previous", "radius_m": "10"},
    "geocentric_circle": {"centre": "20, 0, 10, previous", "radius_m": "10"},
    "loiter": {"time_s": "5"},
}


def seg_fields(typ: str) -> list[dataclasses.Field]:
    """The type's own fields first, then the overrides (corner radius on lines only)."""
    cls = SEGMENT_TYPES[typ]
    own = [f for f in dataclasses.fields(cls) if f.name not in OVERRIDE_FIELDS]
    over = [f for f in dataclasses.fields(cls) if f.name in OVERRIDE_FIELDS
            and (f.name != "corner_radius_m" or typ == "line")]
    return own + over


def field_text(seg: Segment | None, name: str, typ: str) -> str:
    if seg is None:
        return NEW_VALUES.get(typ, {}).get(name, "")
    v = getattr(seg, name)
    return format_point(v) if name in POINT_FIELDS else format_value(v)


def build_segment(typ: str, values: dict[str, str]) -> Segment:
    """A segment from the form's texts (ValueError naming the field)."""
    cls = SEGMENT_TYPES[typ]
    kw: dict[str, Any] = {}
    for f in seg_fields(typ):
        text = values.get(f.name, "")
        if f.name in POINT_FIELDS:
            v = parse_point(f.name, text)
        elif f.name in STR_FIELDS:
            v = text.strip() or None
        else:
            v = parse_number(f.name, text, integer=f.name in INT_FIELDS)
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if v is None and required:
            raise ValueError(f"{f.name}: required")
        if v is None and not required and f.default is not None:
            continue                       # keep the field's default (dir, turns)
        kw[f.name] = v
    seg = cls(**kw)
    seg.check()
    return seg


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


class SegmentForm(ModalScreen[Segment | None]):
    """Edit (``seg`` given) or add a segment at ``index`` of ``mission``. Ctrl+S / the OK
    button accept if the plan stays valid; Escape cancels."""

    BINDINGS = [Binding("escape", "cancel", "Cancel"),
                Binding("ctrl+s,ctrl+enter", "accept", "OK", priority=True)]

    def __init__(self, mission: Mission, index: int, seg: Segment | None = None,
                 insert: bool = False) -> None:
        super().__init__()
        self.mission = mission
        self.index = index
        self.seg = seg
        self.insert = insert
        self.typ = seg.TYPE if seg is not None else "line"
        self.result: Segment | None = None
        self.error_text = ""

    def compose(self) -> ComposeResult:
        title = (f"add segment {self.index}" if self.insert
                 else f"segment {self.index} ({self.typ})")
        with Vertical(classes="dialog form"):
            yield Label(title, id="form-title")
            yield Select([(t, t) for t in EDITABLE], value=self.typ, allow_blank=False,
                         id="type", disabled=not self.insert)
            yield VerticalScroll(id="fields")
            yield Static("", id="form-error", classes="error")
            yield Static("", id="verdict")
            with Horizontal(classes="buttons"):
                yield Button("OK (ctrl+s)", variant="primary", id="ok")
                yield Button("Cancel (esc)", id="cancel")

    async def on_mount(self) -> None:
        await self._fields()

    async def _fields(self) -> None:
        box = self.query_one("#fields", VerticalScroll)
        await box.remove_children()
        rows = []
        for f in seg_fields(self.typ):
            hint = HINTS.get(f.name, "empty = the mission's" if f.name in OVERRIDE_FIELDS
                             else "")
            rows.append(Horizontal(Label(f.name, classes="field-name"),
                                   Input(field_text(self.seg if self.seg is not None and
                                                    self.seg.TYPE == self.typ else None,
                                                    f.name, self.typ),
                                         placeholder=hint, id=f"f-{f.name}"),
                                   classes="field"))
        await box.mount_all(rows)
        self.validate_form()
        first = box.query(Input)
        if first:
            first.first().focus()

    def values(self) -> dict[str, str]:
        return {w.id[2:]: w.value for w in self.query("#fields Input").results(Input)}

    def candidate(self) -> Mission:
        seg = build_segment(self.typ, self.values())
        segs = list(self.mission.segments)
        if self.insert:
            segs.insert(self.index, seg)
        else:
            segs[self.index] = seg
        self.result = seg
        return with_segments(self.mission, segs)

    def validate_form(self) -> bool:
        err = self.query_one("#form-error", Static)
        ver = self.query_one("#verdict", Static)
        try:
            m = self.candidate()
        except ValueError as e:
            self.result = None
            self.error_text = str(e)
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

    async def on_select_changed(self, event: Select.Changed) -> None:
        if event.value != self.typ and isinstance(event.value, str):
            self.typ = event.value
            await self._fields()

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
