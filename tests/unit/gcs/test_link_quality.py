"""gcs.link.quality: frames received and lost from MAVLink sequence gaps (per sysid and
compid, 8-bit wrap), recent and total loss %, retries and the signing state."""

from __future__ import annotations

import dataclasses
import math
import threading

import pytest
from pymavlink.dialects.v20 import common as mavlink

from gcs.link.quality import LATE_WINDOW, LinkQuality, LinkQualityMonitor


class Clock:
    """A settable monotonic clock (s)."""

    def __init__(self) -> None:
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


def feed(q: LinkQualityMonitor, seqs, sysid: int = 1, compid: int = 1) -> LinkQuality:
    for s in seqs:
        q.note_frame(sysid, compid, s)
    return q.snapshot(sysid)


def test_no_frames_yet_is_nan_loss_and_signing_off():
    q = LinkQualityMonitor()
    s = q.snapshot(1)
    assert (s.received, s.lost, s.retries_total, s.signing) == (0, 0, 0, "off")
    assert math.isnan(s.loss_pct) and math.isnan(s.recent_loss_pct)


def test_consecutive_frames_lose_nothing():
    s = feed(LinkQualityMonitor(), range(50))
    assert (s.received, s.lost, s.duplicates) == (50, 0, 0)
    assert s.loss_pct == 0.0 and s.recent_loss_pct == 0.0


def test_a_gap_counts_the_frames_in_it():
    s = feed(LinkQualityMonitor(), [0, 1, 2, 6, 7])        # 3, 4, 5 lost
    assert (s.received, s.lost) == (5, 3)
    assert s.loss_pct == pytest.approx(100 * 3 / 8)


def test_the_sequence_wraps_at_256():
    s = feed(LinkQualityMonitor(), [253, 254, 255, 0, 1])
    assert (s.received, s.lost) == (5, 0)
    s = feed(LinkQualityMonitor(), [254, 255, 2])            # 0 and 1 lost across the wrap
    assert (s.received, s.lost) == (3, 2)


def test_many_wraps_with_every_third_frame_lost():
    seqs = [k % 256 for k in range(3000) if k % 3 != 2]
    s = feed(LinkQualityMonitor(), seqs)
    assert s.received == 2000
    assert s.lost == 999                                       # the last frame lost is unseen
    assert s.loss_pct == pytest.approx(100 * 999 / 2999)


def test_duplicates_are_neither_received_nor_lost():
    s = feed(LinkQualityMonitor(), [0, 1, 1, 2, 2, 2, 3, 1])
    assert (s.received, s.lost, s.duplicates) == (4, 0, 4)


def test_a_reordered_frame_takes_its_loss_back():
    s = feed(LinkQualityMonitor(), [0, 1, 3, 2, 4])          # 2 arrives after 3
    assert (s.received, s.lost, s.duplicates) == (5, 0, 0)
    s = feed(LinkQualityMonitor(), [10, 12, 11, 11, 13])     # ... and again: a duplicate
    assert (s.received, s.lost, s.duplicates) == (4, 0, 1)


def test_a_sender_restart_starts_the_count_again():
    behind = (100 - LATE_WINDOW - 20) % 256
    s = feed(LinkQualityMonitor(), [100, 101, behind, behind + 1])
    assert (s.received, s.lost) == (4, 0)


def test_components_of_one_system_have_their_own_sequences():
    q = LinkQualityMonitor()
    for k in range(20):                                       # interleaved, both complete
        q.note_frame(1, mavlink.MAV_COMP_ID_AUTOPILOT1, k)
        q.note_frame(1, mavlink.MAV_COMP_ID_CAMERA, 200 + k)
    q.note_frame(1, mavlink.MAV_COMP_ID_CAMERA, 225)          # 220..224 lost
    s = q.snapshot(1)
    assert (s.received, s.lost) == (41, 5)


def test_systems_are_counted_apart():
    q = LinkQualityMonitor()
    feed(q, [0, 1, 2], sysid=1)
    feed(q, [0, 5], sysid=2)
    assert (q.snapshot(1).received, q.snapshot(1).lost) == (3, 0)
    assert (q.snapshot(2).received, q.snapshot(2).lost) == (2, 4)


