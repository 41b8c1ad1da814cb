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


def _pick(exo: ExoPage, label: str, option: str) -> None:
    """Choose ``option`` in the dropdown labelled ``label`` (a Mantine Select: the input the
    label names opens its list of options)."""
    for_id = exo.page.locator("label").get_by_text(label, exact=True).get_attribute("for")
    box = exo.page.locator(f'[id="{for_id}"]')
    box.click()
    exo.page.get_by_role("option", name=option, exact=True).click()


def test_the_optimiser_runs_catalogue_parts_by_default_and_labels_an_idealised_run(exo, proto):
    """Issue 29, item 2, in the page: the first run (nothing picked) chooses catalogue parts, as
    the CLI does; picking idealised springs labels the result table, and once applied, the live
    spring table says "idealised" on every spring; the model has what the page says."""
    exo.tab("Design tools")
    exo.page.get_by_role("button", name="Optimise springs").click()
    table = exo.page.locator('table[data-testid="optimiser-result"]')
    table.wait_for(state="attached", timeout=300_000)
    assert table.get_attribute("data-kind") == "parts"
    for j in ("R1", "R4", "R5"):
        part = proto.tools.result.design.spring_part(j)[0].part
        assert exo.page.locator(f'[data-testid="opt-what-{j}"]').get_attribute("data-part") == part
    _pick(exo, "Spring type", "Idealised springs (b, c, d0, k)")
    exo.page.get_by_role("button", name="Optimise springs").click()
    exo.page.wait_for_selector(
        'table[data-testid="optimiser-result"][data-kind="ideal"]', timeout=300_000
    )
    heading = exo.page.locator('[data-testid="optimiser-kind"]')
    assert heading.get_attribute("data-kind") == "ideal"
    assert "Idealised springs" in heading.inner_text()
    for j in ("R1", "R4", "R5"):
        what = exo.page.locator(f'[data-testid="opt-what-{j}"]').inner_text()
        assert what.startswith("idealised spring") and "WARNING" in what and "OK" not in what
    assert proto.tools.result.idealised
    exo.page.get_by_role("button", name="Apply optimised springs").click()
    for j in ("R1", "R4", "R5"):
        exo.wait_text(f"kind-{j}", "idealised", timeout_s=30)
    assert proto.state.design == proto.tools.result.design
    assert all(proto.state.design.spring_part(j)[0] is None for j in ("R1", "R4", "R5"))
