"""Retry timeouts from measured round trips, for the protocols both sides run (the mission
protocol): Jacobson/Karels smoothing (RFC 6298) clamped to the protocol's own timeout as the
ceiling, so a fast link retries sooner than the spec's fixed timeout and a slow one never later.
Callers feed only round trips of requests sent once (Karn's rule) and back the timeout off
(doubling it, up to the ceiling) on every retry until a clean round trip comes in again, so a
link that got slower is learnt rather than flooded."""

from __future__ import annotations

import math

RTT_ALPHA = 1 / 8
RTT_BETA = 1 / 4
RTT_K = 4.0
MAX_BACKOFF = 64.0


class RetryTimer:
    """A round-trip estimate and the retry timeout it gives, in wall seconds."""

    def __init__(self, floor_s: float, ceiling_s: float) -> None:
        self.floor_s = floor_s
        self.ceiling_s = ceiling_s
        self.srtt_s: float | None = None
        self.rttvar_s = 0.0
        self.backoff = 1.0

    def sample(self, rtt_s: float) -> None:
        """Add one measured round trip (s); negative or non-finite ones are ignored."""
        if not math.isfinite(rtt_s) or rtt_s < 0:
            return
        self.backoff = 1.0
        if self.srtt_s is None:
            self.srtt_s, self.rttvar_s = rtt_s, rtt_s / 2
            return
        self.rttvar_s += RTT_BETA * (abs(self.srtt_s - rtt_s) - self.rttvar_s)
        self.srtt_s += RTT_ALPHA * (rtt_s - self.srtt_s)

    def retried(self) -> None:
        """A timeout passed and the request went again: double the timeout (until a sample)."""
        self.backoff = min(MAX_BACKOFF, self.backoff * 2.0)

    def timeout_s(self, ceiling_s: float | None = None) -> float:
        """The retry timeout: ``ceiling_s`` (default the timer's) before any sample, else
        (srtt + 4 rttvar) times the backoff, within [floor, ceiling]."""
        top = self.ceiling_s if ceiling_s is None else ceiling_s
        if self.srtt_s is None:
            return top
        base = max(self.floor_s, self.srtt_s + RTT_K * self.rttvar_s)
        return min(top, base * self.backoff)
