"""The Design study tab on a real ViserServer (no browser), driven through its GUI handles.

The heat map's cells are read back from the SVG the tab shows and compared with an independent
``app.studies.study.run`` of the same grid and, at a few cells, with ``evaluate`` of the cell's own
Design over Mov 1-3 (app.io.report.evaluate_movements: one design at a time, not the batch
kernel). The population summary is compared with an independent ``app.studies.population.run``.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from helpers_ui import running_app

from app import Design, evaluate
from app.io.report import evaluate_movements
from app.studies import population, study
from app.studies.tasks import task_segments
from app.ui.panels.study import FIGURE_LABELS, KEY_LABELS, ratings_nm

SVG = "{http://www.w3.org/2000/svg}"
# b4 x d04 over a small grid: 5 x 4 cells; d04 = 150 mm exceeds sqrt(b4^2 + c4^2) for the
# shortest b4 (invalid cells), the other cells are designs
GRID = (("b4", 50.0, 250.0, 5), ("d04", 0.0, 150.0, 4))


@pytest.fixture
def app():
    """A fresh app per test (tests/helpers_ui.py): nothing a test changes reaches the next."""
    with running_app() as proto:
        yield proto


def _label(key: str) -> str:
    return next(lbl for lbl, k in KEY_LABELS.items() if k == key)


def _run(app, figure: str = "peak_R4") -> None:
    p = app.study
    for a, (key, lo, hi, n) in enumerate(GRID):
        p.h_key[a].value = _label(key)
        p.h_lo[a].value, p.h_hi[a].value, p.h_n[a].value = lo, hi, n
    p.h_figure.value = next(lbl for lbl, k in FIGURE_LABELS.items() if k == figure)
    p.start()
    p.wait()
    assert p.result is not None


def _cells(content: str) -> dict[tuple[int, int], float]:
    svg = re.search(r"<svg.*</svg>", content, re.S).group(0)
    out = {}
    for r in ET.fromstring(svg).iter(SVG + "rect"):
        if "data-i" in r.attrib:
            v = r.get("data-value")
            out[int(r.get("data-i")), int(r.get("data-j"))] = np.nan if v is None else float(v)
    return out


def _independent(design: Design) -> study.StudyResult:
    axes = [study.Axis.parse(f"{k}={lo}:{hi}:{n}") for k, lo, hi, n in GRID]
    tasks = study.Tasks.from_segments(task_segments(design, ["movements"]))
    return study.run(design, study.grid_values(design, axes), tasks, ratings_nm(_catalogue()),
                     axes=axes)  # fmt: skip


def _catalogue():
    from app.design.actuators import load_catalogue

    return load_catalogue()


def test_heat_map_cells_equal_an_independent_study_and_evaluate(app):
    _run(app, "peak_R4")
    cells = _cells(app.study.h_map.content)
    assert len(cells) == 5 * 4
    ref = _independent(Design.paper())
    z = np.where(ref.valid, ref.peak_balanced[:, 4] * 1e3, np.nan).reshape(5, 4)
    got = np.array([[cells[i, j] for j in range(4)] for i in range(5)])
    # the same kernel on the same grid: equal to the last bit, NaN where not a design
    np.testing.assert_array_equal(got, z)
    assert np.isnan(got).sum() == int((~ref.valid).sum()) > 0
    # at a few cells: the cell's own Design evaluated one pose at a time, to 1e-9 relative
    for i, j in ((0, 0), (2, 1), (4, 3), (3, 2)):
        if np.isnan(got[i, j]):
            continue
        d = Design.paper().replace(
            b4=float(ref.axes[0].values[i]), d04=float(ref.axes[1].values[j])
        )
        peak = max(float(np.abs(ev.balanced[:, 4]).max()) for ev in evaluate_movements(d).values())
        assert got[i, j] == pytest.approx(peak * 1e3, rel=1e-9)
    # a cell that is not a design says why, and cannot be applied
    i, j = np.argwhere(np.isnan(got))[0]
    app.study.select(int(i), int(j))
    assert (
        "not a design" in app.study.h_cell_text.content and "d04" in app.study.h_cell_text.content
    )
    assert app.study.h_apply.disabled
    # axes with units, the current design marked
    assert "b4, mm" in app.study.h_map.content and "d04, mm" in app.study.h_map.content
    assert "data-marker='current'" in app.study.h_map.content


def test_apply_a_cell_and_undo_restore_the_design_exactly(app):
    _run(app)
    before = app.state.design
    p = app.study
    p.select(3, 1)  # b4 = 200 mm, d04 = 50 mm
    assert "data-selected='3,1'" in p.h_map.content
    idx = p.selected_index()
    assert p.result.valid[idx]
    p.apply_cell()
    assert app.state.design == p.result.design_at(idx)
    assert (app.state.design.b4, app.state.design.d04) == (200.0, 50.0)
    assert app.springs.h_fields["b4"].value == 200.0  # the Springs tab follows
    # the marker follows the design: the ring sits at the chosen cell now
    assert "data-marker='current'" in p.h_map.content
    p.undo()
    assert app.state.design == before
    assert p.h_undo.disabled


def test_best_cell_is_the_smallest_figure(app):
    _run(app, "peak_R4")
    p = app.study
    p.select(0, 0)
    p.pick_best()
    cells = _cells(p.h_map.content)
    best = min((v, k) for k, v in cells.items() if np.isfinite(v))[1]
    assert p.selected() == best


def test_a_design_with_a_payload_is_studied_as_evaluate_sees_it(app):
    # issue 19: the batch kernel carries device masses and a payload; the tab no longer refuses
    app.apply(lambda s: s.with_design_values("load", payload_kg=1.0))
    design = app.state.design
    assert design == Design.paper().replace(payload_kg=1.0)
    _run(app)
    p = app.study
    r = p.result
    assert r.base == design and "exo-err" not in p.h_run_msg.content
    assert "two-mass" not in p.h_run_msg.content
    tasks = r.tasks
    i = int(np.flatnonzero(r.valid)[0])
    cell = design.replace(**{k: float(r.values[k][i]) for k in r.varied_keys()})
    ev = evaluate(cell, tasks.dtheta_rad[tasks.bounds[0] : tasks.bounds[1]])
    np.testing.assert_allclose(
        r.balanced_max[i, 0], np.abs(ev.balanced).max(axis=0), rtol=1e-9, atol=0
    )
    p.start_population()
    p.wait()
    assert "two-mass" not in p.h_pop_msg.content


def test_population_histogram_and_share_in_words(app):
    p = app.study
    p.h_people.value = "500"
    p.start_population()
    p.wait()
    tasks = study.Tasks.from_segments(task_segments(Design.paper(), ["movements"]))
    ref = population.run(
        Design.paper(), population.sample_bodies(500, seed=0), tasks, ratings_nm(_catalogue())
    )
    share = float(np.mean(ref.within_rating()))
    words = p.h_pop_summary.content
    assert f"{share:.0%} of people: every motor within its rating" in words
    assert f"data-share='{share!r}'" in words
    svg = re.search(r"<svg.*</svg>", p.h_hist.content, re.S).group(0)
    bars = [int(r.get("data-count")) for r in ET.fromstring(svg).iter(SVG + "rect")
            if "data-count" in r.attrib]  # fmt: skip
    assert sum(bars) == 500
    # the limit line is the fitted R4 motor's continuous rating
    assert f"data-limit='{ratings_nm(_catalogue())[2] * 1e3!r}'" in svg
    p.h_hist_joint.value = "R1 residual (carried by the wearer)"
    assert "R1 residual" in p.h_hist.content and "carries at R1" in p.h_pop_summary.content


def test_screenshot_runs_a_study_part_or_says_why_not(app):
    from app.ui.screenshot import ScreenshotError, run_study_part

    run_study_part(app, "map")
    assert app.study.result is not None and "data-kind='heatmap'" in app.study.h_map.content
    with pytest.raises(ScreenshotError, match="expected one of map, pareto, population"):
        run_study_part(app, "heatmap")
    app.apply(lambda s: s.with_design_values("load", payload_kg=1.0))
    run_study_part(app, "population")  # a payload is studied too (issue 19)
    assert app.study.pop is not None


def test_pareto_front_of_a_random_sample_is_not_dominated(app):
    p = app.study
    for a, (key, lo, hi, _) in enumerate(GRID):
        p.h_key[a].value = _label(key)
        p.h_lo[a].value, p.h_hi[a].value = lo, hi
    p.h_samples.value = "500"
    p.start_sample()
    p.wait()
    d = Design.paper()
    tasks = study.Tasks.from_segments(task_segments(d, ["movements"]))
    values = study.sample_values(d, {"b4": (50.0, 250.0), "d04": (0.0, 150.0)}, 500, seed=0)
    ref = study.run(d, values, tasks, ratings_nm(_catalogue()), varied=("b4", "d04"))
    x = np.where(ref.valid, ref.peak_balanced[:, 4] * 1e3, np.inf)
    y = np.where(ref.valid, ref.spring_force_max[:, 1], np.inf)
    svg = re.search(r"<svg.*</svg>", p.h_pareto.content, re.S).group(0)
    points = [c for c in ET.fromstring(svg).iter(SVG + "circle")]
    front = {int(c.get("data-index")) for c in points if c.get("data-front")}
    assert len(points) == int(ref.valid.sum()) and 0 < len(front) < len(points)
    for k in range(len(ref)):  # brute force: a point is on the front iff nothing dominates it
        if not ref.valid[k]:
            continue
        dominated = np.any((x <= x[k]) & (y <= y[k]) & ((x < x[k]) | (y < y[k])))
        assert (k in front) == (not dominated), k


def test_a_bad_request_is_explained_next_to_the_button(app):
    p = app.study
    _run(app)
    content, rev = p.h_map.content, app.state.revision
    p.h_key[1].value = _label("b4")  # the same key twice
    p.start()
    assert not p.busy() and "each key varied once" in p.h_run_msg.content
    assert p.h_map.content == content and app.state.revision == rev


def test_the_map_says_when_the_design_moved_off_it(app):
    _run(app)
    p = app.study
    assert "changed since this map" not in p.h_map.content
    app.springs.h_fields["d01"].value = 25.0  # not a key of the map
    assert "changed since this map was made (d01)" in p.h_map.content
    app.springs.h_fields["d01"].value = 20.0  # back to the map's design: the note goes
    assert "changed since this map" not in p.h_map.content


def test_choosing_a_key_sets_a_range_in_its_unit(app):
    p = app.study
    p.h_key[0].value = _label("m1")  # the paper's 2.1 kg upper arm
    assert p.h_lo[0].label.endswith(", kg") and p.h_hi[0].label.endswith(", kg")
    assert (p.h_lo[0].value, p.h_hi[0].value) == (1.0, 3.5)
    assert 1.0 < app.state.design.m1 < 3.5
    p.h_key[0].value = _label("b4")  # and back: a length in mm
    assert p.h_lo[0].label.endswith(", mm")


def test_population_with_free_lengths_retuned_per_person(app):
    p = app.study
    p.h_people.value = "500"
    p.h_retune.value = True
    p.start_population()
    p.wait()
    tasks = study.Tasks.from_segments(task_segments(Design.paper(), ["movements"]))
    ref = population.run(
        Design.paper(), population.sample_bodies(500, seed=0), tasks, ratings_nm(_catalogue()),
        retune_d0=True,
    )  # fmt: skip
    share = float(np.mean(ref.within_rating()))
    assert f"data-share='{share!r}'" in p.h_pop_summary.content
    assert "d0 re-tuned per person" in p.h_pop_summary.content
