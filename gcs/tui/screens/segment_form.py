"""The segment form: the fields of one segment and its overrides, validated as you type
against the whole plan, with the feasibility verdict of the plan as it would be."""

from __future__ import annotations

import dataclasses
from typing import Any

from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.widgets import Input, Label, Select

from gcs.plan import OVERRIDE_FIELDS, SEGMENT_TYPES, Mission, Segment

from ..plan_doc import with_segments
from ..points import format_point, format_value, parse_number, parse_point
from .form_base import ValidatedForm, form_footer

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


class SegmentForm(ValidatedForm):
    """Edit (``seg`` given) or add a segment at ``index`` of ``mission``. Ctrl+S / the OK
    button accept if the plan stays valid; Escape cancels."""

    def __init__(self, mission: Mission, index: int, seg: Segment | None = None,
                 insert: bool = False) -> None:
        super().__init__()
        self.mission = mission
        self.index = index
        self.seg = seg
        self.insert = insert
        self.typ = seg.TYPE if seg is not None else "line"

    def compose(self) -> ComposeResult:
        title = (f"add segment {self.index}" if self.insert
                 else f"segment {self.index} ({self.typ})")
        with Vertical(classes="dialog form"):
            yield Label(title, id="form-title")
            yield Select([(t, t) for t in EDITABLE], value=self.typ, allow_blank=False,
                         id="type", disabled=not self.insert)
            yield VerticalScroll(id="fields")
            yield from form_footer()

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

    def candidate(self) -> tuple[Segment, Mission]:
        seg = build_segment(self.typ, self.values())
        segs = list(self.mission.segments)
        if self.insert:
            segs.insert(self.index, seg)
        else:
            segs[self.index] = seg
        return seg, with_segments(self.mission, segs)

    async def on_select_changed(self, event: Select.Changed) -> None:
        if event.value != self.typ and isinstance(event.value, str):
            self.typ = event.value
            await self._fields()
