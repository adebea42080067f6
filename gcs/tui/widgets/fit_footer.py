"""The footer of every view: as many keys as fit the width, in the view's order, none cut;
the command palette's key stays at the right and the palette lists every action."""

from __future__ import annotations

from rich.cells import cell_len
from textual.app import ComposeResult
from textual.events import Resize
from textual.widgets import Footer
from textual.widgets._footer import FooterKey

PALETTE_EXTRA = 2          # the palette key's own right padding and its left border


def key_width(key_display: str, description: str, palette: bool = False) -> int:
    """Columns a (non-compact) footer key takes: `` key `` then ``description ``."""
    width = cell_len(key_display) + 2
    if description:
        width += cell_len(description) + 1
    return width + (PALETTE_EXTRA if palette else 0)


def fitting(widths: list[int], room: int) -> int:
    """How many of the keys, taken in order, fit in ``room`` columns."""
    n = 0
    for w in widths:
        if w > room:
            break
        room -= w
        n += 1
    return n


class FitFooter(Footer):
    """Textual's footer keeping only the keys that fit (the app's bindings have no groups, so
    every key is a plain ``FooterKey``)."""

    _fitted_width = -1

    def compose(self) -> ComposeResult:
        items = list(super().compose())
        width = self.size.width or self.screen.size.width
        self._fitted_width = width
        palette = [w for w in items if w.has_class("-command-palette")]
        keys = [w for w in items if w not in palette]
        if any(not isinstance(w, FooterKey) for w in keys):
            yield from items                        # grouped keys: as Textual lays them out
            return
        room = width - sum(key_width(p.key_display, p.description, palette=True)
                           for p in palette)
        n = fitting([key_width(k.key_display, k.description) for k in keys], room)
        yield from keys[:n]
        yield from palette

    def on_resize(self, event: Resize) -> None:
        if self._bindings_ready and event.size.width != self._fitted_width:
            self.call_after_refresh(self.recompose)
