"""``gcs tui --web PORT`` in a real browser: Debian's Chromium, driven by Playwright, loads the
page, the app behind its websocket connects to a vehicle-sim and draws it; the screen is read
from xterm.js's own buffer. Served on "localhost" and opened at 127.0.0.1, the page's websocket
follows its own origin; it asks no other host for anything (offline: its font is served here)
and every glyph on the screen is in that font. At 142x40, `f` flies the plan from the plan view
and the fly view's log keeps the start's lines (the app's "fly plan: ... armed" among them)
together with the vehicle's texts; its footer holds whole keys only."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import replace
from urllib.parse import urlsplit

import pytest
from fontTools.ttLib import TTFont
from playwright.sync_api import sync_playwright

from gcs.tui.app import GcsApp
from gcs.tui.screens.fly import FlyScreen
from gcs.tui.screens.params import ParamsScreen
from gcs.tui.screens.plan import PlanScreen
from gcs.tui.web import FONTS_DIR
from tests.unit.gcs.tui.helpers import CIRCLE, ROOT
from vehicle_sim.harness import vehicle_process

CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
# As this machine's browser tests run it: no sandbox as root, nothing fetched in the background
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync"]
COLUMNS = 142
ROWS = 40
SPEED = 10.0

# textual.js keeps its terminal in a closure: catch the object when its constructor sets
# `websocket_url` (a setter on Object.prototype, removed at once), so the test can read
# xterm.js's buffer.
CATCH_TERMINAL = """
Object.defineProperty(Object.prototype, "websocket_url", {
  configurable: true,
  set(value) {
    delete Object.prototype.websocket_url;
    Object.defineProperty(this, "websocket_url", {value, writable: true, enumerable: true});
    window.__gcsTerminal = this;
  },
});
"""
SCREEN_ROWS = """() => {
  const t = window.__gcsTerminal && window.__gcsTerminal.terminal;
  if (!t) return null;
  const b = t.buffer.active, rows = [];
  for (let y = 0; y < t.rows; y++) rows.push(b.getLine(b.viewportY + y).translateToString(true));
  return {cols: t.cols, rows};
}"""
CELL = """() => window.__gcsTerminal.terminal._core._renderService.dimensions.css.cell"""


def free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_screen(page, cond, timeout_s: float, what: str) -> list[str]:
    """The screen's rows once ``cond(rows)``; AssertionError naming ``what`` after the timeout."""
    deadline = time.monotonic() + timeout_s
    got = None
    while time.monotonic() < deadline:
        got = page.evaluate(SCREEN_ROWS)
        if got and cond(got["rows"]):
            return got["rows"]
        page.wait_for_timeout(200)
    shown = (f"{got['cols']}x{len(got['rows'])}\n" + "\n".join(got["rows"])) if got \
        else "(no terminal)"
    raise AssertionError(f"{what} not on the screen within {timeout_s} s:\n{shown}")


def on_screen(text: str):
    return lambda rows: any(text in r for r in rows)


def footer_entries() -> set[str]:
    """Every footer key the app can show, as Textual draws it (`` key description ``)."""
    app = GcsApp()
    return {f" {app.get_key_display(replace(b, key=k.strip()))} {b.description} "
            for view in (FlyScreen, PlanScreen, ParamsScreen, GcsApp)
            for b in view.BINDINGS if b.show and b.description for k in b.key.split(",")}


def whole_keys(text: str, entries: set[str]) -> list[str] | None:
    """``text`` read as whole footer keys side by side (None when one is cut or unknown)."""
    out = []
    while text.strip():
        hit = max((e for e in entries if text.startswith(e)), key=len, default=None)
        if hit is None:
            return None
        out.append(hit.strip())
        text = text[len(hit):]
    return out


def font_chars() -> set[int]:
    chars: set[int] = set()
    for f in FONTS_DIR.glob("*.ttf"):
        chars |= set(TTFont(f).getBestCmap())
    return chars


# xterm.js draws these itself (its custom glyphs): box drawing and block elements
CUSTOM_GLYPHS = set(range(0x2500, 0x25A0))


@pytest.fixture(scope="module")
def vehicle():
    with vehicle_process(speed=SPEED, seed=5) as (proc, ports):
        yield f"udpin:127.0.0.1:{ports[0]}"


