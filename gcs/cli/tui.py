"""``gcs tui``: the terminal ground station (``gcs.tui``), loaded only when asked for."""

from __future__ import annotations

from ..link.urls import check_port_free


def cmd_tui(args) -> int:
    """Open the Textual app on ``args.connect`` (or serve it in a browser with ``--web``)."""
    if args.web is None:
        check_port_free(args.connect)
    from ..tui import run
    from .connect import signing_key

    return run(args.input, args.connect, args.sysid, args.tlog, args.web,
               signing_key=signing_key(args.signing_key_file))
