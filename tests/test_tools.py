"""Designer tools: spring optimiser, motor sizing, body-size presets, task sets (issue 6)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from app import Design, evaluate
from app.core.errors import InputError
from app.design.actuators import load_catalogue
from app.design.body import PRESETS, fit_to_body, segments_for_body
from app.studies.objectives import objective_value
from app.studies.optimize import Bounds, optimise_springs
from app.studies.sizing import size_motors, smallest_covering
from app.studies.tasks import task_poses
from app.studies.workspace import wearable

PAPER_PEAKS_NMM = {1: 650.0, 4: 435.0, 5: 135.0}  # Sect. 4.3, paper's springs


def test_optimised_file_cuts_each_sprung_peak_by_35_percent(tmp_path):
    """The CLI (idealised springs, --ideal) writes OPTIMISED.json; re-evaluating that file (not
    the optimiser's report) shows the peak |balanced| over Mov 1-3 at least 35% below the
    paper's figures at R1, R4, R5."""
    out = tmp_path / "opt.json"
    proc = subprocess.run(
        [sys.executable, "-m", "app", "optimize-springs", "--ideal", "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    json.loads(proc.stdout)
    design = Design.load(out)
    ev = evaluate(design, task_poses(design, "movements"))
    for col, paper in PAPER_PEAKS_NMM.items():
        peak = np.abs(ev.balanced[:, col]).max() * 1e3
        assert peak <= 0.65 * paper, (col, peak)
    # R2 and R3 have no spring: the optimiser must leave them alone
    base = evaluate(Design.paper(), task_poses(design, "movements"))
    np.testing.assert_array_equal(ev.balanced[:, 2:4], base.balanced[:, 2:4])


def test_optimiser_respects_the_default_bounds_and_tension():
    design = Design.paper()
    tasks = task_poses(design, "movements")
    res = optimise_springs(design, tasks)
    d = res.design
    for joint, link in (("1", d.l1), ("4", d.l4), ("5", d.l5)):
        b, c, d0 = getattr(d, "b" + joint), getattr(d, "c" + joint), getattr(d, "d0" + joint)
        assert 10.0 - 1e-9 <= b <= 0.9 * link + 1e-9
        assert 10.0 - 1e-9 <= c <= 60.0 + 1e-9
        assert d0 >= getattr(Design.paper(), "d0" + joint) - 1e-9
    ev = evaluate(d, tasks)
    assert np.all(ev.spring_length >= ev.free_length - 1e-12), "a spring went slack"


def test_rms_objective_is_not_worse_than_the_paper_in_rms():
    design = Design.paper()
    tasks = task_poses(design, "movements")
    res = optimise_springs(design, tasks, objective="rms")
    before = evaluate(design, tasks).balanced[:, [1, 4, 5]]
    after = evaluate(res.design, tasks).balanced[:, [1, 4, 5]]
    rms = lambda a: np.sqrt(np.mean(a**2, axis=0))  # noqa: E731
    assert np.all(rms(after) <= rms(before) + 1e-12)


def test_optimiser_refuses_empty_bounds_and_bad_objective():
    design = Design.paper()
    tasks = task_poses(design, "movements")[:50]
    with pytest.raises(
        InputError, match=r"objective = 'mean' is invalid: expected one of 'max', 'rms'"
    ):
        optimise_springs(design, tasks, objective="mean")
    with pytest.raises(
        InputError, match=r"R1 c bounds = \[70.0, 60.0\] is invalid: expected lo <= hi"
    ):
        optimise_springs(design, tasks, bounds=Bounds(c_min_mm=70.0))


def test_the_objective_is_the_worst_case_or_the_rms():
    residual = np.array([3.0, -4.0, 0.0, 1.0])  # typed in: max |r| = 4, RMS = sqrt(26 / 4)
    assert objective_value(residual, "max") == 4.0
    assert objective_value(residual, "rms") == pytest.approx(np.sqrt(6.5), rel=1e-15)
    with pytest.raises(InputError, match="'max', 'rms'"):
        objective_value(residual, "mean")


def test_motor_sizing_reproduces_the_papers_choice():
    """Sect. 4.3: FLA-14A-100FB at R2-R3, FLA-11A-50FB at R4-R5, for Mov 1-3."""
    ev = evaluate(Design.paper(), task_poses(Design.paper(), "movements"))
    sizes = size_motors(ev.balanced)
    assert [sizes[j].actuator.model for j in ("R2", "R3", "R4", "R5")] == [
        "FLA-14A-100FB",
        "FLA-14A-100FB",
        "FLA-11A-50FB",
        "FLA-11A-50FB",
    ]
    # the sizing torque is the paper's figure (4500 N*mm at R2) times the margin, within 1%
    assert sizes["R2"].peak_nm * 1e3 == pytest.approx(4500, rel=0.01)


def test_smallest_covering_picks_the_lightest_adequate_unit():
    cat = load_catalogue()
    assert smallest_covering(2.0, cat).model == "FLA-11A-50FB"  # 2.9 N*m continuous
    assert smallest_covering(4.0, cat).model == "FLA-11A-100FB"  # 4.2, same mass as 11A-50
    assert smallest_covering(6.0, cat).model == "FLA-14A-100FB"
    assert smallest_covering(7.0, cat) is None
    with pytest.raises(InputError, match="margin = 0.5 is invalid: expected a number >= 1"):
        size_motors(np.zeros((2, 6)), margin=0.5)


@pytest.mark.parametrize("key", sorted(PRESETS))
def test_presets_scale_torques_as_masses_and_lengths_predict(key):
    """R1's holding torque (Eq. 20) is l1 (m1 + m2) g cos th1: linear in the masses and in l1,
    which scales with height. R5's (Eq. 39) at th2 = 0 is m2 g a5 sin th5: linear in m2 and in
    l5 (a5 = a5_frac l5)."""
    p = PRESETS[key]
    paper = Design.paper()
    d = fit_to_body(paper, p.body_mass_kg, p.height_m)
    ev0, ev = evaluate(paper, np.zeros(6)), evaluate(d, np.zeros(6))
    ms = p.body_mass_kg / 80.0
    hs = p.height_m / 1.8
    assert ev.holding[0, 1] == pytest.approx(ev0.holding[0, 1] * ms * hs, rel=1e-12)
    assert ev.holding[0, 5] == pytest.approx(ev0.holding[0, 5] * ms * hs, rel=1e-12)
    # the segments of the arm are those of segments_for_body
    for k, v in segments_for_body(p.body_mass_kg, p.height_m).items():
        assert getattr(d, k) == pytest.approx(v, rel=1e-12), k


def test_workspace_task_set_only_holds_wearable_poses():
    design = Design.paper()
    poses = task_poses(design, "workspace")
    assert len(poses) > 1000 and np.all(wearable(design, poses))
    # all six joints vary (Fig. 9 fixes th5; the task set must not)
    assert np.ptp(poses[:, 5]) > np.radians(100)
