"""Fixtures for the browser tests (pytest -m browser).

- ``browser``: Debian's headless Chromium, launched once per session (flags: app/ui/screenshot.py).
  Skipped, with the install command, only when /usr/bin/chromium is absent.
- ``proto``: a fresh prototype server per test, in this process, on a free 127.0.0.1 port, so
  no test depends on what another one changed.
- ``exo``: a page on that server once the app's ready signal is set, wrapped in ``ExoPage``
  (fill a control by its label, read the readouts as numbers). Its 3D view is shrunk to a few
  pixels: these tests read the panel, and software WebGL spends 0.3-0.5 s per changed frame at
  full size. ``scene_exo``: the same with the full 3D view drawn, for the screenshot tests.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from app import Design
from app.ui.screenshot import CHROMIUM, chromium, open_app
from app.ui.server import PrototypeApp, serve

VIEWPORT = (1280, 800)


@pytest.fixture(scope="session")
def browser():
    if not CHROMIUM.exists():
        pytest.skip(
            f"{CHROMIUM} is absent: `sudo apt-get install chromium` (or scripts/setup.sh "
            "--test) to run the browser tests"
        )
    with chromium() as b:
        yield b


@pytest.fixture
def proto() -> Iterator[PrototypeApp]:
    server, app = serve(Design.paper(), host="127.0.0.1", port=0, block=False)
    try:
        yield app
    finally:
        app.close()


def _exo_page(browser, proto, scene: bool):
    from exo_page import ExoPage

    url = f"http://127.0.0.1:{proto.server.get_port()}"
    page = open_app(browser, url, *VIEWPORT, scene=scene)
    try:
        yield ExoPage(page)
    finally:
        page.close()


@pytest.fixture
def exo(browser, proto):
    """The app in a page whose 3D view is shrunk (fast readout tests)."""
    yield from _exo_page(browser, proto, scene=False)


@pytest.fixture
def scene_exo(browser, proto):
    """Like ``exo``, with the full 3D view drawn (for screenshots)."""
    yield from _exo_page(browser, proto, scene=True)
