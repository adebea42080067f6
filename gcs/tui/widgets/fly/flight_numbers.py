"""Flight figures: position, altitude, speeds, heading, tilt and the tracking error."""

from __future__ import annotations

import math

from gcs.link import VehicleState

from ...session import Extras, rel_ned
from ..text_panel import TextPanel


def _f(v: float, fmt: str = ".1f", unit: str = "") -> str:
    return f"{v:{fmt}}{unit}" if math.isfinite(v) else "—"


def numbers_text(s: VehicleState, x: Extras, error_now_m: float, error_mean_m: float) -> str:
    """The figures panel's lines."""
    n, e, _ = rel_ned(s)
    vn, ve, vd = s.local_vel
    return "\n".join([
        f"N/E      {_f(n)}/{_f(e)} m",
        f"Alt      {_f(s.rel_alt_m)} m",
        f"Gnd spd  {_f(math.hypot(vn, ve))} m/s",
        f"Vert spd {_f(-vd)} m/s",
        f"Heading  {_f(s.heading_deg, '.0f')}°",
        f"Tilt     {_f(x.tilt_deg)}°",
        f"Err now  {_f(error_now_m, '.2f')} m",
        f"Err mean {_f(error_mean_m, '.2f')} m",
    ])


class FlightNumbers(TextPanel):
    """The figures panel of the fly view."""

    def show(self, s: VehicleState, x: Extras, error_now_m: float, error_mean_m: float) -> None:
        self.show_text(numbers_text(s, x, error_now_m, error_mean_m))
