"""A fixed-size text panel that redraws only when its text changes, without a layout pass
(the 10 Hz status updates must not re-lay-out and re-render the whole screen)."""

from __future__ import annotations

from textual.widgets import Static


class TextPanel(Static):
    """``show_text(text)``: update if different; the panel's size is fixed by its CSS."""

    _text: str | None = None

    def show_text(self, text: str) -> None:
        if text != self._text:
            self._text = text
            self.update(text, layout=False)
