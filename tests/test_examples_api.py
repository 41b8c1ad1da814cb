"""examples/NN_*.py, the API's numbered examples: each has a title and a main(), runs as a script
(from the checkout's root and from any other folder, writing nothing there), and the numbers its
main() returns equal independent ones: the model notes' test vector, the paper's Eqs. 42-44 and
the virtual work of every mass (helpers_model), the README's figures, the wearer's rules
written again here, the crosscheck's stated tolerance."""

from __future__ import annotations

import ast
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import helpers_model as ref
import numpy as np
import pytest

from app import Design, evaluate
from app.studies.movements import paper_movements

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
NUMBERED = sorted(EXAMPLES.glob("[0-9][0-9]_*.py"))
REQUIRED = (
    "01_evaluate_design",
    "02_optimise_springs",
    "03_wearer_report",
    "04_design_study",
    "05_export_and_crosscheck",
)
# the script runs: arguments that keep each under about two seconds
SCRIPT_ARGS = {"05_export_and_crosscheck": ["--n", "0"]}
MOV3_END_DEG = (0, -15, -5, 15, -45, -100)  # Table 3
# the model notes' holding torque at Mov 3's end, N*mm rounded to 0.01: true values within 0.005
MOV3_END_HOLDING_NMM = (0, -2357.39, 1759.03, -454.54, -5643.42, 169.72)
ROUNDED_TO_0_01 = 0.005
# `python -m app report` on the paper's design (README): max |M1,b|, |M4,b|, |M5,b| over Mov 1-3,
# N*mm printed to 0.1
PAPER_SPRUNG_PEAKS_NMM = {1: 651.6, 4: 433.9, 5: 134.5}
PRINTED_TO_0_1 = 0.05
ROUTES_NMM = 1e-6  # two numeric routes of one torque (kernel vs reference): ~1e-12 relative


def load(name: str):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_five_examples_are_there():
    assert set(REQUIRED) <= {p.stem for p in NUMBERED}, sorted(p.stem for p in NUMBERED)


