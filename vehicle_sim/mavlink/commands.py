"""Decoding of incoming MAVLink commands (no I/O, no vehicle state): COMMAND_INT frames and
retransmissions of COMMAND_LONG.

* ``decode_command_int`` turns a COMMAND_INT into the seven COMMAND_LONG-style params, as the
  latest PX4 release reads it (v1.14-v1.16, ``mavlink_receiver.cpp``
  handle_message_command_int; px4-semantics.md §6): the frame is ignored, x/y are lat/lon
  degE7 (both INT32_MAX: not set, NaN), z goes to param 7 as it is, and every command that
  reads an altitude there (DO_REPOSITION, DO_ORBIT, NAV_TAKEOFF, DO_SET_HOME, ...) reads it
  AMSL. So MAVSDK's ``action.do_orbit`` and ``set_home``, which send frame 3
  (GLOBAL_RELATIVE_ALT) with an AMSL z, work as against PX4. x = y = 0x7ff80000 (a NaN sent
  as an int) is DENIED, as PX4 does. ``strict`` (param ``QT_CMDINT_STRICT``, off by default)
  gives PX4 main's rule since 2026-02 (8a8496d): any frame but GLOBAL_INT (5) is refused with
  MAV_RESULT_COMMAND_UNSUPPORTED_MAV_FRAME.
* ``Retransmissions`` recognises a resend as MAVLink defines it: ``confirmation`` > 0, from
  the same source, of the same command with the same params, shortly after it was answered,
  and a duplicated datagram (the same frame ``seq``, soon, and not newer than the frame the
  sender sent before it: a new process of a ground station numbers its frames from 0 again and
  may repeat an earlier one's bytes). Only ACCEPTED answers are remembered,
  so a refused command is re-evaluated when resent, and a fresh command (``confirmation`` 0,
  a new frame) always runs, as PX4 runs every command it receives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

M = mavlink
#: MAV_RESULT_COMMAND_UNSUPPORTED_MAV_FRAME (spec value 9); the common.xml of the pymavlink in
#: use predates it.
MAV_RESULT_UNSUPPORTED_MAV_FRAME: int = getattr(
    M, "MAV_RESULT_COMMAND_UNSUPPORTED_MAV_FRAME", 9)
#: an int32 x/y of this value means "not set" (spec COMMAND_INT)
INT32_MAX = 2**31 - 1
#: x and y both this: the bit pattern of a float NaN sent as an int32 (PX4 DENIES it)
NAN_AS_INT32 = 0x7FF80000
#: frames of SET_POSITION_TARGET_GLOBAL_INT (the COMMAND_INT frame is ignored, as PX4)
GLOBAL_AMSL_FRAMES = (M.MAV_FRAME_GLOBAL, M.MAV_FRAME_GLOBAL_INT)
GLOBAL_RELATIVE_FRAMES = (M.MAV_FRAME_GLOBAL_RELATIVE_ALT, M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
#: resends are looked for this long (wall s) after the last answer: longer than a ground station
#: takes for its three resends (MAVSDK: 0.5 s apart; this project's gcs: 1 s), with margin
RETRANSMISSION_WINDOW_S = 5.0
#: a duplicated datagram comes this soon (wall s) after the last answer or not at all: a
#: network's copy, or a sender's second copy, is milliseconds behind the first
DUPLICATE_WINDOW_S = 1.0


@dataclass(frozen=True)
class DecodedCommandInt:
    """A COMMAND_INT as params 1-7 (p5/p6 lat/lon deg or NaN, p7 = z, AMSL where an altitude);
    or its refusal: ``result`` (a MAV_RESULT, 0 = none) and ``error`` (a STATUSTEXT)."""

    params: tuple[float, ...] = ()
    result: int = 0
    error: str = ""


def decode_command_int(command: int, frame: int, p1_4: tuple[float, float, float, float],
                       x: int, y: int, z: float, strict: bool = False) -> DecodedCommandInt:
    """COMMAND_INT fields as COMMAND_LONG params, the frame ignored (PX4 v1.14-v1.16): x/y
    degE7 (both INT32_MAX: NaN), z as it is. ``strict``: PX4 main, only GLOBAL_INT (5)."""
    if x == NAN_AS_INT32 and y == NAN_AS_INT32:
        return DecodedCommandInt(result=M.MAV_RESULT_DENIED,
                                 error=f"COMMAND_INT {command}: x/y invalid (NaN as int)")
    if strict and frame != M.MAV_FRAME_GLOBAL_INT:
        return DecodedCommandInt(result=MAV_RESULT_UNSUPPORTED_MAV_FRAME,
                                 error=f"COMMAND_INT {command}: frame {frame} unsupported")
    if x == INT32_MAX and y == INT32_MAX:
        lat = lon = float("nan")
    else:
        lat, lon = x / 1e7, y / 1e7
    return DecodedCommandInt((*p1_4, lat, lon, z))


def _param_key(params: tuple[float, ...]) -> tuple:
    return tuple(round(v, 6) if isinstance(v, float) and math.isfinite(v) else repr(v)
                 for v in params)


class Retransmissions:
    """The ACCEPTED answers of recent commands, to recognise their repeats (MAVLink command
    protocol: a resend carries ``confirmation`` > 0), so that a command runs exactly once
    however many of its transmissions and ACKs a link loses, duplicates or reorders.

    A repeat is a COMMAND_LONG from the same source, of the same command with the same params,
    within ``window_s`` of the last answer, that is either a resend (``confirmation`` > 0, in
    any order: a late confirmation 1 after a 2 is still a resend) or the very same frame again
    (a datagram the network duplicated: the same ``confirmation`` and frame ``seq``). It is
    answered with the remembered result and not run again. PX4 itself runs every command it
    receives; this is stricter, as the MAVLink command protocol intends.

    MAVLink cannot tell two identical commands apart when the first transmission of the second
    is lost and its resend arrives within the window: it is taken as a resend of the first.
    Commands meant to repeat carry what distinguishes them (DO_DIGICAM_CONTROL's param 6,
    "command identity"). Refusals are not remembered: a refused command is evaluated again
    when resent (nothing ran, so nothing can run twice)."""

    def __init__(self, window_s: float = RETRANSMISSION_WINDOW_S,
                 duplicate_window_s: float = DUPLICATE_WINDOW_S) -> None:
        self.window_s = window_s
        self.duplicate_window_s = duplicate_window_s
        #: (sysid, compid, command) -> (param key, {(confirmation, seq) seen}, last answer s,
        #: the ACK frame sent)
        self._last: dict[tuple[int, int, int], tuple[tuple, set, float, bytes]] = {}
        #: (sysid, compid) -> the sequence number of the last frame received from it
        self._prev_seq: dict[tuple[int, int], int] = {}

    def note_frame(self, source: tuple[int, int], seq: int) -> None:
        """Every frame received from ``source``, after it was handled: its sequence number is
        what the next frame's is compared with."""
        self._prev_seq[source] = seq

    def _newer(self, source: tuple[int, int], seq: int) -> bool:
        """Whether ``seq`` follows the sender's previous frame (1..127 ahead, mod 256): the
        next frame of a sender, never a copy of one that came already."""
        prev = self._prev_seq.get(source)
        return prev is not None and 0 < (seq - prev) % 256 < 128

    def is_resend(self, source: tuple[int, int], command: int, confirmation: int,
                  params: tuple[float, ...], now_s: float, seq: int | None = None) -> bool:
        """Whether this COMMAND_LONG repeats one already executed and ACCEPTED: then only its
        ACK is to be repeated. ``seq``: the frame's sequence number (duplicates share it)."""
        last = self._last.get((*source, command))
        if last is None:
            return False
        key, seen, t, _ = last
        if key != _param_key(params) or now_s - t > self.window_s:
            return False
        if confirmation > 0:
            return True
        return seq is not None and (confirmation, seq) in seen and \
            now_s - t <= self.duplicate_window_s and not self._newer(source, seq)

    def ack_frame(self, source: tuple[int, int], command: int) -> bytes:
        """The ACK frame first sent for the remembered command: every repeat gets this very
        frame again, so a ground station tells it (by its bytes, sequence number included) from
        the answer to a later command, and takes the first copy that reaches it."""
        last = self._last.get((*source, command))
        return last[3] if last is not None else b""

    def answered(self, source: tuple[int, int], command: int, confirmation: int,
                 params: tuple[float, ...], accepted: bool, now_s: float,
                 seq: int | None = None, ack: bytes = b"") -> None:
        """Record the answer (``ack``: its frame) to a command that ran, or to a repeat of it:
        that refreshes the record and remembers the repeat's transmission too."""
        k = (*source, command)
        if not accepted:
            self._last.pop(k, None)
            return
        key = _param_key(params)
        last = self._last.get(k)
        if last is not None and last[0] == key and self.is_resend(source, command,
                                                                 confirmation, params, now_s,
                                                                 seq):
            last[1].add((confirmation, seq))
            self._last[k] = (key, last[1], now_s, last[3] or ack)
        else:
            self._last[k] = (key, {(confirmation, seq)}, now_s, ack)
        if len(self._last) > 256:
            self._last = {kk: v for kk, v in self._last.items()
                          if now_s - v[2] <= self.window_s}
