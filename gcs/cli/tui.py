"""``gcs tui``: the terminal ground station (``gcs.tui``), loaded only when asked for."""

from __future__ import annotations

from flightplan.extras import missing_extra

from ..link.urls import check_port_free
from .common import InputError


def cmd_tui(args) -> int:
    """Open the Textual app on ``args.connect`` (or serve it in a browser with ``--web``)."""
    from .connect import signing_key

    key = signing_key(args.signing_key_file)          # a bad key file: exit 2 before serving
    if args.web is not None:
        if (missing := missing_extra("web")) is not None:
            raise InputError(f"--web: {missing}")
        from ..tui.web import serve
        try:
            return serve(args.input, args.connect, args.sysid, args.tlog, args.web,
                         host=args.web_host, signing_key_file=args.signing_key_file)
        except ValueError as exc:
            raise InputError(str(exc)) from None
    check_port_free(args.connect)
    from ..tui import run

    return run(args.input, args.connect, args.sysid, args.tlog, signing_key=key)
