"""The asyncio face of the link, for the TUI: awaitable commands, transfers and waits, and
state subscriptions as async iterators. It runs the blocking ``VehicleLink`` methods in worker
threads (one implementation beneath both faces); cancelling an awaiting task cancels the
operation through its ``CancelToken`` (an upload then sends MISSION_ACK OPERATION_CANCELLED)."""

from __future__ import annotations

import asyncio
import functools
from collections.abc import AsyncIterator, Callable

from .cancel import CancelToken
from .constants import DEFAULT_URL
from .state import VehicleState
from .vehicle import VehicleLink


class AsyncVehicleLink:
    """``await``-able wrapper of a ``VehicleLink`` (``async with`` closes it)."""

    def __init__(self, link: VehicleLink) -> None:
        self.link = link

    @classmethod
    async def open(cls, url: str = DEFAULT_URL, **kwargs) -> AsyncVehicleLink:
        """Open a connection (``VehicleLink`` arguments) without blocking the event loop."""
        return cls(await asyncio.to_thread(VehicleLink, url, **kwargs))

    async def __aenter__(self) -> AsyncVehicleLink:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.close()

    async def close(self) -> None:
        await asyncio.to_thread(self.link.close)

    def vehicle(self, sysid: int) -> AsyncVehicleLink:
        """The same connection, talking to vehicle ``sysid``."""
        return AsyncVehicleLink(self.link.vehicle(sysid))

    @property
    def state(self) -> VehicleState:
        """The latest snapshot (no await, no lock)."""
        return self.link.state

    def vehicles(self) -> dict[int, VehicleState]:
        return self.link.vehicles()

    async def _run(self, fn: Callable, *args, **kwargs):
        """Run a blocking link call in a thread; a cancelled task cancels the call."""
        token = CancelToken(kwargs.pop("cancel", None))
        call = functools.partial(fn, *args, cancel=token, **kwargs)
        try:
            return await asyncio.to_thread(call)
        except asyncio.CancelledError:
            token.cancel("task cancelled")
            raise

    async def _run_plain(self, fn: Callable, *args, **kwargs):
        return await asyncio.to_thread(functools.partial(fn, *args, **kwargs))

    # ------------------------------------------------------------------ operations
    async def connect(self, timeout_s: float = 15.0) -> VehicleState:
        return await self._run_plain(self.link.connect, timeout_s)

    async def command(self, command: int, *params: float, **kwargs) -> int:
        """COMMAND_LONG until its COMMAND_ACK; the MAV_RESULT (``VehicleLink.command``)."""
        return await self._run(self.link.command, command, *params, **kwargs)

    async def set_mode(self, name: str) -> None:
        await self._run_plain(self.link.set_mode, name)

    async def arm(self, force: bool = False) -> None:
        await self._run_plain(self.link.arm, force)

    async def disarm(self, force: bool = False) -> None:
        await self._run_plain(self.link.disarm, force)

    async def takeoff(self, alt_above_home_m: float | None = None) -> None:
        await self._run_plain(self.link.takeoff, alt_above_home_m)

    async def land(self) -> None:
        await self._run_plain(self.link.land)

    async def rtl(self) -> None:
        await self._run_plain(self.link.rtl)

    async def param_get(self, name: str, **kwargs):
        return await self._run(self.link.param_get, name, **kwargs)

    async def param_set(self, name: str, value: float, **kwargs):
        return await self._run(self.link.param_set, name, value, **kwargs)

    async def param_list(self, **kwargs) -> dict[str, int | float]:
        return await self._run(self.link.param_list, **kwargs)

    async def param_metadata(self, **kwargs):
        """The vehicle's param metadata or None (``VehicleLink.param_metadata``)."""
        return await self._run(self.link.param_metadata, **kwargs)

    async def ftp_read(self, path: str, **kwargs) -> bytes:
        """A file of the vehicle over MAVLink FTP (``VehicleLink.ftp_read``)."""
        return await self._run(self.link.ftp_read, path, **kwargs)

    async def upload(self, items: list, mission_type: int = 0, **kwargs) -> None:
        await self._run(self.link.upload, items, mission_type, **kwargs)

    async def download(self, mission_type: int = 0, **kwargs) -> list:
        return await self._run(self.link.download, mission_type, **kwargs)

    async def clear(self, mission_type: int = 0, **kwargs) -> None:
        await self._run(self.link.clear, mission_type, **kwargs)

    async def wait_until(self, pred: Callable[[VehicleState], bool], **kwargs) -> None:
        await self._run(self.link.wait_until, pred, **kwargs)

    # ------------------------------------------------------------------ state
    async def states(self, rate_hz: float = 10.0) -> AsyncIterator[VehicleState]:
        """The vehicle's latest snapshot, at most ``rate_hz`` times a second (a slow consumer
        gets the newest snapshot, never a backlog)."""
        loop = asyncio.get_running_loop()
        slot: asyncio.Queue = asyncio.Queue(maxsize=1)

        def offer(snap: VehicleState) -> None:         # on the loop's thread
            if slot.full():
                slot.get_nowait()
            slot.put_nowait(snap)

        sub = self.link.subscribe(lambda s: loop.call_soon_threadsafe(offer, s), rate_hz)
        try:
            while True:
                yield await slot.get()
        finally:
            await asyncio.to_thread(sub.close)
