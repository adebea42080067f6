"""The vehicle's own param metadata (``flightplan.component_metadata``): COMPONENT_METADATA on
MAV_CMD_REQUEST_MESSAGE, the general-metadata file and the parameter-metadata file it names,
read over MAVLink FTP (``ftp``). Cached per vehicle on the connection; None when the vehicle
offers none (it NAKs the request, or does not answer within a short timeout)."""

from __future__ import annotations

import logging

from flightplan.component_metadata import (
    COMP_METADATA_TYPE_PARAMETER,
    MSG_ID_COMPONENT_METADATA,
    ParamMeta,
    decode_file,
    parse_general,
    parse_mftp_uri,
    parse_params,
)
from flightplan.ftp import crc32

from .cancel import CancelToken
from .constants import AP_COMP
from .errors import Cancelled, FtpError

log = logging.getLogger(__name__)
#: how long a vehicle may take to answer the COMPONENT_METADATA request (wall s per try), and
#: the tries it gets on a clean link (the request is sent again sooner on a fast link)
METADATA_TIMEOUT_S = 0.5
METADATA_TRIES = 2
_NONE = object()


class MetadataMixin:
    """``param_metadata`` of ``VehicleLink``."""

    def param_metadata(self, timeout_s: float = METADATA_TIMEOUT_S,
                       cancel: CancelToken | None = None) -> dict[str, ParamMeta] | None:
        """Param name -> ``ParamMeta`` (type, default, min, max, units) as the vehicle
        describes its params, or None if it offers no metadata. Cached per vehicle."""
        core = self._core
        target = self.target_sysid
        cache = core.param_metadata_cache
        with core.key_lock(target, "param-metadata"):
            hit = cache.get(target, _NONE)
            if hit is not _NONE:
                return hit
            try:
                meta = self._fetch_param_metadata(timeout_s, cancel)
            except Cancelled:
                raise
            except (FtpError, ValueError) as exc:
                log.warning("vehicle %d: no usable param metadata: %s", target, exc)
                meta = None
            cache[target] = meta
            return meta

    def _fetch_param_metadata(self, timeout_s: float, cancel: CancelToken | None
                              ) -> dict[str, ParamMeta] | None:
        token = self._token(cancel)
        # as long as two tries took on a clean link, longer as the measured loss needs: a
        # vehicle that has metadata must not be taken for one without on a lossy link
        wait_s = timeout_s * (self.loss_tries(METADATA_TRIES) + 1)
        msg = self.request_message(MSG_ID_COMPONENT_METADATA, wait_s, token, refusal_ends=True)
        if msg is None:
            return None                           # refused or silent: no such service
        if not msg.uri:
            return None
        general = self._read_metadata_file(msg.uri, msg.file_crc, token)
        entry = parse_general(general).get(COMP_METADATA_TYPE_PARAMETER)
        if entry is None:
            return None
        uri, crc = entry
        return parse_params(self._read_metadata_file(uri, crc, token))

    def _read_metadata_file(self, uri: str, crc: int | None, token: CancelToken):
        """The JSON document at an ``mftp://`` URI, its CRC32 checked when given."""
        comp, path = parse_mftp_uri(uri)
        data = self.ftp_read(path, comp if comp is not None else AP_COMP, cancel=token)
        if crc and crc32(data) != crc:
            raise ValueError(f"{uri}: CRC32 {crc32(data):#010x}, the vehicle announced "
                             f"{crc:#010x}")
        return decode_file(data, path)


__all__ = ["MetadataMixin", "METADATA_TIMEOUT_S"]
