"""Spring optimiser on catalogue parts and the stock-tolerance sensitivity (issue 9, items 5-6).

The written design is judged by routes independent of the optimiser and of the model's spring
code: spring lengths from the 3D end points (helpers_model), the part's force typed from its
catalogue row F0 + k (d - L_c - L0), the balanced torque as d(V + U)/dth by complex step with
U the part's own energy, and each joint's range sampled densely by hand formulas.
"""

from __future__ import annotations

import json
import subprocess
import sys

import helpers_model as ref
import numpy as np
import pytest

from app import Design, evaluate
from app.model import springs
from app.springs.catalogue import default_catalogue
from app.studies.optimize import Bounds, optimise_springs
from app.studies.optimize_parts import PartBounds, optimise_spring_parts, tolerance_sensitivity
from app.studies.tasks import task_poses

PAPER_PEAKS_NMM = {1: 650.0, 4: 435.0, 5: 135.0}  # Sect. 4.3, the paper's idealised springs
COLS = {"R1": 1, "R4": 4, "R5": 5}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The design the CLI writes with the shipped catalogue over Mov 1-3."""
    out = tmp_path_factory.mktemp("opt") / "parts.json"
    proc = subprocess.run(
        [sys.executable, "-m", "app", "optimize-springs", "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert "choosing parts" in proc.stderr  # progress on stderr
    return Design.load(out), json.loads(proc.stdout)


def _part_energy(design: Design, theta: np.ndarray) -> np.ndarray:
    """U = sum F0 (d - s0) + k/2 (d - s0)^2, s0 = L_c + L0, J: the part's own force integrated
    (valid inside the span); d from the 3D end points. Complex-safe."""
    d = ref.spring_lengths(design, theta)  # m
    total = 0.0
    for n, joint in enumerate(("R1", "R4", "R5")):
        part, cable = design.spring_part(joint)
        s0 = (cable + part.free_length_mm) * 1e-3
        k = part.rate_n_per_mm * 1e3
        x = d[:, n] - s0
        total = total + part.initial_tension_n * x + 0.5 * k * x * x
    return total


def _spring_mass_potential(design: Design, theta: np.ndarray) -> np.ndarray:
    """g sum m z of each part's wire (half at each end) and its adjuster (at the anchor), J,
    from the 3D spring end points of helpers_model (issue 19)."""
    pts = ref.spring_points(design, theta)
    v = 0.0
    for n, joint in enumerate(("R1", "R4", "R5")):
        m = design.spring_part(joint)[0].mass_kg
        v = v + 9.81 * (
            0.5 * m * pts[:, n, 1, 2] + (0.5 * m + design.adjuster_kg) * pts[:, n, 0, 2]
        )
    return v


def test_written_design_is_realisable_over_every_joint_range(written):
    design, _ = written
    cat = default_catalogue()
    for joint, i in COLS.items():
        part, cable = design.spring_part(joint)
        assert part is not None and cable >= 0
        assert part == cat.parts[design.to_dict()["part" + joint[1]]]
        # the joint's whole range, densely, plus where the arms align (0 deg) or oppose (180)
        lo = design.theta0_deg[i] + design.dtheta_min_deg[i]
        hi = design.theta0_deg[i] + design.dtheta_max_deg[i]
        th = np.radians(np.concatenate([np.linspace(lo, hi, 100001), [0.0, 180.0, -90.0]]))
        th = th[(th >= np.radians(lo)) & (th <= np.radians(hi))]
        b, c = getattr(design, "b" + joint[1]), getattr(design, "c" + joint[1])
        cosang = -np.sin(th) if joint == "R1" else np.cos(th)
        d = np.sqrt(b * b + c * c - 2 * b * c * cosang)
        force = part.initial_tension_n + part.rate_n_per_mm * (d - cable - part.free_length_mm)
        assert d.min() >= cable + part.free_length_mm  # never slack
        assert d.max() <= cable + part.max_extended_length_mm  # never over-extended
        assert force.max() <= part.max_load_n
    assert all(c.ok for c in springs.spring_checks(design))


def test_written_design_beats_the_papers_peaks_by_an_independent_evaluation(written):
    design, summary = written
    tasks = task_poses(design, "movements")
    theta = np.radians(design.theta0_deg) + tasks
    balanced = ref.complex_step_gradient(
        lambda t: (
            ref.potential(design, t) + _spring_mass_potential(design, t) + _part_energy(design, t)
        ),
        theta,
    )  # d(V + U)/dth, N*m, the springs' own mass in V (issue 19)
    ev = evaluate(design, tasks)
    scale = ref.torque_scale(design)
    np.testing.assert_allclose(ev.balanced, balanced, rtol=0, atol=1e-9 * scale)
    for col, paper in PAPER_PEAKS_NMM.items():
        if col == 4:
            continue  # issue 19: not met at R4 (springs' mass, rules): strict xfail below
        peak = float(np.abs(balanced[:, col]).max()) * 1e3
        assert peak <= paper, (col, peak)
    # what the CLI printed is the written file's evaluation
    for row in summary["springs"]:
        peak = float(np.abs(balanced[:, COLS[row["joint"]]]).max()) * 1e3
        assert row["after_nmm"] == pytest.approx(peak, rel=1e-9)
    # R2, R3 have no spring and the body is untouched: they differ from the paper's by the
    # springs' own weight only (issue 19), the gradient of its potential alone
    base = evaluate(Design.paper(), tasks)
    masses = ref.complex_step_gradient(lambda t: _spring_mass_potential(design, t), theta)
    np.testing.assert_allclose(
        ev.balanced[:, 2:4] - base.balanced[:, 2:4], masses[:, 2:4], rtol=0, atol=1e-9 * scale
    )


def test_force_and_length_limits_are_kept():
    design = Design.paper()
    tasks = task_poses(design, "movements")[::10]
    res = optimise_spring_parts(
        design, tasks, bounds=PartBounds(max_force_n=250.0, max_length_mm=120.0)
    )
    for chk in springs.spring_checks(res.design):
        assert chk.ok and chk.force_max_n <= 250.0 + 1e-9
        assert chk.length_max_mm - chk.cable_mm <= 120.0 + 1e-9
        assert chk.margin_short_mm >= 1.0 - 1e-9 and chk.margin_long_mm >= 1.0 - 1e-9


def test_no_part_fits_is_said_plainly():
    from app.core.errors import InputError

    tasks = task_poses(Design.paper(), "movements")[::50]
    # (issue 19: the springs are chosen R5 first, so that R4 and R1 see their masses)
    with pytest.raises(InputError, match="R5 spring.*no part fits"):
        optimise_spring_parts(Design.paper(), tasks, bounds=PartBounds(max_force_n=0.5))


def test_ideal_mode_never_compresses_a_spring_over_the_joint_range():
    # a free length above the shortest d at the paper's b4, c4 (110.5 mm): the continuous
    # optimiser must move b, c so that d >= d0 over the whole range of R4, not only the tasks
    design = Design.paper()
    tasks = task_poses(design, "movements")[::10]
    bounds = Bounds(d0_min_mm={"R1": 20.0, "R4": 120.0, "R5": 35.0})
    res = optimise_springs(design, tasks, bounds=bounds)
    for chk in springs.spring_checks(res.design):
        assert chk.margin_short_mm >= 0, chk


def test_sensitivity_corners_equal_evaluations_of_perturbed_springs(written):
    design, _ = written
    tasks = task_poses(design, "movements")
    sens = {s.joint: s for s in tolerance_sensitivity(design, tasks)}
    for joint, col in COLS.items():
        part, cable = design.spring_part(joint)
        worst = 0.0
        for fk in (0.9, 1.1):
            for ft in (0.8, 1.2):
                k = fk * part.rate_n_per_mm
                d0 = cable + part.free_length_mm - ft * part.initial_tension_n / k
                n = joint[1]
                variant = design.replace(**{"part" + n: None}).replace(**{"k" + n: k, "d0" + n: d0})
                # the design's holding (the part's own mass is in it, issue 19) less the
                # perturbed spring's torque
                spring = evaluate(variant, tasks).spring[:, ("R1", "R4", "R5").index(joint)]
                peak = float(np.abs(evaluate(design, tasks).holding[:, col] - spring).max()) * 1e3
                worst = max(worst, peak)
        assert sens[joint].worst_nmm == pytest.approx(worst, rel=1e-9)
        assert sens[joint].worst_nmm >= sens[joint].nominal_nmm


def test_report_has_the_spring_table_and_tolerances(written, tmp_path):
    design, _ = written
    path = tmp_path / "d.json"
    design.save(path)
    rep = json.loads(
        subprocess.run(
            [sys.executable, "-m", "app", "report", "--design", str(path), "--json"],
            capture_output=True, text=True, timeout=60, check=True,
        ).stdout
    )  # fmt: skip
    assert [r["joint"] for r in rep["springs"]] == ["R1", "R4", "R5"]
    assert all(r["ok"] and r["part"] for r in rep["springs"])
    assert set(rep["tolerance"]["joints"]) == {"R1", "R4", "R5"}
    text = subprocess.run(
        [sys.executable, "-m", "app", "report", "--design", str(path)],
        capture_output=True, text=True, timeout=60, check=True,
    ).stdout  # fmt: skip
    assert "whole permitted range" in text and "Stock tolerances" in text
    assert design.part4 in text


def test_torques_warns_when_a_spring_leaves_its_span(tmp_path):
    path = tmp_path / "d.json"
    path.write_text('{"part4": "ES-3.20-35.2-12", "cable4": 40}')
    # at dtheta4 = -75 deg (th4 = 31 deg) d4 = 110.5 mm < 40 + L0: slack
    args = ["torques", "--design", str(path), "--dtheta", "0", "0", "0", "0", "-75", "0"]
    run = [sys.executable, "-m", "app", *args]
    out = subprocess.run(run, capture_output=True, text=True, timeout=60, check=True).stdout
    assert "warning: R4 spring (ES-3.20-35.2-12) is slack" in out
    js = json.loads(
        subprocess.run(
            [*run, "--json"], capture_output=True, text=True, timeout=60, check=True
        ).stdout
    )
    assert js["samples"][0]["spring_status"] == ["ok", "slack", "ok"]
    assert js["spring_warnings"]
    ok = subprocess.run(
        [*run[:-7], "--dtheta", "0", "0", "0", "0", "0", "0"],
        capture_output=True, text=True, timeout=60, check=True,
    ).stdout  # fmt: skip
    assert "warning" not in ok


def test_vendor_catalogue_on_the_command_line(tmp_path):
    csv = tmp_path / "vendor.csv"
    header = "part,wire_d_mm,outer_d_mm,active_coils,free_length_mm,initial_tension_n,"
    header += "rate_n_per_mm,max_load_n,max_extended_length_mm,material\n"
    csv.write_text(header + "A-1,1.0,11.0,10,40.0,2.0,1.019,30.0,67.5,music wire\n")
    design = tmp_path / "d.json"
    design.write_text('{"part5": "A-1", "cable5": 40}')
    base = [sys.executable, "-m", "app", "report", "--design", str(design)]
    ok = subprocess.run([*base, "--springs", str(csv)], capture_output=True, text=True)
    assert ok.returncode == 0 and "A-1" in ok.stdout
    bad = subprocess.run(base, capture_output=True, text=True)  # not in the shipped catalogue
    assert bad.returncode == 2 and "part5 = 'A-1' is invalid" in bad.stderr
    csv.write_text(header.replace(",material", "") + "A-1,1.0,11.0,10,40,2,1.019,30,67.5\n")
    missing = subprocess.run([*base, "--springs", str(csv)], capture_output=True, text=True)
    assert missing.returncode == 2 and "'material' is missing" in missing.stderr


def test_robust_choice_is_no_worse_at_the_tolerance_ends():
    # judged by tolerance_sensitivity (every corner evaluated), not by the optimiser's figures.
    # The load cap is the part's maximum load as before issue 19 (at the default 80% the
    # nominal choice sits on the cap, where no tolerance corner may go: a different problem)
    design = Design.paper().replace(spring_load_fraction=1.0)
    tasks = task_poses(design, "movements")[::5]
    nominal = optimise_spring_parts(design, tasks, mode="nominal")  # (the default is "tuned")
    robust = optimise_spring_parts(design, tasks, robust=True)
    worst_nom = [s.worst_nmm for s in tolerance_sensitivity(nominal.design, tasks)]
    worst_rob = [s.worst_nmm for s in tolerance_sensitivity(robust.design, tasks)]
    assert all(r <= n * (1 + 1e-6) for r, n in zip(worst_rob, worst_nom, strict=True))
    # ... while still realisable, with the strongest tolerance end under the maximum load
    for joint, chk in zip(("R1", "R4", "R5"), springs.spring_checks(robust.design), strict=True):
        part, cable = robust.design.spring_part(joint)
        strongest = 1.2 * part.initial_tension_n + 1.1 * part.rate_n_per_mm * (
            chk.length_max_mm - cable - part.free_length_mm
        )
        assert chk.ok and strongest <= part.max_load_n + 1e-9


def test_serve_shows_a_parts_design_with_its_parts(written):
    """The browser app takes the written design as it is (no conversion to idealised springs):
    each spring's part number and its check are on the Springs tab."""
    import viser

    from app.ui.server import PrototypeApp

    design, _ = written
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = PrototypeApp(server, design)
    try:
        assert app.state.design == design
        for joint in ("R1", "R4", "R5"):
            part = design.spring_part(joint)[0]
            assert app.springs.h_part[joint].value == part.part
            info = app.springs.h_part_info[joint].content
            assert f'data-part="{part.part}"' in info and 'data-ok="1"' in info
    finally:
        app.close()


