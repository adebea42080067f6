"""``gcs param`` and ``gcs command``: the vehicle's params, and single commands (arm, disarm,
takeoff, land, rtl, hold, mode), their values checked before the link opens."""

from __future__ import annotations

from ..link.constants import PX4_MODES
from .common import EXIT_FAILED, EXIT_OK, InputError, number
from .connect import open_link


def _show(name: str, value: int | float) -> str:
    return f"{name} = {value:g}" if isinstance(value, float) else f"{name} = {value}"


def _param_load(args) -> int:
    """Set every param of a QGroundControl or MAVProxy param file; each result is printed;
    exit 1 if the vehicle refused any (the others are set)."""
    from flightplan.param_file import ParamFileError, read_param_file

    from ..link.errors import ParamError

    if not args.name:
        raise InputError("param load: FILE is missing")
    try:
        entries = read_param_file(args.name)
    except ParamFileError as exc:
        raise InputError(f"param load: {exc}") from None
    refused = 0
    with open_link(args) as link:
        for e in entries:
            try:
                print(_show(e.name, link.param_set(e.name, e.value)))
            except ParamError as exc:
                refused += 1
                print(f"{e.name}: not set: {exc}")
    print(f"param load: {len(entries) - refused} of {len(entries)} params set from {args.name}")
    return EXIT_FAILED if refused else EXIT_OK


def _param_save(args) -> int:
    """Write every param of the vehicle to a QGroundControl .params file."""
    from flightplan.param_file import ParamEntry, write_param_file

    if not args.name:
        raise InputError("param save: FILE is missing")
    with open_link(args) as link:
        params = link.param_list()
        sysid = link.target_sysid
    entries = [ParamEntry(n, v) for n, v in params.items()]
    try:
        write_param_file(args.name, entries, sysid=sysid,
                         comment=f"gcs param save: vehicle {sysid}")
    except OSError as exc:
        raise InputError(f"param save: cannot write {args.name}: {exc.strerror}") from None
    print(f"param save: {len(entries)} params written to {args.name}")
    return EXIT_OK


def cmd_param(args) -> int:
    """List, get, set, load or save params."""
    if args.action == "load":
        return _param_load(args)
    if args.action == "save":
        return _param_save(args)
    value = None
    if args.action == "set":
        if not args.name or args.value is None:
            raise InputError("param set: NAME and VALUE are needed")
        value = number(args.value, "param set: VALUE")
    elif args.action == "get" and not args.name:
        raise InputError("param get: NAME is missing")
    with open_link(args) as link:
        if args.action == "list":
            params = link.param_list()
            for name, value in params.items():
                print(f"{name:<17} {value:g}" if isinstance(value, float) else
                      f"{name:<17} {value}")
        elif args.action == "get":
            value, _ = link.param_get(args.name)
            print(_show(args.name, value))
        else:
            assert value is not None
            print(_show(args.name, link.param_set(args.name, value)))
    return EXIT_OK


def cmd_command(args) -> int:
    """Send one command; bad values (a takeoff altitude, a mode name) are exit 2 first."""
    a = args.action
    alt = None
    if a == "takeoff" and args.arg is not None:
        alt = number(args.arg, "command takeoff: ALT (m above home)")
        if alt <= 0.0:
            raise InputError(f"command takeoff: ALT must be above home, > 0 m (got {args.arg})")
    elif a == "mode":
        if not args.arg:
            raise InputError("command mode: NAME is missing (e.g. HOLD, MISSION, OFFBOARD)")
        if args.arg.upper() not in PX4_MODES:
            raise InputError(f"command mode: unknown mode {args.arg!r}; one of "
                             f"{', '.join(sorted(PX4_MODES))}")
    elif args.arg is not None:
        raise InputError(f"command {a}: takes no argument (got {args.arg!r})")
    with open_link(args) as link:
        if a == "arm":
            link.arm(force=args.force)
        elif a == "disarm":
            link.disarm(force=args.force)
        elif a == "takeoff":
            link.wait_home(5.0)
            link.takeoff(alt)
        elif a == "land":
            link.land()
        elif a == "rtl":
            link.rtl()
        elif a == "hold":
            link.hold()
        elif a == "mode":
            link.set_mode(args.arg)
        print(f"{a}: accepted")
    return EXIT_OK
