"""``VehicleLink``: the blocking face of the ground-station link, for one vehicle of a
connection (the default: the first autopilot heard, or the sysid asked for). Views on the other
vehicles of the same connection come from ``link.vehicle(sysid)``; they share its reader.

Timeouts are wall-clock seconds (the protocol's); waits for flight progress can be given in the
vehicle's own clock (``wait_until(..., vehicle_s=...)``), so a simulator running at --speed 10
finishes the same flight ten times sooner. Every long operation takes a ``cancel`` token and
also stops on ``cancel_all()``.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections.abc import Callable

from flightplan.mission.items import cmd_name

from .cancel import CancelToken
from .constants import (
    AP_COMP,
    DEFAULT_URL,
    FORCE_ARM_DISARM,
    GCS_COMPID,
    GCS_SYSID,
    PX4_MODES,
    RESULT_NAMES,
    M,
)
from .core import LinkCore
from .errors import Cancelled, CommandError, LinkError
from .ftp import FtpMixin
from .liveness import LINK_LOST_S, link_lost, link_silent_s
from .metadata import MetadataMixin
from .missions import MissionsMixin
from .params import ParamsMixin
from .quality import LinkQualityMonitor, tries_for
from .replies import command_ack, message
from .state import VehicleState
from .subscription import Subscription

#: sends of an operator's command on a clean link (MAVSDK: the first and 3 retries), and its
#: timeout: at most ``command``'s default, at least this (wall s; a command may take a moment
#: to run, and a resend while it runs would be answered twice)
COMMAND_TRIES = 4
COMMAND_TIMEOUT_S = 1.0
COMMAND_MIN_RETRY_S = 0.25
#: round-trip probes (TIMESYNC) at connect: one every this long, for at most the budget (s)
PROBE_EVERY_S = 0.05
PROBE_BUDGET_S = 0.5
#: a message asked for (``request_message``) is asked for again after at most this long
#: without it, and at least (wall s)
REQUEST_AGAIN_S = 1.0
REQUEST_MIN_AGAIN_S = 0.1


class VehicleLink(ParamsMixin, MissionsMixin, FtpMixin, MetadataMixin):
    """A connection to a vehicle. Use as a context manager or call ``close()``.

    ``target_sysid``: the vehicle to talk to; None takes the first autopilot heard.
    ``signing_key``: sign what is sent and drop what is not signed with it (``link.signing``).

    """

    def __init__(self, url: str = DEFAULT_URL, target_sysid: int | None = None,
                 gcs_sysid: int = GCS_SYSID, gcs_compid: int = GCS_COMPID, tlog: str | None = None,
                 *, signing_key: bytes | None = None, _core: LinkCore | None = None) -> None:
        self._owns_core = _core is None
        self._core = (LinkCore(url, gcs_sysid, gcs_compid, tlog, signing_key) if _core is None
                      else _core)
        self._target = target_sysid
        self._clock_lock = threading.Lock()
        self._last_now = 0.0
        self._cancel_all = CancelToken()
        self._tries = threading.local()

    # ------------------------------------------------------------------ plumbing
    @property
    def url(self) -> str:
        return self._core.url

    @property
    def conn(self):
        return self._core.conn

    @property
    def mav(self):
        return self._core.mav

    @property
    def tlog(self):
        return self._core.tlog

    @property
    def signing(self):
        """The connection's ``gcs.link.signing.LinkSigning``."""
        return self._core.signing

    def signing_state(self) -> str:
        """``off``, ``on`` or ``on, N rejected`` (``LinkCore.signing_state``)."""
        return self._core.signing_state()


    @property
    def target_sysid(self) -> int:
        """The sysid commands go to: as asked, else the first autopilot heard (1 until then)."""
        if self._target is not None:
            return self._target
        aps = self._core.autopilots
        return aps[0] if aps else 1

    def __enter__(self) -> VehicleLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection (a view from ``vehicle()`` leaves it open)."""
        self._cancel_all.cancel("link closed")
        if self._owns_core:
            self._core.close()

    def vehicle(self, sysid: int) -> VehicleLink:
        """The same connection, talking to vehicle ``sysid`` (shares the reader)."""
        return VehicleLink(target_sysid=sysid, _core=self._core)

    def send(self, msg) -> None:
        """Send an encoded message (thread-safe)."""
        self._core.send(msg)

    def add_listener(self, fn: Callable) -> None:
        """Call ``fn(msg)`` for every message received on the connection, on a listener thread
        (not the reader: a slow listener delays no reply)."""
        self._core.add_listener(fn)

    # ------------------------------------------------------------------ state
    @property
    def state(self) -> VehicleState:
        """The latest immutable snapshot of this vehicle (lock-free)."""
        return self._core.state(self.target_sysid)

    def vehicles(self) -> dict[int, VehicleState]:
        """The latest snapshot of every autopilot heard on this connection, by sysid."""
        return self._core.states()

    @property
    def quality(self) -> LinkQualityMonitor:
        """The connection's link quality (``quality.LinkQualityMonitor``: loss per sysid,
        retries, signing state)."""
        return self._core.quality

    def loss_tries(self, least: int) -> int:
        """How many sends a request to this vehicle needs at the loss measured over the last
        seconds (``quality.tries_for``: all lost with a chance below 1e-5), at least
        ``least``."""
        q = self._core.quality.refreshed(self.target_sysid)
        return tries_for(q.recent_loss_pct, least)

    def subscribe(self, fn: Callable[[VehicleState], None], rate_hz: float = 10.0
                  ) -> Subscription:
        """Call ``fn(snapshot)`` with this vehicle's latest snapshot, at most ``rate_hz`` times a
        second, on the subscription's own thread. ``close()`` the result to stop."""
        core = self._core
        sub = Subscription(fn, lambda: self.state, lambda: self.target_sysid, rate_hz,
                           on_close=core.remove_subscription)
        core.add_subscription(sub)
        return sub

    # ------------------------------------------------------------------ cancellation
    def cancel_all(self, reason: str = "cancelled") -> None:
        """Cancel every long operation and wait running on this view now (e.g. from a Ctrl-C
        handler); later operations run normally."""
        old, self._cancel_all = self._cancel_all, CancelToken()
        old.cancel(reason)

    def cancel_token(self, parent: CancelToken | None = None) -> CancelToken:
        """A token cancelled by ``cancel()``, by ``parent`` or by this view's ``cancel_all()``:
        for the caller's own long loops (a flight, an offboard setpoint stream)."""
        return CancelToken(parent, self._cancel_all)

    _token = cancel_token

    # ------------------------------------------------------------------ waiting
    def vehicle_now(self) -> float:
        """The vehicle's clock now (s): its last timestamp, extrapolated at the measured speed
        factor by at most 0.5 s, and never running backwards."""
        s = self.state
        if s.vehicle_time_wall == 0.0:
            return 0.0
        ahead = min(0.5, (time.monotonic() - s.vehicle_time_wall) * s.speed_factor)
        with self._clock_lock:
            self._last_now = max(self._last_now, s.vehicle_time_s + ahead)
            return self._last_now

    def wait_until(self, pred: Callable[[VehicleState], bool], wall_s: float | None = None,
                   vehicle_s: float | None = None, what: str = "condition",
                   cancel: CancelToken | None = None) -> None:
        """Block until ``pred(state)``; raise LinkError on timeout (wall or vehicle seconds)
        or when the link is lost (no frame of any kind from the vehicle for ``LINK_LOST_S``:
        ``liveness``), Cancelled when cancelled."""
        late = self._wait_for(pred, wall_s, vehicle_s, what, cancel)
        if late is not None:
            raise LinkError(late)

    def _wait_for(self, pred: Callable[[VehicleState], bool], wall_s: float | None,
                  vehicle_s: float | None, what: str, cancel: CancelToken | None) -> str | None:
        """``wait_until``, but a timeout is returned (its message), not raised; None: met."""
        token = self._token(cancel)
        w0 = time.monotonic()
        v0 = self.vehicle_now()
        cond = self._core.cond
        with cond:
            while not pred(self.state):
                token.check(f"waiting for {what}")
                now = time.monotonic()
                if wall_s is not None and now - w0 > wall_s:
                    return f"timed out after {wall_s:.0f} s waiting for {what}"
                if vehicle_s is not None and self.vehicle_now() - v0 > vehicle_s:
                    return (f"timed out after {vehicle_s:.0f} s (vehicle time) "
                            f"waiting for {what}")
                self._check_link(now, f" while waiting for {what}")
                cond.wait(0.1)
        return None

    def _check_link(self, now: float, during: str = "") -> None:
        """LinkError if the link rule (``liveness.link_lost``) says the vehicle is gone."""
        s = self.state
        if link_lost(s, now):
            raise LinkError(f"link lost: nothing heard from vehicle {s.sysid} for "
                            f"{link_silent_s(s, now):.0f} s (more than {LINK_LOST_S:g} s){during}")

    @property
    def clock_known(self) -> bool:
        """True once the vehicle's clock rate (its --speed) has been measured."""
        return self.state.clock_known

    def pause(self, wall_s: float, cancel: CancelToken | None = None) -> None:
        """Sleep up to ``wall_s`` (woken by telemetry); LinkError if the link is lost (as
        ``wait_until``), Cancelled when cancelled."""
        token = self._token(cancel)
        token.check("pause")
        with self._core.cond:
            self._core.cond.wait(wall_s)
        token.check("pause")
        self._check_link(time.monotonic())

    def connect(self, timeout_s: float = 15.0) -> VehicleState:
        """Wait for the vehicle's heartbeat, then measure the round trip to it
        (``measure_round_trip``)."""
        who = f"sysid {self._target}" if self._target is not None else "any autopilot"
        try:
            if self._target is None:
                self.wait_until(lambda s: bool(self._core.autopilots), wall_s=timeout_s,
                                what=f"a heartbeat from {who} on {self.url}")
            self.wait_until(lambda s: s.last_heartbeat_wall > 0, wall_s=timeout_s,
                            what=f"a heartbeat from {who} on {self.url}")
        except Cancelled:
            raise
        except LinkError:
            heard = [sid for sid in self._core.autopilots if sid != self._target]
            if heard:                    # the sysid asked for is absent: offer the others
                ids = ", ".join(map(str, heard))
                raise LinkError(f"no vehicle with sysid {self._target} on {self.url} within "
                                f"{timeout_s:.0f} s; heard: sysid {ids} (--sysid {heard[0]}, "
                                "or no --sysid for the first autopilot heard)") from None
            raise LinkError(f"no vehicle ({who}) heard on {self.url} within"
                            f" {timeout_s:.0f} s: is vehicle-sim running, and sending there?")\
                from None
        self.measure_round_trip()
        return self.state

    def measure_round_trip(self, budget_s: float = PROBE_BUDGET_S) -> float | None:
        """One round trip to the vehicle (wall s), measured with TIMESYNC (tc1 = 0, which PX4,
        ArduPilot and vehicle-sim answer with ts1 echoed, PX4's mavlink_receiver.cpp /
        ArduPilot's GCS_Common.cpp ``handle_timesync``: each answer names its probe, so the
        sample is exact even when probes were resent), a probe every ``PROBE_EVERY_S`` for at
        most ``budget_s``. It starts the retry timeouts of every protocol
        (``flightplan.retry``), which would otherwise wait their ceiling on the first loss.
        None if no answer came (nothing is changed)."""
        core = self._core
        target = self.target_sysid
        sent: dict[int, float] = {}
        t0 = time.monotonic()

        def answer(m) -> bool:
            return (m.get_type() == "TIMESYNC" and m.get_srcSystem() == target
                    and m.tc1 != 0 and m.ts1 in sent)

        with core.expect(answer) as replies:
            while time.monotonic() - t0 < budget_s:
                ts1 = time.monotonic_ns()
                sent[ts1] = time.monotonic()
                core.send(self.mav.timesync_encode(0, ts1))
                m = replies.get(PROBE_EVERY_S)
                if m is not None:
                    rtt = time.monotonic() - sent[m.ts1]
                    self._round_trip().sample(rtt)
                    return rtt
        return None

    def request_message(self, msg_id: int, timeout_s: float = 5.0,
                        cancel: CancelToken | None = None, refusal_ends: bool = False):
        """One message of the vehicle (``msg_id``, e.g. HOME_POSITION), asked for with
        MAV_CMD_REQUEST_MESSAGE again and again until it comes (as MAVSDK asks until it is
        answered; a vehicle that does not know the command may still stream it), after the
        round trip's retry timeout (``flightplan.retry``) within ``REQUEST_MIN_AGAIN_S`` ..
        ``REQUEST_AGAIN_S``: a request or its answer lost on the way is no failure. The
        message (its state is folded in as usual), or None after ``timeout_s`` (wall s) or,
        with ``refusal_ends``, as soon as the vehicle refuses the request (a COMMAND_ACK
        other than ACCEPTED / IN_PROGRESS: it has no such message; an ACK does not say which
        message it answers, so a refused request of another caller at the same moment ends
        this one too); LinkError when the link is lost."""
        # the message's name in the dialect the link decodes (which may know more messages
        # than ``M``: COMPONENT_METADATA, ``flightplan.component_metadata``)
        name = sys.modules[type(self.mav).__module__].mavlink_map[msg_id].msgname
        core = self._core
        target = self.target_sysid
        is_msg = message(target, name)
        is_ack = command_ack(target, M.MAV_CMD_REQUEST_MESSAGE, core.gcs_sysid)
        token = self._token(cancel)
        t0 = time.monotonic()
        confirmation = 0
        with core.expect(lambda m: is_msg(m) or (refusal_ends and is_ack(m))) as replies:
            while (left := timeout_s - (time.monotonic() - t0)) > 0:
                # no wait for the ACK: the answer that counts is the message itself
                core.send(self.mav.command_long_encode(
                    target, AP_COMP, M.MAV_CMD_REQUEST_MESSAGE, confirmation, msg_id,
                    0, 0, 0, 0, 0, 0))
                confirmation = min(confirmation + 1, 255)
                again = min(REQUEST_AGAIN_S, max(REQUEST_MIN_AGAIN_S,
                                                 self._round_trip().timeout_s(
                                                     REQUEST_AGAIN_S, confirmation)))
                end = time.monotonic() + min(again, left)
                while (m := replies.get(end - time.monotonic(), token, name)) is not None:
                    if m.get_type() == name:
                        return m
                    if m.result not in (M.MAV_RESULT_ACCEPTED, M.MAV_RESULT_IN_PROGRESS):
                        return None
                self._check_link(time.monotonic(), f" while waiting for {name}")
        return None

    def wait_home(self, timeout_s: float = 5.0, cancel: CancelToken | None = None
                  ) -> tuple[float, float, float]:
        """The vehicle's home (lat, lon deg, alt m AMSL) from HOME_POSITION, asked for until it
        comes (``request_message``) if none was seen yet; LinkError after ``timeout_s``."""
        if self.state.home is None and self.request_message(
                M.MAVLINK_MSG_ID_HOME_POSITION, timeout_s, cancel) is None \
                and self.state.home is None:
            raise LinkError(f"timed out after {timeout_s:.0f} s waiting for HOME_POSITION")
        assert self.state.home is not None
        return self.state.home

    # ------------------------------------------------------------------ commands
    def command(self, command: int, *params: float, retries: int = 3, timeout_s: float = 1.0,
                check: bool = True, cancel: CancelToken | None = None, copies: int = 1) -> int:
        """COMMAND_LONG with retransmission until its COMMAND_ACK; returns the MAV_RESULT.

        As MAVSDK: each resend after ``timeout_s`` without an ACK counts ``confirmation`` up,
        at most ``retries`` of them. The ACK is matched by command and sender, so concurrent
        callers each get their own; the same command to the same vehicle is sent by one caller
        at a time (an ACK cannot tell two of them apart). ``check``: raise CommandError unless
        ACCEPTED. ``copies`` (default 1: one frame per transmission, as MAVSDK and
        QGroundControl send) > 1 sends each transmission that many times as the same frame.
        Only for vehicle-sim, which answers a duplicated frame or a resend of an ACCEPTED
        command with its first ACK: PX4 runs every COMMAND_LONG it receives
        (mavlink_receiver.cpp), so against PX4 two copies of DO_DIGICAM_CONTROL take two
        photos. Even with one copy a resend after a lost ACK runs again on PX4, as it does for
        MAVSDK: send commands that are safe to repeat, or that carry their own identity.
        """
        token = self._token(cancel)
        target = self.target_sysid
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        core = self._core
        what = cmd_name(command)
        with core.key_lock(target, "command", command), \
                core.expect(command_ack(target, command, core.gcs_sysid)) as replies:
            for attempt in range(retries + 1):
                if attempt:
                    core.quality.note_retry("command")
                core.send(self.mav.command_long_encode(target, AP_COMP, command, attempt, *p),
                          copies)
                deadline = time.monotonic() + timeout_s
                while True:
                    ack = replies.get(deadline - time.monotonic(), token, what)
                    if ack is None:
                        break
                    if ack.result == M.MAV_RESULT_IN_PROGRESS:
                        deadline = time.monotonic() + 3.0
                        continue
                    self._tries.n = attempt + 1
                    if check and ack.result != M.MAV_RESULT_ACCEPTED:
                        raise CommandError(f"{what} refused: "
                                           f"{RESULT_NAMES.get(ack.result, ack.result)}"
                                           f"{self._last_text()}")
                    return ack.result
        self._tries.n = 0
        raise CommandError(f"{what}: no COMMAND_ACK after {retries + 1} tries")

    @property
    def last_command_tries(self) -> int:
        """How many transmissions this thread's last ``command`` took until its ACK (1: no
        resend); 0 when it got none."""
        return getattr(self._tries, "n", 0)

    def _last_text(self) -> str:
        texts = self.state.texts
        return f" ({texts[-1]})" if texts else ""

    # The operator's commands below are idempotent (a second run of one leaves the vehicle as
    # the first did), so they are resent as often as the measured loss needs (``loss_tries``:
    # at 30 % loss each way MAVSDK's 3 retries leave 6.8 % of them unanswered), and sooner
    # than after the full second where the round trip is known to be short.
    def _idempotent(self, command: int, *params: float) -> int:
        wait = min(COMMAND_TIMEOUT_S, max(COMMAND_MIN_RETRY_S,
                                          self._round_trip().timeout_s(COMMAND_TIMEOUT_S, 1)))
        return self.command(command, *params, retries=self.loss_tries(COMMAND_TRIES) - 1,
                            timeout_s=wait)

    def set_mode(self, name: str) -> None:
        key = name.upper()
        if key not in PX4_MODES:
            raise CommandError(f"unknown mode {name!r}; one of {', '.join(sorted(PX4_MODES))}")
        main, sub = PX4_MODES[key]
        base = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (
            M.MAV_MODE_FLAG_SAFETY_ARMED if self.state.armed else 0)
        self._idempotent(M.MAV_CMD_DO_SET_MODE, base, main, sub)

    def arm(self, force: bool = False) -> None:
        self._idempotent(M.MAV_CMD_COMPONENT_ARM_DISARM, 1, FORCE_ARM_DISARM if force else 0)

    def disarm(self, force: bool = False) -> None:
        self._idempotent(M.MAV_CMD_COMPONENT_ARM_DISARM, 0, FORCE_ARM_DISARM if force else 0)

    def takeoff(self, alt_above_home_m: float | None = None) -> None:
        alt = math.nan
        home = self.state.home
        if alt_above_home_m is not None and home is not None:
            alt = home[2] + alt_above_home_m
        self._idempotent(M.MAV_CMD_NAV_TAKEOFF, math.nan, 0, 0, math.nan, math.nan, math.nan,
                         alt)

    def land(self) -> None:
        self._idempotent(M.MAV_CMD_NAV_LAND, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)

    def rtl(self) -> None:
        self._idempotent(M.MAV_CMD_NAV_RETURN_TO_LAUNCH)

    def hold(self) -> None:
        self.set_mode("HOLD")

    def request_message_interval(self, msg_id: int, rate_hz: float) -> None:
        self._idempotent(M.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, 1e6 / rate_hz if rate_hz > 0
                         else -1)

    def set_current(self, seq: int) -> None:
        self._idempotent(M.MAV_CMD_DO_SET_MISSION_CURRENT, seq)

    def clear_reached(self) -> None:
        """Forget the mission items reported reached (from the next snapshot on)."""
        model = self._core.model(self.target_sysid)
        if model is not None:
            model.forget_reached()
