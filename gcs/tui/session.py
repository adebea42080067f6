"""Where the TUI's telemetry comes from: a live ``VehicleLink`` (MAVLink on its own threads,
never the UI's event loop) or a fixed replay of recorded snapshots (tests, screenshots).

The UI polls ``Session.poll()`` at about 10 Hz: it reads the latest immutable
``VehicleState`` snapshot (lock-free), folds it into the ``History`` the plots and the map are
drawn from, and tracks the link's health (connected, lost, found again: ``gcs.link.liveness``'
display rule, with its hysteresis, per vehicle).
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field

from gcs.link import VehicleLink, VehicleState
from gcs.link.liveness import VehicleLiveness, Verdict, last_heard_wall
from gcs.link.quality import LinkQuality, LinkQualityMonitor

from .tracking import Reference, RunningMean

HISTORY = 6000                  # samples kept (10 minutes at 10 Hz)


@dataclass(frozen=True)
class Extras:
    """What the state snapshots do not carry, from GPS_RAW_INT and ATTITUDE."""

    fix_type: int = 0
    satellites: int = -1
    roll_rad: float = math.nan
    pitch_rad: float = math.nan

    @property
    def tilt_deg(self) -> float:
        """Angle between the body z axis and the vertical (deg)."""
        if not (math.isfinite(self.roll_rad) and math.isfinite(self.pitch_rad)):
            return math.nan
        c = math.cos(self.roll_rad) * math.cos(self.pitch_rad)
        return math.degrees(math.acos(max(-1.0, min(1.0, c))))


@dataclass
class Sample:
    """One history point: vehicle time (s), position NED from home (m), altitude above home
    (m), horizontal speed and desired speed (m/s), tracking error (m)."""

    t_s: float
    ned: tuple[float, float, float]
    alt_m: float
    speed_mps: float
    desired_mps: float
    error_m: float


@dataclass
class History:
    """The flown track and the plotted series of one vehicle."""

    samples: deque = field(default_factory=lambda: deque(maxlen=HISTORY))
    mean_error: RunningMean = field(default_factory=RunningMean)
    last_seq: int = -1


def rel_ned(s: VehicleState) -> tuple[float, float, float]:
    """The vehicle's position NED (m) from its home."""
    hn, he, hd = s.home_local_ned
    n, e, d = s.local_ned
    return (n - hn, e - he, d - hd)


def sample_of(s: VehicleState, ref: Reference | None) -> tuple[Sample, tuple | None]:
    """The history point of snapshot ``s`` and S_d (NED m) if known."""
    ned = rel_ned(s)
    vx, vy, _ = s.local_vel
    speed = math.hypot(vx, vy)
    sd = None
    desired = math.nan
    got = ref.desired(s.vehicle_time_s) if ref is not None else None
    if got is not None:
        pos, desired = got
        sd = tuple(float(x) for x in pos)
    elif all(math.isfinite(x) for x in s.sd_ned):
        hn, he, hd = s.home_local_ned
        sd = (s.sd_ned[0] - hn, s.sd_ned[1] - he, s.sd_ned[2] - hd)
    err = math.dist(sd, ned) if sd is not None and all(map(math.isfinite, ned)) else math.nan
    alt = s.rel_alt_m if math.isfinite(s.rel_alt_m) else -ned[2]
    return Sample(s.vehicle_time_s, ned, alt, speed, desired, err), sd


