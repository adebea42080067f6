"""Mission files: the project's TOML (``toml_plan``), QGroundControl .plan (``qgc_plan``, with
its complex items in ``qgc_complex``) and QGC WPL 110 (``wpl``, .waypoints / .txt).

``load(path) -> Mission`` and ``save(mission, path) -> list[str]`` (what the format could not
hold) choose the format by the file's extension (``common``).  Every error is a
``MissionFileError`` (a ValueError) whose message starts with the file name and names the
segment or item and the field, e.g. ``missions/x.toml: segment 2 (line): unknown field
'speed' (did you mean v_cr_mps?)``.  Segment and item indices count from 0.  Settings a file
does not give are ``FILE_DEFAULTS``: the navigation params' defaults with a take-off
altitude of 10 m above home.
"""

from .common import EXTENSIONS, FILE_DEFAULTS, MissionFileError, load, save
from .toml_plan import dumps_toml, loads_toml

__all__ = ["MissionFileError", "EXTENSIONS", "FILE_DEFAULTS", "load", "save", "dumps_toml",
           "loads_toml"]
