"""The STATUSTEXT log, with the TUI's own command results between them."""

from __future__ import annotations

from textual.widgets import RichLog


def new_texts(prev: tuple[str, ...], cur: tuple[str, ...]) -> tuple[str, ...]:
    """The texts in ``cur`` that ``prev`` did not have (both the vehicle's last texts, oldest
    first, dropping from the front at their cap)."""
    if cur is prev or cur == prev:
        return ()
    for k in range(len(cur) + 1):          # smallest shift where prev's tail starts cur
        tail = prev[k:] if k < len(prev) else ()
        if cur[:len(tail)] == tail and len(tail) <= len(cur):
            return cur[len(tail):]
    return cur


class StatusLog(RichLog):
    """Vehicle texts and command results, newest at the bottom (never takes the focus: the
    arrow keys stay with the map)."""

    can_focus = False

    def __init__(self, **kwargs) -> None:
        super().__init__(max_lines=500, wrap=True, markup=True, **kwargs)
        self.shown = 0

    def catch_up(self, lines: list[str]) -> None:
        """Write ``lines[self.shown:]``."""
        for line in lines[self.shown:]:
            self.write(line)
        self.shown = len(lines)
