"""The plan's settings checked against the connected vehicle's own param ranges (its component
metadata, ``VehicleLink.param_metadata``), before it is uploaded or flown."""

from __future__ import annotations

from ..link.vehicle import VehicleLink
from ..plan import Mission


class OutOfRange(ValueError):
    """A setting of the plan lies outside the vehicle's range (bad input: the plan must be
    changed, not flown)."""


def check_vehicle_ranges(link: VehicleLink, mission: Mission) -> list[str]:
    """Check the plan's settings against the vehicle's own param metadata; OutOfRange naming
    the setting, the param and the vehicle's range. Without metadata the table's check (at
    load) stands, silently. Returns the notes of what was done.

    A file's planning speed outside the vehicle range (``ItemSource.speed_mps``: a plan made
    for another vehicle type, previewed at the nearest speed in range) is checked here, and
    only here: refused if it lies outside this vehicle's range (its metadata, else the
    navigation param table's, PX4's), else flown at the nearest speed the plan model takes."""
    from flightplan.component_metadata import bounds_of

    from ..formats.qgc_plan import clamp_speed

    notes: list[str] = []
    meta = link.param_metadata()
    bounds = bounds_of(meta) if meta else None
    src = mission.source
    if src is not None and src.speed_mps is not None and \
            mission.settings.v_cr_mps == clamp_speed(src.speed_mps)[0]:
        try:
            mission.settings._replace(v_cr_mps=src.speed_mps).checked(bounds)
        except ValueError as exc:
            whose = ("the vehicle's own range (its param metadata)" if meta else
                     "the vehicle range (the vehicle offers no param metadata: PX4's)")
            raise OutOfRange(f"the plan's planning speed {src.speed_mps:g} m/s (a plan made "
                             f"for another vehicle type?): {exc}: outside {whose}") from None
        notes.append(f"the plan's speed {src.speed_mps:g} m/s is within the vehicle's range "
                     f"but not the plan model's: flown at {mission.settings.v_cr_mps:g} m/s")
    if not meta:
        return notes
    try:
        mission.check(bounds=bounds)
    except ValueError as exc:
        raise OutOfRange(f"{exc}: outside the vehicle's own range (its param metadata)") \
            from None
    return notes
