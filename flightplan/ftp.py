"""MAVLink FTP (FILE_TRANSFER_PROTOCOL, msg 110) payload codec both sides share.

The 251-byte payload (MAVLink devguide, services/ftp; PX4 ``mavlink_ftp.h``; QGC
``FTPManager``), little-endian::

    0-1 seq_number (uint16)  2 session  3 opcode  4 size  5 req_opcode  6 burst_complete
    7 padding  8-11 offset (uint32)  12-250 data (up to 239 bytes)

A reply carries the request's ``seq_number + 1``, ``opcode`` ACK or NAK and the request's
opcode in ``req_opcode``; a NAK's ``data[0]`` is a MAV_FTP_ERR code (``data[1]`` an errno with
FAILERRNO), its ``size`` 1 or 2. Opcodes and error codes are pymavlink's ``MAV_FTP_OPCODE_*``
and ``MAV_FTP_ERR_*``. ``crc32`` is the CRC-32 of MAVLink FTP's CalcFileCRC32 and of the
component-metadata ``fileCrc`` fields (PX4 ``crc32part`` with a zero start, as QGC checks it).
"""

from __future__ import annotations

import struct
from typing import NamedTuple

from pymavlink.dialects.v20 import common as mavlink

__all__ = ["FtpPayload", "HEADER_LEN", "MAX_DATA_LEN", "PAYLOAD_LEN", "ERROR_NAMES",
           "OPCODE_NAMES", "crc32", "nak_error", "pack_u32", "unpack_u32"]

M = mavlink
PAYLOAD_LEN = 251                 # FILE_TRANSFER_PROTOCOL.payload is uint8_t[251]
HEADER_LEN = 12
MAX_DATA_LEN = PAYLOAD_LEN - HEADER_LEN
_HEADER = struct.Struct("<HBBBBBBI")
_U32 = struct.Struct("<I")

#: MAV_FTP_ERR_* value -> name ("FILENOTFOUND"), for messages
ERROR_NAMES: dict[int, str] = {getattr(M, n): n[len("MAV_FTP_ERR_"):] for n in dir(M)
                               if n.startswith("MAV_FTP_ERR_") and not n.endswith("ENUM_END")}
#: MAV_FTP_OPCODE_* value -> name ("OPENFILERO")
OPCODE_NAMES: dict[int, str] = {getattr(M, n): n[len("MAV_FTP_OPCODE_"):] for n in dir(M)
                                if n.startswith("MAV_FTP_OPCODE_") and not n.endswith("ENUM_END")}


class FtpPayload(NamedTuple):
    """One FTP payload, decoded (``data`` holds ``size`` bytes)."""

    seq: int
    session: int
    opcode: int
    size: int
    req_opcode: int
    burst_complete: int
    offset: int
    data: bytes

    @classmethod
    def request(cls, seq: int, opcode: int, session: int = 0, offset: int = 0,
                data: bytes = b"", size: int | None = None) -> FtpPayload:
        """A request; ``size`` defaults to ``len(data)`` (a read gives the bytes it wants)."""
        return cls(seq & 0xFFFF, session, opcode, len(data) if size is None else size, 0, 0,
                   offset, bytes(data))

    def pack(self) -> list[int]:
        """The 251 payload bytes as the message field wants them."""
        if len(self.data) > MAX_DATA_LEN:
            raise ValueError(f"FTP data of {len(self.data)} bytes: at most {MAX_DATA_LEN}")
        raw = _HEADER.pack(self.seq & 0xFFFF, self.session, self.opcode, self.size,
                           self.req_opcode, self.burst_complete, 0, self.offset) + self.data
        return list(raw.ljust(PAYLOAD_LEN, b"\0"))

    @classmethod
    def unpack(cls, payload) -> FtpPayload:
        """Decode a received payload (list of ints or bytes); ValueError if too short."""
        raw = bytes(payload).ljust(PAYLOAD_LEN, b"\0")
        seq, session, opcode, size, req, burst, _pad, offset = _HEADER.unpack_from(raw)
        if size > MAX_DATA_LEN:
            raise ValueError(f"FTP payload size {size} > {MAX_DATA_LEN}")
        return cls(seq, session, opcode, size, req, burst, offset,
                   raw[HEADER_LEN:HEADER_LEN + size])

    def reply(self, opcode: int, data: bytes = b"", **changes) -> FtpPayload:
        """The reply to this request: seq + 1, ``req_opcode`` = this opcode."""
        fields = {"seq": (self.seq + 1) & 0xFFFF, "opcode": opcode, "req_opcode": self.opcode,
                  "size": len(data), "data": bytes(data), "burst_complete": 0}
        fields.update(changes)
        return self._replace(**fields)

    def nak(self, error: int) -> FtpPayload:
        """A NAK reply carrying ``error`` (a MAV_FTP_ERR code)."""
        return self.reply(M.MAV_FTP_OPCODE_NAK, bytes([error]))


def nak_error(p: FtpPayload) -> str:
    """The error name of a NAK payload ("FILENOTFOUND", "EOF", ...)."""
    code = p.data[0] if p.data else M.MAV_FTP_ERR_FAIL
    return ERROR_NAMES.get(code, f"error {code}")


def pack_u32(value: int) -> bytes:
    """The 4 data bytes of a uint32 answer (OpenFileRO's file size, CalcFileCRC32's CRC)."""
    return _U32.pack(value)


def unpack_u32(data: bytes) -> int:
    """The uint32 at the start of an answer's data; ValueError if it holds fewer bytes."""
    if len(data) < _U32.size:
        raise ValueError(f"FTP answer of {len(data)} bytes: a uint32 needs 4")
    return _U32.unpack_from(data)[0]


def _crc_table() -> tuple[int, ...]:
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ 0xEDB88320 if c & 1 else c >> 1
        table.append(c)
    return tuple(table)


_CRC_TABLE = _crc_table()


def crc32(data: bytes, crc: int = 0) -> int:
    """CRC-32 (reflected polynomial 0xEDB88320) continued from ``crc``, without the initial
    and final inversion: PX4's ``crc32part`` (CalcFileCRC32 and metadata ``fileCrc``)."""
    for b in data:
        crc = _CRC_TABLE[(crc ^ b) & 0xFF] ^ (crc >> 8)
    return crc & 0xFFFFFFFF
