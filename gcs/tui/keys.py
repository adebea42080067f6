"""The TUI's key table, read from the app's and the views' bindings (the table of docs/tui.md
is generated from it, so it cannot drift from the keys the app has)."""

from __future__ import annotations

from textual.binding import Binding

KEY_NAMES = {"pageup": "PgUp", "pagedown": "PgDn", "slash": "/", "plus": "+", "minus": "-",
             "equals_sign": "=", "escape": "Esc", "enter": "Enter", "delete": "Del",
             "insert": "Ins", "up": "↑", "down": "↓", "left": "←", "right": "→"}


def key_text(b: Binding) -> str:
    """All keys of a binding, as one types them ("ctrl+l", "a / Ins")."""
    return " / ".join(KEY_NAMES.get(k.strip(), k.strip()) for k in b.key.split(","))


def views() -> list[tuple[str, list[Binding]]]:
    """(view, bindings) in the order the docs list them."""
    from .app import GcsApp
    from .screens.dialogs import ConfirmScreen
    from .screens.fly import FlyScreen
    from .screens.params import ParamsScreen
    from .screens.plan import PlanScreen
    from .screens.segment_form import SegmentForm

    return [("everywhere", list(GcsApp.BINDINGS)), ("fly", list(FlyScreen.BINDINGS)),
            ("plan", list(PlanScreen.BINDINGS)), ("params", list(ParamsScreen.BINDINGS)),
            ("segment / settings form", list(SegmentForm.BINDINGS)),
            ("confirmation", list(ConfirmScreen.BINDINGS))]


def describe(view: str, b: Binding) -> str:
    if b.description:
        return b.description
    return b.action.replace("_", " ").split("(")[0]


def key_table_markdown() -> str:
    """The markdown key table: view, keys, action."""
    lines = ["| view | keys | action |", "|---|---|---|"]
    for view, bindings in views():
        if view == "plan":                  # the segment table's own (DataTable) keys
            lines.append("| plan | `↑ / ↓` | select a segment |")
            lines.append("| plan | `Enter` | edit the selected segment |")
        if view == "params":
            lines.append("| params | `Enter` | edit the selected param |")
        for b in bindings:
            lines.append(f"| {view} | `{key_text(b)}` | {describe(view, b)} |")
    lines.append("| everywhere | `ctrl+p` | command palette: every action above by name |")
    return "\n".join(lines) + "\n"
