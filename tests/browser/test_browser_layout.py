"""The designer's panel at laptop size (issue 21 item 6), in headless Chromium: the joint
sliders are in view without scrolling, a real mouse drag on a slider thumb changes the readout,
and a number box shows the value the model uses."""

from __future__ import annotations

import time

import numpy as np
import pytest
from exo_page import JOINT_LABELS, ExoPage, expected_torques_nmm

from app.ui.screenshot import open_app, wait_demo, wait_revision_above

pytestmark = pytest.mark.browser

R4 = JOINT_LABELS[4]


def _thumb(page, label: str):
    lit = f'"{label}"'
    return page.locator(
        f"xpath=//label[normalize-space(.)={lit}]"
        "/ancestor::div[contains(@class,'mantine-Flex-root')][1]"
        "//div[contains(@class,'mantine-Slider-thumb')]"
    )


def _inside(box: dict, width: int, height: int) -> bool:
    return (
        box["x"] >= 0
        and box["y"] >= 0
        and box["x"] + box["width"] <= width
        and box["y"] + box["height"] <= height
    )


@pytest.fixture
def page_at(browser, proto):
    pages = []

    def open_at(width: int, height: int):
        page = open_app(
            browser, f"http://127.0.0.1:{proto.server.get_port()}", width, height, scene=False
        )
        pages.append(page)
        return page

    yield open_at
    for p in pages:
        p.close()


@pytest.mark.parametrize(("width", "height"), [(1366, 768), (1280, 800)])
def test_the_six_joint_sliders_are_in_view_without_scrolling(page_at, width, height):
    page = page_at(width, height)
    for label in JOINT_LABELS:
        box = _thumb(page, label).bounding_box()
        assert box is not None and _inside(box, width, height), (label, box)


def test_at_1024x600_the_dragged_slider_and_the_readout_it_changes_are_in_view(page_at):
    page = page_at(1024, 600)
    box = _thumb(page, R4).bounding_box()
    assert box is not None and _inside(box, 1024, 600), box
    summary = page.locator('[data-testid="summary"]').bounding_box()
    assert summary is not None and _inside(summary, 1024, 600), summary
    before = page.locator('[data-testid="summary"]').inner_text()
    _drag(page, box, +60)
    page.wait_for_function(
        "s => document.querySelector('[data-testid=\"summary\"]').textContent !== s", arg=before
    )


def _drag(page, box: dict, dx: float) -> None:
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + dx / 2, y, steps=4)
    page.mouse.move(x + dx, y, steps=4)
    page.mouse.up()


def test_a_mouse_drag_on_the_r4_thumb_moves_r4_and_the_readouts_follow(page_at, proto):
    page = page_at(1280, 800)
    exo = ExoPage(page)
    rev = exo.revision()
    _drag(page, _thumb(page, R4).bounding_box(), +60)
    wait_revision_above(page, rev, 10)
    page.wait_for_timeout(300)  # the drag's last steps
    r4 = proto.state.dtheta_deg[4]
    assert r4 > 5.0  # moved to the right (flexion), by the mouse alone
    page.wait_for_function(
        "([l, v]) => { const e = [...document.querySelectorAll('label')].find(x => "
        "x.textContent.trim() === l); const b = e.closest('.mantine-Flex-root')"
        ".querySelector('input.mantine-NumberInput-input'); return parseFloat(b.value) === v; }",
        arg=[R4, r4],
    )
    exo.wait_torques(expected_torques_nmm(proto.state.design, proto.state.dtheta_deg))


def test_999_typed_shows_the_limit_75_with_a_note(page_at, proto):
    page = page_at(1280, 800)
    exo = ExoPage(page)
    exo.fill(R4, 999)
    hi = proto.state.design.dtheta_max_deg[4]
    assert proto.state.dtheta_deg[4] == hi == 75.0
    box = exo.number_box(R4)
    page.wait_for_function("b => b.value === '75'", arg=box.element_handle())
    note = exo.wait_text("joints-error", "set to 75°")
    assert "999" in note and "highest" in note
    exo.wait_torques(expected_torques_nmm(proto.state.design, proto.state.dtheta_deg))
    assert np.isclose(proto.state.dtheta_deg[4], 75.0)


