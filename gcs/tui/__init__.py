"""The terminal ground station (Textual): fly, plan and params views over the ``gcs``
library. ``run(args)`` is the ``gcs tui`` command."""

from __future__ import annotations

__all__ = ["run"]


def run(file: str | None, connect: str, sysid: int | None, tlog: str | None = None,
        web_port: int | None = None, signing_key: bytes | None = None) -> int:
    """Open the app (or serve it on ``web_port`` through textual-serve); returns an exit code."""
    if web_port is not None:
        from .web import serve
        return serve(file, connect, sysid, tlog, web_port)
    from pathlib import Path

    from .app import GcsApp, tlog_name
    from .session import LiveSession

    tlog = tlog or tlog_name()
    Path(tlog).parent.mkdir(parents=True, exist_ok=True)
    session = LiveSession(connect, sysid, tlog, signing_key=signing_key)

    GcsApp(session, file).run()
    print(f"telemetry log: {tlog}")
    return 0
