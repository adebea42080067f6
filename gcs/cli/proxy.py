"""``gcs proxy``: the lossy UDP proxy (``gcs.netem``) between a ground station and a vehicle,
until Ctrl-C or SIGTERM; then its counts. ``--up-*`` flags impair ground station -> vehicle,
``--down-*`` vehicle -> ground station, the plain flags both; ``--client`` says which of the two
sends to the listen port (the other is at ``--to``)."""

from __future__ import annotations

import signal
import time

from ..netem import DirectionStats, Impairment, LossyProxy
from .common import EXIT_OK, InputError, number

#: (flag stem, Impairment field, unit factor to the field's unit, what it is)
IMPAIRMENTS = (
    ("loss", "loss", 1.0, "probability a datagram is dropped"),
    ("duplicate", "duplicate", 1.0, "probability a datagram is sent twice"),
    ("reorder", "reorder", 1.0, "probability a datagram is overtaken by the next"),
    ("delay-ms", "delay_s", 1e-3, "added delay in ms"),
    ("jitter-ms", "jitter_s", 1e-3, "uniform +- jitter on the delay in ms"),
    ("truncate", "truncate", 1.0, "probability a datagram is cut short"),
    ("corrupt", "corrupt", 1.0, "probability 1-3 bytes of a datagram are changed"),
)
CLIENTS = ("gcs", "vehicle")
COUNTS = ("received", "forwarded", "dropped", "duplicated", "reordered", "truncated",
          "corrupted", "unroutable", "send_errors")


def add_arguments(sp) -> None:
    """The flags of ``gcs proxy`` (numbers as text: ``cmd_proxy`` checks them, exit 2)."""
    sp.add_argument("--listen", required=True, metavar="PORT",
                    help="UDP port the client sends to")
    sp.add_argument("--listen-host", default="127.0.0.1", metavar="HOST",
                    help="address of the listen port (default 127.0.0.1; 0.0.0.0 for all)")
    sp.add_argument("--to", required=True, metavar="HOST:PORT", help="the other endpoint")
    sp.add_argument("--client", choices=CLIENTS, default="gcs",
                    help="who sends to --listen: the ground station (default; the vehicle "
                    "is at --to) or the vehicle (the ground station listens at --to)")
    sp.add_argument("--seed", default="0", metavar="N", help="random seed (default 0)")
    for stem, _, _, what in IMPAIRMENTS:
        sp.add_argument(f"--{stem}", default=None, metavar="X", help=f"{what}, both ways")
        sp.add_argument(f"--up-{stem}", default=None, metavar="X",
                        help="ground station -> vehicle only")
        sp.add_argument(f"--down-{stem}", default=None, metavar="X",
                        help="vehicle -> ground station only")


def _port(text: str, what: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise InputError(f"{what}: port must be a whole number (got {text!r})") from None
    if not 0 < port < 65536:
        raise InputError(f"{what}: port out of range 1..65535 (got {port})")
    return port


def parse_target(text: str) -> tuple[str, int]:
    """HOST:PORT of ``--to``, else InputError."""
    host, sep, port = text.rpartition(":")
    if not sep or not host:
        raise InputError(f"--to: expected HOST:PORT (got {text!r})")
    return host, _port(port, "--to")


def impairments(args) -> tuple[Impairment, Impairment]:
    """(ground station -> vehicle, vehicle -> ground station) from the flags; InputError on a
    bad value."""
    out = []
    for way in ("up", "down"):
        values = {}
        for stem, name, factor, _ in IMPAIRMENTS:
            attr = stem.replace("-", "_")
            text = getattr(args, f"{way}_{attr}")
            flag = f"--{way}-{stem}"
            if text is None:
                text, flag = getattr(args, attr), f"--{stem}"
            if text is None:
                continue
            values[name] = number(text, flag) * factor
            if name.endswith("_s") and values[name] < 0:
                raise InputError(f"{flag} must be >= 0 (got {text!r})")
            if not name.endswith("_s") and not 0.0 <= values[name] <= 1.0:
                raise InputError(f"{flag} must be a probability in 0..1 (got {text!r})")
        out.append(Impairment(**values))
    return out[0], out[1]


def format_counts(label: str, s: DirectionStats) -> str:
    """One line of a direction's counts."""
    return f"{label}: " + ", ".join(f"{k.replace('_', ' ')} {getattr(s, k)}" for k in COUNTS)


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def cmd_proxy(args) -> int:
    """Run the proxy until Ctrl-C (or SIGTERM), then print both directions' counts."""
    listen = _port(args.listen, "--listen")
    target = parse_target(args.to)
    try:
        seed = int(args.seed)
    except ValueError:
        raise InputError(f"--seed must be a whole number (got {args.seed!r})") from None
    gcs_to_vehicle, vehicle_to_gcs = impairments(args)
    client_is_gcs = args.client == "gcs"
    up, down = ((gcs_to_vehicle, vehicle_to_gcs) if client_is_gcs
                else (vehicle_to_gcs, gcs_to_vehicle))
    try:
        proxy = LossyProxy(listen, target, up=up, down=down, seed=seed,
                           listen_host=args.listen_host)
    except OSError as exc:
        raise InputError(f"cannot open {args.listen_host}:{listen} or reach {args.to}: "
                         f"{exc.strerror or exc}") from None
    print(f"gcs proxy: {args.listen_host}:{proxy.port} ({args.client}) <-> "
          f"{target[0]}:{target[1]} (from port {proxy.target_side_port}), seed {seed}; "
          "Ctrl-C stops", flush=True)
    # a shell starts background jobs with SIGINT ignored: stop on it (and SIGTERM) anyway
    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        with proxy:
            while True:
                time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    st = proxy.stats()
    to_vehicle, to_gcs = (st.up, st.down) if client_is_gcs else (st.down, st.up)
    print(format_counts("ground station -> vehicle", to_vehicle))
    print(format_counts("vehicle -> ground station", to_gcs))
    return EXIT_OK