# ---- nothing cut, covered or under the scrollbar (issue 29 item 6) ---------------------------
SIZES = ((820, 1180), (1024, 600), (1280, 800), (1366, 768))
SIZE_IDS = [f"{w}x{h}" for w, h in SIZES]

# Every cell of the visible tables (and every figure of demo mode) against the panel: inside
# its scroll viewport (not clipped) and left of its vertical scrollbar (not under it), and the
# tables no wider than their box. Returns the offenders, [] when all is clear.
_UNDER_SCROLLBAR_JS = """
() => {
  const panel = document.querySelector('[data-testid="floating-panel"]');
  const vp = panel.querySelector('.mantine-ScrollArea-viewport').getBoundingClientRect();
  const bars = [...panel.querySelectorAll(
      '.mantine-ScrollArea-scrollbar[data-orientation=vertical]')]
    .map(e => e.getBoundingClientRect()).filter(r => r.width > 0 && r.height > 0);
  const limit = Math.min(vp.right, ...bars.map(r => r.left));
  const bad = [];
  const cells = [...panel.querySelectorAll('table.exo-t td, table.exo-t th'),
      ...[...panel.querySelectorAll('[data-testid="demo-figures"] *')].filter(
          e => !e.children.length)].filter(e => e.checkVisibility() && e.textContent.trim());
  for (const e of cells) {
    const r = e.getBoundingClientRect();
    if (r.right > limit + 0.5 || r.left < vp.left - 0.5)
      bad.push([e.textContent.trim().slice(0, 20), Math.round(r.left), Math.round(r.right),
                Math.round(limit)]);
  }
  for (const t of panel.querySelectorAll('table.exo-t')) {
    if (t.checkVisibility() && t.scrollWidth > t.parentElement.clientWidth + 0.5)
      bad.push(['table wider than its box', t.scrollWidth, t.parentElement.clientWidth]);
  }
  return {bad, cells: cells.length, bars: bars.length};
}
"""


# True when the panel's content is taller than the panel (it scrolls, and has a scrollbar).
_OVERFLOWS_JS = """
() => { const v = document.querySelector(
    '[data-testid="floating-panel"] .mantine-ScrollArea-viewport');
  return v.scrollHeight > v.clientHeight + 1; }
"""
_BAR_SHOWN_JS = """
() => [...document.querySelectorAll('[data-testid="floating-panel"]'
    + ' .mantine-ScrollArea-scrollbar[data-orientation=vertical]')].some(e => {
  const r = e.getBoundingClientRect(); return r.width > 0 && r.height > 0; })
"""


def _clear_of_the_scrollbar(page) -> dict:
    """Measure with the panel's scrollbar shown: it shows while the mouse is over the panel
    (and for a moment after the content changes height), and covers what is beneath it."""
    box = page.locator('[data-testid="floating-panel"]').bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    overflows = page.evaluate(_OVERFLOWS_JS)
    if overflows:
        page.wait_for_function(_BAR_SHOWN_JS, timeout=5_000)
    got = page.evaluate(_UNDER_SCROLLBAR_JS)
    assert got["cells"] > 0, got  # something was measured
    assert got["bars"] == (1 if overflows else 0), got
    assert got["bad"] == [], got["bad"]
    page.mouse.move(0, 0)
    return got


@pytest.mark.parametrize(("width", "height"), SIZES, ids=SIZE_IDS)
def test_no_figure_is_clipped_or_under_the_scrollbar(page_at, proto, width, height):
    """The Pose tab's torque and spring tables (the % of each motor), the Design tools motor
    table (its "use" column) and the Movements table (its R5 column): every cell inside the
    panel and left of its scrollbar."""
    page = page_at(width, height)
    exo = ExoPage(page)
    _clear_of_the_scrollbar(page)
    exo.tab("Design tools")
    page.wait_for_selector("[data-testid=size-R5]", state="visible", timeout=60_000)
    _clear_of_the_scrollbar(page)
    exo.tab("Movements")
    page.get_by_text("R5", exact=True).first.wait_for(state="visible")
    _clear_of_the_scrollbar(page)