class Session:
    """Telemetry for the UI: the selected vehicle's snapshot, every vehicle's, their
    histories, and the link's health. Subclasses give the snapshots."""

    url = ""
    tlog_path: str | None = None
    #: the vehicle asked for (``--sysid``), None: the first autopilot heard
    asked_sysid: int | None = None

    def __init__(self) -> None:
        self.histories: dict[int, History] = {}
        self.reference: Reference | None = None
        self.sd_ned: tuple | None = None
        self.error_now_m = math.nan
        self.lost = False
        self.was_lost = False
        self.events: list[str] = []            # link events since the last poll
        self._liveness: dict[int, VehicleLiveness] = {}
        self._verdicts: dict[int, Verdict] = {}
        self._absent_said: int | None = None     # the absent vehicle already said so

    # to be given by subclasses
    @property
    def link(self) -> VehicleLink | None:
        return None

    @property
    def state(self) -> VehicleState:
        raise NotImplementedError

    def vehicles(self) -> dict[int, VehicleState]:
        raise NotImplementedError

    def extras(self, sysid: int) -> Extras:
        return Extras()

    def link_quality(self) -> LinkQuality | None:
        """The link figures of the vehicle shown (loss, retries, signing), lock-free; None
        without a link (a replay with no recorded figures)."""
        return None

    def now(self) -> float:
        return time.monotonic()

    def select(self, sysid: int) -> None:
        """Talk to and show vehicle ``sysid``."""

    def close(self) -> None:
        """Close the link."""

    # shared
    @property
    def sysid(self) -> int:
        return self.state.sysid

    def history(self, sysid: int | None = None) -> History:
        sid = self.sysid if sysid is None else sysid
        return self.histories.setdefault(sid, History())

    def set_reference(self, ref: Reference | None) -> None:
        """Measure the tracking error against ``ref`` from now on (a new running mean)."""
        self.reference = ref
        self.history().mean_error = RunningMean()

    def link_status(self) -> tuple[str, str]:
        """(kind, text): kind one of "none", "waiting", "ok", "lost", "found"."""
        s = self.state
        if self.link is None and not s.seq:
            return "none", "no link"
        if not s.last_heartbeat_wall:
            if self.asked_absent():
                return "waiting", f"no vehicle {self.asked_sysid} on {self.url}"
            return "waiting", f"waiting for a vehicle on {self.url}"
        verdict = self._verdicts.get(s.sysid)
        if verdict is None:                     # not polled yet: the rule without hysteresis
            verdict = VehicleLiveness().judge(s, self.now())
        if verdict.lost:
            return "lost", verdict.text
        if self.was_lost:
            return "found", "link found again"
        return "ok", "connected"

    def asked_absent(self) -> bool:
        """True when the vehicle asked for is not heard but others are (``v`` switches)."""
        return (self.asked_sysid is not None and not self.state.last_heartbeat_wall
                and any(sid != self.asked_sysid for sid in self.vehicles()))

    def poll(self) -> VehicleState:
        """Fold the newest snapshots into the histories; note link loss and recovery."""
        for sid, s in self.vehicles().items():
            h = self.history(sid)
            if s.seq == h.last_seq or not math.isfinite(s.local_ned[0]):
                continue
            h.last_seq = s.seq
            smp, sd = sample_of(s, self.reference if sid == self.sysid else None)
            h.samples.append(smp)
            if sid == self.sysid:
                self.sd_ned, self.error_now_m = sd, smp.error_m
                if s.armed:
                    h.mean_error.add(smp.error_m)
        s = self.state
        if s.last_heartbeat_wall:
            live = self._liveness.setdefault(s.sysid, VehicleLiveness())
            self._verdicts[s.sysid] = live.update(s, self.now())
        if self.asked_absent() and self._absent_said != self.asked_sysid:
            self._absent_said = self.asked_sysid
            heard = ", ".join(str(sid) for sid in sorted(self.vehicles()))
            self.events.append(f"vehicle {self.asked_sysid} is not on the link; heard: "
                               f"{heard} (v switches)")
        kind, _ = self.link_status()
        if kind == "lost" and not self.lost:
            self.lost = True
            self.events.append(f"vehicle {self.sysid}: link lost")
        elif kind in ("ok", "found") and self.lost:
            self.lost = False
            self.was_lost = True
            self.events.append(f"vehicle {self.sysid}: link found again")
        return self.state


