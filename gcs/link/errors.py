"""Exceptions of the ground-station link."""

from __future__ import annotations


class LinkError(RuntimeError):
    """No vehicle, or the vehicle stopped answering."""


class Cancelled(LinkError):
    """The operation was cancelled by its caller (a ``CancelToken`` or ``link.cancel_all()``)."""


class CommandError(RuntimeError):
    """A command was refused or never acknowledged."""


class MissionError(RuntimeError):
    """A mission transfer failed (with the MAV_MISSION_* reason)."""


class ParamError(RuntimeError):
    """A param could not be read or written."""


class FtpError(LinkError):
    """A MAVLink FTP read failed: the vehicle NAKed it (the MAV_FTP_ERR is named) or went
    silent."""
