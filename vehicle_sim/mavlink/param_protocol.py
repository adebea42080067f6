"""The MAVLink parameter protocol of the vehicle (PARAM_REQUEST_LIST, PARAM_REQUEST_READ by
name or index, PARAM_SET), served from its ``ParamStore``; PX4's INT32 bit-cast on the wire
(``flightplan.wire``). Part of ``MavlinkEndpoint``."""

from __future__ import annotations

from pymavlink.dialects.v20 import common as mavlink

from flightplan.wire import MAV_PARAM_TYPE, decode_value, encode_value
from vehicle_sim.mavlink.fields import text_field
from vehicle_sim.mavlink.link import Link, Peer
from vehicle_sim.params.store import ParamError

M = mavlink


class ParamProtocol:
    """The param protocol's message handlers (mixin of ``MavlinkEndpoint``)."""

    def _param_msg(self, index: int):
        d = self.params.def_at(index)
        ptype = MAV_PARAM_TYPE[d.type]
        return self.mav.param_value_encode(d.name.encode(), encode_value(d.type, self.params.get(
            d.name)), ptype, self.params.count, index)

    def _on_param_request_list(self, link: Link, msg, peer: Peer) -> None:
        for i in range(self.params.count):
            self._send(link, self._param_msg(i))

    def _on_param_request_read(self, link: Link, msg, peer: Peer) -> None:
        if msg.param_index >= 0:
            if msg.param_index < self.params.count:
                self._send(link, self._param_msg(msg.param_index))
            return
        name = text_field(msg.param_id)
        try:
            self._send(link, self._param_msg(self.params.index_of(name)))
        except (KeyError, ParamError):
            pass                                   # PX4 stays silent on unknown names

    def _on_param_set(self, link: Link, msg, peer: Peer) -> None:
        name = text_field(msg.param_id)
        try:
            idx = self.params.index_of(name)
        except (KeyError, ParamError):
            self.statustext(f"param {name} unknown", M.MAV_SEVERITY_WARNING)
            return
        d = self.params.def_at(idx)
        try:
            value = decode_value(d.type, msg.param_value)
            self.params.set(name, value)
        except (ParamError, ValueError, OverflowError) as exc:
            self.statustext(str(exc)[:50], M.MAV_SEVERITY_WARNING)
        # echo the (possibly unchanged) value with its own type, as PX4 does
        self.broadcast(self._param_msg(idx))
