"""Design for the wearer (issue 25, items 3-4): the bound against a general minimiser, the
objectives against the wearer report's own per-pose lists, the CLI and its refusals. A few
poses each: the equilibrium is the slow part."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import minimize

from app.cli.main import main
from app.core.errors import InputError
from app.design.design import Design
from app.io.tasks import load_task
from app.model.evaluate import evaluate
from app.studies import wearer_bound
from app.studies.movements import paper_movements
from app.studies.wearer_objectives import checked_shares, wearer_objectives
from app.studies.workspace import sample_wearable_increments
from app.wearer import moments, wearer_report
from app.wearer.cuffs import Cuffs
from app.wearer.tasks import posture_increments

DESIGN = Design()
# the minimiser's own tolerance on |M| (xatol/fatol below): the closed form may not be above it
MINIMISER_NMM = 1e-3
PAPER_M4B_NMM = 433.9  # the paper's max |M4,b| over Mov 1-3 (README), printed to 0.1


def _poses() -> np.ndarray:
    lib = [
        posture_increments(DESIGN, load_task(DESIGN, n).postures)
        for n in ("overhead_120", "chest_height")
    ]
    return np.concatenate([*lib, sample_wearable_increments(DESIGN, 3, seed=4)])


@pytest.mark.parametrize("name", list(wearer_bound.BOUNDS))
def test_bound_is_the_minimum_a_general_minimiser_finds(name):
    poses = _poses()
    b = wearer_bound.shoulder_bound(DESIGN, poses, name)
    free = [j for j in range(6) if np.any(b.torque_nm[:, j] != 0)]
    for i, pose in enumerate(poses):

        def f(x, pose=pose):
            extra = np.zeros((1, 6))
            extra[0, free] = x
            return float(wearer_bound.shoulder_moment_nmm(DESIGN, pose, extra)[0])

        res = minimize(
            f,
            np.zeros(len(free)),
            method="Nelder-Mead",
            options={"xatol": 1e-9, "fatol": 1e-6, "maxiter": 4000},
        )
        assert b.best_nmm[i] <= res.fun + MINIMISER_NMM
        assert b.best_nmm[i] == pytest.approx(res.fun, abs=MINIMISER_NMM)
        # the torque it names gives the moment it reports
        assert f(b.torque_nm[i, free]) == pytest.approx(b.best_nmm[i], abs=1e-6)


def test_bound_reads_the_rigid_mapping_of_the_wearer_layer():
    poses = _poses()
    b = wearer_bound.shoulder_bound(DESIGN, poses, "R4")
    so = moments.springs_only(DESIGN, poses).shoulder_magnitude_nmm
    alone = moments.unassisted(DESIGN, poses).shoulder_magnitude_nmm
    np.testing.assert_allclose(b.design_nmm, so, rtol=1e-9)
    np.testing.assert_allclose(b.alone_nmm, alone, rtol=1e-9)
    # more free joints never give less; with R2 or R3 added the minimiser has one more column
    for more in ("R4+R2", "R4+R3"):
        assert np.all(
            wearer_bound.shoulder_bound(DESIGN, poses, more).best_nmm <= b.best_nmm + 1e-9
        )


def test_bound_refuses_an_unknown_name():
    with pytest.raises(InputError, match="bound"):
        wearer_bound.shoulder_bound(DESIGN, np.zeros(6), "R1")


def test_objectives_against_the_wearer_report():
    poses = _poses()
    shares = np.array([0.3, 0.1, 0.2, 0.25, 0.15])
    obj = wearer_objectives(DESIGN, poses, shares)
    doc = wearer_report(DESIGN, poses, cuff_mode="springs_only")  # the elastic reading
    un = np.array(doc["shoulder_moment_nmm"]["unassisted"])
    so = np.array(doc["shoulder_moment_nmm"]["springs_only"])
    # the report rounds its lists to 0.001 N*mm
    assert obj.mean_relief_pct == pytest.approx(100 * (1 - shares @ so / (shares @ un)), abs=1e-4)
    assert obj.worst_relief_pct == pytest.approx(np.min(100 * (1 - so / un)), abs=1e-3)
    assert obj.share_worse == pytest.approx(float(shares @ (so > un)))
    kpa = np.maximum(
        doc["cuffs"]["upper_arm"]["pressure_kpa"], doc["cuffs"]["forearm"]["pressure_kpa"]
    )
    assert obj.peak_kpa == pytest.approx(kpa.max(), abs=1e-3)
    assert obj.share_below_discomfort == pytest.approx(float(shares @ (kpa < 13.7)))
    mis = np.array(doc["misalignment_mm"])
    assert obj.misalignment_mean_mm == pytest.approx(float(shares @ mis), abs=1e-3)
    assert obj.misalignment_max_mm == pytest.approx(mis.max(), abs=1e-3)


def test_motor_peak_is_the_papers_m4b_over_the_movements():
    mv = np.concatenate([m.dtheta_rad for m in paper_movements().values()])
    peak = wearer_objectives(DESIGN, mv[::3]).motor_peak_nmm  # Mov 3's end is a kept row
    assert peak <= PAPER_M4B_NMM + 0.05
    full = evaluate(DESIGN, mv).balanced[:, 4:6]
    assert np.abs(full).max() * 1e3 == pytest.approx(PAPER_M4B_NMM, abs=0.05)


@pytest.mark.parametrize(
    ("shares", "match"),
    [([0.5, 0.4], "shares = 0.9"), ([1.0, 0.0], "shares = 0.0"), ([1.0], r"shares = \[1\]")],
)
def test_shares_refused(shares, match):
    with pytest.raises(InputError, match=match):
        checked_shares(shares, 2)


def test_cli_for_wearer_on_one_posture(tmp_path, capsys):
    out = tmp_path / "w.json"
    args = ["optimize-springs", "--for", "wearer", "--task", "overhead_90", "--out", str(out)]
    assert main([*args, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    written = Design.load(out, DESIGN.catalogue)
    c = doc["chosen"]
    dth = posture_increments(DESIGN, load_task(DESIGN, "overhead_90").postures)
    cuffs = Cuffs(upper_arm_mm=c["cuffs_mm"]["upper_arm"], forearm_mm=c["cuffs_mm"]["forearm"])
    fresh = wearer_objectives(written, dth, None, cuffs)  # the file, not the optimiser's figures
    assert c["mean_relief_pct"] == pytest.approx(fresh.mean_relief_pct, abs=1e-3)
    bound = wearer_bound.shoulder_bound(written, dth, "R4")
    assert doc["bounds_pct"]["R4"] == pytest.approx(bound.relief_pct(), abs=1e-3)
    assert doc["share_of_bound"] == pytest.approx(
        bound.design_relief_pct() / bound.relief_pct(), abs=1e-4
    )
    assert set(doc["pareto_front"]) <= {x["label"] for x in doc["candidates"]}


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--for", "wearer", "--task", "nope"], "task = 'nope' is invalid"),
        (["--for", "wearer"], "--for wearer without --task"),
        (["--task", "overhead_90"], "--task overhead_90 is invalid"),
        (["--for", "wearer", "--task", "overhead_90", "--ideal"], "--ideal"),
        (["--for", "wearer", "--task", "SHARES"], "share = 0.9 is invalid"),
        (["--for", "wearer", "--task", "workspace", "--poses", "0"], "poses = 0 is invalid"),
    ],
)
def test_cli_refuses(tmp_path, capsys, extra, message):
    bad = tmp_path / "bad.csv"
    bad.write_text(
        "plane_of_elevation_deg,elevation_deg,axial_rotation_deg,elbow_flexion_deg,share\n"
        "90,90,-90,90,0.5\n90,120,-90,60,0.4\n"
    )
    extra = [str(bad) if x == "SHARES" else x for x in extra]
    out = tmp_path / "w.json"
    assert main(["optimize-springs", *extra, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_design_tools_for_the_wearer_return_what_the_cli_writes(tmp_path, capsys):
    from html import escape

    from helpers_ui import running_app

    from app.ui.panels.tools import FOR, OBJECTIVES

    out = tmp_path / "w.json"
    args = ["optimize-springs", "--for", "wearer", "--task", "overhead_90", "--out", str(out)]
    assert main([*args, "--json", "--objective", "rms"]) == 0
    doc = json.loads(capsys.readouterr().out)
    written = Design.load(out, DESIGN.catalogue)
    with running_app() as app:
        tools = app.tools
        assert FOR[tools.h_for.value] == "device"  # the default stays
        assert not tools.h_wearer_task.visible
        tools.h_for.value = next(k for k, v in FOR.items() if v == "wearer")
        tools.h_obj.value = next(k for k, v in OBJECTIVES.items() if v == "rms")
        tools.h_wearer_task.value = "overhead_90"
        assert tools.h_wearer_task.visible
        tools.start()
        tools.wait(300)
        html = tools.h_result.content
        assert "optimiser-wearer-result" in html, html
        assert tools.result.design.to_dict() == written.to_dict()
        assert f"{doc['bounds_pct']['R4']:.1f}%" in html
        assert f"{100 * doc['share_of_bound']:.0f}% of the bound" in html
        assert escape(doc["verdict"]) in html  # the CLI's verdict, in words, on the page
        tools.apply()
        assert app.state.design == written


def test_part_optimiser_fits_a_spring_to_a_given_target():
    from app.studies.optimize_parts import optimise_spring_parts

    mv = paper_movements(21)["mov3"].dtheta_rad
    hold = evaluate(DESIGN, mv).holding[:, 4]
    target = 0.6 * hold  # a spring that takes 60% of the holding torque at R4

    def misfit(d: Design) -> float:  # RMS of R4's spring torque against the target, N*m
        return float(np.sqrt(np.mean((evaluate(d, mv).spring[:, 1] - target) ** 2)))

    plain = optimise_spring_parts(DESIGN, mv, "rms", mode="nominal").design
    fitted = optimise_spring_parts(
        DESIGN, mv, "rms", mode="nominal", targets_nm={"R4": target}
    ).design
    assert misfit(fitted) < 0.5 * misfit(plain)
    assert fitted.part5 == plain.part5  # R5 kept its own target


def test_verdict_says_plainly_when_the_worn_device_hinders(tmp_path, capsys):
    """overhead_150: every spring tried reads above 90% of the (rigid) bound yet hinders at
    equilibrium; the verdict must say so in words, never as a success."""
    from app.studies.wearer_design import verdict

    out = tmp_path / "w.json"
    args = ["optimize-springs", "--for", "wearer", "--task", "overhead_150", "--out", str(out)]
    assert main([*args, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["chosen"]["mean_relief_pct"] < 0  # the finding this test stands on
    assert "work harder" in doc["verdict"] and "motors" in doc["verdict"]
    helps = {"chosen": {"mean_relief_pct": 30.0, "share_worse": 0.05}, "candidates": []}
    assert verdict(helps).startswith("It relieves the wearer's shoulder by 30%")
    mixed = {"chosen": {"mean_relief_pct": 30.0, "share_worse": 0.4}, "candidates": []}
    assert "work harder 40% of the time" in verdict(mixed)
