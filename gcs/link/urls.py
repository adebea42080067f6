"""Connection URLs (pymavlink syntax): which bind a local port, which name a serial device, and
what a failure to open one means, in one line a user can act on."""

from __future__ import annotations

import errno
import re
import socket

from .errors import LinkError

#: URL schemes whose connection binds a local port: scheme -> (protocol, socket type)
LISTENING_SCHEMES: dict[str, tuple[str, int]] = {
    "udpin": ("UDP", socket.SOCK_DGRAM),
    "udp": ("UDP", socket.SOCK_DGRAM),          # pymavlink's udp: listens, like udpin:
    "tcpin": ("TCP", socket.SOCK_STREAM),
}
#: every scheme pymavlink knows; a URL with none of them and no ``host:port`` is a serial device
_SCHEMES = ("tcp", "tcpin", "udp", "udpin", "udpout", "udpbcast", "uds", "unix", "mcast", "ws",
            "wss", "wsserver", "csv")
_WINDOWS_PORT = re.compile(r"^COM\d+(,\d+)?$", re.IGNORECASE)


def listen_port(url: str) -> tuple[str, str, int] | None:
    """(protocol "UDP" / "TCP", host, port) of the local port ``url`` binds (``udpin:``,
    ``udp:``, ``tcpin:``), else None."""
    scheme, _, rest = url.partition(":")
    if scheme not in LISTENING_SCHEMES or ":" not in rest:
        return None
    host, _, port = rest.rpartition(":")
    try:
        return LISTENING_SCHEMES[scheme][0], host, int(port)
    except ValueError:
        return None


def serial_device(url: str) -> str | None:
    """The device of a serial URL (``/dev/ttyUSB0``, ``/dev/ttyACM0,57600``, ``COM3``), else
    None (a network URL or a log file)."""
    if _WINDOWS_PORT.match(url):
        return url.split(",", 1)[0]
    if url.partition(":")[0] in _SCHEMES or ":" in url:
        return None
    return url.split(",", 1)[0]


def check_port_free(url: str) -> None:
    """LinkError if another program already has the local port ``url`` binds.  pymavlink binds
    with SO_REUSEADDR, so a second ground station on a UDP port would share it silently and the
    two would split the vehicle's datagrams: a UDP probe bound without it fails instead.  A TCP
    probe keeps SO_REUSEADDR (a port in TIME_WAIT is free) and still fails on a listener."""
    where = listen_port(url)
    if where is None:
        return
    proto, host, port = where
    kind = LISTENING_SCHEMES[url.partition(":")[0]][1]
    probe = socket.socket(socket.AF_INET, kind)
    try:
        if kind == socket.SOCK_STREAM:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        probe.bind((host, port))
        if kind == socket.SOCK_STREAM:
            probe.listen(1)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise LinkError(f"{proto} port {port} ({url}) is already in use by another program "
                            "(another gcs, MAVProxy or QGroundControl?): stop it or use "
                            "another --connect port") from None
        if exc.errno == errno.EACCES:
            raise LinkError(f"{proto} port {port} ({url}) cannot be used: permission denied "
                            "(another program holds it exclusively, or it is below 1024)") \
                from None
        raise LinkError(f"cannot listen on {url}: {exc.strerror or exc}") from None
    finally:
        probe.close()


_SERIAL_WHY = {
    errno.ENOENT: "no such device (is it plugged in? e.g. --connect /dev/ttyUSB0,57600)",
    errno.ENODEV: "no such device (is it plugged in?)",
    errno.ENXIO: "no such device (is it plugged in?)",
    errno.EACCES: "permission denied (on Linux, join the dialout group)",
    errno.EPERM: "permission denied (on Linux, join the dialout group)",
    errno.EBUSY: "busy (another program has it open)",
}


def open_error(url: str, exc: BaseException) -> str:
    """One line saying why ``url`` could not be opened (pymavlink raised ``exc``)."""
    device = serial_device(url)
    if device is not None:
        if isinstance(exc, ImportError):
            return f"cannot open serial port {device}: pyserial is not installed"
        code = getattr(exc, "errno", None)
        if code in _SERIAL_WHY:
            return f"cannot open serial port {device}: {_SERIAL_WHY[code]}"
        if "configure port" in str(exc):
            return f"cannot open serial port {device}: not a serial device ({exc})"
        return f"cannot open serial port {device}: {getattr(exc, 'strerror', None) or exc}"
    where = listen_port(url)
    if where is not None and getattr(exc, "errno", None) == errno.EADDRINUSE:
        proto, _, port = where
        return f"{proto} port {port} ({url}) is already in use by another program"
    return f"cannot open {url!r}: {getattr(exc, 'strerror', None) or exc}"