class LiveSession(Session):
    """A live link: ``VehicleLink(url, sysid, tlog)`` opened at once; its reader, heartbeat
    and listener threads do all MAVLink work."""

    def __init__(self, url: str, sysid: int | None = None, tlog: str | None = None,
                 signing_key: bytes | None = None) -> None:
        super().__init__()
        self.url = url
        self.tlog_path = tlog
        self.asked_sysid = sysid
        self._root = VehicleLink(url, target_sysid=sysid, tlog=tlog, signing_key=signing_key)

        self._view = self._root
        self._extras: dict[int, Extras] = {}
        self._root.add_listener(self._on_message)

    def _on_message(self, msg) -> None:           # the link's listener thread
        t = msg.get_type()
        if t not in ("GPS_RAW_INT", "ATTITUDE"):
            return
        sid = msg.get_srcSystem()
        old = self._extras.get(sid, Extras())
        if t == "GPS_RAW_INT":
            new = Extras(msg.fix_type, msg.satellites_visible if msg.satellites_visible != 255
                         else -1, old.roll_rad, old.pitch_rad)
        else:
            new = Extras(old.fix_type, old.satellites, msg.roll, msg.pitch)
        self._extras = {**self._extras, sid: new}

    @property
    def link(self) -> VehicleLink:
        return self._view

    @property
    def state(self) -> VehicleState:
        return self._view.state

    def vehicles(self) -> dict[int, VehicleState]:
        return self._root.vehicles()

    def extras(self, sysid: int) -> Extras:
        return self._extras.get(sysid, Extras())

    def link_quality(self) -> LinkQuality:
        return self._root.quality.snapshot(self.sysid)

    def select(self, sysid: int) -> None:
        self._view = self._root.vehicle(sysid)
        self.asked_sysid = sysid
        self.reference = None
        self.was_lost = self.lost = False

    def close(self) -> None:
        self._root.close()


class ReplaySession(Session):
    """A fixed replay: ``frames`` (snapshots of one or more vehicles, oldest first) are folded
    into the histories at once; the last frame of each vehicle is its state. The clock stands
    ``age_s`` after the last frame heard, so nothing depends on the wall clock.  ``quality``:
    the replay's link figures (a ``LinkQualityMonitor`` fed by whoever replays frames), or
    None: a replay has no link, its figures show as "—"."""

    def __init__(self, frames: list[VehicleState], extras: dict[int, Extras] | None = None,
                 reference: Reference | None = None, age_s: float = 0.2,
                 url: str = "replay", quality: LinkQualityMonitor | None = None) -> None:
        super().__init__()
        self.url = url
        self.quality = quality
        self.reference = reference
        self._extras = extras or {}
        self._latest: dict[int, VehicleState] = {}
        self._sysid = frames[0].sysid if frames else 1
        self._age_s = age_s
        for f in frames:
            self._latest[f.sysid] = f
            self._fold(f)

    def _fold(self, f: VehicleState) -> None:
        saved = self._latest
        self._latest = {f.sysid: f}
        sel, self._sysid = self._sysid, f.sysid
        try:
            Session.poll(self)
        finally:
            self._latest = {**saved, f.sysid: f}
            self._sysid = sel

    def feed(self, frame: VehicleState) -> None:
        """Add one more snapshot (as if it had just arrived)."""
        self._latest[frame.sysid] = frame
        self._fold(frame)

    @property
    def state(self) -> VehicleState:
        return self._latest.get(self._sysid, VehicleState(sysid=self._sysid))

    def vehicles(self) -> dict[int, VehicleState]:
        return dict(self._latest)

    def extras(self, sysid: int) -> Extras:
        return self._extras.get(sysid, Extras())

    def link_quality(self) -> LinkQuality | None:
        return None if self.quality is None else self.quality.snapshot(self.sysid)

    def now(self) -> float:
        return max((last_heard_wall(s) for s in self._latest.values()), default=0.0) \
            + self._age_s

    def select(self, sysid: int) -> None:
        if sysid in self._latest:
            self._sysid = sysid

