"""The MAVLink component-metadata service both sides share: the COMPONENT_METADATA message, the
general-metadata and parameter-metadata JSON files and their ``mftp://`` URIs.

A ground station asks for COMPONENT_METADATA (msg 397) with MAV_CMD_REQUEST_MESSAGE; its
``uri`` names the general-metadata file on the vehicle, read over MAVLink FTP
(``flightplan.ftp``); that file lists the other metadata files by COMP_METADATA_TYPE, among
them the parameter metadata (MAVLink devguide, services/component_information; the schemas
``general.schema.json`` and ``parameter.schema.json`` of mavlink/component_information; PX4
serves them as ``.json.xz``, QGroundControl reads them so). Files whose path ends in ``.xz``
are xz-compressed.

pymavlink 2.4.50's common dialect has neither COMPONENT_METADATA nor COMP_METADATA_TYPE: the
message is defined here (id 397, CRC extra 182, ``time_boot_ms`` uint32, ``file_crc`` uint32,
``uri`` char[100]) and registered with that dialect on import, so both sides encode and
decode it like any other message.
"""

from __future__ import annotations

import json
import lzma
import re
import struct
from collections.abc import Iterable, Mapping
from typing import Any, NamedTuple

from pymavlink.dialects.v20 import common as mavlink

from .nav_params import INT32, REAL32

__all__ = [
    "COMP_METADATA_TYPE_GENERAL", "COMP_METADATA_TYPE_PARAMETER", "MSG_ID_COMPONENT_METADATA",
    "MAVLink_component_metadata_message", "ParamMeta", "component_metadata_msg",
    "general_metadata", "param_metadata", "parse_general", "parse_params", "parse_mftp_uri",
    "decode_file", "encode_file", "bounds_of",
]

#: COMP_METADATA_TYPE (MAVLink common.xml; not in pymavlink 2.4.50)
COMP_METADATA_TYPE_GENERAL = 0
COMP_METADATA_TYPE_PARAMETER = 1
MSG_ID_COMPONENT_METADATA = 397
_CRC_EXTRA = 182
URI_LEN = 100
SCHEMA_VERSION = 1
#: param-metadata "type" names (parameter.schema.json) of this project's param types
JSON_TYPE = {REAL32: "Float", INT32: "Int32"}
_INT_JSON_TYPES = frozenset({"Uint8", "Int8", "Uint16", "Int16", "Uint32", "Int32"})


class MAVLink_component_metadata_message(mavlink.MAVLink_message):  # noqa: N801 - pymavlink's
    """COMPONENT_METADATA (397): CRC32 and MAVLink FTP URI of the general-metadata file."""

    id = MSG_ID_COMPONENT_METADATA
    msgname = "COMPONENT_METADATA"
    fieldnames = ["time_boot_ms", "file_crc", "uri"]
    ordered_fieldnames = ["time_boot_ms", "file_crc", "uri"]
    fieldtypes = ["uint32_t", "uint32_t", "char"]
    fielddisplays_by_name: dict[str, str] = {}
    fieldenums_by_name: dict[str, str] = {}
    fieldunits_by_name: dict[str, str] = {"time_boot_ms": "ms"}
    native_format = bytearray(b"<IIc")
    orders = [0, 1, 2]
    lengths = [1, 1, 1]
    array_lengths = [0, 0, URI_LEN]
    crc_extra = _CRC_EXTRA
    unpacker = struct.Struct(f"<II{URI_LEN}s")
    instance_field = None
    instance_offset = -1

    def __init__(self, time_boot_ms: int, file_crc: int, uri: bytes) -> None:
        mavlink.MAVLink_message.__init__(self, self.id, self.msgname)
        self._fieldnames = self.fieldnames
        self._instance_field = None
        self._instance_offset = -1
        self.time_boot_ms = time_boot_ms
        self.file_crc = file_crc
        self._uri_raw = uri
        self.uri = uri.split(b"\0", 1)[0].decode("ascii", errors="replace")

    def pack(self, mav, force_mavlink1: bool = False) -> bytes:
        return self._pack(mav, self.crc_extra, self.unpacker.pack(
            self.time_boot_ms, self.file_crc, self._uri_raw), force_mavlink1=force_mavlink1)


mavlink.mavlink_map.setdefault(MSG_ID_COMPONENT_METADATA, MAVLink_component_metadata_message)


def component_metadata_msg(time_boot_ms: int, file_crc: int, uri: str
                           ) -> MAVLink_component_metadata_message:
    """A COMPONENT_METADATA message; ValueError if ``uri`` does not fit its 100 chars."""
    raw = uri.encode("ascii")
    if len(raw) >= URI_LEN:
        raise ValueError(f"COMPONENT_METADATA uri: at most {URI_LEN - 1} chars (got {uri!r})")
    return MAVLink_component_metadata_message(time_boot_ms & 0xFFFFFFFF, file_crc, raw)


