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
from app.wearer import coupled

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
    """Demo mode's shoulder figure at the state's pose, from the equilibrium directly (the
    Wearer tab's reading: the device at rest against the arm, app.wearer.coupled)."""
    design, x = state.design, np.radians(state.dtheta_deg)
    un = np.linalg.norm(coupled.unassisted(design, x)[0], axis=1)[0]
    so = np.linalg.norm(coupled.equilibrium(design, x, motors="off").shoulder_nm, axis=1)[0]
    pct = 100 * (1 - so / un)
    return f"{so / un:.0f}×" if so > 2 * un else f"{abs(pct):.0f}%"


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
        technical = sorted(proto.technical_labels())
        assert len(technical) == 7  # six joints' loads and the misalignment
        assert proto.hidden_labels(view1) == technical
        assert proto.hidden_labels(view2) == []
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


def test_each_page_has_its_own_load_drawing_and_cuffs(browser, proto):
    """The load rings' drawing and the cuffs are each page's own view settings (issue 29 item
    5): the first page draws the holding torque, then no load, and hides the cuffs and the
    misalignment line; the second keeps the shared scene's motor torque, labels and cuffs; a
    pose change shows on both, each in its own drawing, equal to an independent evaluate."""
    from app import evaluate
    from app.ui.panels.load import RING_MIN_M, RING_PER_NM_M, LoadView
    from app.ui.panels.wearer import WearerView

    url = f"http://127.0.0.1:{proto.server.get_port()}"
    first = ExoPage(open_app(browser, url, 1280, 800, scene=False))
    second = ExoPage(open_app(browser, url, 1280, 800, scene=False))
    try:
        views = list(proto.pages.values())
        assert len(views) == 2
        view1, view2 = views
        load1, load2 = view1.part(LoadView), view2.part(LoadView)
        cuffs1, cuffs2 = view1.part(WearerView), view2.part(WearerView)
        shared = proto.wearer.scene
        # the first page: the holding torque drawn, then the cuffs hidden
        first.page.get_by_label("Load drawn at the joints", exact=True).click()
        first.page.get_by_role("option", name="Holding torque (no springs)", exact=True).click()
        _wait(lambda: load1.h_mode.value == "Holding torque (no springs)", what="the drawing")
        first.tab("Wearer")
        first.page.get_by_label("Cuffs and shoulder in the scene", exact=True).uncheck()
        _wait(lambda: cuffs1.h_show.value is False, what="the first page's cuffs switch")
        hidden = sorted([h.name for h in shared.cuffs.values()] + [shared.misalignment.name])
        assert cuffs1.shadowed == sorted([*hidden, shared.label.name])
        # the second page still shows the shared scene: its switches untouched, no own nodes
        assert load2.h_mode.value == "Motor torque still needed" and load2.own_nodes == []
        assert cuffs2.h_show.value is True and cuffs2.shadowed == []
        assert all(h.visible for h in (*shared.cuffs.values(), shared.misalignment))
        assert shared.label.visible

        # a pose change on the second page shows on both, each page in its own drawing
        pose = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)
        second.set_joints(pose)
        _wait(lambda: proto.state.dtheta_deg == pose, what="the pose")
        ev = evaluate(proto.state.design, np.radians(pose))
        second.wait_torques(expected_torques_nmm(proto.state.design, proto.state.dtheta_deg))
        radius = lambda tau: min(RING_MIN_M + RING_PER_NM_M * abs(tau), 0.13)  # noqa: E731
        for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
            assert load1.rings[j].scale == pytest.approx(radius(ev.holding[0, i]), abs=6e-4)
            assert load2.rings[j].scale == pytest.approx(radius(ev.balanced[0, i]), abs=6e-4)
        assert load1.rings["R4"].name == proto.load.rings["R4"].name  # in the shared one's place
        assert load1.rings["R4"] is not proto.load.rings["R4"]
        shown1 = [h for h in load1.labels.values() if h.visible]
        shown2 = [h for h in load2.labels.values() if h.visible]
        assert len(shown1) == 2 and len(shown2) == 2
        hardest = int(np.argmax(np.abs(ev.holding[0])))
        assert any(f"{abs(ev.holding[0, hardest]):.1f} N·m" in h.text for h in shown1)
        proto.wearer.wait()
        doc = proto.wearer.doc
        assert doc is not None
        assert shared.label.text == f"shoulder misalignment {doc['misalignment_mm'][0]:.0f} mm"
        assert cuffs1.shadowed == sorted([*hidden, shared.label.name])  # still hidden there

        # no load on the first page: its own rings and labels hidden; the second's stay
        first.tab("Pose")
        first.page.get_by_label("Load drawn at the joints", exact=True).click()
        first.page.get_by_role("option", name="Off", exact=True).click()
        _wait(lambda: not any(h.visible for h in load1.rings.values()), what="no load drawn")
        assert not any(h.visible for h in load1.labels.values())
        assert all(h.visible for h in proto.load.rings.values())
        assert load2.rings == proto.load.rings
        # and back: the first page's own nodes go, the shared ones show again
        first.page.get_by_label("Load drawn at the joints", exact=True).click()
        first.page.get_by_role("option", name="Motor torque still needed", exact=True).click()
        _wait(lambda: load1.own_nodes == [], what="the shared drawing again")
        first.tab("Wearer")
        first.page.get_by_label("Cuffs and shoulder in the scene", exact=True).check()
        _wait(lambda: cuffs1.shadowed == [], what="the shared cuffs again")
    finally:
        first.page.close()
        second.page.close()
    _wait(lambda: not proto.pages, what="the pages to close")
