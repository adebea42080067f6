"""The footer of every view: as many keys as fit the width, in the view's order, none cut;
the command palette's key stays at the right and the palette lists every action."""

from __future__ import annotations

from textual.geometry import Size
from textual.widgets import Footer
from textual.widgets._footer import FooterKey


def fitting(widths: list[int], room: int) -> int:
    """How many of the keys, taken in order, fit in ``room`` columns."""
    n = 0
    for w in widths:
        if w > room:
            break
        room -= w
        n += 1
    return n


def key_width(key: FooterKey) -> int:
    """Columns a mounted footer key takes (its text, padding, border and margin, as styled)."""
    text = key.get_content_width(Size(0, 0), Size(0, 0))
    return text + key.styles.gutter.width + key.styles.margin.width


class FitFooter(Footer):
    """Textual's footer, its keys past the width hidden rather than cut (after every layout)."""

    def palette_key(self) -> FooterKey | None:
        return next((k for k in self.query(FooterKey) if k.has_class("-command-palette")), None)

    def keys(self) -> list[FooterKey]:
        """The keys in the footer's order, the palette's excepted (shown or not)."""
        return [k for k in self.query(FooterKey) if not k.has_class("-command-palette")]

    def fit(self) -> None:
        """Show the keys that fit before the palette's, in order; hide the rest."""
        if not self.is_attached or not self.size.width:
            return
        palette = self.palette_key()
        room = self.size.width - (key_width(palette) if palette is not None else 0)
        keys = self.keys()
        n = fitting([key_width(k) for k in keys], room)
        for i, k in enumerate(keys):
            k.display = i < n

    def on_resize(self) -> None:
        self.fit()

    async def recompose(self) -> None:
        await super().recompose()
        self.fit()
