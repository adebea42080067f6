"""A ULog file writer (PX4 docs/en/dev_log/ulog_file_format.md, version 1 files as PX4's logger
writes them): the header, the definitions section (flag bits, formats, information messages,
initial and default parameters) and the data section (subscriptions, data, logged strings,
parameter changes, sync markers).  Little-endian throughout; strings without a terminating NUL.
"""

from __future__ import annotations

import struct
from typing import BinaryIO

from .topics import Topic

__all__ = ["UlogWriter", "ULOG_MAGIC"]

ULOG_MAGIC = b"ULog\x01\x12\x35"
_FILE_VERSION = 1
_HEADER = struct.Struct("<7sBQ")          # magic, version, start timestamp (us)
_MSG = struct.Struct("<HB")               # msg_size, msg_type
_FLAG_BITS = struct.Struct("<8B8B3Q")     # compat, incompat, appended offsets
_COMPAT_DEFAULT_PARAMETERS = 1            # compat_flags[0] bit 0: 'Q' messages present
_DEFAULT_SYSTEM = 1                       # 'Q' default_types bit 0: the system-wide default
_SYNC_MAGIC = bytes([0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12])
_MAX_MSG = 0xFFFF                         # msg_size is 16 bits
_LOG_LEVEL_0 = ord("0")                   # logged strings carry the severity as '0'..'7'

# message types
_B, _F, _I, _P, _Q, _A, _D, _L, _S = (ord(c) for c in "BFIPQADLS")


def _key(ctype: str, name: str) -> bytes:
    k = f"{ctype} {name}".encode("ascii")
    if len(k) > 255:
        raise ValueError(f"ULog key too long: {name!r}")
    return bytes([len(k)]) + k


class UlogWriter:
    """Writes one ULog file to ``out`` (an open binary file).  Call ``header`` first, then the
    definitions (``format``, ``info``, ``param``, ``default``), then ``subscribe`` and the
    data-section messages (``data``, ``log``, ``param`` for a change, ``sync``)."""

    def __init__(self, out: BinaryIO) -> None:
        self.out = out
        self._ids: dict[str, int] = {}
        self._topics: dict[str, Topic] = {}

    def _msg(self, msg_type: int, body: bytes) -> None:
        if len(body) > _MAX_MSG:
            raise ValueError(f"ULog message of {len(body)} bytes: more than {_MAX_MSG}")
        self.out.write(_MSG.pack(len(body), msg_type) + body)

    # ---- header and definitions
    def header(self, start_us: int, default_params: bool = False) -> None:
        """The file header and the flag bits (the first message, at its fixed offset)."""
        self.out.write(_HEADER.pack(ULOG_MAGIC, _FILE_VERSION, int(start_us)))
        compat = [_COMPAT_DEFAULT_PARAMETERS if default_params else 0] + [0] * 7
        self._msg(_B, _FLAG_BITS.pack(*compat, *([0] * 8), 0, 0, 0))

    def format(self, topic: Topic) -> None:
        """The format message of ``topic``."""
        self._topics[topic.name] = topic
        self._msg(_F, topic.format_text().encode("ascii"))

    def info(self, name: str, value: str | int) -> None:
        """An information message: a string (``char[len]``) or an int32 value."""
        if isinstance(value, str):
            v = value.encode("utf-8")
            self._msg(_I, _key(f"char[{len(v)}]", name) + v)
        else:
            self._msg(_I, _key("int32_t", name) + struct.pack("<i", int(value)))

    def info_uint32(self, name: str, value: int) -> None:
        """An information message with a uint32 value (``ver_sw_release``)."""
        self._msg(_I, _key("uint32_t", name) + struct.pack("<I", int(value)))

    @staticmethod
    def _param_body(name: str, value: int | float, is_int: bool) -> bytes:
        if is_int:
            return _key("int32_t", name) + struct.pack("<i", int(value))
        return _key("float", name) + struct.pack("<f", float(value))

    def param(self, name: str, value: int | float, is_int: bool) -> None:
        """A parameter: its initial value in the definitions, a change in the data section."""
        self._msg(_P, self._param_body(name, value, is_int))

    def default(self, name: str, value: int | float, is_int: bool) -> None:
        """A parameter's system-wide default (where it differs from the value)."""
        self._msg(_Q, bytes([_DEFAULT_SYSTEM]) + self._param_body(name, value, is_int))

    # ---- data section
    def subscribe(self, topic_name: str, multi_id: int = 0) -> int:
        """The subscription message of a topic whose format was written; returns its msg_id."""
        if topic_name not in self._topics:
            raise KeyError(f"{topic_name}: no format written")
        msg_id = len(self._ids)
        self._ids[topic_name] = msg_id
        self._msg(_A, struct.pack("<BH", multi_id, msg_id) + topic_name.encode("ascii"))
        return msg_id

    def data(self, topic_name: str, values: dict) -> None:
        """One sample of a subscribed topic (``values``: field -> value; see ``Topic.pack``)."""
        body = self._topics[topic_name].pack(values)
        self._msg(_D, struct.pack("<H", self._ids[topic_name]) + body)

    def log(self, severity: int, timestamp_us: int, text: str) -> None:
        """A logged string at MAVLink/syslog severity 0..7."""
        level = _LOG_LEVEL_0 + min(7, max(0, int(severity)))
        self._msg(_L, struct.pack("<BQ", level, int(timestamp_us)) + text.encode("utf-8"))

    def sync(self) -> None:
        """A synchronisation marker (a reader recovers from corruption at the next one)."""
        self._msg(_S, _SYNC_MAGIC)
