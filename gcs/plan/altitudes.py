"""Altitude modes an item file gave its items (QGroundControl's), kept with the items.

QGroundControl's ``AltMode`` numbers (src/QmlControls/QGroundControlQmlGlobal.h), as a
.plan item's ``AltitudeMode`` key gives them:

* 1 relative: frame GLOBAL_RELATIVE_ALT (3), ``Altitude`` m above home = param7;
* 2 AMSL: frame GLOBAL (0), ``Altitude`` m AMSL = param7;
* 3 calc above terrain: frame GLOBAL (0); ``Altitude`` is the height above terrain and
  QGroundControl computes the AMSL altitude from its terrain data into param7 and
  ``AMSLAltAboveTerrain`` (both null while it has none; QGroundControl does not upload such
  a plan).  The vehicle flies the AMSL param7;
* 4 terrain frame: frame GLOBAL_TERRAIN_ALT (10), ``Altitude`` = param7 m above terrain; a
  vehicle needs terrain data to fly it (PX4 refuses the frame, and so does vehicle-sim).

0 (mixed) is a plan-wide mode only, 5 (none) a distance unrelated to the ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flightplan import mission
from flightplan.checks import fmt_number as fmt

__all__ = ["ALT_MODE_AMSL", "ALT_MODE_CALC_ABOVE_TERRAIN", "ALT_MODE_RELATIVE",
           "ALT_MODE_TERRAIN_FRAME", "MODE_NAMES", "ItemAltitude", "mode_of_frame"]

ALT_MODE_MIXED = 0
ALT_MODE_RELATIVE = 1
ALT_MODE_AMSL = 2
ALT_MODE_CALC_ABOVE_TERRAIN = 3
ALT_MODE_TERRAIN_FRAME = 4
ALT_MODE_NONE = 5
MODE_NAMES = {ALT_MODE_MIXED: "mixed", ALT_MODE_RELATIVE: "relative", ALT_MODE_AMSL: "AMSL",
              ALT_MODE_CALC_ABOVE_TERRAIN: "calc above terrain",
              ALT_MODE_TERRAIN_FRAME: "terrain frame", ALT_MODE_NONE: "none"}
_REFERENCE = {ALT_MODE_RELATIVE: "above home", ALT_MODE_AMSL: "AMSL",
              ALT_MODE_CALC_ABOVE_TERRAIN: "above terrain",
              ALT_MODE_TERRAIN_FRAME: "above terrain"}


@dataclass(frozen=True)
class ItemAltitude:
    """An item's altitude mode as its file gave it: ``mode`` (QGroundControl's
    ``AltitudeMode``), ``altitude_m`` (``Altitude``: m above home, AMSL or above terrain by
    the mode; NaN for null) and ``amsl_above_terrain_m`` (``AMSLAltAboveTerrain``, m AMSL;
    NaN for null)."""

    mode: int
    altitude_m: float
    amsl_above_terrain_m: float

    @property
    def above_terrain(self) -> bool:
        """True for the two terrain modes (3 and 4)."""
        return self.mode in (ALT_MODE_CALC_ABOVE_TERRAIN, ALT_MODE_TERRAIN_FRAME)

    def describe(self) -> str:
        """"QGroundControl altitude mode 'calc above terrain' (30 m above terrain)"."""
        h = ("no altitude" if math.isnan(self.altitude_m) else
             f"{fmt(self.altitude_m)} m {_REFERENCE.get(self.mode, '')}".strip())
        return f"QGroundControl altitude mode {MODE_NAMES[self.mode]!r} ({h})"


def mode_of_frame(frame: int) -> int | None:
    """The altitude mode QGroundControl gives an item of MAVLink ``frame`` (None: the frame
    has no altitude)."""
    if frame in (mission.MAV_FRAME_GLOBAL, mission.MAV_FRAME_GLOBAL_INT):
        return ALT_MODE_AMSL
    if frame in (mission.MAV_FRAME_GLOBAL_RELATIVE_ALT, mission.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                 mission.MAV_FRAME_LOCAL_NED):
        return ALT_MODE_RELATIVE
    if frame in mission.TERRAIN_FRAMES:
        return ALT_MODE_TERRAIN_FRAME
    return None
