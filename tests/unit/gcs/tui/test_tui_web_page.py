"""The web face without a browser: its page (served in-process by aiohttp's test server) names
no host, so the websocket and the font come from wherever the page was loaded; `--web-host`
defaults to loopback and warns otherwise; a server that cannot listen is one line, exit 2; the
footer holds only whole keys at every width; the log grows with the window; the palette's icon
is in the served font."""

from __future__ import annotations

import re
import socket

import pytest

from flightplan.extras import missing_extra

if missing_extra("web"):        # `make test-gcs`: gcs installed without textual-serve
    pytest.skip(missing_extra("web"), allow_module_level=True)

from aiohttp.test_utils import TestClient, TestServer  # noqa: E402
from fontTools.ttLib import TTFont  # noqa: E402
from textual.command import CommandPalette, SearchIcon  # noqa: E402
from textual.widgets import Footer  # noqa: E402
from textual.widgets._footer import FooterKey  # noqa: E402

from gcs.cli import main  # noqa: E402
from gcs.cli.parser import build_parser  # noqa: E402
from gcs.tui.app import PALETTE_ICON, GcsApp  # noqa: E402
from gcs.tui.web import FONTS_DIR, WEBPAGE_DIR, _server_class, exposure_warning, tui_command  # noqa: E402
from tests.unit.gcs.tui.helpers import recorded_session, wait_for  # noqa: E402


@pytest.mark.asyncio
async def test_the_page_names_no_host_and_everything_it_loads_is_served_here():
    server = _server_class()("true", host="127.0.0.1", port=0, title="gcs",
                             templates_path=WEBPAGE_DIR)
    async with TestClient(TestServer(await server._make_app())) as client:
        r = await client.get("/")
        assert r.status == 200
        page = await r.text()
        assert "://" not in page and "localhost" not in page and "127.0.0.1" not in page
        assert 'new URL("ws", window.location.href)' in page     # the page's own origin
        refs = re.findall(r'(?:href|src)="([^"]+)"|url\("([^"]+)"\)', page)
        refs = [a or b for a, b in refs]
        assert len(refs) >= 4, refs                 # the css, textual.js and two font faces
        for ref in refs:
            got = await client.get("/" + ref)
            assert got.status == 200, ref
            assert len(await got.read()) > 1000, ref


def test_web_host_defaults_to_loopback_and_warns_otherwise():
    args = build_parser().parse_args(["tui", "--web", "8000"])
    assert args.web_host == "127.0.0.1" and exposure_warning(args.web_host, 8000) is None
    assert exposure_warning("localhost", 8000) is None
    assert exposure_warning("::1", 8000) is None
    for host in ("0.0.0.0", "192.168.1.20", "::"):
        w = exposure_warning(host, 8000)
        assert w and "not loopback" in w and "8000" in w and "\n" not in w


def test_a_web_port_that_cannot_be_used_is_one_line_exit_2(capsys):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        assert main(["tui", "--web", str(port), "--web-host", "127.0.0.1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "already in use" in err and str(port) in err, err
    assert main(["tui", "--web", "70000"]) == 2
    assert "not a TCP port" in capsys.readouterr().err


def test_each_session_gets_the_signing_key_file():
    cmd = tui_command("plan.toml", "udpin:0.0.0.0:14550", 2, "x.tlog", "key.bin")
    assert "--signing-key-file key.bin" in cmd and "--sysid 2" in cmd
    assert cmd.endswith("plan.toml")


def test_fitting_takes_keys_in_order_while_they_fit():
    from gcs.tui.widgets.fit_footer import fitting

    assert fitting([5, 5, 5], 14) == 2 and fitting([5, 20, 1], 24) == 1 and fitting([9], 8) == 0
    assert fitting([], 10) == 0 and fitting([3, 3], 6) == 2


def whole_and_as_many_as_fit(app: GcsApp) -> bool:
    """Every footer key shown is whole (its full text drawn), the shown ones are the first in
    the view's order (one per action, as Textual's footer), and the next would not fit."""
    footer = app.screen.query_one(Footer)
    palette = next((k for k in footer.query(FooterKey) if k.has_class("-command-palette")), None)
    keys = [k for k in footer.query(FooterKey) if k is not palette]
    if palette is None or not keys or palette.region.right != footer.size.width:
        return False
    actions: dict[str, tuple[str, str]] = {}
    for _, b, _, _ in app.screen.active_bindings.values():
        if b.show and b.description:
            actions.setdefault(b.action, (app.get_key_display(b), b.description))
    if [(k.key_display, k.description) for k in keys] != list(actions.values()):
        return False
    shown = [k for k in keys if k.display]
    if keys[:len(shown)] != shown or not shown:
        return False
    x = 0
    for k in shown:                    # side by side from the left, each as wide as its text
        text = f" {k.key_display} {k.description} "
        if k.region.x != x or k.region.width != len(text):
            return False
        x = k.region.right
    if x > palette.region.x:
        return False
    nxt = keys[len(shown):len(shown) + 1]
    return not nxt or x + len(f" {nxt[0].key_display} {nxt[0].description} ") > palette.region.x


@pytest.mark.asyncio
async def test_footer_log_and_palette_fit_the_window():
    """One app through the sizes: at 142x40 (a 1280 px browser) the footer holds whole keys
    and the log 9 lines or more; at 80x24 log and map keep their 3 and 12; the plan view's
    footer at 200x50; the palette's icon is a glyph of the served font."""
    font = TTFont(FONTS_DIR / "DejaVuSansMono.ttf").getBestCmap()
    assert all(ord(c) in font for c in PALETTE_ICON)
    app = GcsApp(recorded_session(), tick=False)

    def keys() -> list:
        return [(k.key_display, k.description, k.display, k.region)
                for k in app.screen.query_one(Footer).query(FooterKey)]
    async with app.run_test(size=(142, 40)) as pilot:
        assert await wait_for(pilot, lambda: whole_and_as_many_as_fit(app), 5), keys()
        assert app.screen.query_one("#log").size.height >= 9    # a flight start's 7 and more
        assert app.screen.query_one("#map").size.height >= 16
        await pilot.resize_terminal(80, 24)
        # the footer may already fit before the new size is laid out: wait for the layout
        assert await wait_for(pilot, lambda: app.screen.query_one("#log").size.height == 3
                              and app.screen.query_one("#map").size.height == 12, 5), \
            (app.screen.query_one("#log").size, app.screen.query_one("#map").size)  # as before
        assert await wait_for(pilot, lambda: whole_and_as_many_as_fit(app), 5), keys()
        await pilot.resize_terminal(200, 50)
        await pilot.press("f2")                                     # the plan view's keys
        assert await wait_for(pilot, lambda: whole_and_as_many_as_fit(app), 5), keys()
        await pilot.press("ctrl+p")
        assert await wait_for(pilot, lambda: isinstance(app.screen, CommandPalette))
        assert await wait_for(pilot, lambda: app.screen.query_one(SearchIcon).icon
                              == PALETTE_ICON)
