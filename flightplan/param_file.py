"""Parameter files, as QGroundControl and MAVProxy save them.

QGroundControl (``.params``): ``#`` comment lines, then one tab-separated line per param:
``sysid  compid  NAME  VALUE  TYPE`` (TYPE: MAV_PARAM_TYPE, 6 INT32, 9 REAL32).
MAVProxy (``param save``): ``NAME VALUE`` per line. Both are read; QGroundControl's is
written. Both sides use this: the simulator's ``tune`` writes the file, ``vehicle-sim
--param-file`` and ``gcs param load`` read it, and skip (``split_known``) the params the
vehicle does not have, as QGroundControl does with a file from another vehicle.
"""

from __future__ import annotations

import os
import re
import struct
from collections.abc import Collection, Iterable
from dataclasses import dataclass
from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink

from . import checks

__all__ = ["ParamEntry", "ParamFileError", "read_param_file", "write_param_file", "split_known",
           "same_value", "MAV_PARAM_TYPE_INT32", "MAV_PARAM_TYPE_REAL32"]

#: the MAV_PARAM_TYPE values PX4 uses
MAV_PARAM_TYPE_INT32 = mavlink.MAV_PARAM_TYPE_INT32
MAV_PARAM_TYPE_REAL32 = mavlink.MAV_PARAM_TYPE_REAL32
_NAME = re.compile(r"^[A-Za-z0-9_]{1,16}$")


class ParamFileError(ValueError):
    """A param file that cannot be read; the message names the file, the line and why."""


@dataclass(frozen=True)
class ParamEntry:
    """One param of a file: its name, value and MAV_PARAM_TYPE (None: the file did not say)."""

    name: str
    value: float | int
    type: int | None = None


def _value(text: str, ptype: int | None, where: str) -> float | int:
    try:
        v = checks.finite(f"{where}: value", text)
    except ValueError as exc:
        raise ParamFileError(str(exc)) from None
    if ptype == MAV_PARAM_TYPE_INT32:
        if v != int(v):
            raise ParamFileError(f"{where}: value {text!r} of an INT32 param is not an integer")
        return int(v)
    return v


def read_param_file(path: str | Path) -> list[ParamEntry]:
    """The params of a QGroundControl or MAVProxy param file, in file order;
    ParamFileError naming the line of the first fault."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ParamFileError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ParamFileError(f"{p}: cannot read ({exc})") from None
    out: list[ParamEntry] = []
    seen: set[str] = set()
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        where = f"{p}:{n}"
        cols = line.split()
        if len(cols) == 5:
            _, _, name, value, type_text = cols
            try:
                ptype = int(type_text)
            except ValueError:
                raise ParamFileError(f"{where}: type {type_text!r} is not a MAV_PARAM_TYPE "
                                     "number") from None
            if ptype not in (MAV_PARAM_TYPE_INT32, MAV_PARAM_TYPE_REAL32):
                raise ParamFileError(f"{where}: type {ptype} is not INT32 (6) or REAL32 (9)")
        elif len(cols) == 2:
            (name, value), ptype = cols, None
        else:
            raise ParamFileError(f"{where}: expected 'sysid compid NAME VALUE TYPE' "
                                 "(QGroundControl) or 'NAME VALUE' (MAVProxy)")
        if not _NAME.match(name):
            raise ParamFileError(f"{where}: {name!r} is not a param name (1-16 letters, "
                                 "digits, _)")
        if name in seen:
            raise ParamFileError(f"{where}: {name} is given twice")
        seen.add(name)
        out.append(ParamEntry(name, _value(value, ptype, where), ptype))
    if not out:
        raise ParamFileError(f"{p}: holds no params")
    return out


def same_value(a: float | int, b: float | int) -> bool:
    """Whether two param values are the same on the wire (as float32: a REAL32 read back
    from a vehicle is the float32 of what a file holds)."""
    try:
        return struct.pack("<f", float(a)) == struct.pack("<f", float(b))
    except (OverflowError, struct.error):
        return a == b


def split_known(entries: Iterable[ParamEntry], have: Collection[str]
                ) -> tuple[list[ParamEntry], list[str]]:
    """(the entries of the params in ``have``, in file order; the names of the others): a
    file saved from another vehicle (a PX4 one: ~1000 params) holds many a vehicle lacks,
    which are skipped, not an error, as QGroundControl skips them on load."""
    known: list[ParamEntry] = []
    unknown: list[str] = []
    for e in entries:
        if e.name in have:
            known.append(e)
        else:
            unknown.append(e.name)
    return known, unknown


def write_param_file(path: str | Path, entries: list[ParamEntry], *, sysid: int = 1,
                     compid: int = 1, comment: str = "") -> Path:
    """Write ``entries`` in QGroundControl's format (atomically: temp file, fsync, rename)."""
    p = Path(path)
    lines = [f"# {c}" for c in comment.splitlines()] if comment else []
    lines.append("# Vehicle-Id Component-Id Name Value Type")
    for e in entries:
        ptype = e.type if e.type is not None else (
            MAV_PARAM_TYPE_INT32 if isinstance(e.value, int) else MAV_PARAM_TYPE_REAL32)
        value = str(int(e.value)) if ptype == MAV_PARAM_TYPE_INT32 else repr(float(e.value))
        lines.append(f"{sysid}\t{compid}\t{e.name}\t{value}\t{ptype}")
    tmp = p.with_name(p.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, p)
    return p
