"""The plan's segments, one row each with its settings in force (the mission's where the
segment does not override them, marked * where it does)."""

from __future__ import annotations

from textual.widgets import DataTable

from gcs.plan import Mission, Segment

from ...points import format_point

COLUMNS = ("#", "segment", "where", "v_cr", "climb", "sink", "ramp", "t_alter", "corner")
WHERE_FIELDS = ("to", "centre", "exit", "at", "alt_m", "time_s")


def where(seg: Segment) -> str:
    """The segment's defining values, short."""
    parts = []
    for name in WHERE_FIELDS:
        if hasattr(seg, name):
            v = getattr(seg, name)
            if v is None:
                continue
            if name == "alt_m":
                parts.append(f"{v:g} m")
            elif name == "time_s":
                parts.append(f"{v:g} s")
            else:
                parts.append(format_point(v))
    if hasattr(seg, "radius_m"):
        parts.append(f"r {seg.radius_m:g}")
    if hasattr(seg, "items"):
        n = len(seg.items)
        parts.append(f"{seg.label} ({n} item{'s' if n != 1 else ''})")
    return " ".join(parts)


def rows(m: Mission) -> list[tuple[str, ...]]:
    out = []
    for i, seg in enumerate(m.segments):
        eff = m.effective(i)
        over = seg.overrides()

        def cell(name: str, fmt: str = "g", eff=eff, over=over) -> str:
            v = getattr(eff, name)
            text = v if isinstance(v, str) else format(v, fmt)
            return text + ("*" if name in over else "")

        corner = cell("corner_radius_m") if seg.TYPE == "line" else ""
        out.append((str(i), seg.TYPE, where(seg), cell("v_cr_mps"), cell("climb_rate_mps"),
                    cell("sink_rate_mps"), cell("ramp"), cell("t_alter_s"), corner))
    return out


class SegmentTable(DataTable):
    """Up / down select a segment."""

    def on_mount(self) -> None:
        self.cursor_type = "row"
        self.zebra_stripes = True
        self.add_columns(*COLUMNS)

    def show(self, m: Mission) -> None:
        row = self.cursor_row
        self.clear()
        for r in rows(m):
            self.add_row(*r)
        if self.row_count:
            self.move_cursor(row=min(max(row, 0), self.row_count - 1))

    @property
    def selected(self) -> int | None:
        return self.cursor_row if self.row_count else None

    @property
    def insert_index(self) -> int:
        """Where a new segment goes: after the selected one."""
        return self.cursor_row + 1 if self.row_count else 0

    def select(self, i: int) -> None:
        if self.row_count:
            self.move_cursor(row=min(max(i, 0), self.row_count - 1))
