"""The param protocol (PX4's bitwise INT32 encoding, ``flightplan.wire``): read, set, list with
progress and cancellation. Replies are PARAM_VALUEs matched by id (read/set) or taken all
(list).

On a lossy link (unless the caller gives ``retries``: then exactly that many resends, each
after ``timeout_s``): a read or a set is sent again after a timeout from the measured round
trip (``flightplan.retry``, the estimate the mission protocol keeps; ``timeout_s``, MAVSDK's 0.5 s,
is the ceiling), as often as the measured loss needs (``VehicleLink.loss_tries``: at 30 % loss each
way 18 sends, where MAVSDK's and QGroundControl's fixed 4-6 leave 2-7 % unanswered), and is
given up no sooner than MAVSDK would (4 x ``timeout_s``: a vehicle without the param stays
silent, as PX4 does, and a slow one is not taken for it). A set whose echo disagrees is sent
once more before it counts as refused (a late answer to an earlier read may carry the old
value). A list asks again for the whole list until the first param comes, then by index for
the missing ones (as MAVSDK and QGroundControl do), and gives up only after ``timeout_s``
without a new param."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from flightplan.wire import decode_value, encode_value

from .cancel import CancelToken
from .constants import AP_COMP, M
from .errors import ParamError
from .replies import param_value

INT_TYPES = (M.MAV_PARAM_TYPE_INT32, M.MAV_PARAM_TYPE_UINT32, M.MAV_PARAM_TYPE_INT16,
             M.MAV_PARAM_TYPE_INT8, M.MAV_PARAM_TYPE_UINT8, M.MAV_PARAM_TYPE_UINT16)


#: sends of a read or a set on a clean link (MAVSDK's first and 3 retries); the exchange lasts
#: at least that many timeouts before "no answer"
PARAM_TRIES = 4
#: the shortest retry timeout of a read or a set (wall s)
PARAM_MIN_RETRY_S = 0.05
#: indexes re-asked at once in a list, after a silence of the round trip's retry timeout
#: (``flightplan.retry``), within these bounds (wall s)
LIST_BATCH = 20
LIST_MIN_QUIET_S = 0.1
LIST_QUIET_S = 0.5


class ParamsMixin:
    """Param methods of ``VehicleLink`` (uses its core, target and cancel tokens)."""

    @staticmethod
    def decode_param(msg) -> int | float:
        """The value of a PARAM_VALUE (integers are sent bitwise in the float, as PX4 does)."""
        wire_type = M.MAV_PARAM_TYPE_INT32 if msg.param_type in INT_TYPES \
            else M.MAV_PARAM_TYPE_REAL32
        return decode_value(wire_type, msg.param_value)

    def _param_timeout_s(self, ceiling_s: float, tries: int) -> float:
        """The retry timeout of a read or a set: from the vehicle's round trip (shared with
        the mission protocol and FTP: ``_round_trip``), within [``PARAM_MIN_RETRY_S``, ceiling]."""
        return min(ceiling_s, max(PARAM_MIN_RETRY_S,
                                  self._round_trip().timeout_s(ceiling_s, tries)))

    def _param_exchange(self, name: str, make_request: Callable[[int], object],
                        retries: int | None, timeout_s: float, cancel: CancelToken | None,
                        accept: Callable[[object], bool] = lambda m: True,
                        disagree_tries: int = 1):
        """Send the request (see the module for how often) until a PARAM_VALUE for ``name``
        comes back that ``accept`` takes, or ``disagree_tries`` answers in a row (to as many
        sends) it does not take (then the last of them); None when none came."""
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        adaptive = retries is None
        tries = self.loss_tries(PARAM_TRIES) if adaptive else retries + 1
        timer = self._round_trip()
        t0 = time.monotonic()
        last, disagreed, attempt = None, 0, 0
        with core.key_lock(target, "param", name), \
                core.expect(param_value(target, name=name)) as replies:
            request = make_request(target)
            while attempt < tries or (adaptive and
                                      time.monotonic() - t0 < PARAM_TRIES * timeout_s):
                if attempt < tries:
                    if attempt:
                        core.quality.note_retry("param")
                    attempt += 1
                    sent_at = time.monotonic()
                    self.send(request)
                    wait = self._param_timeout_s(timeout_s, attempt) if adaptive \
                        else timeout_s
                    deadline = sent_at + wait
                else:                     # all sent: a late answer may still come
                    deadline = t0 + PARAM_TRIES * timeout_s
                answered = False
                while (m := replies.get(deadline - time.monotonic(), token,
                                        f"param {name}")) is not None:
                    rtt = time.monotonic() - sent_at
                    if attempt == 1:
                        timer.sample(rtt)
                    else:
                        timer.lower_bound(rtt)
                    if accept(m):
                        return m
                    last, answered = m, True
                if answered:
                    disagreed += 1
                    if disagreed >= disagree_tries:
                        return last
        return last

    def param_get(self, name: str, retries: int | None = None, timeout_s: float = 0.5,
                  cancel: CancelToken | None = None):
        """(value, MAV_PARAM_TYPE) of a param; ParamError if the vehicle has none.
        ``retries``: resends after the first (None: as the measured loss needs, see the
        module)."""
        m = self._param_exchange(name, lambda t: self.mav.param_request_read_encode(
            t, AP_COMP, name.encode(), -1), retries, timeout_s, cancel)
        if m is None:
            raise ParamError(f"param {name}: the vehicle did not answer (it may not have it)")
        return self.decode_param(m), m.param_type

    def param_set(self, name: str, value: float, param_type: int | None = None,
                  retries: int | None = None, timeout_s: float = 0.5,
                  cancel: CancelToken | None = None):
        """Set a param and return the value the vehicle echoed; ParamError when it kept
        another value (two echoes in a row disagree) or never answered."""
        if param_type is None:
            _, param_type = self.param_get(name, retries=retries, cancel=cancel)
        if param_type == M.MAV_PARAM_TYPE_REAL32:
            wire = float(value)
        else:
            try:
                wire = encode_value(M.MAV_PARAM_TYPE_INT32, value)
            except ValueError:
                raise ParamError(f"param {name}: integer param, got {value}") from None

        def same(m) -> bool:
            return math.isclose(float(self.decode_param(m)), float(value), rel_tol=1e-6,
                                abs_tol=1e-6)

        m = self._param_exchange(name, lambda t: self.mav.param_set_encode(
            t, AP_COMP, name.encode(), wire, param_type), retries, timeout_s, cancel,
            accept=same, disagree_tries=2)
        if m is None:
            raise ParamError(f"param {name}: no answer to PARAM_SET")
        got = self.decode_param(m)
        if not same(m):
            raise ParamError(f"param {name}: the vehicle kept {got} "
                             f"(refused {value}){self._last_text()}")
        return got

    def param_list(self, timeout_s: float = 5.0,
                   progress: Callable[[int, int], None] | None = None,
                   cancel: CancelToken | None = None) -> dict[str, int | float]:
        """All params: PARAM_REQUEST_LIST, sent again until the first param comes, then the
        missing ones asked for by index, ``LIST_BATCH`` at a time after a silence of the
        retry timeout (``LIST_MIN_QUIET_S`` .. ``LIST_QUIET_S``); ParamError after
        ``timeout_s`` (wall s) without a new param.

        ``progress(received, total)`` after each new param; Cancelled when cancelled.
        """
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        got: dict[int, object] = {}
        total = None
        with core.key_lock(target, "param-list"), \
                core.expect(param_value(target)) as replies:
            timer = self._round_trip()
            self.send(self.mav.param_request_list_encode(target, AP_COMP))
            last_new = last_rx = sent_at = time.monotonic()
            sends = 1                    # of the last request (list or batch) so far
            while time.monotonic() - last_new < timeout_s:
                quiet = max(LIST_MIN_QUIET_S, self._param_timeout_s(LIST_QUIET_S, sends))
                m = replies.get(min(0.05, quiet), token, "param list")
                now = time.monotonic()
                if m is None:
                    if now - last_rx <= quiet:
                        continue
                    last_rx = sent_at = now
                    core.quality.note_retry("param")
                    if total is None:            # the request or all its answers lost
                        self.send(self.mav.param_request_list_encode(target, AP_COMP))
                        sends += 1
                        continue
                    missing = [i for i in range(total) if i not in got]
                    for i in missing[:LIST_BATCH]:
                        self.send(self.mav.param_request_read_encode(target, AP_COMP, b"", i))
                    sends = 1
                    continue
                if sent_at is not None:          # the first answer to the last request
                    (timer.sample if sends == 1 else timer.lower_bound)(now - sent_at)
                    sent_at = None
                last_rx = now
                if not 0 <= m.param_index < m.param_count:
                    continue                      # an answer to a read by name (index -1)
                total = m.param_count
                if m.param_index in got:
                    continue
                got[m.param_index] = m
                last_new = now
                if progress:
                    progress(len(got), total)
                if len(got) >= total:
                    break
        if total is None:
            raise ParamError("param list: the vehicle sent no params")
        if len(got) < total:
            raise ParamError(f"param list: got {len(got)} of {total} params")
        return {m.param_id: self.decode_param(m) for _, m in sorted(got.items())}
