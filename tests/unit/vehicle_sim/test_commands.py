"""Command decoding without a link (``vehicle_sim.mavlink.commands``): COMMAND_INT frames decode
or are refused, and a resend (``confirmation`` > 0) is recognised only as MAVLink defines it."""

import math

import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.mavlink.commands import (  # noqa: E402
    MAV_RESULT_UNSUPPORTED_MAV_FRAME,
    Retransmissions,
    decode_command_int,
)

M = mavutil.mavlink
NAN = float("nan")
ARM = M.MAV_CMD_COMPONENT_ARM_DISARM


# ------------------------------------------------------------------ pure decoding
def test_command_int_frame_is_ignored_and_z_kept_as_px4_v1_16_does():
    """PX4 v1.14-v1.16 (mavlink_receiver.cpp handle_message_command_int): x/y are lat/lon
    degE7 and z is param 7 whatever the frame; MAVSDK's do_orbit sends frame 3 with an AMSL
    z, and that z must not be read as relative to home."""
    for frame in (M.MAV_FRAME_GLOBAL_INT, M.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                  M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_FRAME_GLOBAL, M.MAV_FRAME_MISSION,
                  M.MAV_FRAME_LOCAL_NED):
        d = decode_command_int(M.MAV_CMD_DO_ORBIT, frame, (10, 2, 0, NAN), 473980362,
                               85450146, 498.0)
        assert d.error == "", frame
        assert d.params[:3] == (10, 2, 0) and math.isnan(d.params[3])
        assert d.params[4:] == pytest.approx((47.3980362, 8.5450146, 498.0)), frame
    d = decode_command_int(M.MAV_CMD_DO_REPOSITION, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                           (0, 0, 0, 0), 2**31 - 1, 2**31 - 1, 10.0)
    assert math.isnan(d.params[4]) and math.isnan(d.params[5]) and d.params[6] == 10.0
    # a NaN sent as an int in x and y: DENIED, as PX4
    d = decode_command_int(M.MAV_CMD_DO_REPOSITION, M.MAV_FRAME_GLOBAL_INT, (0, 0, 0, 0),
                           0x7FF80000, 0x7FF80000, 10.0)
    assert d.error and d.result == M.MAV_RESULT_DENIED


def test_command_int_strict_frames_as_px4_main():
    """QT_CMDINT_STRICT = 1: PX4 main (8a8496d) refuses every frame but GLOBAL_INT, even for
    commands without a position."""
    for frame in (M.MAV_FRAME_GLOBAL, M.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                  M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_FRAME_MISSION, M.MAV_FRAME_LOCAL_NED):
        d = decode_command_int(M.MAV_CMD_DO_SET_MODE, frame, (1, 4, 3, 0), 0, 0, 0.0,
                               strict=True)
        assert d.result == MAV_RESULT_UNSUPPORTED_MAV_FRAME
        assert d.error == f"COMMAND_INT 176: frame {frame} unsupported"
    d = decode_command_int(M.MAV_CMD_DO_REPOSITION, M.MAV_FRAME_GLOBAL_INT, (-1, 1, 0, NAN),
                           473977420, 85455940, 500.0, strict=True)
    assert d.error == "" and d.params[4:] == pytest.approx((47.397742, 8.545594, 500.0))


def test_retransmissions_only_as_mavlink_defines_them():
    r = Retransmissions(window_s=3.0)
    src, p = (255, 190), (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert not r.is_resend(src, ARM, 0, p, 0.0)
    r.answered(src, ARM, 0, p, True, 0.0)
    assert not r.is_resend(src, ARM, 0, p, 0.1)              # a fresh command always runs
    assert r.is_resend(src, ARM, 1, p, 0.5)                  # the same one resent
    assert not r.is_resend((254, 190), ARM, 1, p, 0.5)       # another source
    assert not r.is_resend(src, ARM, 1, (0.0,) * 7, 0.5)     # other params: a new command
    assert not r.is_resend(src, ARM, 1, p, 3.5)              # too late
    r.answered(src, ARM, 0, p, False, 1.0)                   # refusals are not remembered
    assert not r.is_resend(src, ARM, 1, p, 1.1)


def test_duplicated_and_reordered_transmissions_are_repeats_not_new_commands():
    """Exactly once over a link that duplicates and reorders: the same frame again (same seq)
    and resends in any order are repeats; a fresh frame (confirmation 0, new seq) runs."""
    r = Retransmissions(window_s=5.0)
    src, p = (255, 190), (0.0, 0.0, 0.0, 0.0, 1.0, 17.0, 0.0)
    r.answered(src, ARM, 0, p, True, 0.0, seq=10)
    assert r.is_resend(src, ARM, 0, p, 0.1, seq=10)          # the datagram duplicated
    assert not r.is_resend(src, ARM, 0, p, 0.1, seq=11)      # a new command, same params
    assert r.is_resend(src, ARM, 2, p, 1.0, seq=13)          # confirmation 2 first ...
    r.answered(src, ARM, 2, p, True, 1.0, seq=13)
    assert r.is_resend(src, ARM, 1, p, 1.1, seq=12)          # ... then the late 1
    assert r.is_resend(src, ARM, 0, p, 1.2, seq=10)          # and a late copy of the original
    assert r.is_resend(src, ARM, 3, p, 5.9, seq=14)          # the window runs from the last
    assert not r.is_resend(src, ARM, 3, p, 6.1, seq=14)
    r.answered(src, ARM, 0, p, True, 7.0, seq=20)            # a new one: a new record
    assert not r.is_resend(src, ARM, 0, p, 7.1, seq=10)


def test_a_new_process_repeating_an_earlier_frames_bytes_is_a_new_command():
    """A ground station's new process numbers its frames from 0 again: its ARM may have the
    sequence number of the last process's ARM. It follows the sender's previous frame, so it
    is new; a true copy follows frames with later numbers, or its own original."""
    r = Retransmissions(window_s=5.0)
    src, p = (255, 190), (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for seq in range(5):
        r.note_frame(src, seq)
    r.answered(src, ARM, 0, p, True, 0.0, seq=5)
    r.note_frame(src, 5)
    assert r.is_resend(src, ARM, 0, p, 0.01, seq=5)          # the datagram right again
    for seq in (6, 7):
        r.note_frame(src, seq)
    assert r.is_resend(src, ARM, 0, p, 0.2, seq=5)           # a copy behind later frames
    for seq in range(5):                                     # the next process, from 0
        r.note_frame(src, seq)
    assert not r.is_resend(src, ARM, 0, p, 0.3, seq=5)
    assert r.is_resend(src, ARM, 1, p, 0.3, seq=6)           # its resends still count


def test_a_duplicate_comes_within_a_second_or_is_a_new_command():
    r = Retransmissions(window_s=5.0, duplicate_window_s=1.0)
    src, p = (255, 190), (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    r.answered(src, ARM, 0, p, True, 0.0, seq=9)
    assert r.is_resend(src, ARM, 0, p, 0.9, seq=9)
    assert not r.is_resend(src, ARM, 0, p, 1.1, seq=9)
    assert r.is_resend(src, ARM, 2, p, 4.0, seq=12)          # resends: the longer window
