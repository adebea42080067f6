"""Flight logs whose autopilot clock restarts (gcs.analysis.boot_clock, decode): real public
.tlogs (tests/data/logs/README.md) against pymavlink's own reading of them, and synthetic
clock sequences for the cases the real logs do not show."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as M  # noqa: E402

from gcs.analysis.boot_clock import continuous_clock  # noqa: E402
from gcs.analysis.flightlog import FlightLog  # noqa: E402
from gcs.analysis.metrics import summarize  # noqa: E402

DATA = Path(__file__).resolve().parents[2] / "data" / "logs"
REBOOT_TLOG = DATA / "arducopter_reboot.tlog"    # ArduCopter 3.5.7, reboots 240 s in
SITL_TLOG = DATA / "ardupilot_sitl_vtol.tlog"    # ArduPlane SITL: a 1.4 s burst of old frames
# The vehicle's crystal against the ground station's clock: in the reboot log time_boot_ms runs
# 0.12 % slow over the 622 s after the reboot, and the radio delays frames by up to 1.7 s
# (tlog receive time minus time_boot_ms, its spread): intervals agree within this.
AGREE_S = 1.5


def _pymavlink_armed_intervals(path: Path) -> list[tuple[float, float]]:
    """(armed, disarmed) receive times (s from the first record) of the autopilot's
    HEARTBEATs, read by pymavlink itself."""
    m = mavutil.mavlink_connection(str(path))
    out, start, t0 = [], None, None
    while True:
        msg = m.recv_match(type="HEARTBEAT")
        if msg is None:
            break
        t0 = msg._timestamp if t0 is None else t0
        if msg.get_srcSystem() != 1 or msg.autopilot == M.MAV_AUTOPILOT_INVALID:
            continue
        armed = bool(msg.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
        if armed and start is None:
            start = msg._timestamp - t0
        elif not armed and start is not None:
            out.append((start, msg._timestamp - t0))
            start = None
    return out


@pytest.fixture(scope="module")
def reboot_log() -> FlightLog:
    return FlightLog.read(REBOOT_TLOG)


def test_reboot_log_keeps_one_time_line(reboot_log):
    """Each flight of a real log that spans a reboot lasts what pymavlink measures, and the
    summary's duration (first arming to last disarm) too."""
    log = reboot_log
    assert len(log.clock_restarts_t_s) == 1
    ours = log.armed_intervals()
    ref = _pymavlink_armed_intervals(REBOOT_TLOG)
    assert len(ours) == len(ref) == 6
    for (a, b), (ra, rb) in zip(ours, ref, strict=True):
        assert b is not None
        assert abs((b - a) - (rb - ra)) < AGREE_S
    # the gaps between flights too: the same time line, not only the same flight lengths
    for (a, _), (ra, _) in zip(ours[1:], ref[1:], strict=True):
        assert abs((a - ours[0][0]) - (ra - ref[0][0])) < AGREE_S
    s = summarize(log)
    assert abs(s["duration_s"] - (ref[-1][1] - ref[0][0])) < AGREE_S
    assert s["clock_restarts"] == 1


def test_reboot_log_vehicle_is_not_flying_before_it_arms(reboot_log):
    """Before the fix the previous boot's samples were laid over the next boot: the plot had
    the vehicle 20 m up 130 s before its first arming."""
    log = reboot_log
    t_arm = log.armed_intervals()[0][0]
    before = log.est_t_s < t_arm
    assert before.any() or log.est_t_s[0] >= t_arm
    alt = -log.est_pos_ned[before, 2]
    assert alt.size == 0 or alt.max() < 3.0
    # every stream and the heartbeats ascend on the joined clock
    for t in (log.est_t_s, log.att_t_s, log.global_t_s, log.hb_t_s):
        assert np.all(np.diff(t) >= 0)
    # the vehicle flies 20 m up in each of the five later flights, not between them
    for a, b in log.armed_intervals()[1:]:
        m = (log.global_t_s >= a) & (log.global_t_s <= b)
        assert log.global_rel_alt_m[m].max() > 15.0
    for (_, b), (a, _) in zip(log.armed_intervals()[:-1], log.armed_intervals()[1:],
                              strict=True):
        m = (log.global_t_s > b + 2.0) & (log.global_t_s < a - 2.0)
        assert log.global_rel_alt_m[m].max() < 3.0


def test_burst_of_old_frames_is_no_restart():
    """A real SITL log whose frames arrive 1.4 s out of order once: no restart, and its one
    flight lasts what pymavlink measures."""
    log = FlightLog.read(SITL_TLOG)
    assert log.clock_restarts_t_s == []
    (a, b), = log.armed_intervals()
    (ra, rb), = _pymavlink_armed_intervals(SITL_TLOG)
    assert abs((b - a) - (rb - ra)) < AGREE_S


def _boot(t_log0: float, n: int, vt0: float, rate: float, dt: float = 0.02):
    t = t_log0 + dt * np.arange(n)
    return t, vt0 + rate * (t - t_log0)


def test_restart_at_speed_10_after_a_short_boot():
    """vehicle-sim at --speed 10 restarted after 5 s of simulated time: its new clock from 0
    catches up with the old one within a second of receive time, still a restart."""
    t1, v1 = _boot(100.0, 25, 0.0, 10.0)          # 0 .. 4.8 s simulated in 0.48 s
    t2, v2 = _boot(101.5, 200, 0.01, 10.0)        # restarted 1 s later, from 0.01 s
    vt, restarts = continuous_clock(np.r_[t1, t2], np.r_[v1, v2])
    assert restarts == [25]
    assert np.allclose(vt[:25], v1)
    # the second boot keeps its own rate and starts one receive interval after the first ends
    assert np.allclose(np.diff(vt[25:]), np.diff(v2))
    assert vt[25] == pytest.approx(v1[-1] + (t2[0] - t1[-1]))
    assert np.all(np.diff(vt) > 0)


def test_burst_and_real_restart_in_one_log():
    """A burst of frames 1.4 s old (back on the old clock 0.15 s later), then a reboot."""
    t1, v1 = _boot(0.0, 500, 600.0, 1.0)                  # 600 .. 610 s
    tb, vb = _boot(10.0, 10, 598.6, 1.0, dt=0.001)        # old frames, then on as before
    t2, v2 = _boot(10.15, 500, 610.15, 1.0)
    t3, v3 = _boot(40.0, 500, 26.0, 1.0)                  # rebooted: 26 s since boot
    t = np.r_[t1, tb, t2, t3]
    v = np.r_[v1, vb, v2, v3]
    vt, restarts = continuous_clock(t, v)
    assert restarts == [len(t1) + len(tb) + len(t2)]
    k = restarts[0]
    assert np.array_equal(vt[:k], v[:k])                  # the burst keeps its own times
    assert vt[k] == pytest.approx(v2[-1] + (t3[0] - t2[-1]))


def test_clock_without_samples_or_restarts():
    vt, restarts = continuous_clock(np.zeros(0), np.zeros(0))
    assert vt.size == 0 and restarts == []
    t, v = _boot(0.0, 100, 5.0, 2.0)
    vt, restarts = continuous_clock(t, v)
    assert restarts == [] and np.array_equal(vt, v)
