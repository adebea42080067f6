"""``gcs param`` and ``gcs command``: the vehicle's params, and single commands (arm, disarm,
takeoff, land, rtl, hold, mode), their values checked before the link opens."""

from __future__ import annotations

import sys

from ..link.constants import PX4_MODES
from .common import EXIT_FAILED, EXIT_OK, InputError, number
from .connect import open_link


def _show(name: str, value: int | float) -> str:
    return f"{name} = {value:g}" if isinstance(value, float) else f"{name} = {value}"


def _param_load(args) -> int:
    """Set the params of a QGroundControl or MAVProxy param file, as QGroundControl loads one:
    params the vehicle does not have, or of another type, are skipped (one warning line
    naming them), params that already hold the file's value are left alone; each set is
    printed; exit 1 if the vehicle refused any (the others are set)."""
    from flightplan.param_file import (
        MAV_PARAM_TYPE_INT32,
        MAV_PARAM_TYPE_REAL32,
        ParamFileError,
        read_param_file,
        same_value,
        split_known,
    )

    from ..link.errors import ParamError

    if not args.name:
        raise InputError("param load: FILE is missing")
    try:
        entries = read_param_file(args.name)
    except ParamFileError as exc:
        raise InputError(f"param load: {exc}") from None
    refused = unchanged = 0
    with open_link(args) as link:
        current = link.param_list()
        known, missing = split_known(entries, current)
        types = {n: MAV_PARAM_TYPE_INT32 if isinstance(v, int) else MAV_PARAM_TYPE_REAL32
                 for n, v in current.items()}
        mismatched = [e.name for e in known if e.type is not None and e.type != types[e.name]]
        if missing:
            print(f"gcs param load: warning: {len(missing)} params the vehicle does not have, "
                  f"skipped: {' '.join(missing)}", file=sys.stderr)
        if mismatched:
            print(f"gcs param load: warning: {len(mismatched)} params of another type on the "
                  f"vehicle, skipped: {' '.join(mismatched)}", file=sys.stderr)
        for e in known:
            if e.name in mismatched:
                continue
            if same_value(current[e.name], e.value):
                unchanged += 1
                continue
            try:
                print(_show(e.name, link.param_set(e.name, e.value, types[e.name])))
            except ParamError as exc:
                refused += 1
                print(f"{e.name}: not set: {exc}")
    n = len(known) - len(mismatched)
    print(f"param load: {n - refused} of {n} params the vehicle has set from {args.name} "
          f"({unchanged} already had the value; {len(missing) + len(mismatched)} skipped)")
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


def _bound(v: float | int | None) -> str:
    return "" if v is None else f"{v:g}"


def _param_show(args) -> int:
    """A param's value and the vehicle's metadata for it: type, default, range, units and
    description (a TRJ_/QT_ param's says "not in PX4")."""
    if not args.name:
        raise InputError("param show: NAME is missing")
    with open_link(args) as link:
        value, _ = link.param_get(args.name)
        meta = (link.param_metadata() or {}).get(args.name)
    print(_show(args.name, value))
    if meta is None:
        print("  (the vehicle gives no metadata for it)")
        return EXIT_OK
    print(f"  {meta.type}, default {_bound(meta.default)}, range [{_bound(meta.min)}, "
          f"{_bound(meta.max)}]{' ' + meta.units if meta.units else ''}")
    print(f"  {meta.description}")
    return EXIT_OK


def cmd_param(args) -> int:
    """List, get, set, show, load or save params."""
    if args.action == "load":
        return _param_load(args)
    if args.action == "save":
        return _param_save(args)
    if args.action == "show":
        return _param_show(args)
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
