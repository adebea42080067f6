"""What the mission file formats share: the extension table, ``load`` / ``save`` by
extension (atomic writes), the one error type, the file formats' default settings and the
settings a format cannot hold.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

from flightplan.mission import TERRAIN_FRAMES, MissionItem, latlon_given
from flightplan.settings import SETTING_PARAM, NavigatorSettings

from ..plan.items import GLOBAL_FRAMES, ItemSource, is_nav
from ..plan.mission import Mission
from ..plan.settings import PLAN_DEFAULTS, PLAN_KEYS

__all__ = ["EXTENSIONS", "FILE_DEFAULTS", "MissionFileError", "first_position", "load",
           "save", "settings_dropped", "stand_in_home", "wnum"]

EXTENSIONS: dict[str, str] = {
    ".toml": "toml", ".plan": "plan", ".waypoints": "wpl", ".txt": "wpl",
    ".mission": "mission",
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
    """Read a mission file (format by extension).  ``home`` (lat, lon, alt AMSL, the
    command line's ``--home``) stands in for a home the file does not give: a WPL row 0 or
    a .plan home at 0, 0, a null home altitude, a fence or rally list (which have none)."""
    from . import mavproxy_fence, qgc_plan, toml_plan, wpl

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
            return qgc_plan.loads_plan(text, p.stem, home)
        if kind == "mission":
            return qgc_plan.loads_mission(text, p.stem, home)
        if mavproxy_fence.legacy_kind(text) is not None:
            return mavproxy_fence.loads_legacy(text, p.stem, home)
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
    from .altitude_modes import losses as altitude_losses

    p = Path(path)
    kind = _kind(p)
    try:
        if kind == "toml":
            text = toml_plan.dumps_toml(mission)
            dropped = settings_dropped(mission, "TOML", PLAN_KEYS)
            dropped += altitude_losses(mission, "TOML")
            dropped += [f"normalised: {d}" for d in mission.normalisation()]
        elif kind == "plan":
            text, dropped = qgc_plan.dumps_plan(mission)
        elif kind == "mission":
            raise ValueError("QGroundControl's old .mission format is read, not written: "
                             "write .plan (QGroundControl's format since 2017)")
        else:
            text, dropped = wpl.dumps_wpl(mission)
        src = mission.source
        if kind == "toml" and src is not None and src.file_home is not None and \
                src.home_stand_in == mission.home:
            h = ", ".join(wnum(x) for x in mission.home)
            dropped.append(f"home: the file's own ({', '.join(wnum(x) for x in src.file_home)})"
                           f" not stored in TOML (it holds no unset home): written as the "
                           f"stand-in ({h})")
        if kind != "wpl" and src is not None and src.comments:
            dropped.append(f"comments: {len(src.comments)} comment block(s) of the WPL file "
                           f"not stored ({p.suffix} has no place for them)")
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


def first_position(items: Sequence[MissionItem]) -> tuple[int, float, float] | None:
    """(index, lat deg, lon deg) of the first item with a global position, or None."""
    for k, it in enumerate(items):
        if it.frame in GLOBAL_FRAMES + tuple(TERRAIN_FRAMES) and latlon_given(it) and \
                is_nav(it.command):
            return k, float(it.lat_deg), float(it.lon_deg)
    return None


def stand_in_home(file_home: tuple[float, ...], given: tuple[float, float, float] | None,
                  items: Sequence[MissionItem] = ()
                  ) -> tuple[tuple[float, float, float], str]:
    """The mission's home for a file whose home is ``file_home`` (lat, lon, alt AMSL; NaN
    for null; lat/lon 0, 0 = not set), and a note when something stood in for it: ``given``
    (``--home``) if the file gives none, else the first item with a position (at the file's
    altitude, or 0 m AMSL).  ValueError if nothing can."""
    lat, lon, alt = (float(x) for x in file_home)
    no_pos = math.isnan(lat) or math.isnan(lon) or (lat == 0.0 and lon == 0.0)
    if not no_pos and not math.isnan(alt):
        return (lat, lon, alt), ("" if given is None else
                                 "--home not used: the file gives its home")
    if given is not None:
        what = "no home position (0, 0)" if no_pos else "home altitude null"
        return given, f"{what}: --home stands in ({wnum(given[0])}, {wnum(given[1])}, " \
                      f"{wnum(given[2])} m AMSL)"
    alt0 = 0.0 if math.isnan(alt) else alt
    if not no_pos:
        return (lat, lon, 0.0), ("home altitude null (read as NaN, as QGroundControl "
                                 "does): 0 m AMSL stands in for it (give --home LAT,LON,ALT "
                                 "for the real one)")
    first = first_position(items)
    if first is None:
        if math.isnan(lat) or math.isnan(lon):
            raise ValueError("home position not set (null) and no item gives a position: "
                             "give --home LAT,LON,ALT")
        return (0.0, 0.0, alt0), ("home position not set (0, 0) and no item gives a position: "
                                  "kept at 0, 0 (give --home LAT,LON,ALT for the real one)")
    k, la, lo = first
    return (la, lo, alt0), (f"no home position (0, 0): item {k}'s position stands in "
                            f"({wnum(la)}, {wnum(lo)}, {wnum(alt0)} m AMSL; give --home "
                            "LAT,LON,ALT for the real one)")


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
