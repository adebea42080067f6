"""Which received message answers which request, as the protocols define it:
COMMAND_ACK by command and target; PARAM_VALUE by id or index; MISSION_* by mission type (and
sequence, for items); FILE_TRANSFER_PROTOCOL by sender (the FTP client checks the sequence
number). Every matcher also checks the sender (the vehicle asked) and, where the
message has one, that it is addressed to us (target 0 = broadcast, as MAVLink 1 sends)."""

from __future__ import annotations

from collections.abc import Callable


def _to_us(msg, gcs_sysid: int) -> bool:
    return getattr(msg, "target_system", 0) in (0, gcs_sysid)


def command_ack(sysid: int, command: int, gcs_sysid: int) -> Callable[[object], bool]:
    """COMMAND_ACK of ``command`` from ``sysid``."""
    def match(m) -> bool:
        return (m.get_type() == "COMMAND_ACK" and m.get_srcSystem() == sysid
                and m.command == command and _to_us(m, gcs_sysid))
    return match


def param_value(sysid: int, name: str | None = None,
                index: int | None = None) -> Callable[[object], bool]:
    """PARAM_VALUE from ``sysid`` with id ``name`` or index ``index`` (any, if neither)."""
    def match(m) -> bool:
        if m.get_type() != "PARAM_VALUE" or m.get_srcSystem() != sysid:
            return False
        if name is None and index is None:
            return True
        return (name is not None and m.param_id == name) or \
            (index is not None and index >= 0 and m.param_index == index)
    return match


def mission(sysid: int, mission_type: int, types: tuple[str, ...],
            gcs_sysid: int) -> Callable[[object], bool]:
    """MISSION_* messages of ``types`` (and every MISSION_ACK) of ``mission_type`` from
    ``sysid``; the caller checks item sequences against what it asked for."""
    wanted = (*types, "MISSION_ACK")

    def match(m) -> bool:
        return (m.get_type() in wanted and m.get_srcSystem() == sysid
                and getattr(m, "mission_type", 0) == mission_type and _to_us(m, gcs_sysid))
    return match


def ftp_reply(sysid: int, gcs_sysid: int) -> Callable[[object], bool]:
    """FILE_TRANSFER_PROTOCOL from ``sysid`` addressed to us (the caller matches the payload's
    sequence number and ``req_opcode``)."""
    def match(m) -> bool:
        return (m.get_type() == "FILE_TRANSFER_PROTOCOL" and m.get_srcSystem() == sysid
                and _to_us(m, gcs_sysid))
    return match


def message(sysid: int, msg_type: str) -> Callable[[object], bool]:
    """Any ``msg_type`` message from ``sysid``."""
    def match(m) -> bool:
        return m.get_type() == msg_type and m.get_srcSystem() == sysid
    return match
