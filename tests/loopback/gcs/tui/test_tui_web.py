"""``gcs tui --web PORT`` serves the app in a browser through textual-serve: the page is
served, and an app starts behind its websocket and draws the fly view."""

from __future__ import annotations

import asyncio
import subprocess
import sys
import time

import aiohttp

from tests.unit.gcs.tui.helpers import ROOT
from vehicle_sim.harness import free_udp_port


def free_tcp_port() -> int:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def _get_page(url: str, timeout_s: float = 20.0) -> str:
    deadline = time.monotonic() + timeout_s
    async with aiohttp.ClientSession() as http:
        while True:
            try:
                async with http.get(url) as r:
                    if r.status == 200:
                        return await r.text()
            except aiohttp.ClientError:
                pass
            if time.monotonic() > deadline:
                raise AssertionError(f"{url}: not served within {timeout_s} s")
            await asyncio.sleep(0.3)


async def _app_output(ws_url: str, want: bytes, timeout_s: float = 30.0) -> bytes:
    got = b""
    async with aiohttp.ClientSession() as http, http.ws_connect(ws_url) as ws:
        deadline = time.monotonic() + timeout_s
        while want not in got and time.monotonic() < deadline:
            try:
                msg = await ws.receive(timeout=1.0)
            except asyncio.TimeoutError:
                continue
            if msg.type == aiohttp.WSMsgType.BINARY:
                got += msg.data
            elif msg.type == aiohttp.WSMsgType.TEXT:
                got += msg.data.encode()
            elif msg.type in (aiohttp.WSMsgType.CLOSED, aiohttp.WSMsgType.ERROR):
                break
    return got


def test_the_page_is_served_and_the_app_starts_behind_it(tmp_path):
    port = free_tcp_port()
    url = f"udpin:127.0.0.1:{free_udp_port()}"
    proc = subprocess.Popen([sys.executable, "-m", "gcs.cli", "tui", "--web", str(port),
                             "--connect", url, "--tlog", str(tmp_path / "web.tlog")],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        page = asyncio.run(_get_page(f"http://localhost:{port}/"))
        assert "<html" in page.lower() and "/ws" in page
        out = asyncio.run(_app_output(f"ws://localhost:{port}/ws?width=100&height=30",
                                      b"waiting for a vehicle"))
        assert b"waiting for a vehicle" in out, out[-2000:]
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
