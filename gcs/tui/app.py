"""The terminal ground station: the app composes the fly, plan and params views (Textual
modes), the global keys, the command palette and the ~10 Hz redraw from the session's
snapshots. What the keys do lives in ``vehicle_actions`` and ``plan_actions``."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from textual import work
from textual.app import App
from textual.binding import Binding
from textual.command import CommandPalette, SearchIcon
from textual.css.query import NoMatches
from textual.screen import ModalScreen

from gcs.plan import Mission

from .commands import ActionCommands
from .plan_actions import PlanActions
from .plan_doc import PlanDocument
from .screens.dialogs import ConfirmScreen
from .screens.fly import FlyScreen
from .screens.params import ParamsScreen
from .screens.plan import PlanScreen
from .session import ReplaySession, Session
from .vehicle_actions import VehicleActions
from .widgets.fly.status_log import new_texts

TICK_S = 0.1                  # redraw of the figures (10 Hz)
SLOW_EVERY = 2                # the map every 2nd tick (5 Hz), the plots between
MAX_MESSAGES = 2000
PALETTE_ICON = "⌕"            # the palette's search icon: a glyph of the web face's font
GLOBAL_ACTIONS = {"open", "save", "upload", "download", "undo", "redo", "switch_mode"}


class GcsApp(VehicleActions, PlanActions, App):
    """``session``: where telemetry comes from (live link or replay); ``mission_file``: a
    plan to open in the plan view."""

    CSS_PATH = "app.tcss"
    TITLE = "gcs"
    MODES = {"fly": FlyScreen, "plan": PlanScreen, "params": ParamsScreen}
    COMMANDS = App.COMMANDS | {ActionCommands}
    BINDINGS = [
        Binding("f1", "switch_mode('fly')", "Fly"),
        Binding("f2", "switch_mode('plan')", "Plan"),
        Binding("f3", "switch_mode('params')", "Params"),
        Binding("ctrl+l", "open", "Open", priority=True),
        Binding("ctrl+s", "save", "Save", priority=True),
        Binding("ctrl+w", "upload", "Write mission", priority=True),
        Binding("ctrl+r", "download", "Read mission", priority=True),
        Binding("ctrl+z", "undo", "Undo", priority=True),
        Binding("ctrl+y", "redo", "Redo", priority=True),
        Binding("ctrl+q", "quit", "Quit", priority=True),
    ]

    def __init__(self, session: Session | None = None, mission_file: str | None = None,
                 mission: Mission | None = None, tick: bool = True,
                 on_exit: Callable[[], None] | None = None) -> None:
        super().__init__()
        self.session = session if session is not None else ReplaySession([])
        self.doc = PlanDocument(mission)
        self.mission_file = mission_file
        self.flown_mission: Mission | None = None
        self.messages: list[str] = []
        self.params: dict[str, int | float] = {}
        self.param_meta: dict | None = None    # the vehicle's own metadata, if it offers it
        self.params_version = 0
        self.params_info = "no params read yet (F5 reads them)"
        self._texts: tuple[str, ...] = ()
        self._ticks = 0
        self._tick_enabled = tick
        self._on_exit = on_exit
        self.open_error: str | None = None

    def on_mount(self) -> None:
        start = "fly"
        if self.mission_file:
            try:
                self.doc.open(self.mission_file)
                start = "plan"
            except ValueError as exc:
                self.open_error = str(exc)
                self.say(str(exc), "error")
        self.switch_mode(start)
        if self._tick_enabled:
            self.set_interval(TICK_S, self.tick)

    @work
    async def action_quit(self) -> None:
        """Quit; asks first while the vehicle shown is armed (it keeps flying without us)."""
        s = self.session.state
        if s.armed and self.session.link is not None and not await self.push_screen_wait(
                ConfirmScreen(f"Vehicle {s.sysid} is armed ({s.mode}); quit anyway?")):
            return
        self.exit()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The global keys (save, open, undo, ...) belong to the dialogs while one is open."""
        if action in GLOBAL_ACTIONS and isinstance(self.screen, ModalScreen):
            return False
        return True

    def on_command_palette_opened(self, event: CommandPalette.Opened) -> None:
        """The palette's icon in a glyph the web face's font has (Textual's is an emoji)."""
        for icon in self.screen.query(SearchIcon):
            icon.icon = PALETTE_ICON

    def say(self, text: str, severity: str = "information") -> None:
        """A message in the log and, unless routine, as a notification."""
        mark = {"error": "[red]✗[/] ", "warning": "[yellow]![/] "}.get(severity, "")
        self.messages.append(mark + text)
        del self.messages[:-MAX_MESSAGES]
        self.notify(text, severity=severity, timeout=6 if severity == "error" else 3)

    def tick(self) -> None:
        """Fold new telemetry and redraw the view shown (the ~10 Hz UI clock)."""
        ses = self.session
        s = ses.poll()
        for t in new_texts(self._texts, s.texts):
            self.messages.append(f"[dim]vehicle:[/] {t}")
        self._texts = s.texts
        for ev in ses.events:
            self.say(ev, "warning" if "lost" in ev else "information")
        ses.events.clear()
        self._ticks += 1
        if not self._screen_stack:
            return                               # switching modes or shutting down
        screen = self.screen
        if hasattr(screen, "refresh_view") and screen.is_attached:
            try:
                screen.refresh_view(slow=self._ticks % SLOW_EVERY == 0)
            except NoMatches:
                pass                             # a view being built or torn down

    def on_unmount(self) -> None:
        if self.offboard is not None:
            self.offboard.stop()
        self.session.close()
        if self._on_exit is not None:
            self._on_exit()


def tlog_name(directory: str | Path = "logs") -> str:
    """A fresh .tlog path for this run of the app."""
    import time
    return str(Path(directory) / time.strftime("tui-%Y%m%d-%H%M%S.tlog"))
