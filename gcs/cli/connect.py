"""Opening the vehicle link for a subcommand: refused with one line when its local port is
busy (``gcs.link.urls.check_port_free``) or its device cannot be opened, before anything waits."""

from __future__ import annotations

import sys

from flightplan.signing import KeyFileError, load_key_file

from ..link.errors import LinkError
from ..link.urls import check_port_free
from ..link.vehicle import VehicleLink
from .common import InputError


def signing_key(path: str | None) -> bytes | None:
    """The key of ``--signing-key-file`` (None without one); InputError (exit 2) if unusable."""
    if not path:
        return None
    try:
        return load_key_file(path)
    except KeyFileError as exc:
        raise InputError(str(exc)) from exc


def open_link(args, tlog: str | None = None) -> VehicleLink:
    """The link of ``args.connect`` to ``args.sysid``, connected within ``args.timeout`` s;
    LinkError (exit 3) if the port is busy, the device does not open or no vehicle answers."""
    key = signing_key(getattr(args, "signing_key_file", None))
    check_port_free(args.connect)
    link = VehicleLink(args.connect, target_sysid=args.sysid, tlog=tlog, signing_key=key)
    try:
        link.connect(args.timeout)
    except LinkError:
        link.close()
        raise
    if key is None and link.signing.peer_signs:
        print(f"gcs: warning: vehicle {link.target_sysid} signs its messages (MAVLink 2 "
              "signing): without its key (--signing-key-file) it ignores this ground station",
              file=sys.stderr)
    return link
