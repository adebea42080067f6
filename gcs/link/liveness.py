"""When the ground station takes a vehicle for gone: two rules, one for the link, one for the
operator's display.

The link rule (every waiter of ``VehicleLink``, so every command): the link is lost when no
frame at all has come from the vehicle's system id for ``LINK_LOST_S``. A vehicle sends tens
of frames a second (PX4 SITL: HEARTBEAT 1 Hz, ATTITUDE, positions, SYS_STATUS...), so 30 %
loss never silences it for seconds; judged on its 1 Hz HEARTBEAT alone, three heartbeats lost
in a row (0.3^3: every 40 s or so at 1 Hz) would end a transfer that is going well.

* MAVProxy judges the link on the arrival of any of its "activity packets" (HEARTBEAT,
  SYS_STATUS, GLOBAL_POSITION_INT, GPS_RAW_INT, ...), "no link" after its ``timeout``
  setting, 5 s by default (MAVProxy/mavproxy.py ``check_link_status``,
  modules/mavproxy_link.py ``activityPackets``): ``LINK_LOST_S`` is that 5 s.
* QGroundControl restarts its "heartbeat" timer on *any* message of the vehicle except
  RADIO_STATUS (a SiK radio's own report: no sign of life of the vehicle) and says
  "communication lost" after 3.5 s (src/Vehicle/VehicleLinkManager.cc
  ``mavlinkMessageReceived``, ``_heartbeatMaxElpasedMSecs``): RADIO_STATUS does not count
  here either (``counts_as_life``).

The display rule (the TUI's "vehicle lost"): on the autopilot's HEARTBEATs, with a hysteresis
(``VehicleLiveness``): lost when the link rule says so, or when no heartbeat came for
``VEHICLE_LOST_S`` (PX4's own time for the same judgement from the other end, COM_DL_LOSS_T =
10 s, src/modules/commander/commander_params.c), so an autopilot that stopped while another
component of its system still talks is shown lost too; back only after
``FOUND_HEARTBEATS`` new heartbeats (one stray or late datagram is no recovery). At 30 % loss
ten heartbeats in a row go missing once in about 47 hours of 1 Hz heartbeats (0.3^10): the
display does not flicker.
"""

from __future__ import annotations

from dataclasses import dataclass

#: no frame of any kind from the vehicle for this long (wall s): the link is lost (MAVProxy's
#: ``timeout`` default)
LINK_LOST_S = 5.0
#: no autopilot HEARTBEAT for this long (wall s): the TUI shows the vehicle lost (PX4's
#: COM_DL_LOSS_T default, its own rule for a lost ground station)
VEHICLE_LOST_S = 10.0
#: heartbeats after a loss that show the vehicle back
FOUND_HEARTBEATS = 2
#: a frame that changes nothing else moves ``VehicleState.last_frame_wall`` only when the
#: stored time is older than this (wall s): at most ten snapshots a second for liveness alone
FRAME_TIME_RESOLUTION_S = 0.1
#: messages that are no sign of the vehicle's life (QGroundControl's exception: a telemetry
#: radio reports itself)
NOT_LIFE = frozenset({"RADIO_STATUS", "RADIO"})


def counts_as_life(msg_type: str) -> bool:
    """Whether a received message of ``msg_type`` shows that its system is alive."""
    return msg_type not in NOT_LIFE


def last_heard_wall(state) -> float:
    """When anything was last heard of the vehicle of ``state`` (monotonic s; 0: never)."""
    return max(state.last_frame_wall, state.last_heartbeat_wall)


def link_silent_s(state, now: float) -> float:
    """Wall seconds since the vehicle's last frame; 0 when it was never heard (nothing to
    lose yet)."""
    last = last_heard_wall(state)
    return now - last if last else 0.0


def link_lost(state, now: float, limit_s: float = LINK_LOST_S) -> bool:
    """The link rule: a vehicle heard before, silent (no frame at all) for over ``limit_s``."""
    return link_silent_s(state, now) > limit_s


@dataclass(frozen=True)
class Verdict:
    """What the display shows: ``lost`` and a short text ("" while connected)."""

    lost: bool
    text: str = ""


class VehicleLiveness:
    """The display rule with its hysteresis, fed the vehicle's snapshots in turn
    (``update``). Starts "not lost"; not thread-safe (one UI loop feeds it)."""

    def __init__(self, link_lost_s: float = LINK_LOST_S,
                 vehicle_lost_s: float = VEHICLE_LOST_S,
                 found_heartbeats: int = FOUND_HEARTBEATS) -> None:
        self.link_lost_s = link_lost_s
        self.vehicle_lost_s = vehicle_lost_s
        self.found_heartbeats = found_heartbeats
        self.lost = False
        self._hb_at_loss = 0

    def judge(self, state, now: float) -> Verdict:
        """Without hysteresis: lost by the link rule or the heartbeat rule, and why."""
        if not state.last_heartbeat_wall:
            return Verdict(False)
        silent = link_silent_s(state, now)
        if silent > self.link_lost_s:
            return Verdict(True, f"LINK LOST {silent:.0f} s")
        hb_age = now - state.last_heartbeat_wall
        if hb_age > self.vehicle_lost_s:
            return Verdict(True, f"VEHICLE LOST: no heartbeat for {hb_age:.0f} s")
        return Verdict(False)

    def update(self, state, now: float) -> Verdict:
        """The verdict for snapshot ``state`` at ``now``: once lost, it stays lost until
        ``found_heartbeats`` heartbeats have come since (and the link rule is met again)."""
        raw = self.judge(state, now)
        if not self.lost:
            if raw.lost:
                self.lost = True
                self._hb_at_loss = state.heartbeats
            return raw
        if not raw.lost and state.heartbeats >= self._hb_at_loss + self.found_heartbeats:
            self.lost = False
            return raw
        if raw.lost:
            return raw
        got = state.heartbeats - self._hb_at_loss
        return Verdict(True, f"LINK LOST, heard again ({got} of {self.found_heartbeats} "
                             "heartbeats)")

    def reset(self) -> None:
        """Forget a loss (another vehicle is shown)."""
        self.lost = False
        self._hb_at_loss = 0
