"""The top line of every view: link health, the vehicle shown, its mode, the link's signing
state and the tlog."""

from __future__ import annotations

from ..session import Session
from .text_panel import TextPanel


class LinkStatus(TextPanel):
    """Link health (connected / waiting / LOST / found again), sysid, mode, the signing
    state, vehicles."""

    def show(self, session: Session, transfer: tuple[str, int, int] | None = None) -> None:
        kind, text = session.link_status()
        s = session.state
        others = sorted(sid for sid in session.vehicles() if sid != s.sysid)
        parts = [f"● {text}"]
        if s.last_heartbeat_wall:
            parts.append(f"sysid {s.sysid}")
            parts.append(f"{s.mode}{' ARMED' if s.armed else ''}")
            q = session.link_quality()
            parts.append(f"signing {q.signing if q is not None else '—'}")
        if transfer is not None:
            what, done, total = transfer
            parts.append(f"{what} {done}/{total} (Esc cancels)")
        if others:
            parts.append("others " + ",".join(map(str, others)) + " (v: switch)")
        if session.tlog_path:
            parts.append(f"log {session.tlog_path}")
        cls = f"link-{kind}"
        if not self.has_class(cls):
            self.set_classes(cls)
        self.show_text("  │  ".join(parts))
