"""Design studies (app.studies.study, ``python -m app study``): grid and random candidates over a
task
set, checked cell by cell against single-design reports."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import helpers_model as ref
import numpy as np
import pytest

from app import Design, evaluate
from app.core.errors import DesignError, InputError
from app.core.joints import JOINTS
from app.design.actuators import load_catalogue
from app.io.report import report
from app.io.trajectory import task_segments
from app.studies import study

# A study cell and the report of the same design go through the same kernel with the same
# operations: they agree bit for bit (measured). The tests allow 1e-12 relative, the accuracy
# the kernel is held to against the numpy reference, so that a change of path (numba present
# in one process and not the other) does not fail them.
RTOL = 1e-12
RATINGS = [6.8, 6.8, 4.2, 4.2]  # N*m, a stand-in catalogue for the in-process runs


def run_cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "app", *args], capture_output=True, text=True, timeout=120,
        check=check,
    )  # fmt: skip


def test_study_json_cells_equal_report_json_maxima_of_the_single_designs(tmp_path):
    proc = run_cli("study", "--vary", "b4=60:240:4", "--vary", "c4=10:70:3", "--json")
    out = json.loads(proc.stdout)
    assert out["axes"] == {"b4": [60.0, 120.0, 180.0, 240.0], "c4": [10.0, 40.0, 70.0]}
    assert out["shape"] == [4, 3]
    assert "study: 12 candidates x 3003 poses in" in proc.stderr  # the timing line
    for i, j in [(0, 0), (1, 2), (2, 1), (3, 2)]:
        d = Design.paper().replace(b4=out["axes"]["b4"][i], c4=out["axes"]["c4"][j])
        rep = report(d)
        for joint in ("R1", "R2", "R3", "R4", "R5"):
            expected = max(m["balanced_max_abs_nmm"][joint] for m in rep["movements"].values())
            got = out["peak_balanced_nmm"][joint][i][j]
            assert got == pytest.approx(expected, rel=RTOL), (i, j, joint)
            expected_h = max(m["holding_max_abs_nmm"][joint] for m in rep["movements"].values())
            assert out["peak_holding_nmm"][joint][i][j] == pytest.approx(expected_h, rel=RTOL)
        motors = rep["motors"]["joints"]
        for joint in ("R2", "R3", "R4", "R5"):
            # motor use: of the motor fitted at the joint (assets/actuators.json), as in the app
            rating_nmm = load_catalogue().fitted_actuator(joint).continuous_torque_nm * 1e3
            use = motors[joint]["peak_nmm"] / rating_nmm
            assert out["peak_motor_use"][joint][i][j] == pytest.approx(use, rel=RTOL)
        assert out["stiffness_n_per_mm"]["k4"][i][j] == pytest.approx(
            rep["stiffness_n_per_mm"]["k4"], rel=1e-14
        )
    # one cell through the report command itself, as a user would compare them
    d = Design.paper().replace(b4=180.0, c4=40.0)
    d.save(tmp_path / "cell.json")
    rep_cli = json.loads(
        run_cli("report", "--design", str(tmp_path / "cell.json"), "--json").stdout
    )
    assert out["peak_balanced_nmm"]["R4"][2][1] == pytest.approx(
        rep_cli["max_abs_nmm"]["M4b"], rel=RTOL
    )


def test_the_papers_design_as_a_one_cell_grid_gives_the_papers_figures():
    d = Design.paper()
    axes = [study.Axis.parse(f"b4={d.b4!r}:{d.b4!r}:1")]
    tasks = study.Tasks.from_segments(task_segments(d, ["movements"]))
    res = study.run(d, study.grid_values(d, axes), tasks, RATINGS, axes=axes)
    pb = res.peak_balanced[0] * 1e3
    # Sect. 4.3: 650, 435, 135 N*mm (M1b, M4b, M5b), within 1%
    assert pb[1] == pytest.approx(650, rel=0.01)
    assert pb[4] == pytest.approx(435, rel=0.01)
    assert pb[5] == pytest.approx(135, rel=0.01)
    assert res.design_at(0) == d


def test_invalid_cells_are_marked_with_their_reason_not_a_crash():
    proc = run_cli("study", "--vary", "d04=0:200:5", "--vary", "c4=10:30:2", "--json")
    out = json.loads(proc.stdout)
    # sqrt(b4^2 + c4^2) is about 135.4 and 138.4 mm: d04 = 150 and 200 mm are no design
    assert out["valid"] == 6
    bad = {tuple(item["index"]): item for item in out["invalid"]}
    assert set(bad) == {(3, 0), (3, 1), (4, 0), (4, 1)}
    assert "d04 = 150 mm" in bad[(3, 0)]["reason"] and "sqrt(b4^2 + c4^2)" in bad[(3, 0)]["reason"]
    assert out["peak_balanced_nmm"]["R4"][3][0] is None
    assert out["peak_balanced_nmm"]["R4"][2][0] is not None
    # the same verdict and the same words as the Design itself
    with pytest.raises(DesignError, match="d04"):
        Design.paper().replace(d04=150.0, c4=10.0)


def test_candidate_check_agrees_with_design_validation():
    rng = np.random.default_rng(3)
    base = Design.paper()
    n = 400
    values = study.base_values(base, n)
    values["b4"] = rng.choice([30.0, 60.0, 135.08], n)
    values["c4"] = np.where(rng.random(n) < 0.3, values["b4"], rng.uniform(-5, 80, n))
    values["d04"] = rng.uniform(-10, 160, n)
    values["a5_frac"] = rng.choice([0.425, 0.0, 1.2], n, p=[0.9, 0.05, 0.05])
    values["k5"] = rng.choice([np.nan, 2.0, -1.0], n, p=[0.8, 0.1, 0.1])
    valid, reason = study.check_candidates(base, values)
    for i in range(n):
        changes = {k: float(values[k][i]) for k in ("b4", "c4", "d04", "a5_frac")}
        k5 = values["k5"][i]
        changes["k5"] = None if np.isnan(k5) else float(k5)
        try:
            base.replace(**changes)
            ok = True
        except DesignError:
            ok = False
        assert valid[i] == ok, (changes, reason[i])
        assert (reason[i] is None) == ok
    assert 20 < valid.sum() < n - 20  # both kinds were drawn


def test_first_vary_is_the_first_index_and_csv_has_one_row_per_candidate(tmp_path):
    out_csv = tmp_path / "grid.csv"
    proc = run_cli("study", "--vary", "c5=20:40:3", "--vary", "d05=0:30:2", "--out", str(out_csv))
    assert "study: 6 candidates" in proc.stdout
    rows = list(csv.DictReader(out_csv.open()))
    assert len(rows) == 6
    assert [(float(r["c5"]), float(r["d05"])) for r in rows] == [
        (20, 0), (20, 30), (30, 0), (30, 30), (40, 0), (40, 30)
    ]  # fmt: skip
    for r in rows[::2]:
        d = Design.paper().replace(c5=float(r["c5"]), d05=float(r["d05"]))
        tasks = np.vstack([t for _, t in task_segments(d, ["movements"])])
        ev = evaluate(d, tasks)
        want = np.abs(ev.balanced[:, 5]).max() * 1e3
        assert float(r["peak_balanced_R5_nmm"]) == pytest.approx(want, rel=1e-9)
        # the spring force from the 3D end points of the helpers (independent geometry)
        k5 = float(r["k5_n_per_mm"])
        length = ref.spring_lengths(d, np.radians(d.theta0_deg) + tasks)[:, 2] * 1e3
        assert float(r["spring_force_max_R5_n"]) == pytest.approx(
            np.max(k5 * (length - d.d05)), rel=1e-9
        )


def test_random_study_with_bounds_is_reproducible_and_within_bounds(tmp_path):
    bounds = {"b4": [80, 200], "d04": [0, 60], "k4": [0.5, 3.0]}
    (tmp_path / "b.json").write_text(json.dumps(bounds))
    args = ("study", "--sample", "300", "--bounds", str(tmp_path / "b.json"), "--json")
    a = json.loads(run_cli(*args).stdout)
    b = json.loads(run_cli(*args).stdout)
    assert a["peak_balanced_nmm"] == b["peak_balanced_nmm"]
    assert a["candidates"] == 300 and "axes" not in a
    for key, (lo, hi) in bounds.items():
        v = np.array(a["samples"][key])
        assert v.shape == (300,) and np.all((v >= lo) & (v <= hi))
    # a candidate re-evaluated on its own, with its k4 override
    i = 17
    d = Design.paper().replace(**{k: a["samples"][k][i] for k in bounds})
    ev = evaluate(d, np.vstack([t for _, t in task_segments(d, ["movements"])]))
    assert a["peak_balanced_nmm"]["R4"][i] == pytest.approx(
        np.abs(ev.balanced[:, 4]).max() * 1e3, rel=1e-9
    )


def test_trajectory_tasks(tmp_path):
    path = tmp_path / "reach.csv"
    rows = ["t,dtheta0,dtheta1,dtheta2,dtheta3,dtheta4,dtheta5", "0,0,0,0,0,0,0",
            "1,5,-10,-30,20,-40,-60", "2,10,-20,-50,40,-70,-120"]  # fmt: skip
    path.write_text("\n".join(rows) + "\n")
    d = Design.paper()
    tasks = study.Tasks.from_segments(task_segments(d, [str(path), "movements"]))
    assert tasks.names == ("reach", "mov1", "mov2", "mov3")
    axes = [study.Axis.parse("b5=40:120:3")]
    res = study.run(d, study.grid_values(d, axes), tasks, RATINGS, axes=axes)
    for i, b5 in enumerate(axes[0].values):
        ev = evaluate(d.replace(b5=float(b5)), np.radians(np.array([[0, 0, 0, 0, 0, 0],
                      [5, -10, -30, 20, -40, -60], [10, -20, -50, 40, -70, -120]])))  # fmt: skip
        np.testing.assert_allclose(
            res.balanced_max[i, 0], np.abs(ev.balanced).max(axis=0), rtol=RTOL, atol=0
        )


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("b4=50:250", "KEY=LO:HI:N"),
        ("b4=50:250:0", "KEY=LO:HI:N"),
        ("b4=50:250:2.5", "KEY=LO:HI:N"),
        ("b4=a:250:3", "KEY=LO:HI:N"),
        ("theta0_deg=0:1:2", "one of"),
        ("q=0:1:2", "one of"),
    ],
)
def test_bad_vary_is_refused_with_the_valid_form(text, words):
    with pytest.raises(InputError, match=words):
        study.Axis.parse(text)


def test_cli_refusals_are_one_line_exit_2(tmp_path):
    proc = run_cli("study", "--vary", "b4=50:250", check=False)
    assert proc.returncode == 2 and "KEY=LO:HI:N" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    proc = run_cli("study", "--sample", "10", check=False)
    assert proc.returncode == 2 and "--bounds" in proc.stderr
    (tmp_path / "b.json").write_text('{"b4": [200, 100]}')
    proc = run_cli("study", "--sample", "10", "--bounds", str(tmp_path / "b.json"), check=False)
    assert proc.returncode == 2 and "LO <= HI" in proc.stderr


def test_best_candidate_breaks_ties_of_an_untouched_motor_by_the_others():
    # varying the R4 spring cannot change R2's motor, which is the worst everywhere here: the
    # best candidate is then the one with the least R4 (and R5) use
    d = Design.paper()
    axes = [study.Axis.parse("b4=60:240:7"), study.Axis.parse("c4=10:60:6")]
    tasks = study.Tasks.from_segments(task_segments(d, ["movements"]))
    res = study.run(d, study.grid_values(d, axes), tasks, RATINGS, axes=axes)
    worst = res.worst_motor_use
    ties = worst == worst.min()  # R2 is the worst motor in these cells, the same in each
    assert ties.sum() > 5 and np.all(res.motor_use[ties, 0] == worst.min())
    best = res.best()
    assert ties[best]
    assert res.motor_use[best].sum() == res.motor_use[ties].sum(axis=1).min()
    assert res.to_json()["best"]["index"] == list(np.unravel_index(best, res.shape))


# Issue 19: the batch kernel carries the device's masses, the payload and catalogue parts (the
# extra-mass packing), so a study of the real device equals evaluate of each cell's Design. Not
# bit for bit (evaluate's extra term takes its sine from app.core.trig): 1e-9 relative.
REAL_RTOL = 1e-9


def _real_device(payload_kg: float = 1.5):
    from app.core.paths import example

    return Design.load(example("realistic.json")).replace(payload_kg=payload_kg)


def _cells_equal_evaluate(design, axes, monkeypatch, force_numpy: bool) -> int:
    from app.model import kernel
    from app.studies.study import Tasks, grid_values
    from app.studies.tasks import task_segments

    tasks = Tasks.from_segments(task_segments(design, ["movements"]))
    values = grid_values(design, axes)
    if force_numpy:  # the numpy twin of the compiled kernel
        real_peaks = kernel.peaks
        monkeypatch.setattr(
            kernel, "peaks", lambda *a, **k: real_peaks(*a, **(k | {"force_numpy": True}))
        )
    res = study.run(design, values, tasks, [6.8, 6.8, 2.9, 2.9], axes=axes)
    assert res.valid.all()
    for i in range(len(res)):
        cell = design.replace(**{a.key: float(values[a.key][i]) for a in axes})
        for seg, (a, b) in enumerate(zip(tasks.bounds[:-1], tasks.bounds[1:], strict=True)):
            ev = evaluate(cell, tasks.dtheta_rad[a:b])
            hold, bal = np.abs(ev.holding).max(axis=0), np.abs(ev.balanced).max(axis=0)
            np.testing.assert_allclose(res.holding_max[i, seg], hold, rtol=REAL_RTOL, atol=0)
            np.testing.assert_allclose(res.balanced_max[i, seg], bal, rtol=REAL_RTOL, atol=0)
        np.testing.assert_allclose(res.stiffness[i], ev.stiffness / 1e3, rtol=REAL_RTOL, atol=0)
    return len(res)


@pytest.mark.parametrize("force_numpy", [True, False])
def test_a_study_of_the_real_device_with_a_payload_equals_evaluate_cell_by_cell(
    force_numpy, monkeypatch
):
    # examples/realistic.json (links and motors) with a 1.5 kg payload: every length the device's
    # moments depend on varies, and a spring key, so the affine extra-mass packing is exercised
    from app.model import kernel

    if not force_numpy:
        kernel.warm_up()  # the compiled path where numba is installed
    design = _real_device()
    axes = [study.Axis.parse(t) for t in ("l4=250:350:3", "r2=60:90:2", "b4=80:200:2")]
    assert _cells_equal_evaluate(design, axes, monkeypatch, force_numpy) == 12


def test_a_study_with_catalogue_parts_and_link_masses_equals_evaluate(monkeypatch):
    # a catalogue part (its rate and equivalent free length) and a link centre left to the
    # middle of its link (link4_com_mm null: the centre moves with l4)
    part = Design.paper().replace(part4="ES-3.20-35.2-12", cable4=10.0)
    design = part.replace(link4_kg=0.3, link5_kg=0.2, payload_kg=0.5, motor_masses=True)
    axes = [study.Axis.parse(t) for t in ("l4=260:320:3", "l5=250:300:2", "l1=90:130:2")]
    assert _cells_equal_evaluate(design, axes, monkeypatch, force_numpy=True) == 12


def test_the_device_block_is_zero_for_the_paper_and_not_for_a_real_device():
    from app.model import params, terms

    device = slice(terms.DEVICE, terms.DEVICE + terms.N_DEVICE)
    P = params.params(Design.paper())
    assert P.shape == (terms.N_PARAMS,) and not np.any(P[device])
    real = params.params(_real_device())
    slack = [b + terms.SLACK for b in terms.SPRING_BLOCKS]  # -inf: idealised springs
    assert np.all(np.isneginf(real[slack])) and np.all(np.isfinite(np.delete(real, slack)))
    assert np.any(real[device])


def test_spring_realisability_over_the_range_equals_each_designs_own_spring_check():
    # d04 from 30 to 130 mm: the R4 spring (b4 = 135, c4 = 30) is at least 110.5 mm long over
    # R4's range, so free lengths past that would be compressed somewhere (issue 9's example:
    # d04 = 130 pushes at dth4 = -75 deg). The study's verdict per cell must be the one that
    # app.model.springs.spring_check gives the single design over the whole range.
    from app.model.springs import spring_check

    out = json.loads(run_cli("study", "--vary", "d04=30:130:6", "--json").stdout)
    flags = out["springs_realisable_over_range"]
    assert len(flags) == 6 and flags[0] is True and flags[-1] is False
    for d04, flag in zip(out["axes"]["d04"], flags, strict=True):
        check = spring_check(Design.paper().replace(d04=d04), "R4")
        assert flag == (check.status == "ok"), (d04, check.status)


def test_the_candidates_module_is_what_the_study_re_exports():
    from app.studies import candidates

    for name in ("Axis", "base_values", "check_candidates", "grid_values", "sample_values"):
        assert getattr(study, name) is getattr(candidates, name)


def test_varying_the_free_length_of_a_catalogue_part_is_refused():
    from app.studies.study import Tasks, grid_values
    from app.studies.tasks import task_segments

    d = Design.paper().replace(part4="ES-3.20-35.2-12", cable4=10.0)
    tasks = Tasks.from_segments(task_segments(d, ["movements"]))
    axes = [study.Axis.parse("d04=30:40:2")]
    with pytest.raises(InputError, match="d04 = 'varied'.*catalogue part"):
        study.run(d, grid_values(d, axes), tasks, [6.8, 6.8, 2.9, 2.9], axes=axes)
    axes = [study.Axis.parse("d01=30:40:2")]  # an idealised spring beside it: fine
    assert study.run(d, grid_values(d, axes), tasks, [6.8, 6.8, 2.9, 2.9], axes=axes).valid.all()


def test_study_cli_over_the_realistic_example_with_a_payload_equals_evaluate(tmp_path):
    # issue 19's must-show: `study` over examples/realistic.json with a 1.5 kg payload runs, and
    # each cell equals evaluate of that cell's design within 1e-9 relative
    from app.core.paths import example
    from app.studies.tasks import task_poses

    data = json.loads(example("realistic.json").read_text()) | {"payload_kg": 1.5}
    path = tmp_path / "real.json"
    path.write_text(json.dumps(data))
    proc = subprocess.run(
        [sys.executable, "-m", "app", "study", "--design", str(path), "--vary", "l4=250:350:3",
         "--vary", "b4=80:200:2", "--json"],
        capture_output=True, text=True, timeout=300, check=True,
    )  # fmt: skip
    out = json.loads(proc.stdout)
    assert out["shape"] == [3, 2] and out["valid"] == 6
    design = Design.load(path)
    for i, l4 in enumerate(out["axes"]["l4"]):
        for j, b4 in enumerate(out["axes"]["b4"]):
            cell = design.replace(l4=l4, b4=b4)
            ev = evaluate(cell, task_poses(cell, "movements"))
            peak = np.abs(ev.balanced).max(axis=0) * 1e3
            got = [out["peak_balanced_nmm"][k][i][j] for k in JOINTS]
            np.testing.assert_allclose(got, peak, rtol=1e-9, atol=0)


def test_the_extra_mass_packing_falls_back_to_direct_rows_when_not_affine(monkeypatch):
    # a body whose centre moves with b4, and not linearly (as a spring's own mass might): the
    # affine packing cannot hold it; its check sees that, and every row is computed directly
    from app.design.bodies import Body
    from app.model import extra_masses

    real = extra_masses.device_bodies

    def with_spring(design):
        z = (design.b4 * 1e-3) ** 2  # m, nonlinear in b4
        return [*real(design), Body("spring4", "exo_link4", 0.05, (0.0, 0.0, z), (0.0, 0.0, 0.0))]

    monkeypatch.setattr(extra_masses, "device_bodies", with_spring)
    design = _real_device()
    values = study.grid_values(design, [study.Axis.parse("b4=60:240:4"), study.Axis.parse(
        "l4=260:340:3")])  # fmt: skip
    extra, load = extra_masses.extra_params(design, values, 12)
    for i in range(12):
        cell = extra_masses._Lengths(design, b4=values["b4"][i], l4=values["l4"][i])
        np.testing.assert_allclose(extra[i], extra_masses.extra_row(cell), rtol=1e-12, atol=1e-15)
    # and without the odd body the affine route stands (same numbers as direct rows)
    monkeypatch.setattr(extra_masses, "device_bodies", real)
    extra, _ = extra_masses.extra_params(design, values, 12)
    cell = extra_masses._Lengths(design, b4=values["b4"][5], l4=values["l4"][5])
    np.testing.assert_allclose(extra[5], extra_masses.extra_row(cell), rtol=1e-12, atol=1e-15)
