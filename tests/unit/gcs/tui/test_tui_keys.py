"""The keys the issue asks for are bound, and the docs' key table (docs/tui.md) is the app's."""

from __future__ import annotations

from gcs.tui.keys import key_table_markdown, views
from tests.unit.gcs.tui.helpers import ROOT


def bound() -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for view, bindings in views():
        for b in bindings:
            for k in b.key.split(","):
                out.setdefault(view, set()).add(k.strip())
    return out


def test_the_operators_shortcuts_are_bound():
    keys = bound()
    assert {"ctrl+l", "ctrl+s", "ctrl+w", "ctrl+r", "ctrl+z", "ctrl+y", "ctrl+q"} <= \
        keys["everywhere"]
    assert {"pageup", "pagedown"} <= keys["plan"]
    assert {"plus", "minus", "up", "down", "left", "right"} <= keys["fly"]
    assert {"a", "d", "t", "m", "p", "h", "l", "r", "o", "c", "f"} <= keys["fly"]


def test_the_docs_key_table_is_generated_from_the_bindings():
    table = key_table_markdown()
    assert "| everywhere | `ctrl+w` | Write mission |" in table
    assert table in (ROOT / "docs" / "tui.md").read_text()