@pytest.mark.parametrize("path", NUMBERED, ids=lambda p: p.stem)
def test_example_has_a_title_a_typed_main_and_a_script_entry(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    doc = ast.get_docstring(tree)
    assert doc, f"{path.name}: no module docstring"
    title, blank, paragraph = (doc.splitlines() + ["", ""])[:3]
    assert title and len(title) <= 60 and not title.endswith("."), title
    assert blank == "" and paragraph, f"{path.name}: the title is followed by a blank line, text"
    mains = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
    assert len(mains) == 1, f"{path.name}: no module-level main()"
    args = mains[0].args
    params = args.posonlyargs + args.args + args.kwonlyargs
    defaults = args.defaults + [d for d in args.kw_defaults if d is not None]
    assert params and len(defaults) == len(params), f"{path.name}: main()'s arguments need defaults"
    assert all(p.annotation is not None for p in params), f"{path.name}: untyped main() argument"
    assert mains[0].returns is not None, f"{path.name}: main() has no return type"
    last = tree.body[-1]
    assert isinstance(last, ast.If) and "__main__" in ast.unparse(last.test), path.name
    assert "main(" in ast.unparse(last), path.name


@pytest.mark.parametrize("where", ["root", "elsewhere"])
@pytest.mark.parametrize("path", NUMBERED, ids=lambda p: p.stem)
def test_example_runs_as_a_script_and_writes_nothing(path, where, tmp_path):
    """Exit 0 and figures with units on stdout; no file left in the folder it ran from (the
    checkout's root: its files and examples/ unchanged)."""
    cwd = ROOT if where == "root" else tmp_path
    before = sorted(os.listdir(ROOT)), sorted(os.listdir(EXAMPLES))
    cmd = [sys.executable, str(path), *SCRIPT_ARGS.get(path.stem, [])]
    run = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "N*mm" in run.stdout, run.stdout[-2000:]
    assert (sorted(os.listdir(ROOT)), sorted(os.listdir(EXAMPLES))) == before
    assert list(tmp_path.iterdir()) == []


# ---- 01: evaluate a design ---------------------------------------------------------------------
def test_01_torques_equal_the_test_vector_eqs_42_44_and_the_virtual_work(capsys):
    got = load("01_evaluate_design").main(dtheta_deg=MOV3_END_DEG)
    paper = got["paper"]
    end = paper["poses"]["end"]
    np.testing.assert_allclose(
        end["holding_nmm"], MOV3_END_HOLDING_NMM, rtol=0, atol=ROUNDED_TO_0_01
    )
    d = Design.paper()
    np.testing.assert_allclose(paper["stiffness_n_per_mm"], ref.stiffness_eqs_42_44(d), rtol=1e-12)
    for row in paper["poses"].values():  # the spring columns sit under their joints
        sprung = [1, 4, 5]
        np.testing.assert_allclose(
            row["holding_nmm"][sprung] - row["spring_nmm"][sprung],
            row["balanced_nmm"][sprung],
            rtol=0,
            atol=ROUTES_NMM,
        )
        assert np.isnan(row["spring_nmm"][[0, 2, 3]]).all()
    # the file's design (device links and motors with mass): the virtual work of every mass
    loaded = Design.load(EXAMPLES / "realistic.json")
    for name, row in got["loaded"]["poses"].items():
        theta = np.radians(np.asarray(loaded.theta0_deg) + row["dtheta_deg"])[None]
        dv = ref.complex_step_gradient(lambda t: ref.total_potential(loaded, t), theta)[0]
        np.testing.assert_allclose(
            row["holding_nmm"], dv * 1e3, rtol=0, atol=ROUTES_NMM, err_msg=name
        )
    out = capsys.readouterr().out
    assert "-2357.39" in out and "k1 = 3.066 N/mm" in out


# ---- 02: optimise the springs ------------------------------------------------------------------
@pytest.mark.parametrize("ideal", [True, False], ids=["idealised", "parts"])
def test_02_optimised_peak_is_not_worse_than_the_papers(ideal, tmp_path):
    out = tmp_path / "optimised.json"
    got = load("02_optimise_springs").main(ideal=ideal, out=out)
    before, after = got["before_nmm"], got["after_nmm"]
    for col, peak in PAPER_SPRUNG_PEAKS_NMM.items():
        assert before[col] == pytest.approx(peak, abs=PRINTED_TO_0_1), col
    sprung = list(PAPER_SPRUNG_PEAKS_NMM)
    assert after[sprung].max() <= max(PAPER_SPRUNG_PEAKS_NMM.values())
    assert after[1] < before[1] and after[5] < before[5]  # R1 and R5 improve in both modes
    if ideal:  # massless springs: every joint at least as good, R0, R2, R3 untouched
        assert np.all(after[sprung] <= before[sprung])
        np.testing.assert_allclose(after[[0, 2, 3]], before[[0, 2, 3]], rtol=0, atol=ROUTES_NMM)
    # the file written is the design judged: read back and evaluated here
    written = Design.load(out)
    poses = np.vstack([m.dtheta_rad for m in paper_movements().values()])
    peaks = np.abs(evaluate(written, poses).balanced).max(axis=0) * 1e3
    np.testing.assert_allclose(peaks, after, rtol=0, atol=ROUTES_NMM)


# ---- 03: the wearer's side ---------------------------------------------------------------------
def test_03_wearer_at_mov3_end_follows_the_rules_of_the_readme(capsys):
    """The rigid reading's rules (the device's torques mapped to the wearer's joints)."""
    doc = load("03_wearer_report").main(dtheta_deg=MOV3_END_DEG, coupling="rigid")
    d = Design.paper()
    theta_deg = np.asarray(d.theta0_deg) + MOV3_END_DEG
    # elbow flexion = theta4 - theta5 (R5 measured on the shoulder side of the parallelogram)
    assert doc["elbow_flexion_deg"][0] == pytest.approx(theta_deg[4] - theta_deg[5], abs=1e-4)
    assert doc["within_rom"] == [True]
    # the elbow moment alone is the model's R5 holding torque; with springs, its balanced one
    elbow = doc["elbow_moment_nmm"]
    assert elbow["unassisted"][0] == pytest.approx(
        abs(MOV3_END_HOLDING_NMM[5]), abs=ROUNDED_TO_0_01 + 5e-4
    )
    balanced_r5 = evaluate(d, np.radians(MOV3_END_DEG)).balanced[0, 5] * 1e3
    assert elbow["springs_only"][0] == pytest.approx(abs(balanced_r5), abs=5e-4)  # 3 decimals
    assert elbow["device"][0] == pytest.approx(0.0, abs=5e-4)
    relief = 100 * (1 - elbow["springs_only"][0] / elbow["unassisted"][0])
    assert doc["relief"]["elbow_springs_only"]["mean_pct"] == pytest.approx(relief, abs=0.01)
    for cuff in ("upper_arm", "forearm"):  # kPa = N / mm^2 x 1000
        c = doc["cuffs"][cuff]
        kpa = c["force_n"][0] / c["area_mm2"] * 1e3
        assert c["pressure_kpa"][0] == pytest.approx(kpa, abs=2e-3)
    assert "within the AAOS range of motion" in capsys.readouterr().out


def test_03_the_default_reading_is_the_device_at_rest(capsys):
    """The elastic reading: the same unassisted moments, the device's own rest in the file."""
    rigid = load("03_wearer_report").main(dtheta_deg=MOV3_END_DEG, coupling="rigid")
    doc = load("03_wearer_report").main(dtheta_deg=MOV3_END_DEG)
    assert doc["coupling"] == "elastic" and "equilibrium" in doc
    for part in ("shoulder", "elbow"):
        un = doc[f"{part}_moment_nmm"]["unassisted"][0]
        assert un == pytest.approx(rigid[f"{part}_moment_nmm"]["unassisted"][0], abs=2e-3)
        so = doc[f"{part}_moment_nmm"]["springs_only"][0]
        relief = 100 * (1 - so / un)
        assert doc["relief"][f"{part}_springs_only"]["mean_pct"] == pytest.approx(relief, abs=0.01)
    assert "(elastic reading)" in capsys.readouterr().out


def test_03_an_elbow_bent_past_150_deg_is_outside_the_range(capsys):
    """theta4 - theta5 = 106 - (90 - 140) = 156 deg > AAOS's 150 deg."""
    doc = load("03_wearer_report").main(dtheta_deg=(0, 0, 0, 0, 0, -140))
    assert doc["elbow_flexion_deg"][0] == pytest.approx(156.0, abs=1e-4)
    assert doc["within_rom"] == [False]
    assert "OUTSIDE the AAOS range" in capsys.readouterr().out


# ---- 04: a design study ------------------------------------------------------------------------
def test_04_study_cells_equal_the_report_and_single_evaluations(capsys):
    got = load("04_design_study").main(vary=("d04=50:150:3",), joint="R4")
    grid, result = got["peak_nmm"], got["result"]
    assert grid.shape == (3,)
    assert grid[0] == pytest.approx(PAPER_SPRUNG_PEAKS_NMM[4], abs=PRINTED_TO_0_1)  # d04 = 50
    poses = np.vstack([m.dtheta_rad for m in paper_movements().values()])
    one = evaluate(Design.paper().replace(d04=100.0), poses)
    assert grid[1] == pytest.approx(np.abs(one.balanced[:, 4]).max() * 1e3, abs=ROUTES_NMM)
    # d04 = 150 mm >= sqrt(b4^2 + c4^2) = 138.4 mm: no stiffness balances R4 (Eq. 8)
    assert np.isnan(grid[2]) and not result.valid[2] and "d04" in result.reason[2]
    assert got["best"] == {"d04": 50.0}
    assert "not a design" in capsys.readouterr().out


# ---- 05: export and crosscheck -----------------------------------------------------------------
def test_05_written_files_agree_within_the_stated_tolerance(tmp_path):
    pytest.importorskip("pinocchio")
    rep = load("05_export_and_crosscheck").main(out=tmp_path, n_random=5)
    assert rep["tolerance_nmm"] == 1e-3 and rep["loop_tolerance_m"] == 1e-9  # README's verdict
    assert rep["poses"]["n"] == 3 * 21 + 5
    engines = {e["engine"]: e for e in rep["engines"]}
    for engine, package in (
        ("pinocchio", "pinocchio"),
        ("mujoco", "mujoco"),
        ("opensim", "opensim"),
    ):
        e = engines[engine]
        if importlib.util.find_spec(package) is None:
            assert e["status"] == "skipped" and engine not in rep["files"]
            continue
        assert e["status"] == "ok", e
        path = Path(rep["files"][engine])
        assert path.is_file() and path.is_relative_to(tmp_path)
        assert e["file"] == str(path)  # the written file was checked, not a fresh export
        assert e["worst_nmm"] < rep["tolerance_nmm"], e["max_diff_nmm"]
        assert e["findings"] == [] and e["within_tolerance"] is True
        if e["loop_residual_m"] is not None:
            assert e["loop_residual_m"] < rep["loop_tolerance_m"]
    assert rep["max_abs_balanced_nmm"] > 1000.0  # the agreement is of large torques
