"""``gcs tui --web PORT``: the same app in a browser, through textual-serve (each browser
session runs ``gcs tui`` in a terminal of its own). The page is ours (``webpage/``): its font
is served from here and its websocket address comes from the page's own origin, so a tablet on
the field network can use it when ``--web-host`` lets it in."""

from __future__ import annotations

import errno
import ipaddress
import shlex
import socket
import sys
from pathlib import Path

WEBPAGE_DIR = Path(__file__).resolve().parent / "webpage"
FONTS_DIR = WEBPAGE_DIR / "fonts"
DEFAULT_WEB_HOST = "127.0.0.1"


def tui_command(file: str | None, connect: str, sysid: int | None, tlog: str | None,
                signing_key_file: str | None = None) -> str:
    """The shell command textual-serve runs per session."""
    args = ["tui", "--connect", connect]
    if sysid is not None:
        args += ["--sysid", str(sysid)]
    if tlog:
        args += ["--tlog", tlog]
    if signing_key_file:
        args += ["--signing-key-file", signing_key_file]
    if file:
        args.append(file)
    code = "import sys; from gcs.cli import main; sys.exit(main(sys.argv[1:]))"
    return " ".join(shlex.quote(a) for a in [sys.executable, "-c", code, *args])


def is_loopback(host: str) -> bool:
    """True when every address ``host`` names is a loopback one (so only this machine can
    reach the server); a name that does not resolve is not loopback."""
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(host, None, proto=socket.IPPROTO_TCP)
    except OSError:
        return False
    return bool(infos) and all(ipaddress.ip_address(i[4][0]).is_loopback for i in infos)


def check_listen(host: str, port: int) -> None:
    """ValueError (one line) unless a TCP server can listen on ``host``:``port``."""
    if not 0 < port < 65536:
        raise ValueError(f"--web {port}: not a TCP port (1-65535)")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except OSError as exc:
        raise ValueError(f"--web-host {host}: cannot be resolved ({exc.strerror or exc})") \
            from None
    family, kind, proto, _, addr = infos[0]
    probe = socket.socket(family, kind, proto)
    try:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        probe.bind(addr)
        probe.listen(1)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise ValueError(f"--web {port}: TCP port {port} on {host} is already in use by "
                             "another program") from None
        raise ValueError(f"--web-host {host} --web {port}: cannot listen there "
                         f"({exc.strerror or exc})") from None
    finally:
        probe.close()


def exposure_warning(host: str, port: int) -> str | None:
    """The warning line for a server other machines can reach (None on loopback)."""
    if is_loopback(host):
        return None
    return (f"warning: --web-host {host} is not loopback: anyone who can reach port {port} "
            "can command the vehicle (the page has no login)")


def _server_class():
    from textual_serve.server import Server

    class GcsWebServer(Server):
        """textual-serve's server with our page (``webpage/app_index.html``: the template
        name its index handler renders) and the page's fonts under ``/font``."""

        async def _make_app(self):
            app = await super()._make_app()
            app.router.add_static("/font", FONTS_DIR, name="font")
            return app

    return GcsWebServer


def serve(file: str | None, connect: str, sysid: int | None, tlog: str | None, port: int,
          host: str = DEFAULT_WEB_HOST, signing_key_file: str | None = None) -> int:
    """Serve until interrupted (ValueError, one line, when it cannot listen)."""
    check_listen(host, port)
    warning = exposure_warning(host, port)
    if warning:
        print(f"gcs tui: {warning}", file=sys.stderr, flush=True)
    server = _server_class()(tui_command(file, connect, sysid, tlog, signing_key_file),
                             host=host, port=port, title="gcs", templates_path=WEBPAGE_DIR)
    server.serve()
    return 0