@pytest.fixture(scope="module")
def web(vehicle, tmp_path_factory):
    """The web face on localhost, serving the TUI with the 25 m circle loaded."""
    port = free_tcp_port()
    tlog = tmp_path_factory.mktemp("web") / "web.tlog"
    proc = subprocess.Popen([sys.executable, "-m", "gcs.cli", "tui", str(CIRCLE), "--web",
                             str(port), "--web-host", "localhost", "--connect", vehicle,
                             "--tlog", str(tlog)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 20
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise AssertionError(f"gcs tui --web not listening: "
                                         f"{proc.stdout.read().decode(errors='replace')}") from None
                time.sleep(0.1)
        yield port
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


def test_chromium_is_installed():
    """`make install` installs Debian's chromium (the browser test needs it, and must not
    skip without it)."""
    assert shutil.which(CHROMIUM) or os.path.exists(CHROMIUM), \
        f"{CHROMIUM} missing: `make install` installs it (apt-get install chromium) as root"


def test_the_web_face_in_a_browser_shows_the_vehicle_and_flies(web):
    port = web
    # 127.0.0.1, not the "localhost" the server was given: the page must use its own origin
    origin = f"http://127.0.0.1:{port}"
    foreign: list[str] = []
    sockets: list[str] = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 720})

            def only_here(route):
                u = urlsplit(route.request.url)
                if f"{u.scheme}://{u.netloc}" == origin or u.scheme == "data":
                    route.continue_()
                else:                                   # offline: nothing from elsewhere
                    foreign.append(route.request.url)
                    route.abort()
            page.route("**/*", only_here)
            page.on("websocket", lambda ws: sockets.append(ws.url))
            page.add_init_script(CATCH_TERMINAL)
            # the terminal's cell in the served font, from the page with no session
            # (?delay: textual.js waits for a click), then the window for 142x40 and the app
            page.goto(origin + "/?delay=1")
            page.wait_for_function("() => window.__gcsTerminal && window.__gcsTerminal.terminal")
            got, cell = page.evaluate(SCREEN_ROWS), page.evaluate(CELL)
            page.set_viewport_size({
                "width": int(1280 + (COLUMNS - got["cols"]) * cell["width"]),
                "height": int(720 + (ROWS - len(got["rows"])) * cell["height"])})
            page.goto(origin + "/")
            rows = wait_screen(page, lambda r: "sysid 1" in r[0] and "palette" in r[-1], 60,
                               "the vehicle (sysid 1) and the footer")
            got = page.evaluate(SCREEN_ROWS)
            assert got["cols"] == COLUMNS, got["cols"]
            assert sockets and all(urlsplit(s).netloc == f"127.0.0.1:{port}" and
                                   urlsplit(s).path == "/ws" for s in sockets), sockets

            # a key works: f flies the plan (one confirmation) and shows the fly view
            page.focus("textarea.xterm-helper-textarea")
            page.keyboard.press("f")
            wait_screen(page, on_screen("switch to MISSION and arm?"), 30, "the confirmation")
            page.keyboard.press("y")
            armed = "fly plan: 6 items uploaded, MISSION, armed"
            wait_screen(page, on_screen(armed), 60, armed)
            # the log holds the start: the app's own lines (the placement note, the armed
            # line) stay on the screen with the vehicle's texts and the takeoff after them
            start = ("note: placing the plan", armed, "vehicle: Armed by external command",
                     "vehicle: Mission started", "vehicle: Takeoff detected")
            rows = wait_screen(page, lambda r: all(any(x[28:].startswith(line) for x in r)
                                                   for line in start) and
                               "MISSION ARMED" in r[0], 30, "the start's log lines together")
            fly_rows = rows

            # the fly view's footer: whole keys only, then the palette's at the right
            footer = rows[-1]
            assert footer.rstrip().endswith("▏^p palette"), footer
            keys = whole_keys(footer[:footer.rindex("▏")], footer_entries())
            assert keys is not None and len(keys) >= 8 and "a Arm" in keys, footer

            # every glyph drawn is in the served font (or drawn by xterm.js itself)
            page.keyboard.press("Control+p")
            rows = wait_screen(page, on_screen("Search for commands"), 30, "the palette")
            have = font_chars() | CUSTOM_GLYPHS
            drawn = "".join(fly_rows + rows)
            missing = {c for c in drawn if ord(c) > 0x7E and ord(c) not in have}
            assert not missing, (missing, "\n".join(fly_rows + rows))
        finally:
            browser.close()
    assert not foreign, f"the page asked other hosts: {foreign}"
