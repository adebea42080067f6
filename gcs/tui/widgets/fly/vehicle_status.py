"""Vehicle status: mode, armed, landed state, GPS, battery, estimator, pre-arm, and the
link's recent loss rate and retries (``gcs.link.quality``; QGroundControl's "Loss rate")."""

from __future__ import annotations

import math

from gcs.link import VehicleState
from gcs.link.constants import LANDED_STATE_NAMES
from gcs.link.quality import LinkQuality

from ...session import Extras
from ..text_panel import TextPanel

FIX = {0: "no GPS", 1: "no fix", 2: "2D", 3: "3D", 4: "DGPS", 5: "RTK float", 6: "RTK fix"}


def _ok(flag: bool) -> str:
    return "[green]ok[/]" if flag else "[red]FAIL[/]"


def link_text(q: LinkQuality | None) -> tuple[str, str]:
    """The panel's link lines: the loss rate over the recent window (red above 10 %) and
    the retries the link had to make; "—" without a link or before any frame."""
    if q is None:
        return "Loss     —", "Retries  —"
    pct = q.recent_loss_pct
    if math.isfinite(pct):
        loss = f"{pct:.1f} % ({q.window_s:g} s)"
        if pct > 10.0:
            loss = f"[b red]{loss}[/]"
    else:
        loss = "—"
    return f"Loss     {loss}", f"Retries  {q.retries_total}"


def status_text(s: VehicleState, x: Extras, q: LinkQuality | None = None) -> str:
    """The status panel's lines for snapshot ``s`` and link figures ``q``."""
    batt = f"{s.battery_remaining * 100:.0f} %" if math.isfinite(s.battery_remaining) else "—"
    sats = f", {x.satellites} sat" if x.satellites >= 0 else ""
    mission = (f"{s.mission_seq + 1}/{s.mission_total}" if s.mission_total else "none")
    armed = "[b red]ARMED[/]" if s.armed else "disarmed"
    return "\n".join([
        f"Mode     [b]{s.mode}[/]",
        f"Armed    {armed}",
        f"Landed   {LANDED_STATE_NAMES.get(s.landed_state, s.landed_state)}",
        f"GPS      {FIX.get(x.fix_type, x.fix_type)}{sats}",
        f"Battery  {batt}",
        f"Estim.   {_ok(s.health_ok)}",
        f"Pre-arm  {'[dim]armed[/]' if s.armed else _ok(s.prearm_ok)}",
        f"Mission  item {mission}",
        *link_text(q),
    ])


class VehicleStatus(TextPanel):
    """The status panel of the fly view."""

    def show(self, s: VehicleState, x: Extras, q: LinkQuality | None = None) -> None:
        self.show_text(status_text(s, x, q))
