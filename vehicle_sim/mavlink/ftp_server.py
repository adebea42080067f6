"""A read-only MAVLink FTP server (FILE_TRANSFER_PROTOCOL) for the vehicle's component
metadata, and COMPONENT_METADATA on MAV_CMD_REQUEST_MESSAGE. Part of ``MavlinkEndpoint``.

Served as PX4's ``mavlink_ftp`` serves (MAVLink devguide, services/ftp): OpenFileRO answers
the session and the file size (uint32), ReadFile ``size`` bytes at ``offset`` (NAK EOF past
the end), BurstReadFile streams the file from ``offset`` in 239-byte ACKs (``burst_complete``
on the last of a burst), TerminateSession / ResetSessions close sessions, CalcFileCRC32
answers the file's CRC32. Every reply carries the request's sequence number + 1, and a request
that repeats its sender's last one (same sequence number, opcode and fields) is answered again
with the same replies (its reply was lost). Writing opcodes are NAKed FILEPROTECTED, unknown
ones UNKNOWNCOMMAND, unknown paths FILENOTFOUND. PX4 has one session; this server has
``MAX_SESSIONS``.
"""

from __future__ import annotations

from pymavlink.dialects.v20 import common as mavlink

from flightplan.component_metadata import component_metadata_msg
from flightplan.ftp import MAX_DATA_LEN, FtpPayload, crc32, pack_u32
from vehicle_sim.mavlink.link import Link, Peer
from vehicle_sim.mavlink.metadata_files import metadata_files

M = mavlink
MAX_SESSIONS = 4
#: bytes sent per BurstReadFile before ``burst_complete`` (PX4: about 35 kB)
BURST_MAX_BYTES = 35000
_WRITE_OPCODES = frozenset({
    M.MAV_FTP_OPCODE_CREATEFILE, M.MAV_FTP_OPCODE_WRITEFILE, M.MAV_FTP_OPCODE_REMOVEFILE,
    M.MAV_FTP_OPCODE_CREATEDIRECTORY, M.MAV_FTP_OPCODE_REMOVEDIRECTORY,
    M.MAV_FTP_OPCODE_OPENFILEWO, M.MAV_FTP_OPCODE_TRUNCATEFILE, M.MAV_FTP_OPCODE_RENAME})


def _path(data: bytes) -> str:
    """A request's path: up to the first NUL, with a leading '/'."""
    text = data.split(b"\0", 1)[0].decode("ascii", errors="replace")
    return text if text.startswith("/") else "/" + text


class FtpServer:
    """The FTP handlers and COMPONENT_METADATA (mixin of ``MavlinkEndpoint``)."""

    def _ftp_init(self) -> None:
        meta = metadata_files()
        self.ftp_files: dict[str, bytes] = dict(meta.files)
        self.metadata_uri = meta.general_uri
        self.metadata_crc = meta.general_crc
        self.ftp_sessions: dict[int, str] = {}
        # (sysid, compid) -> its last request and our replies to it
        self._ftp_last: dict[tuple[int, int], tuple[FtpPayload, list[FtpPayload]]] = {}

    def _component_metadata(self):
        """COMPONENT_METADATA: the general-metadata file's CRC32 and ``mftp://`` URI."""
        ms = int(self.telemetry().time_s * 1000)
        return component_metadata_msg(ms, self.metadata_crc, self.metadata_uri)

    def _on_file_transfer_protocol(self, link: Link, msg, peer: Peer) -> None:
        try:
            req = FtpPayload.unpack(msg.payload)
        except ValueError:
            raw = bytes(msg.payload)
            req = FtpPayload.unpack(raw[:4] + b"\0" + raw[5:])      # the header, size 0
            self._ftp_send(link, peer, [req.nak(M.MAV_FTP_ERR_INVALIDDATASIZE)])
            return
        key = (peer.sysid, peer.compid)
        last = self._ftp_last.get(key)
        if last is not None and last[0] == req:
            self._ftp_send(link, peer, last[1])          # our reply was lost: the same again
            return
        replies = self._ftp_handle(req)
        self._ftp_last[key] = (req, replies)
        self._ftp_send(link, peer, replies)

    def _ftp_send(self, link: Link, peer: Peer, replies: list[FtpPayload]) -> None:
        for r in replies:
            self._send(link, self.mav.file_transfer_protocol_encode(
                0, peer.sysid, peer.compid, r.pack()))

    def _ftp_handle(self, req: FtpPayload) -> list[FtpPayload]:
        op = req.opcode
        ack = M.MAV_FTP_OPCODE_ACK
        if op == M.MAV_FTP_OPCODE_NONE:
            return [req.reply(ack)]
        if op == M.MAV_FTP_OPCODE_RESETSESSION:
            self.ftp_sessions.clear()
            return [req.reply(ack)]
        if op == M.MAV_FTP_OPCODE_TERMINATESESSION:
            if self.ftp_sessions.pop(req.session, None) is None:
                return [req.nak(M.MAV_FTP_ERR_INVALIDSESSION)]
            return [req.reply(ack)]
        if op == M.MAV_FTP_OPCODE_OPENFILERO:
            path = _path(req.data)
            if path not in self.ftp_files:
                return [req.nak(M.MAV_FTP_ERR_FILENOTFOUND)]
            free = [s for s in range(MAX_SESSIONS) if s not in self.ftp_sessions]
            if not free:
                return [req.nak(M.MAV_FTP_ERR_NOSESSIONSAVAILABLE)]
            self.ftp_sessions[free[0]] = path
            return [req.reply(ack, pack_u32(len(self.ftp_files[path])), session=free[0])]
        if op == M.MAV_FTP_OPCODE_CALCFILECRC:
            path = _path(req.data)
            if path not in self.ftp_files:
                return [req.nak(M.MAV_FTP_ERR_FILENOTFOUND)]
            return [req.reply(ack, pack_u32(crc32(self.ftp_files[path])))]
        if op in (M.MAV_FTP_OPCODE_READFILE, M.MAV_FTP_OPCODE_BURSTREADFILE):
            path = self.ftp_sessions.get(req.session)
            if path is None:
                return [req.nak(M.MAV_FTP_ERR_INVALIDSESSION)]
            data = self.ftp_files[path]
            if req.offset >= len(data):
                return [req.nak(M.MAV_FTP_ERR_EOF)]
            if op == M.MAV_FTP_OPCODE_READFILE:
                n = min(req.size or MAX_DATA_LEN, MAX_DATA_LEN)
                return [req.reply(ack, data[req.offset:req.offset + n])]
            return self._ftp_burst(req, data)
        if op in _WRITE_OPCODES:
            return [req.nak(M.MAV_FTP_ERR_FILEPROTECTED)]
        return [req.nak(M.MAV_FTP_ERR_UNKNOWNCOMMAND)]

    @staticmethod
    def _ftp_burst(req: FtpPayload, data: bytes) -> list[FtpPayload]:
        """The ACKs of one burst from ``req.offset``: consecutive sequence numbers, the last
        one ``burst_complete`` (at the end of the file or after ``BURST_MAX_BYTES``)."""
        out: list[FtpPayload] = []
        offset = req.offset
        end = min(len(data), req.offset + BURST_MAX_BYTES)
        seq = req.seq
        while offset < end:
            chunk = data[offset:offset + MAX_DATA_LEN]
            last = offset + len(chunk) >= end
            p = req._replace(seq=seq)
            out.append(p.reply(M.MAV_FTP_OPCODE_ACK, chunk, offset=offset,
                               burst_complete=1 if last else 0))
            offset += len(chunk)
            seq += 1
        return out
