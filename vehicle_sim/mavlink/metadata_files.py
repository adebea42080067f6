"""The vehicle's component-metadata files, generated from its param table: a general-metadata
JSON naming a parameter-metadata JSON (xz-compressed, as PX4 serves it) with every param's
type, default, min, max, units and short description (``vehicle_sim.params.table``).

The files are served read-only over MAVLink FTP (``ftp_server``) under the paths below; the
COMPONENT_METADATA message carries the general file's URI and CRC32. Pure: no MAVLink I/O.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from flightplan.component_metadata import (
    COMP_METADATA_TYPE_PARAMETER,
    ParamMeta,
    encode_file,
    general_metadata,
    param_metadata,
)
from flightplan.ftp import crc32
from vehicle_sim.params.table import PARAM_DEFS, ParamDef

__all__ = ["GENERAL_PATH", "PARAMS_PATH", "MetadataFiles", "metadata_files", "param_meta"]

#: where the files live on the vehicle's FTP root (PX4 keeps them in etc/extras)
GENERAL_PATH = "/etc/extras/component_general.json"
PARAMS_PATH = "/etc/extras/parameters.json.xz"


def _uri(path: str) -> str:
    return "mftp://" + path


def _bound(v: float) -> float | None:
    """A bound as the metadata gives it: none where the param has none (infinite)."""
    return v if math.isfinite(v) else None


def param_meta(d: ParamDef) -> ParamMeta:
    """The metadata a ground station gets for one param definition (a TRJ_/QT_ param's
    description says "not in PX4"; a bound PX4 does not give is left out, as in PX4's)."""
    return ParamMeta(d.name, d.type, d.default, _bound(d.min), _bound(d.max), d.unit,
                     d.description)


@dataclass(frozen=True)
class MetadataFiles:
    """The served files by path, and the general file's URI and CRC32 (COMPONENT_METADATA)."""

    files: dict[str, bytes]
    general_uri: str
    general_crc: int


def metadata_files(defs: Iterable[ParamDef] = PARAM_DEFS) -> MetadataFiles:
    """The metadata files of the param definitions ``defs``."""
    params = encode_file(param_metadata((param_meta(d) for d in defs),
                                        group="vehicle-sim"), PARAMS_PATH)
    general = encode_file(general_metadata(
        {COMP_METADATA_TYPE_PARAMETER: (_uri(PARAMS_PATH), crc32(params))},
        vendor="Puls & Hein vehicle-sim", model="quadrocopter"), GENERAL_PATH)
    return MetadataFiles({GENERAL_PATH: general, PARAMS_PATH: params}, _uri(GENERAL_PATH),
                         crc32(general))
