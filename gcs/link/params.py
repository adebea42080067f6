"""The param protocol (PX4's bitwise INT32 encoding, ``flightplan.wire``): read, set, list with
progress and cancellation. Replies are PARAM_VALUEs matched by id (read/set) or taken all
(list)."""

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


class ParamsMixin:
    """Param methods of ``VehicleLink`` (uses its core, target and cancel tokens)."""

    @staticmethod
    def decode_param(msg) -> int | float:
        """The value of a PARAM_VALUE (integers are sent bitwise in the float, as PX4 does)."""
        wire_type = M.MAV_PARAM_TYPE_INT32 if msg.param_type in INT_TYPES \
            else M.MAV_PARAM_TYPE_REAL32
        return decode_value(wire_type, msg.param_value)

    def _param_exchange(self, name: str, make_request: Callable[[int], object], retries: int,
                        timeout_s: float, cancel: CancelToken | None):
        """Send the request until a PARAM_VALUE for ``name`` comes back (or None)."""
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        with core.key_lock(target, "param", name), \
                core.expect(param_value(target, name=name)) as replies:
            request = make_request(target)
            for attempt in range(retries + 1):
                if attempt:
                    core.quality.note_retry("param")
                self.send(request)
                m = replies.get(timeout_s, token, f"param {name}")
                if m is not None:
                    return m
        return None

    def param_get(self, name: str, retries: int = 3, timeout_s: float = 0.5,
                  cancel: CancelToken | None = None):
        """(value, MAV_PARAM_TYPE) of a param; ParamError if the vehicle has none."""
        m = self._param_exchange(name, lambda t: self.mav.param_request_read_encode(
            t, AP_COMP, name.encode(), -1), retries, timeout_s, cancel)
        if m is None:
            raise ParamError(f"param {name}: the vehicle did not answer (it may not have it)")
        return self.decode_param(m), m.param_type

    def param_set(self, name: str, value: float, param_type: int | None = None,
                  retries: int = 3, timeout_s: float = 0.5, cancel: CancelToken | None = None):
        """Set a param and return the value the vehicle echoed."""
        if param_type is None:
            _, param_type = self.param_get(name, cancel=cancel)
        if param_type == M.MAV_PARAM_TYPE_REAL32:
            wire = float(value)
        else:
            try:
                wire = encode_value(M.MAV_PARAM_TYPE_INT32, value)
            except ValueError:
                raise ParamError(f"param {name}: integer param, got {value}") from None
        m = self._param_exchange(name, lambda t: self.mav.param_set_encode(
            t, AP_COMP, name.encode(), wire, param_type), retries, timeout_s, cancel)
        if m is None:
            raise ParamError(f"param {name}: no answer to PARAM_SET")
        got = self.decode_param(m)
        if not math.isclose(float(got), float(value), rel_tol=1e-6, abs_tol=1e-6):
            raise ParamError(f"param {name}: the vehicle kept {got} "
                             f"(refused {value}){self._last_text()}")
        return got

    def param_list(self, timeout_s: float = 5.0,
                   progress: Callable[[int, int], None] | None = None,
                   cancel: CancelToken | None = None) -> dict[str, int | float]:
        """All params (re-asking by index for any that went missing).

        ``progress(received, total)`` after each new param; Cancelled when cancelled.
        """
        token = self._token(cancel)
        core = self._core
        target = self.target_sysid
        got: dict[int, object] = {}
        total = None
        with core.key_lock(target, "param-list"), \
                core.expect(param_value(target)) as replies:
            self.send(self.mav.param_request_list_encode(target, AP_COMP))
            deadline = time.monotonic() + timeout_s
            last_rx = time.monotonic()
            while time.monotonic() < deadline:
                m = replies.get(0.2, token, "param list")
                if m is None:
                    if total is not None and time.monotonic() - last_rx > 0.5:
                        missing = [i for i in range(total) if i not in got]
                        if not missing:
                            break
                        for i in missing[:20]:
                            core.quality.note_retry("param")
                            self.send(self.mav.param_request_read_encode(target, AP_COMP, b"", i))
                        last_rx = time.monotonic()
                    continue
                last_rx = time.monotonic()
                if not 0 <= m.param_index < m.param_count:
                    continue                      # an answer to a read by name (index -1)
                total = m.param_count
                new = m.param_index not in got
                got[m.param_index] = m
                if new and progress:
                    progress(len(got), total)
                if len(got) >= total:
                    break
        if total is None:
            raise ParamError("param list: the vehicle sent no params")
        if len(got) < total:
            raise ParamError(f"param list: got {len(got)} of {total} params")
        return {m.param_id: self.decode_param(m) for _, m in sorted(got.items())}