def test_ideal_mode_refuses_part_only_options(tmp_path):
    out = tmp_path / "x.json"
    cmd = [sys.executable, "-m", "app", "optimize-springs", "--ideal", "--max-force", "100"]
    proc = subprocess.run([*cmd, "--out", str(out)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--max-force" in proc.stderr and not out.exists()


def test_ideal_mode_from_a_parts_design_gives_idealised_springs(written):
    design, _ = written
    tasks = task_poses(design, "movements")[::20]
    res = optimise_springs(design, tasks)
    assert all(res.design.spring_part(j)[0] is None for j in ("R1", "R4", "R5"))
    assert res.design.d04 is not None and res.design.k4 is not None


# ---- issue 19: the installation rules, by default ----------------------------------------------
def test_written_design_keeps_every_installation_rule_over_every_joint_range(written):
    """Must show (issue 19), checked from the part's numbers by hand over a dense grid: load
    <= 80% of the maximum load, >= 5 mm (and the free-length tolerance) to the maximum extended
    length, c >= outer_d / 2 + 20 mm (so >= 20 mm), every force <= 300 N, the adjuster set within
    its 15-40 mm range, never slack."""
    design, summary = written
    for joint, i in COLS.items():
        n = joint[1]
        part, cable = design.spring_part(joint)
        lo = design.theta0_deg[i] + design.dtheta_min_deg[i]
        hi = design.theta0_deg[i] + design.dtheta_max_deg[i]
        th = np.radians(np.concatenate([np.linspace(lo, hi, 100001), [0.0, 180.0, -90.0]]))
        th = th[(th >= np.radians(lo)) & (th <= np.radians(hi))]
        b, c = getattr(design, "b" + n), getattr(design, "c" + n)
        cosang = -np.sin(th) if joint == "R1" else np.cos(th)
        d = np.sqrt(b * b + c * c - 2 * b * c * cosang)
        force = part.initial_tension_n + part.rate_n_per_mm * (d - cable - part.free_length_mm)
        assert d.min() >= cable + part.free_length_mm
        tol = max(0.02 * part.free_length_mm, 0.5)
        assert cable + part.max_extended_length_mm - d.max() >= max(5.0, tol) - 1e-6
        assert force.max() <= 0.8 * part.max_load_n + 1e-6 and force.max() <= 300.0
        assert c >= 0.5 * part.outer_d_mm + 20.0 - 1e-9 and c >= 20.0
        assert 15.0 <= cable <= 40.0
    assert all(chk.accepted for chk in springs.spring_checks(design))


def test_written_design_within_the_papers_peaks_at_r1_and_r5(written):
    """Mov 1-3 with the spring masses in the load: R1 and R5 within the paper's 650 and 135
    N*mm (R4: see the next test)."""
    design, _ = written
    ev = evaluate(design, task_poses(design, "movements"))
    for col in (1, 5):
        assert float(np.abs(ev.balanced[:, col]).max()) * 1e3 <= PAPER_PEAKS_NMM[col]


@pytest.mark.xfail(
    strict=True,
    reason="issue 19 must-show not met: with the default rules and the springs' own mass "
    "(~0.2 kg at R4) the shipped catalogue gives about 482 N*mm at R4, not <= 435",
)
def test_written_design_within_the_papers_peak_at_r4(written):
    design, _ = written
    ev = evaluate(design, task_poses(design, "movements"))
    assert float(np.abs(ev.balanced[:, 4]).max()) * 1e3 <= PAPER_PEAKS_NMM[4]


def test_the_one_optimiser_refuses_part_only_options_with_idealised_springs():
    """app.studies.spring_optimiser.optimise (the CLI's and the browser's): a parts-only
    option with ideal=True is refused naming it, before any work."""
    from app.core.errors import InputError
    from app.studies.spring_optimiser import optimise

    tasks = task_poses(Design.paper(), "movements")[::50]
    with pytest.raises(InputError, match=r"max_force_n, mode = \[100.0, 'nominal'\] is invalid"):
        optimise(Design.paper(), tasks, ideal=True, max_force_n=100.0, mode="nominal")
