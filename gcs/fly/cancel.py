"""Leaving an interrupted flight's vehicle in a safe, stated mode (``gcs fly --on-cancel``)."""

from __future__ import annotations

from ..link.constants import M
from ..link.errors import CommandError, LinkError
from ..link.vehicle import VehicleLink

#: what ``gcs fly`` does with a vehicle in the air when the flight is interrupted (Ctrl-C)
ON_CANCEL = ("hold", "rtl", "land", "none")


def cancel_flight(link: VehicleLink, on_cancel: str = "hold", wall_s: float = 5.0) -> str:
    """Leave an interrupted flight's vehicle in a safe, stated mode: HOLD (PX4 AUTO.LOITER),
    RTL, LAND, or as it is (``none``).  Returns what was done, for the flight's reason; never
    raises for a vehicle that refuses or is gone (it says so instead)."""
    if on_cancel not in ON_CANCEL:
        raise ValueError(f"on_cancel: one of {', '.join(ON_CANCEL)} (got {on_cancel!r})")
    s = link.state
    if not s.armed:
        return "the vehicle is disarmed"
    if on_cancel == "none":
        return f"the vehicle was left as it was (armed, {s.mode}; --on-cancel none)"
    want = {"hold": "HOLD", "rtl": "RTL", "land": "LAND"}[on_cancel]
    try:
        {"hold": link.hold, "rtl": link.rtl, "land": link.land}[on_cancel]()
        link.wait_until(lambda st: st.mode == want, wall_s=wall_s,
                        what=f"the vehicle to switch to {want}")
    except (CommandError, LinkError) as exc:
        return f"could not put the vehicle in {want} ({exc}); it is in {link.state.mode}"
    return f"the vehicle was put in {want}" + (" (armed, in the air)" if link.state.armed
                                               and link.state.landed_state
                                               != M.MAV_LANDED_STATE_ON_GROUND else "")
