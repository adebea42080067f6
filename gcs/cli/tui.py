"""``gcs tui``: the terminal ground station (``gcs.tui``), loaded only when asked for."""

from __future__ import annotations

from flightplan.extras import missing_extra

from ..link.urls import check_port_free
from .common import InputError


def cmd_tui(args) -> int:
    """Open the Textual app on ``args.connect`` (or serve it in a browser with ``--web``)."""
    if args.web is None:
        check_port_free(args.connect)
    elif (missing := missing_extra("web")) is not None:
        raise InputError(f"--web: {missing}")
    from ..tui import run
    from .connect import signing_key

    return run(args.input, args.connect, args.sysid, args.tlog, args.web,
               signing_key=signing_key(args.signing_key_file))
