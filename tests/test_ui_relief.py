"""The relief map in the app (app/ui/panels/relief.py, the Workspace tab's colouring and demo
mode's sentence), on a real ViserServer without a browser: what a page shows is compared with
independent calls of app.studies.relief_map and app.wearer.wearer_report for the same design."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
from helpers_ui import running_app

from app.studies.relief_map import relief_map
from app.ui.panels.demo import OVERHEAD_TASKS, DemoView
from app.ui.panels.workspace import RELIEF_COLOURING, WorkspaceView
from app.ui.readouts.relief import RELIEF_CLASSES
from app.wearer import tasks, wearer_report

N = 80  # poses of the app's map in these tests (the app's own is app.studies.relief_map.POSES)


@pytest.fixture
def app():
    with running_app() as proto:
        proto.workspace.relief.n = N
        yield proto


def _state(legend: str) -> str:
    return re.search(r'data-testid="relief-legend" data-state="(\w+)"', legend).group(1)


def test_relief_colouring_shows_the_current_designs_map(app):
    view = app.open_page().part(WorkspaceView)
    view.h_show.value = True
    view.h_colour.value = RELIEF_COLOURING
    assert _state(view.h_legend.content) in ("working", "ready")
    assert not view.cloud.visible  # the 10k cloud goes
    app.workspace.relief.wait()
    assert _state(view.h_legend.content) == "ready"
    m = relief_map(app.state.design, N)  # the same map, computed here
    T = app.scene.T_world_base
    np.testing.assert_allclose(view.relief_cloud.points, m.Q_m @ T[:3, :3].T + T[:3, 3], atol=1e-3)
    for name, (rgb, _css, _words) in RELIEF_CLASSES.items():
        assert (np.all(view.relief_cloud.colors == rgb, axis=1) == (m.classes == name)).all()
        assert f'data-{name}="{m.counts()[name]}"' in view.h_legend.content
    # a new design: the old map is hidden at once, the new one worked out and shown
    app.springs.h_fields["d04"].value = 40.0
    assert _state(view.h_legend.content) == "working"
    assert "design changed" in view.h_legend.content and not view.relief_cloud.visible
    app.workspace.relief.wait()
    m2 = relief_map(app.state.design, N)
    assert m2.counts() != m.counts()  # the two designs' maps differ, so the check below can fail
    assert all(f'data-{k}="{v}"' in view.h_legend.content for k, v in m2.counts().items())
    assert view.relief_cloud.visible
    # another colouring: the relief dots go, the cloud comes back
    view.h_colour.value = "Motor effort still needed"
    assert view.cloud.visible and not view.relief_cloud.visible


def test_a_design_changed_while_the_map_is_worked_out_gets_its_own_map(app):
    maps = app.workspace.relief
    maps.request()
    app.springs.h_fields["d04"].value = 40.0  # while the first design's map is under way
    maps.wait()
    m = maps.current()
    assert m is not None and m.design == app.state.design
    np.testing.assert_allclose(m.relief_pct, relief_map(app.state.design, N).relief_pct)


def test_demo_sentence_gives_the_overhead_relief_of_the_wearer_report(app):
    view = app.open_page().part(DemoView)
    view.show(True)
    app.workspace.relief.wait()
    text = view.h_overhead.content
    assert 'data-state="ready"' in text and "hinder-picture" in text
    # independently: the three overhead postures, equal time, at the equilibrium
    d = app.state.design
    postures = [
        dataclasses.replace(p, share=1 / 3)
        for name in OVERHEAD_TASKS
        for p in tasks.TASKS[name].postures
    ]
    assert len(postures) == 3
    doc = wearer_report(d, tasks.posture_increments(d, postures))
    alone = np.mean(doc["shoulder_moment_nmm"]["unassisted"])
    springs = np.mean(doc["shoulder_moment_nmm"]["springs_only"])
    pct = 100 * (1 - springs / alone)
    assert re.search(r'data-pct="(\d+)"', text).group(1) == f"{abs(pct):.0f}"
    assert ("relieves" if pct >= 0 else "adds to the effort of") in text
    # and each height's own figure, so that the mean cannot hide one the device makes worse
    for p, a, s in zip(
        postures,
        doc["shoulder_moment_nmm"]["unassisted"],
        doc["shoulder_moment_nmm"]["springs_only"],
        strict=True,
    ):
        own = 100 * (1 - s / a)
        said = f"{own:.0f}% less effort" if own >= 0 else f"{s / a:.1f} times the effort"
        assert f"{said} with the arm raised {p.elevation_deg:.0f}°" in text, (own, text)
    m = relief_map(d, N)
    assert f'data-red="{m.counts()["hinders"]}"' in text
    assert f"{m.counts()['hinders']} of {N} poses" in text
