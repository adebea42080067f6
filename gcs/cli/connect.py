"""Opening the vehicle link for a subcommand: refused with one line when its local port is
busy (``gcs.link.urls.check_port_free``) or its device cannot be opened, before anything waits."""

from __future__ import annotations

from ..link.errors import LinkError
from ..link.urls import check_port_free
from ..link.vehicle import VehicleLink


def open_link(args, tlog: str | None = None) -> VehicleLink:
    """The link of ``args.connect`` to ``args.sysid``, connected within ``args.timeout`` s;
    LinkError (exit 3) if the port is busy, the device does not open or no vehicle answers."""
    check_port_free(args.connect)
    link = VehicleLink(args.connect, target_sysid=args.sysid, tlog=tlog)
    try:
        link.connect(args.timeout)
    except LinkError:
        link.close()
        raise
    return link
