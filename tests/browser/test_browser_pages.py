"""The view is per page, the design is shared (issue 29 item 5), with two pages in headless
Chromium: one page turns its workspace cloud and demo mode on; a page opened after it on the
plain address shows the normal view (no demo, no cloud, the default camera, its own tab);
a pose change made on the second page and a design change made in the first's demo both show
on both, equal to independent calls of the model and app.wearer. The scene's technical labels
are hidden for the demo page alone."""

from __future__ import annotations

import time

import numpy as np
import pytest
from exo_page import ExoPage, expected_torques_nmm

from app.design.body import PRESETS
from app.ui.panels.demo import DemoView
from app.ui.panels.workspace import WorkspaceView
from app.ui.screenshot import open_app, wait_demo, wait_revision_above
from app.ui.server import DEMO_CAMERA_SHIFT_M
from app.wearer import moments

pytestmark = pytest.mark.browser

# What a page shows of the two views: demo figures, the torque table, visible tabs, open tab.
_VIEW_JS = """
() => ({
  demo: !!document.querySelector('[data-testid="demo-figures"]')?.checkVisibility(),
  torques: !!document.querySelector('[data-testid="torques"]')?.checkVisibility(),
  tabs: [...document.querySelectorAll('[role=tab]')].filter(t => t.checkVisibility()).length,
  open: [...document.querySelectorAll('[role=tab]')].find(
      t => t.getAttribute('aria-selected') === 'true')?.textContent.trim(),
})
"""


def _shoulder_words(state) -> str:
    """Demo mode's shoulder figure at the state's pose, from app.wearer's moments directly."""
    design, x = state.design, np.radians(state.dtheta_deg)
    un = moments.unassisted(design, x).shoulder_magnitude_nmm[0]
    so = moments.springs_only(design, x).shoulder_magnitude_nmm[0]
    return f"{abs(100 * (1 - so / un)):.0f}%"


def _wait(condition, timeout_s: float = 15.0, what: str = "") -> None:
    deadline = time.time() + timeout_s
    while not condition():
        if time.time() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def test_two_pages_have_their_own_views_and_share_the_design(browser, proto):
    url = f"http://127.0.0.1:{proto.server.get_port()}"
    first = ExoPage(open_app(browser, url, 1280, 800, scene=False))
    second = None
    try:
        (id1,) = proto.pages
        view1 = proto.pages[id1]
        # the first page: the workspace cloud on, then demo mode
        first.tab("Workspace")
        first.page.get_by_label("Show workspace (Fig. 9)", exact=True).check()
        cloud1 = lambda: view1.part(WorkspaceView).cloud  # noqa: E731
        _wait(lambda: cloud1() is not None and cloud1().visible, what="the first page's cloud")
        assert len(cloud1().points) == 10000
        first.page.get_by_label("Demo mode", exact=True).check()
        wait_demo(first.page)
        assert first.page.evaluate(_VIEW_JS)["demo"]

        # a second page on the plain address: the normal view, no cloud, the default camera
        second = ExoPage(open_app(browser, url, 1280, 800, scene=False))
        (id2,) = set(proto.pages) - {id1}
        view2 = proto.pages[id2]
        shown = second.page.evaluate(_VIEW_JS)
        assert shown == {"demo": False, "torques": True, "tabs": 10, "open": "Pose"}, shown
        assert not view2.part(DemoView).on and view1.part(DemoView).on
        assert view2.part(WorkspaceView).cloud is None
        assert view2.part(WorkspaceView).h_show.value is False
        assert cloud1().visible  # the first page keeps its cloud
        # the scene's technical labels: hidden for the demo page alone, under labels of its own
        technical = sorted(proto.demo.technical_labels())
        assert len(technical) == 7  # six joints' loads and the misalignment
        assert view1.part(DemoView).shadowed_labels == technical
        assert view2.part(DemoView).shadowed_labels == []
        assert any(h.visible for h in proto.load.labels.values())  # the shared ones stay
        default, demo = proto.default_view(0.0)[0], proto.default_view(DEMO_CAMERA_SHIFT_M)[0]
        assert np.linalg.norm(demo - default) == pytest.approx(DEMO_CAMERA_SHIFT_M)
        _wait(lambda: np.allclose(view1.camera.look_at, demo, atol=1e-3), what="demo camera")
        np.testing.assert_allclose(view2.camera.look_at, default, atol=1e-3)
        # each page's open tab is its own
        second.tab("Springs")
        assert second.page.evaluate(_VIEW_JS)["open"] == "Springs"
        assert first.page.evaluate(_VIEW_JS)["open"] == "Workspace"  # (hidden by its demo)
        assert first.page.evaluate(_VIEW_JS)["demo"]

        # a pose change on the second page shows on both
        second.set_joints((0.0, 0.0, 0.0, 0.0, 30.0, 0.0))
        assert proto.state.dtheta_deg[4] == 30.0
        first.wait_text("demo-shoulder", _shoulder_words(proto.state))
        second.wait_torques(expected_torques_nmm(proto.state.design, proto.state.dtheta_deg))

        # a design change in the first page's demo (a body size) shows on both
        preset = PRESETS["female_p5"]
        rev = second.revision()
        first.page.get_by_label("Body size", exact=True).click()
        first.page.get_by_role("option", name=preset.label, exact=True).click()
        wait_revision_above(second.page, rev, 15)
        _wait(lambda: proto.state.height_m == preset.height_m, what="the body size")
        assert proto.state.design.l4 == pytest.approx(307.0 * preset.height_m / 1.8)
        second.wait_torques(expected_torques_nmm(proto.state.design, proto.state.dtheta_deg))
        first.wait_text("demo-shoulder", _shoulder_words(proto.state))
        second.tab("Body")
        second.page.wait_for_function(
            "([l, v]) => { const e = [...document.querySelectorAll('label')].find(x => "
            "x.textContent.trim() === l); const b = e && e.closest('.mantine-Flex-root')"
            ".querySelector('input.mantine-NumberInput-input');"
            " return !!b && Math.abs(parseFloat(b.value) - v) < 1e-6; }",
            arg=["Body height, m", preset.height_m],
            timeout=10_000,
        )
        # the first page's cloud followed the new design; the second still has none
        _wait(lambda: cloud1().visible and view2.part(WorkspaceView).cloud is None, what="cloud")
    finally:
        first.page.close()
        if second is not None:
            second.page.close()
    # a page that closes takes its view with it
    _wait(lambda: not proto.pages, what="the pages to close")