@pytest.mark.parametrize(("width", "height"), SIZES, ids=SIZE_IDS)
def test_demo_figures_are_clear_of_the_scrollbar(browser, proto, width, height):
    page = open_app(
        browser, f"http://127.0.0.1:{proto.server.get_port()}/?demo=1", width, height, scene=False
    )
    try:
        wait_demo(page)
        _clear_of_the_scrollbar(page)
    finally:
        page.close()


# The panel's box (the element holding the tab list that is as tall as the panel: the floating
# panel at a laptop's width, a bottom sheet on a narrow page) and the 3D canvas, in CSS pixels.
_BOXES_JS = """
() => {
  const box = e => { const r = e.getBoundingClientRect();
    return [r.left, r.top, r.right, r.bottom]; };
  const canvas = document.querySelector('canvas[data-engine]');
  let e = document.querySelector('[role=tablist]');
  let panel = null;
  while (e && e !== document.body) {
    const s = getComputedStyle(e);
    if (['fixed', 'absolute'].includes(s.position) && e.getBoundingClientRect().width > 150) {
      panel = e; }
    e = e.parentElement;
  }
  return {canvas: box(canvas), panel: panel && box(panel)};
}
"""


def _pixels(camera, points: np.ndarray, canvas: list[float]) -> np.ndarray:
    """Points (N, 3) world m through a pinhole camera (viser's: ``position``, ``look_at``,
    ``up_direction``, vertical ``fov`` rad) onto the canvas box (left, top, right, bottom)."""
    pos, at = np.asarray(camera.position), np.asarray(camera.look_at)
    forward = (at - pos) / np.linalg.norm(at - pos)
    right = np.cross(forward, np.asarray(camera.up_direction))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    left, top, r, bottom = canvas
    w, h = r - left, bottom - top
    f = (h / 2) / np.tan(camera.fov / 2)
    rel = points - pos
    z = rel @ forward
    assert (z > 0).all()  # in front of the camera
    x = left + w / 2 + f * (rel @ right) / z
    y = top + h / 2 - f * (rel @ up) / z
    return np.stack([x, y], axis=1)


@pytest.mark.parametrize(("width", "height"), [(820, 1180), (1024, 600), (1280, 800), (1366, 768)])
def test_the_arm_is_in_the_scene_left_of_the_panel(browser, proto, width, height):
    """The model's shoulder S and hand point Q (app.design.kinematics.forward, in the world
    frame as the scene draws them), projected through the page's own camera, lie inside the
    canvas and left of the panel, on a laptop and on a tablet in portrait."""
    from app.design.kinematics import forward, theta_rad

    page = open_app(browser, f"http://127.0.0.1:{proto.server.get_port()}", width, height)
    try:
        (view,) = proto.pages.values()
        camera = view.camera
        # the page's camera once it has reported its own aspect ratio and the app framed it
        deadline = time.time() + 15
        while abs(camera.aspect - width / height) > 0.02 or not proto.framed(view):
            assert time.time() < deadline, (camera.aspect, width / height)
            time.sleep(0.1)
        boxes = page.evaluate(_BOXES_JS)
        d = proto.state.design
        kin = forward(d, theta_rad(d, np.radians(proto.state.dtheta_deg)[None]))
        points = proto.scene.to_world(np.stack([kin.S[0], kin.Q[0]]))
        (sx, sy), (qx, qy) = _pixels(camera, points, boxes["canvas"])
        left, top, right, bottom = boxes["canvas"]
        assert boxes["panel"] is not None, boxes
        panel_left = boxes["panel"][0]
        assert left < panel_left < right, boxes  # the panel floats over the scene's right side
        for name, x, y in (("S", sx, sy), ("Q", qx, qy)):
            assert left <= x <= right and top <= y <= bottom, (name, x, y, boxes)
            assert x < panel_left, (name, x, panel_left, boxes)
    finally:
        page.close()