def test_the_recent_loss_covers_the_last_window_only():
    clock = Clock()
    q = LinkQualityMonitor(window_s=10.0, clock=clock)
    seq = 0
    for _ in range(20):                                       # 20 s with half the frames lost
        for _ in range(5):
            q.note_frame(1, 1, seq % 256)
            seq += 2
        clock.t += 1.0
    for _ in range(12):                                       # then 12 s of a clean link
        for _ in range(5):
            seq += 1
            q.note_frame(1, 1, seq % 256)
        clock.t += 1.0
    s = q.snapshot(1)
    assert s.recent_loss_pct == 0.0
    assert s.recent_received == 50                             # 10 s at 5 frames/s
    assert s.received == 160
    assert s.lost == 99 + 2 and s.loss_pct == pytest.approx(100 * 101 / 261)


def test_refreshed_ages_out_a_quiet_link():
    clock = Clock()
    q = LinkQualityMonitor(window_s=10.0, clock=clock)
    feed(q, [0, 5])
    assert q.snapshot(1).recent_lost == 4
    clock.t += 30.0
    s = q.refreshed(1)
    assert (s.recent_received, s.recent_lost, s.lost) == (0, 0, 4)
    assert math.isnan(s.recent_loss_pct)


def test_retries_by_kind_and_signing_state_in_every_snapshot():
    q = LinkQualityMonitor()
    q.note_retry("param")
    assert q.snapshot(1).retries == (("param", 1),)          # before any frame too
    feed(q, [0, 1])
    q.note_retry("mission")
    q.note_retry("mission")
    q.note_retry("command")
    q.set_signing("on")
    s = q.snapshot(1)
    assert s.retries == (("command", 1), ("mission", 2), ("param", 1))
    assert (s.retries_total, s.retries_of("mission"), s.retries_of("ftp")) == (4, 2, 0)
    assert s.signing == "on" and q.snapshot(7).signing == "on"
    q.note_retry("mission", 3)                                # a transfer's count at once
    q.note_retry("ftp", 0)                                    # none: nothing noted
    assert q.snapshot(1).retries == (("command", 1), ("mission", 5), ("param", 1))


def test_the_snapshot_is_immutable_and_kept_by_the_reader():
    q = LinkQualityMonitor()
    old = feed(q, [0, 1])
    with pytest.raises(dataclasses.FrozenInstanceError):
        old.lost = 3                                          # type: ignore[misc]
    feed(q, [5])
    assert (old.received, old.lost) == (2, 0)
    assert (q.snapshot(1).received, q.snapshot(1).lost) == (3, 3)


def test_counts_from_two_threads_add_up():
    q = LinkQualityMonitor()

    def sender(compid: int) -> None:
        for k in range(2000):
            q.note_frame(1, compid, k % 256)
            if k % 100 == 0:
                q.note_retry("command")

    threads = [threading.Thread(target=sender, args=(c,)) for c in (1, 2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    s = q.snapshot(1)
    assert (s.received, s.lost, s.retries_of("command")) == (4000, 0, 40)


def test_the_link_core_counts_what_it_dispatches():
    """``LinkCore.dispatch`` feeds the monitor (without opening a connection)."""
    from gcs.link.core import LinkCore

    core = LinkCore.__new__(LinkCore)
    core.quality = LinkQualityMonitor()
    core._models, core.autopilots, core._waiters, core._subs = {}, (), (), ()
    core._listeners, core.cond = (), threading.Condition()
    core._seq_clock, core._recent_acks = {}, {}
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    for seq in (0, 1, 4):
        mav.seq = seq
        buf = mav.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, 0, 0,
                                   mavlink.MAV_STATE_STANDBY).pack(mav)
        msg = mavlink.MAVLink(None).parse_char(buf)
        core.dispatch(msg, msg.get_type())
    s = core.quality.snapshot(1)
    assert (s.received, s.lost) == (3, 2)
