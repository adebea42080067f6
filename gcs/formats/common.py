"""What the mission file formats share: the extension table, ``load`` / ``save`` by
extension (atomic writes), the one error type, the file formats' default settings and the
settings a format cannot hold.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from flightplan.settings import SETTING_PARAM, NavigatorSettings

from ..plan.items import ItemSource
from ..plan.mission import Mission
from ..plan.settings import PLAN_DEFAULTS, PLAN_KEYS

__all__ = ["EXTENSIONS", "FILE_DEFAULTS", "MissionFileError", "load", "save",
           "settings_dropped", "wnum"]

EXTENSIONS: dict[str, str] = {
    ".toml": "toml", ".plan": "plan", ".waypoints": "wpl", ".txt": "wpl",
}

#: the settings of a file that does not give them: the navigation params' defaults, but a
#: take-off altitude of 10 m above home (the TOML format's default since its first version;
#: .plan and WPL files, which hold no take-off altitude, are previewed with it too); the
#: plans' own defaults (``gcs.plan.settings.PLAN_DEFAULTS``)
FILE_DEFAULTS: NavigatorSettings = PLAN_DEFAULTS


class MissionFileError(ValueError):
    """A mission file could not be read or written; the message names the file, the
    segment / item and the field."""


def _kind(path: Path) -> str:
    k = EXTENSIONS.get(path.suffix.lower())
    if k is None:
        raise MissionFileError(
            f"{path}: unknown mission file extension {path.suffix or '(none)'!r} "
            f"(one of {', '.join(EXTENSIONS)})")
    return k


def load(path: str | os.PathLike[str], home: tuple[float, float, float] | None = None
         ) -> Mission:
    """Read a mission file (format by extension).  ``home`` (lat, lon, alt AMSL) is used
    only when a WPL file's row 0 has no home position (0, 0)."""
    from . import qgc_plan, toml_plan, wpl

    p = Path(path)
    kind = _kind(p)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise MissionFileError(f"{p}: cannot read: {e}") from None
    try:
        if kind == "toml":
            return toml_plan.loads_toml(text, name_hint=p.stem)
        if kind == "plan":
            return qgc_plan.loads_plan(text, p.stem)
        return wpl.loads_wpl(text, p.stem, home)
    except ValueError as e:
        raise MissionFileError(f"{p}: {e}") from None
    except (TypeError, KeyError, IndexError, AttributeError, ArithmeticError,
            RecursionError) as e:  # pragma: no cover - a parser's bug: still one line
        raise MissionFileError(f"{p}: unexpected content ({type(e).__name__}: {e})") from None


def save(mission: Mission, path: str | os.PathLike[str]) -> list[str]:
    """Write ``mission`` (format by extension, atomically); returns what the format could
    not hold (human-readable strings; for TOML the normalisation of a file-read mission)."""
    from . import qgc_plan, toml_plan, wpl

    p = Path(path)
    kind = _kind(p)
    try:
        if kind == "toml":
            text = toml_plan.dumps_toml(mission)
            dropped = settings_dropped(mission, "TOML", PLAN_KEYS)
            dropped += [f"normalised: {d}" for d in mission.normalisation()]
        elif kind == "plan":
            text, dropped = qgc_plan.dumps_plan(mission)
        else:
            text, dropped = wpl.dumps_wpl(mission)
    except ValueError as e:
        raise MissionFileError(f"{p}: {e}") from None
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=p.name + ".", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.replace(tmp, p)
    except OSError as e:
        raise MissionFileError(f"{p}: cannot write: {e}") from None
    return dropped


def settings_dropped(m: Mission, fmt: str, keep: tuple[str, ...]) -> list[str]:
    """The settings of ``m`` that format ``fmt`` cannot hold (those not in ``keep`` that
    differ from the file default), each with where it goes instead."""
    out = []
    for key, v in m.settings._asdict().items():
        if key in keep or v == getattr(FILE_DEFAULTS, key):
            continue
        if key in PLAN_KEYS and key in SETTING_PARAM:
            how = f"set vehicle param {SETTING_PARAM[key].name}"
        elif key in PLAN_KEYS:
            how = "already in the waypoints' pass radius"
        elif key in SETTING_PARAM:
            how = f"a vehicle setting: its param {SETTING_PARAM[key].name}"
        else:
            how = "a vehicle setting"
        out.append(f"settings.{key} = {v!r} not stored in {fmt} ({how})")
    return out


def wnum(x: float) -> str:
    """A number as the item files write it: integers without a point, NaN as "nan"."""
    if x != x:
        return "nan"
    if float(x).is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(float(x))


def from_items(items: list, home: tuple[float, ...], name: str, settings: NavigatorSettings,
               fence: list | None = None, rally: list | None = None, fmt: str = "") -> Mission:
    """The mission of a file's items; it keeps them (``Mission.source``) so that an unedited
    mission is written and uploaded item for item."""
    h = (float(home[0]), float(home[1]), float(home[2]))
    m = Mission.from_items(items, h, name=name or "imported", settings=settings,
                           fence=fence or [], rally=rally or [], keep_items=True)
    assert isinstance(m.source, ItemSource)
    m.source.fmt = fmt
    return m
