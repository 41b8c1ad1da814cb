"""The Design tools tab in headless Chromium: the spring optimiser's result table is laid out
within the panel (at 1280x800 it is about 380 px wide; the table had cut off its last column)."""

from __future__ import annotations

import pytest
from exo_page import ExoPage

pytestmark = pytest.mark.browser

# every cell's box against the panel's visible box (the scroll area that clips the panel)
CELLS_OUTSIDE_JS = """
() => {
  const t = document.querySelector('table[data-testid="optimiser-result"]');
  const area = t.closest('.mantine-ScrollArea-viewport') || document.body;
  const a = area.getBoundingClientRect();
  const out = [];
  for (const c of t.querySelectorAll('td, th')) {
    const r = c.getBoundingClientRect();
    if (r.left < a.left - 0.5 || r.right > a.right + 0.5) out.push(c.textContent);
  }
  return {out, table: t.scrollWidth, box: t.clientWidth, width: a.width};
}
"""


def test_optimiser_table_fits_the_panel(exo: ExoPage):
    exo.tab("Design tools")
    exo.page.get_by_role("button", name="Optimise springs").click()
    exo.page.wait_for_selector('[data-testid="opt-R1"]', state="attached", timeout=300_000)
    got = exo.page.evaluate(CELLS_OUTSIDE_JS)
    assert got["width"] > 300  # the panel, not the page
    assert got["out"] == [], got
    assert got["table"] <= got["box"] + 1, got  # nothing overflows the table either
