"""Demo mode at the three sizes of issue 11 (a 1366x768 laptop, a 1024x600 netbook, a tablet in
portrait 820x1180): opened as ``?demo=1``, the technical tables, tabs and scene labels are gone,
the clinician's three figures (issue 29, item 4: the shoulder's and the elbow's relief, the
cuffs' pressure against the discomfort threshold with its source) equal independent calls of
app.wearer, every control of the demo and each movement's line is inside the window without
scrolling, and the picture matches its reference (see ``snapshots.py``)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from snapshots import check

from app.studies.movements import TABLE3_DEG
from app.ui.panels.demo import DemoView
from app.ui.screenshot import open_app, settled_screenshot, wait_demo, wait_relief
from app.wearer import wearer_report

pytestmark = pytest.mark.browser

SIZES = ((1366, 768), (1024, 600), (820, 1180))
POSE = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)

# Bounding boxes of the demo's controls, and whether the technical tables are in the page.
_LAYOUT_JS = r"""
() => {
  const box = e => {
    const r = e.getBoundingClientRect();
    return [r.left, r.top, r.right, r.bottom];
  };
  const buttons = [...document.querySelectorAll('button')].filter(
      b => /^Mov \d$/.test(b.textContent.trim())).map(box);
  const lines = [...document.querySelectorAll('[data-testid^="demo-move-"]')].map(box);
  const preset = [...document.querySelectorAll('label')].find(
      l => l.textContent.trim() === 'Body size');
  return {buttons, lines, preset: preset ? box(preset) : null,
          text: document.body.innerText,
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
        # the sentence on overhead work below the movements: its picture once its map is known
        wait_relief(proto, page, '[data-testid="demo-overhead"]')
        assert proto.page().part(DemoView).on
        layout = page.evaluate(_LAYOUT_JS)
        assert not layout["torques"] and layout["tabs"] == 0  # technical blocks hidden
        assert len(layout["buttons"]) == 3 and len(layout["lines"]) == 3
        assert layout["preset"] is not None
        for left, top, right, bottom in [*layout["buttons"], *layout["lines"], layout["preset"]]:
            assert left >= 0 and right <= width and top >= 0 and bottom <= height, layout
        # the scene's technical labels (joint loads in N·m, the misalignment) are drawn in WebGL,
        # not in the page's text: this page hides them for itself, each under a hidden label of
        # its own of the same name (the picture below shows none); no table's N·m is left either
        shadowed = proto.hidden_labels(proto.page())
        assert shadowed == sorted(proto.technical_labels()) and len(shadowed) == 7
        assert "N·m" not in layout["text"] and "misalignment" not in layout["text"]
        assert "weight" not in layout["text"]  # "effort" is kept, not "weight carried"
        x, d = np.radians(POSE), proto.state.design
        # the Wearer tab's reading: the device at rest against the arm (elastic cuffs)
        doc = wearer_report(d, x)
        for part in ("shoulder", "elbow"):
            un = doc[f"{part}_moment_nmm"]["unassisted"][0]
            so = doc[f"{part}_moment_nmm"]["springs_only"][0]
            text = page.locator(f'[data-testid="demo-{part}-pct"]').inner_text()
            # over twice the effort reads as how many times (so / un), else the share in %
            want = f"{so / un:.0f}×" if so > 2 * un else f"{abs(100 * (1 - so / un)):.0f}%"
            assert text == want, part
        kpa = max(doc["cuffs"][c]["pressure_kpa"][0] for c in ("upper_arm", "forearm"))
        assert page.locator('[data-testid="demo-cuff-kpa"]').inner_text() == f"{kpa:.0f} kPa"
        source = page.locator('[data-testid="demo-threshold-source"]').inner_text()
        assert "Kermavnar et al." in source and "knee" in source
        check(f"demo-{width}x{height}", settled_screenshot(page))
    finally:
        page.close()


def test_demo_movement_button_plays_it(exo, proto):
    proto.page().part(DemoView).h_switch.value = True  # the page's own switch
    exo.page.get_by_role("button", name="Mov 1", exact=True).click()
    # the click reaches the server; the movement then plays to its end
    deadline = time.time() + 30
    while time.time() < deadline and proto.state.dtheta_deg != pytest.approx(TABLE3_DEG["mov1"]):
        time.sleep(0.1)
    assert proto.state.dtheta_deg == pytest.approx(TABLE3_DEG["mov1"])
    assert proto.player.name == "Mov 1"
