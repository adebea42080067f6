"""``gcs tui --web PORT``: the same app in a browser, through textual-serve (each browser
session runs ``gcs tui`` in a terminal of its own)."""

from __future__ import annotations

import shlex
import sys


def tui_command(file: str | None, connect: str, sysid: int | None, tlog: str | None) -> str:
    """The shell command textual-serve runs per session."""
    args = ["tui", "--connect", connect]
    if sysid is not None:
        args += ["--sysid", str(sysid)]
    if tlog:
        args += ["--tlog", tlog]
    if file:
        args.append(file)
    code = "import sys; from gcs.cli import main; sys.exit(main(sys.argv[1:]))"
    return " ".join(shlex.quote(a) for a in [sys.executable, "-c", code, *args])


def serve(file: str | None, connect: str, sysid: int | None, tlog: str | None, port: int,
          host: str = "localhost") -> int:
    """Serve until interrupted."""
    from textual_serve.server import Server

    Server(tui_command(file, connect, sysid, tlog), host=host, port=port,
           title="gcs").serve()
    return 0
