"""Small modal dialogs: confirm, ask for a file name, pick a flight mode."""

from __future__ import annotations

from pathlib import Path

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.suggester import SuggestFromList
from textual.widgets import Button, Input, Label, OptionList, Static


class ConfirmScreen(ModalScreen[bool]):
    """Yes / no: ``y`` or Enter confirms, ``n`` or Escape declines."""

    BINDINGS = [Binding("y,enter", "answer(True)", "Yes", priority=True),
                Binding("n,escape", "answer(False)", "No", priority=True)]

    def __init__(self, question: str) -> None:
        super().__init__()
        self.question = question

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.question, id="question")
            with Horizontal(classes="buttons"):
                yield Button("Yes (y)", variant="warning", id="yes")
                yield Button("No (n)", id="no")

    def on_button_pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "yes")

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)


def mission_files(root: Path = Path(".")) -> list[str]:
    """Mission files under ``root`` (for completion)."""
    out = []
    for pat in ("*.toml", "*.plan", "*.waypoints", "missions/*", "out/*"):
        out += [str(p) for p in root.glob(pat) if p.suffix in (".toml", ".plan", ".waypoints",
                                                                  ".txt")]
    return sorted(set(out) - {"pyproject.toml"})


class PathScreen(ModalScreen[str | None]):
    """Ask for a file name; ``check(path)`` may refuse it with a message (the dialog stays
    open showing it, e.g. the parser's error)."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, value: str = "", check=None) -> None:
        super().__init__()
        self.title_text = title
        self.value = value
        self.check = check

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.title_text)
            yield Input(self.value, id="path", placeholder="missions/…toml | .plan | .waypoints",
                        suggester=SuggestFromList(mission_files(), case_sensitive=True))
            yield Static("", id="error", classes="error")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        path = event.value.strip()
        if not path:
            return
        if self.check is not None:
            err = self.check(path)
            if err:
                self.query_one("#error", Static).update(err)
                return
        self.dismiss(path)

    def action_cancel(self) -> None:
        self.dismiss(None)


class ChoiceScreen(ModalScreen[str | None]):
    """Pick one of ``choices`` (a flight mode, a vehicle)."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, choices: list[str]) -> None:
        super().__init__()
        self.title_text = title
        self.choices = choices

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.title_text)
            yield OptionList(*self.choices, id="choices")

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(self.choices[event.option_index])

    def action_cancel(self) -> None:
        self.dismiss(None)