class ParamMeta(NamedTuple):
    """One parameter's metadata from the vehicle: wire name, type (``REAL32``/``INT32``),
    default, bounds (None where the vehicle gives none), units, short description."""

    name: str
    type: str
    default: float | int | None
    min: float | int | None
    max: float | int | None
    units: str
    description: str


# --------------------------------------------------------------------------------------
# the files
# --------------------------------------------------------------------------------------
def general_metadata(types: Mapping[int, tuple[str, int]], vendor: str = "",
                     model: str = "") -> dict[str, Any]:
    """The general-metadata document: ``types`` maps COMP_METADATA_TYPE -> (uri, fileCrc)."""
    doc: dict[str, Any] = {"version": SCHEMA_VERSION}
    if vendor:
        doc["vendorName"] = vendor
    if model:
        doc["modelName"] = model
    doc["metadataTypes"] = [{"type": t, "uri": uri, "fileCrc": crc}
                            for t, (uri, crc) in sorted(types.items())]
    return doc


def param_metadata(params: Iterable[ParamMeta], group: str = "") -> dict[str, Any]:
    """The parameter-metadata document (parameter.schema.json) of ``params``."""
    out = []
    for p in params:
        entry: dict[str, Any] = {"name": p.name, "type": JSON_TYPE[p.type],
                                 "shortDesc": p.description}
        for key, value in (("default", p.default), ("min", p.min), ("max", p.max)):
            if value is not None:
                entry[key] = value
        if p.units:
            entry["units"] = p.units
        if group:
            entry["group"] = group
        out.append(entry)
    return {"version": SCHEMA_VERSION, "parameters": out}


def encode_file(doc: Mapping[str, Any], path: str) -> bytes:
    """``doc`` as the bytes of the file ``path`` (xz-compressed JSON if it ends in .xz)."""
    data = json.dumps(doc, indent=1, sort_keys=False).encode()
    return lzma.compress(data, format=lzma.FORMAT_XZ) if path.endswith(".xz") else data


def decode_file(data: bytes, path: str) -> Any:
    """The JSON document in a metadata file (xz-decompressed if ``path`` ends in .xz or the
    data starts with the xz magic); ValueError if it is neither."""
    try:
        if path.endswith(".xz") or data.startswith(b"\xfd7zXZ\0"):
            data = lzma.decompress(data)
        return json.loads(data.decode("utf-8"))
    except (lzma.LZMAError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a metadata JSON file ({exc})") from None


def parse_general(doc: Any) -> dict[int, tuple[str, int | None]]:
    """COMP_METADATA_TYPE -> (uri, fileCrc or None) of a general-metadata document."""
    if not isinstance(doc, dict) or not isinstance(doc.get("metadataTypes"), list):
        raise ValueError("general metadata: no metadataTypes list")
    out: dict[int, tuple[str, int | None]] = {}
    for entry in doc["metadataTypes"]:
        if isinstance(entry, dict) and isinstance(entry.get("type"), int) \
                and isinstance(entry.get("uri"), str):
            crc = entry.get("fileCrc")
            out[entry["type"]] = (entry["uri"], crc if isinstance(crc, int) else None)
    return out


def _number(v: Any) -> float | int | None:
    return v if isinstance(v, int | float) and not isinstance(v, bool) else None


def parse_params(doc: Any) -> dict[str, ParamMeta]:
    """Param name -> ``ParamMeta`` of a parameter-metadata document."""
    if not isinstance(doc, dict) or not isinstance(doc.get("parameters"), list):
        raise ValueError("parameter metadata: no parameters list")
    out: dict[str, ParamMeta] = {}
    for e in doc["parameters"]:
        if not isinstance(e, dict) or not isinstance(e.get("name"), str):
            continue
        jtype = e.get("type")
        ptype = INT32 if jtype in _INT_JSON_TYPES else REAL32
        out[e["name"]] = ParamMeta(e["name"], ptype, _number(e.get("default")),
                                   _number(e.get("min")), _number(e.get("max")),
                                   str(e.get("units", "")), str(e.get("shortDesc", "")))
    return out


def bounds_of(meta: Mapping[str, ParamMeta]) -> dict[str, tuple[float, float]]:
    """Param name -> (min, max) for the params whose metadata gives both bounds (the
    ``bounds`` argument of ``NavigatorSettings.checked``)."""
    return {n: (float(m.min), float(m.max)) for n, m in meta.items()
            if m.min is not None and m.max is not None}


_MFTP = re.compile(r"^mftp://(?:\[;comp=(\d+)\])?(.*)$")


def parse_mftp_uri(uri: str) -> tuple[int | None, str]:
    """(component id or None, path) of ``mftp://[;comp=<id>]<path>``; ValueError for any
    other scheme (an http(s) fallback is not read here)."""
    m = _MFTP.match(uri)
    if m is None or not m.group(2):
        raise ValueError(f"not a MAVLink FTP URI: {uri!r}")
    return (int(m.group(1)) if m.group(1) else None), m.group(2)
