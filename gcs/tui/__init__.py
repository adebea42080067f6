"""The terminal ground station (Textual): fly, plan and params views over the ``gcs``
library. ``run(args)`` is the ``gcs tui`` command."""

from __future__ import annotations

__all__ = ["run"]


def run(file: str | None, connect: str, sysid: int | None, tlog: str | None = None,
        signing_key: bytes | None = None) -> int:
    """Open the app in this terminal (``gcs.tui.web.serve`` serves it in a browser); returns
    an exit code."""
    from pathlib import Path

    from .app import GcsApp, tlog_name
    from .session import LiveSession

    tlog = tlog or tlog_name()
    Path(tlog).parent.mkdir(parents=True, exist_ok=True)
    session = LiveSession(connect, sysid, tlog, signing_key=signing_key)

    GcsApp(session, file).run()
    print(f"telemetry log: {tlog}")
    return 0
