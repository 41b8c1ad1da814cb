"""The shoulder relief map in the page (issue 25, item 5): the Workspace tab's cloud coloured by
relief shows its legend once the map's background job is done, with the counts of an independent
call of app.studies.relief_map; demo mode's sentence on overhead work shows the figure that the
wearer report gives for the task library's overhead postures."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from app.studies.relief_map import POSES, relief_map
from app.ui.panels.demo import OVERHEAD_TASKS
from app.ui.panels.workspace import RELIEF_COLOURING
from app.ui.screenshot import open_app, wait_demo, wait_relief
from app.wearer import tasks, wearer_report

pytestmark = pytest.mark.browser


def test_relief_legend_shows_after_the_job(exo, proto):
    exo.tab("Workspace")
    exo.page.get_by_label("Show workspace (Fig. 9)", exact=True).check()
    exo.page.wait_for_selector('[data-testid="ws-legend"]', state="attached", timeout=30_000)
    exo.page.get_by_label("Colour by", exact=True).click()
    exo.page.get_by_role("option", name=RELIEF_COLOURING, exact=True).click()
    wait_relief(proto, exo.page, '[data-testid="relief-legend"]')
    legend = exo.page.locator('[data-testid="relief-legend"]')
    m = relief_map(proto.state.design, POSES)  # the same map, computed here
    assert legend.get_attribute("data-n") == str(POSES)
    for name, count in m.counts().items():
        assert legend.get_attribute(f"data-{name}") == str(count), name
    text = legend.inner_text()
    assert "the device helps here" in text and "it gets in the way here" in text
    assert "at least 10% less" in text and f"{m.counts()['hinders']} poses" in text


def test_demo_sentence_shows_the_models_overhead_relief(browser, proto):
    url = f"http://127.0.0.1:{proto.server.get_port()}/?demo=1"
    page = open_app(browser, url, 1280, 800, scene=False)
    try:
        wait_demo(page)
        wait_relief(proto, page, '[data-testid="demo-overhead"]')
        d = proto.state.design
        postures = [
            dataclasses.replace(p, share=1 / 3)
            for name in OVERHEAD_TASKS
            for p in tasks.TASKS[name].postures
        ]
        doc = wearer_report(d, tasks.posture_increments(d, postures))
        alone = np.mean(doc["shoulder_moment_nmm"]["unassisted"])
        springs = np.mean(doc["shoulder_moment_nmm"]["springs_only"])
        pct = 100 * (1 - springs / alone)
        shown = page.locator('[data-testid="demo-overhead-pct"]').inner_text()
        assert shown == f"{abs(pct):.0f}%"
        sentence = page.locator('[data-testid="demo-overhead"]').inner_text()
        assert "relieves the shoulder by" in sentence and "gets in the way" in sentence
        assert "N·mm" not in sentence and "R4" not in sentence  # plain words
        red = page.locator('[data-testid="hinder-picture"]').get_attribute("data-red")
        assert red == str(relief_map(d, POSES).counts()["hinders"])
    finally:
        page.close()
