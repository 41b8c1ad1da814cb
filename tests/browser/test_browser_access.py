"""A demo others join (issue 28, item 5), in Chromium: on a server with an access key the page
opened with ``?key=`` edits; a page without it shows the ``read-only`` marker, is in demo mode,
cannot move a slider (its own page swallows the input, and a change sent past that is refused
by the server: the model is unchanged either way), and follows the presenter's change."""

from __future__ import annotations

import time

import pytest
from exo_page import JOINT_LABELS, ExoPage, expected_torques_nmm

from app import Design
from app.ui.access import READ_ONLY_TEXT
from app.ui.number_field import RESTORE_S
from app.ui.panels.demo import DemoView
from app.ui.screenshot import open_app
from app.ui.server import serve

pytestmark = pytest.mark.browser

KEY = "demo-room-key-0123456789"
R4 = JOINT_LABELS[4]
MARKER = '[data-testid="read-only"]'


@pytest.fixture
def keyed():
    server, app = serve(Design.paper(), host="127.0.0.1", port=0, block=False, key=KEY)
    try:
        yield app
    finally:
        app.close()


def _settle() -> None:
    time.sleep(RESTORE_S + 1.0)  # a typed number is read after RESTORE_S; then its round trip


def test_a_follower_is_read_only_and_follows_the_presenter(browser, keyed):
    app = keyed
    url = f"http://127.0.0.1:{app.server.get_port()}"
    presenter = open_app(browser, f"{url}/?key={KEY}", scene=False)
    follower = open_app(browser, url, scene=False)
    try:
        follower.wait_for_selector(MARKER, state="visible", timeout=30e3)
        assert follower.locator(MARKER).inner_text().strip() == READ_ONLY_TEXT
        presenter.wait_for_selector(MARKER, state="detached", timeout=30e3)
        ids = sorted(app.access.pages)
        assert [app.access.presenter(i) for i in ids] == [True, False]
        assert app.page(ids[1]).part(DemoView).on  # the follower opens in demo mode
        # the key box is in neither page's view
        for page in (presenter, follower):
            assert not page.get_by_text("Access key", exact=True).is_visible()

        # the follower leaves demo mode (its own view: allowed) to reach the sliders
        follower.locator("label", has_text="Demo mode").first.click()
        deadline = time.perf_counter() + 10
        while app.page(ids[1]).part(DemoView).on and time.perf_counter() < deadline:
            time.sleep(0.05)
        assert not app.page(ids[1]).part(DemoView).on
        F, P = ExoPage(follower), ExoPage(presenter)
        F.tab("Pose")
        rev, refused = app.state.revision, app.access.refused

        # 1. typed into the follower's box: its page swallows the input, nothing is sent
        F.number_box(R4).fill("20")
        _settle()
        assert app.state.revision == rev and app.state.dtheta_deg[4] == 0.0
        assert app.access.refused == refused
        # 2. the page's own guard lifted (as a tampered page would): the server refuses it
        follower.evaluate("window.__exoGuardOff = 1")
        F.number_box(R4).fill("25")
        _settle()
        assert app.access.refused > refused  # it reached the server, which dropped it
        assert app.state.revision == rev and app.state.dtheta_deg[4] == 0.0
        assert app.pose.h_joints[4].value == 0.0 and P.slider_value(R4) == 0.0
        follower.evaluate("window.__exoGuardOff = 0")

        # 3. the presenter's change: applied, and the follower's readouts follow
        P.fill(R4, 30.0)
        assert app.state.dtheta_deg[4] == 30.0
        pose = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]
        F.wait_torques(expected_torques_nmm(Design.paper(), pose))
        follower.wait_for_function(
            "([l]) => { const t = [...document.querySelectorAll('label')].find("
            "e => e.textContent.trim() === l)?.closest('.mantine-Flex-root')"
            "?.querySelector('.mantine-Slider-thumb'); return t?.getAttribute('aria-valuenow')"
            " === '30'; }",
            arg=[R4],
            timeout=10e3,
        )
        assert F.revision() == app.state.revision
    finally:
        presenter.close()
        follower.close()
