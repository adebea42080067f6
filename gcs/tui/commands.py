"""The command palette (ctrl+p): every action with a key, by its description, from any view."""

from __future__ import annotations

from functools import partial

from textual.command import DiscoveryHit, Hit, Hits, Provider


class ActionCommands(Provider):
    """The app's and the current view's key bindings as palette commands."""

    def _commands(self) -> list[tuple[str, str, object]]:
        app = self.app
        screen = self.screen
        out = []
        seen = set()
        for owner, bindings in ((screen, screen.BINDINGS), (app, app.BINDINGS)):
            for b in bindings:
                desc = b.description
                if not desc or desc in seen:
                    continue
                seen.add(desc)
                key = b.key_display or b.key.split(",")[0]
                out.append((f"{desc}  [{key}]", b.action, owner))
        return out

    async def discover(self) -> Hits:
        for text, action, owner in self._commands():
            yield DiscoveryHit(text, partial(self._run, action, owner))

    async def search(self, query: str) -> Hits:
        matcher = self.matcher(query)
        for text, action, owner in self._commands():
            score = matcher.match(text)
            if score > 0:
                yield Hit(score, matcher.highlight(text), partial(self._run, action, owner))

    async def _run(self, action: str, owner) -> None:
        await self.app.run_action(action, owner)
