"""QGroundControl complex items (survey, corridor scan, structure scan) in a .plan file.

QGroundControl writes a complex item as one ``"type": "ComplexItem"`` object in
``mission.items``.  The transect-style ones (``complexItemType`` "survey", "CorridorScan")
keep the simple items they generated in ``TransectStyleComplexItem.Items`` (SimpleItem
objects: command, frame, params, autoContinue, doJumpId) and QGroundControl, loading a plan,
sends exactly those items (``TransectStyleComplexItem::_appendLoadedMissionItems``); they are
read here the same way, so the mission flies as QGroundControl would fly it.

A structure scan ("StructureScan") stores no items, only its polygon, layers and camera
settings (QGroundControl regenerates the items from them); it is refused with a message
saying so.  Other complex items (landing patterns) are refused by name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vehicle_sim.mission import MissionItem

__all__ = ["TRANSECT_KINDS", "complex_items"]

#: complexItemType values that hold their items in TransectStyleComplexItem.Items
TRANSECT_KINDS = ("survey", "CorridorScan")


def complex_items(where: str, raw: dict[str, Any], home: tuple[float, ...], first_seq: int,
                  parse_simple: Callable[[str, Any, int], tuple[MissionItem, int | None]]
                  ) -> list[MissionItem]:
    """The MAVLink items of one complex item, numbered from ``first_seq``; ValueError naming
    ``where`` and the field for anything that cannot be read."""
    kind = raw.get("complexItemType")
    if kind in TRANSECT_KINDS:
        inner = raw.get("TransectStyleComplexItem")
        if not isinstance(inner, dict):
            raise ValueError(f"{where}: TransectStyleComplexItem: missing (QGroundControl "
                             "stores the generated items there)")
        items = inner.get("Items")
        if not isinstance(items, list) or not items:
            raise ValueError(f"{where}: TransectStyleComplexItem.Items: must be a non-empty "
                             f"list of the generated items (got {items!r})")
        out = []
        for j, r in enumerate(items):
            it, _ = parse_simple(f"{where}: TransectStyleComplexItem.Items[{j}]", r,
                                 first_seq + j)
            out.append(it)
        return out
    if kind == "StructureScan":
        raise ValueError(f"{where}: a structure scan stores no mission items in the .plan "
                         "(QGroundControl regenerates them from its polygon and camera "
                         "settings); upload it from QGroundControl or save the mission from "
                         "the vehicle (gcs download) first")
    raise ValueError(f"{where}: complex item {kind!r} is not supported (only "
                     f"{', '.join(repr(k) for k in TRANSECT_KINDS)}: their stored items)")
