"""The vehicle's clock across autopilot restarts: ``time_boot_ms`` starts again from zero when
the autopilot reboots (a real vehicle after a compass calibration, a parameter reset, a
``vehicle-sim`` restart) while the ground station's log keeps recording.  ``continuous_clock``
joins the boots into one time line: after a restart the vehicle's times continue from the last
time of the previous boot plus the log's receive time between the two, so each boot keeps its
own clock rate (``--speed``) and the reboot gap lasts as long as it did on the receive clock
(what pymavlink's ``_timestamp`` measures).

A drop that does not last is no restart: links that merge two routes, or buffer, deliver a burst
of older frames (ArduPilot SITL logs show 1.4 s), after which the clock resumes where it was.
"""

from __future__ import annotations

import numpy as np

__all__ = ["continuous_clock", "MIN_DROP_S", "CONFIRM_S"]

#: a vehicle time this far (s) below the boot's latest one may be a restart
MIN_DROP_S = 1.0
#: receive time (s) after a drop within which the old clock must come back for a burst
CONFIRM_S = 2.0
#: shortest receive-time span (s) over which a boot's clock rate is measured (else rate 1)
_RATE_SPAN_S = 0.2


def _rate(t_log: np.ndarray, vt: np.ndarray, start: int, top: int) -> float:
    """Vehicle seconds per receive second over samples ``start`` .. ``top`` (1.0 if too short)."""
    span = t_log[top] - t_log[start]
    if span < _RATE_SPAN_S:
        return 1.0
    r = (vt[top] - vt[start]) / span
    return float(r) if r > 0 else 1.0


def _old_clock_resumes(t_log: np.ndarray, vt: np.ndarray, i: int, top: int, rate: float) -> bool:
    """Whether a sample after the drop at ``i`` is back on the old boot's clock (the boot's
    latest time ``vt[top]`` advanced at ``rate``): then the drop was a burst of old frames."""
    n = vt.size
    j_end = int(np.searchsorted(t_log, t_log[i] + CONFIRM_S, side="right"))
    j_end = max(j_end, i + 2)               # at least the next sample, however late
    j = np.arange(i + 1, min(j_end, n))
    if j.size == 0:
        return False
    expected = vt[top] + rate * np.maximum(0.0, t_log[j] - t_log[top])
    return bool(np.any(vt[j] >= expected - MIN_DROP_S))


def continuous_clock(t_log_s: np.ndarray, vt_s: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """The vehicle times ``vt_s`` (s, in receive order, with their receive times ``t_log_s``)
    on one time line across restarts; returns (times s, indices of the first sample of each
    boot after the first).  Times within a boot are unchanged apart from a constant offset."""
    t_log = np.asarray(t_log_s, dtype=float)
    vt = np.asarray(vt_s, dtype=float)
    out = vt.copy()
    restarts: list[int] = []
    n = vt.size
    start = 0                                # first sample of the current boot
    offset = 0.0                             # added to the current boot's times
    while start < n:
        seg = vt[start:]
        top_so_far = np.maximum.accumulate(seg)
        # index of the boot's latest time so far, for every sample
        top_idx = np.maximum.accumulate(np.where(seg >= top_so_far, np.arange(seg.size), 0))
        found = None
        for c in np.flatnonzero(seg < top_so_far - MIN_DROP_S):
            i = start + int(c)
            top = start + int(top_idx[c])
            if not _old_clock_resumes(t_log, vt, i, top, _rate(t_log, vt, start, top)):
                found = (i, top)
                break
            # else a burst of older frames: the old clock goes on
        if found is None:
            out[start:] = vt[start:] + offset
            break
        i, top = found
        out[start:i] = vt[start:i] + offset
        # the new boot continues from the old one's last time plus the receive time between
        new_offset = (vt[top] + offset) + max(0.0, t_log[i] - t_log[top]) - vt[i]
        offset = new_offset
        restarts.append(i)
        start = i
    return out, restarts
