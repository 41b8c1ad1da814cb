"""Demo mode at the three sizes of issue 11 (a 1366x768 laptop, a 1024x600 netbook, a tablet in
portrait 820x1180): opened as ``?demo=1``, the technical tables and tabs are gone, the key
figures equal the model (``spring_share`` and the motor use of an independent ``evaluate``),
every control of the demo is inside the window without scrolling, and the picture matches its
reference (see ``snapshots.py``)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from snapshots import check

from app.design.actuators import MOTOR_JOINTS, load_catalogue, motor_use
from app.model.evaluate import evaluate
from app.studies.movements import TABLE3_DEG
from app.studies.workspace import spring_share
from app.ui.panels.demo import DemoView
from app.ui.screenshot import open_app, settled_screenshot, wait_demo

pytestmark = pytest.mark.browser

SIZES = ((1366, 768), (1024, 600), (820, 1180))
POSE = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)

# Bounding boxes of the demo's controls, and whether the technical tables are in the page.
_LAYOUT_JS = """
() => {
  const box = e => {
    const r = e.getBoundingClientRect();
    return [r.left, r.top, r.right, r.bottom];
  };
  const buttons = [...document.querySelectorAll('button')].filter(
      b => /overhead task/.test(b.textContent)).map(box);
  const preset = [...document.querySelectorAll('label')].find(
      l => l.textContent.trim() === 'Body size');
  return {buttons, preset: preset ? box(preset) : null,
          figures: box(document.querySelector('[data-testid="demo-figures"]')),
          torques: !!document.querySelector('[data-testid="torques"]')?.checkVisibility(),
          tabs: [...document.querySelectorAll('[role=tab]')].filter(
              t => t.checkVisibility()).length,
          w: innerWidth, h: innerHeight};
}
"""


@pytest.mark.parametrize(("width", "height"), SIZES, ids=[f"{w}x{h}" for w, h in SIZES])
def test_demo_mode_fits_and_shows_the_models_figures(browser, proto, width, height):
    for i, v in reversed(list(enumerate(POSE))):  # R5 first: the elbow bent, then the shoulder
        proto.pose.h_joints[i].value = v
    url = f"http://127.0.0.1:{proto.server.get_port()}/?demo=1"
    page = open_app(browser, url, width, height)
    try:
        wait_demo(page)
        assert proto.page().part(DemoView).on
        layout = page.evaluate(_LAYOUT_JS)
        assert not layout["torques"] and layout["tabs"] == 0  # technical blocks hidden
        assert len(layout["buttons"]) == 3 and layout["preset"] is not None
        for left, top, right, bottom in [*layout["buttons"], layout["preset"]]:
            assert left >= 0 and right <= width and top >= 0 and bottom <= height, layout
        ev = evaluate(proto.state.design, np.radians(POSE))
        share = float(spring_share(ev)[0])
        text = page.locator('[data-testid="demo-spring-share"]').inner_text()
        assert text == f"{share * 100:.0f}%"
        use = motor_use(ev.balanced, load_catalogue())[0]
        for j, u in zip(MOTOR_JOINTS, use, strict=True):
            assert page.locator(f'[data-testid="demo-use-{j}"]').inner_text() == f"{u * 100:.0f}%"
        busiest = page.locator('[data-testid="demo-busiest-use"]').inner_text()
        assert busiest == f"{use.max() * 100:.0f}%"
        check(f"demo-{width}x{height}", settled_screenshot(page))
    finally:
        page.close()


def test_demo_movement_button_plays_it(exo, proto):
    proto.page().part(DemoView).h_switch.value = True  # the page's own switch
    exo.page.get_by_role("button", name="Mov 1 · overhead task 1").click()
    # the click reaches the server; the movement then plays to its end
    deadline = time.time() + 30
    while time.time() < deadline and proto.state.dtheta_deg != pytest.approx(TABLE3_DEG["mov1"]):
        time.sleep(0.1)
    assert proto.state.dtheta_deg == pytest.approx(TABLE3_DEG["mov1"])
    assert proto.player.name == "Mov 1"
