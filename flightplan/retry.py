"""Retry timeouts from measured round trips, for the protocols both sides run (the mission
protocol): Jacobson/Karels smoothing (RFC 6298) clamped to the protocol's own timeout as the
ceiling, so a fast link retries sooner than the spec's fixed timeout and a slow one never later.

A radio link loses datagrams at random rather than from congestion: at 30 % loss each way half
the round trips fail, so TCP's doubling on every retry would stall a transfer on each run of bad
luck. Here a step's first two tries wait the estimate, later ones back off (doubling, at most
``MAX_BACKOFF`` times). Clean round trips (the request went once) are samples; a reply after a
resend is ambiguous (Karn), but the time since the last send is a lower bound of the round
trip, taken when it exceeds the estimate, so a link that got slower is learnt."""

from __future__ import annotations

import math

RTT_ALPHA = 1 / 8
RTT_BETA = 1 / 4
RTT_K = 2.0
MAX_BACKOFF = 4.0
#: tries of one step that wait the plain estimate before the backoff starts
TRIES_BEFORE_BACKOFF = 2


class RetryTimer:
    """A round-trip estimate and the retry timeout it gives, in wall seconds."""

    def __init__(self, floor_s: float, ceiling_s: float) -> None:
        self.floor_s = floor_s
        self.ceiling_s = ceiling_s
        self.srtt_s: float | None = None
        self.rttvar_s = 0.0

    def sample(self, rtt_s: float) -> None:
        """Add one measured round trip (s) of a request sent once; negative or non-finite
        ones are ignored."""
        if not math.isfinite(rtt_s) or rtt_s < 0:
            return
        if self.srtt_s is None:
            self.srtt_s, self.rttvar_s = rtt_s, rtt_s / 2
            return
        self.rttvar_s += RTT_BETA * (abs(self.srtt_s - rtt_s) - self.rttvar_s)
        self.srtt_s += RTT_ALPHA * (rtt_s - self.srtt_s)

    def lower_bound(self, rtt_s: float) -> None:
        """A reply came ``rtt_s`` after the last of several sends: the round trip is at least
        that; taken as a sample only when it is longer than the estimate."""
        if self.srtt_s is not None and rtt_s > self.srtt_s:
            self.sample(rtt_s)

    def timeout_s(self, ceiling_s: float | None = None, tries: int = 0) -> float:
        """The retry timeout after ``tries`` sends of a step: ``ceiling_s`` (default the
        timer's) before any sample, else srtt + 2 rttvar, backed off from the third try on,
        within [floor, ceiling]."""
        top = self.ceiling_s if ceiling_s is None else ceiling_s
        if self.srtt_s is None:
            return top
        base = max(self.floor_s, self.srtt_s + RTT_K * self.rttvar_s)
        backoff = min(MAX_BACKOFF, 2.0 ** max(0, tries - TRIES_BEFORE_BACKOFF))
        return min(top, base * backoff)
