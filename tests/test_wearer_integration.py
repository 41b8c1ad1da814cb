"""The wearer everywhere a user looks (issue 18, outside the browser): the torques command marks
poses outside the range of motion without altering them, the report's wearer block over Mov 1-3,
the study and population task samples keep to wearable poses, and the relief over a population.
Every number against an independent route: the chain's points for the angles
(tests/helpers_wearer.py), the masses' cross products for the unassisted moment, and separate
wearer_report calls (per movement, per person) for the relief."""

from __future__ import annotations

import json

import helpers_wearer as hw
import numpy as np
import pytest

from app import Design, evaluate
from app.cli.main import main
from app.core.units import G
from app.design import body
from app.design.kinematics import forward, theta_rad
from app.io.report import report
from app.io.report_text import format_report
from app.io.report_wearer import wearer_block
from app.io.torques import torques_text
from app.io.trajectory import task_segments
from app.model import params as model_params
from app.studies import population, study
from app.studies.movements import Movement, paper_movements
from app.wearer import shoulder, wearer_report
from app.wearer.anatomy import AAOS

PAPER = Design.paper()
# a wearable pose, an elbow flexed to 16 + 60 + 100 = 176 deg, one hyperextended to -30 deg
POSES_DEG = np.array([[0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 60, -100], [0, 0, 0, 0, -46, 0]], float)


def _trajectory(tmp_path, rows=POSES_DEG):
    f = tmp_path / "poses.csv"
    lines = ["dtheta0,dtheta1,dtheta2,dtheta3,dtheta4,dtheta5"]
    lines += [",".join(f"{v:g}" for v in r) for r in rows]
    f.write_text("\n".join(lines) + "\n")
    return str(f)


def _unassisted_nmm(design, dtheta):
    """|sum (c_i - S) x m_i g| over the arm's masses and the payload, N*mm, (N,)."""
    kin = forward(design, theta_rad(design, dtheta))
    g = np.array([0.0, 0.0, -G])
    m = np.cross(kin.com_arm - kin.S, design.m1 * g) + np.cross(
        kin.com_forearm - kin.S, design.m2 * g
    )
    m += np.cross(kin.Q - kin.S, design.payload_kg * g)
    return np.linalg.norm(m, axis=1) * 1e3


# ---- torques -------------------------------------------------------------------------------
def test_torques_json_marks_each_pose_and_keeps_the_torques(tmp_path, capsys):
    assert main(["torques", "--trajectory", _trajectory(tmp_path), "--json"]) in (0, None)
    doc = json.loads(capsys.readouterr().out)
    flags = hw.flagged(PAPER, np.radians(POSES_DEG), AAOS)
    np.testing.assert_array_equal(flags, [False, True, True])  # the test's own check
    assert [s["within_rom"] for s in doc["samples"]] == list(~flags)
    ev = evaluate(PAPER, np.radians(POSES_DEG))  # the model computes every Table 2 pose
    for i, s in enumerate(doc["samples"]):
        np.testing.assert_allclose(s["holding_nmm"], ev.holding[i] * 1e3, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(s["balanced_nmm"], ev.balanced[i] * 1e3, rtol=1e-12, atol=1e-9)
        assert s["dtheta_deg"] == list(POSES_DEG[i])  # not altered
    (note,) = doc["rom_warnings"]
    assert "2 of 3 samples" in note and "first sample 1" in note and "176.0 deg" in note


def test_torques_text_keeps_stdout_and_notes_on_stderr(tmp_path, capsys):
    main(["torques", "--trajectory", _trajectory(tmp_path)])
    out, err = capsys.readouterr()
    ev = evaluate(PAPER, np.radians(POSES_DEG))
    assert out == torques_text(PAPER, ev) + "\n"
    assert "note: 2 of 3 samples are outside the wearer's range of motion" in err
    assert "first sample 1: elbow flexion 176.0 deg, outside [0, 150] deg" in err
    main(["torques", "--dtheta", "0", "-10", "10", "20", "10", "-20"])
    assert "range of motion" not in capsys.readouterr().err  # a wearable pose: no note
    main(["torques", "--dtheta", "0", "0", "0", "0", "-46", "0"])
    err = capsys.readouterr().err
    assert "the sample is outside" in err and "elbow flexion -30.0 deg" in err


def test_torques_out_notes_on_stderr(tmp_path, capsys):
    main(["torques", "--trajectory", _trajectory(tmp_path), "--out", str(tmp_path / "o.csv")])
    assert "2 of 3 samples are outside" in capsys.readouterr().err


# ---- the study and population task samples -------------------------------------------------
def test_the_study_and_population_workspace_tasks_are_wearable():
    """What `study` and `population` run for --tasks workspace (app.io.trajectory ->
    app.studies.tasks -> study.Tasks): 4000 poses, none flagged from the chain's points."""
    tasks = study.Tasks.from_segments(task_segments(PAPER, ["workspace", "movements"]))
    assert tasks.names == ("workspace", "mov1", "mov2", "mov3")
    x = tasks.dtheta_rad
    assert tasks.bounds[1] == 4000
    assert not hw.flagged(PAPER, x, AAOS).any()


# ---- the report's wearer block ---------------------------------------------------------------
@pytest.fixture(scope="module")
def rep():
    return report(PAPER)


@pytest.fixture(scope="module")
def rigid():
    """The rigid reading's block over Mov 1-3 at their 1001 samples (wearer_block)."""
    from app.io.report_wearer import wearer_block

    return {"wearer": wearer_block(PAPER, coupling="rigid")}


def test_report_keeps_the_paper_figures_and_adds_the_wearer(rep):
    got = {k: round(v, 1) for k, v in rep["max_abs_nmm"].items()}
    assert got == {"M1b": 651.6, "M2": 4527.7, "M3": 1962.3, "M4b": 433.9, "M5b": 134.5}
    for key in ("stiffness_n_per_mm", "movements", "paper_max_abs_nmm", "motors", "duty"):
        assert key in rep
    assert list(rep)[-1] == "wearer"
    w = rep["wearer"]
    assert set(w["movements"]) == {"mov1", "mov2", "mov3"}
    json.dumps(rep)  # plain JSON


def test_wearer_block_moments_against_the_cross_products(rep):
    from app.io.report_wearer import ELASTIC_SAMPLES

    w = rep["wearer"]
    movs = paper_movements(ELASTIC_SAMPLES)
    for name, m in movs.items():
        need = _unassisted_nmm(PAPER, m.dtheta_rad)
        got = w["movements"][name]["shoulder_moment_nmm"]["unassisted"]
        assert got["mean"] == pytest.approx(need.mean(), rel=0.005)  # the brief's tolerance
        assert got["mean"] == pytest.approx(need.mean(), abs=0.051)  # in fact: rounding (0.1)
        assert got["peak"] == pytest.approx(need.max(), abs=0.051)
    allx = np.vstack([m.dtheta_rad for m in movs.values()])
    assert w["overall"]["shoulder_moment_nmm"]["unassisted"]["mean"] == pytest.approx(
        _unassisted_nmm(PAPER, allx).mean(), abs=0.051
    )


@pytest.mark.parametrize("coupling", ["rigid", "elastic"])
def test_wearer_block_relief_equals_separate_wearer_reports(rep, rigid, coupling):
    """Per movement, a wearer_report of that movement alone (the block slices one call over all
    three): relief of the mean and the peak, springs only, to the reports' 0.01 %."""
    from app.io.report_wearer import ELASTIC_SAMPLES

    w = (rigid if coupling == "rigid" else rep)["wearer"]
    assert w["coupling"] == coupling
    samples = ELASTIC_SAMPLES if coupling == "elastic" else 1001
    for name, m in paper_movements(samples).items():
        doc = wearer_report(PAPER, m.dtheta_rad, coupling=coupling)
        for part in ("shoulder", "elbow"):
            r = doc["relief"][f"{part}_springs_only"]
            got = w["movements"][name][f"{part}_relief_pct"]["springs_only"]
            assert got["mean"] == pytest.approx(r["mean_pct"], abs=0.011)
            assert got["peak"] == pytest.approx(r["peak_pct"], abs=0.011)
            so = np.asarray(doc[f"{part}_moment_nmm"]["springs_only"])
            assert w["movements"][name][f"{part}_moment_nmm"]["springs_only"][
                "mean"
            ] == pytest.approx(so.mean(), abs=0.051)
    # the relief is 100 (1 - springs_only / unassisted) of the reported means
    o = w["overall"]
    mm = o["shoulder_moment_nmm"]
    expect = 100 * (1 - mm["springs_only"]["mean"] / mm["unassisted"]["mean"])
    assert o["shoulder_relief_pct"]["springs_only"]["mean"] == pytest.approx(expect, abs=0.01)
    if coupling == "rigid":
        assert 60 < o["shoulder_relief_pct"]["springs_only"]["mean"] < 75  # measured 68.88
        assert o["shoulder_relief_pct"]["device"]["mean"] == 100.0  # unlimited motors
    else:  # the motors' torque reaches the arm through the cuffs, R0 and R1 free: not all
        assert 0 < o["shoulder_relief_pct"]["device"]["mean"] < 100.0


def test_wearer_block_misalignment_cuffs_and_rom(rigid):
    w = rigid["wearer"]
    allx = np.vstack([m.dtheta_rad for m in paper_movements().values()])
    mis = shoulder.misalignment(PAPER, allx, "initial").mm
    assert w["misalignment_mm"]["mean"] == pytest.approx(mis.mean(), abs=0.006)
    assert w["misalignment_mm"]["max"] == pytest.approx(mis.max(), abs=0.006)
    for mode in ("device", "springs_only"):
        doc = wearer_report(PAPER, allx, cuff_mode=mode, coupling="rigid")
        for cuff in ("upper_arm", "forearm"):
            c = w["cuffs"]["support"][mode][cuff]
            force = np.asarray(doc["cuffs"][cuff]["force_n"])
            # pressure = force / area, kPa = N / mm^2 x 1000
            assert c["peak_pressure_kpa"] == pytest.approx(
                force.max() / c["area_mm2"] * 1e3, abs=0.01
            )
            kpa = c["peak_pressure_kpa"]
            level = "below discomfort" if kpa < 13.7 else "discomfort" if kpa < 52.9 else "pain"
            assert c["level"] == level  # Kermavnar et al.'s lower ends
    rom = w["rom"]
    assert not hw.flagged(PAPER, allx, AAOS).any()  # Mov 1-3 are wearable, by the points
    assert rom["within_rom"] and rom["outside"] == 0 and rom["poses"] == len(allx)
    assert rom["note"] is None


def test_a_movement_leaving_the_range_is_said_so_not_altered():
    ramp = np.linspace(0.0, 1.0, 11)[:, None] * np.array([0, 0, 0, 0, 60, -100.0])
    bent = Movement("bent", np.linspace(0, 1, 11), ramp)
    flags = hw.flagged(PAPER, bent.dtheta_rad, AAOS)
    w = wearer_block(PAPER, {"bent": bent})
    assert w["rom"]["outside"] == int(flags.sum()) > 0 and not w["rom"]["within_rom"]
    assert w["movements"]["bent"]["outside_rom"] == int(flags.sum())
    assert "elbow flexion" in w["rom"]["note"]
    # evaluated at the poses as given
    need = _unassisted_nmm(PAPER, bent.dtheta_rad)
    got = w["movements"]["bent"]["shoulder_moment_nmm"]["unassisted"]["mean"]
    assert got == pytest.approx(need.mean(), abs=0.051)
    text = " ".join(" ".join(wearer_text_lines(w)).split())  # the paragraphs unwrapped
    assert "outside the wearer's range of motion" in text and "as the paper gives them" in text


def wearer_text_lines(block):
    from app.io.report_wearer import format_wearer

    return format_wearer(block)


def test_report_text_says_it_in_plain_words(rep):
    text = format_report(rep)
    block = text[text.index("The wearer's side over Mov 1-3") :]
    assert max(len(line) for line in block.splitlines()) <= 100
    block = " ".join(block.split())  # the paragraphs unwrapped
    o = rep["wearer"]["overall"]["shoulder_relief_pct"]["springs_only"]["mean"]
    assert f"the springs alone take {o:.0f}% off the shoulder moment over Mov 1-3" in block
    assert "the device at rest against the arm through elastic cuffs" in block
    assert "Every pose is one a wearer can take" in block
    for unit in ("N*mm", "kPa", "mm^2", " mm, largest", "deg"):
        assert unit in block, unit
    assert "Kermavnar" in block and "knee" in block


# ---- the relief over a population ---------------------------------------------------------
def _loop(design, bodies, segments):
    """Per person, wearer_report of the refitted design over each segment and all together:
    the shoulder relief of the mean with springs only, %."""
    allx = np.vstack([x for _, x in segments])
    out = []
    for i in range(len(bodies)):
        d = body.fit_to_body(design, float(bodies.mass_kg[i]), float(bodies.stature_m[i]))
        row = [
            wearer_report(d, x, coupling="rigid")["relief"]["shoulder_springs_only"]["mean_pct"]
            for x in [*(x for _, x in segments), allx]
        ]
        out.append(row)
    return np.array(out)


@pytest.mark.parametrize("springs", ["refitted", "kept"])
def test_population_relief_equals_a_per_person_loop(springs):
    bodies = population.sample_bodies(12, seed=3)
    segments = [(n, m.dtheta_rad) for n, m in paper_movements(21).items()]
    rel = population.wearer_relief(PAPER, bodies, segments, springs=springs)
    design = PAPER
    if springs == "kept":
        k = model_params.stiffness_n_per_mm(model_params.design_values(PAPER))[0]
        design = PAPER.replace(k1=float(k[0]), k4=float(k[1]), k5=float(k[2]))
    ref = _loop(design, bodies, segments)
    np.testing.assert_allclose(rel.shoulder_mean_pct, ref, atol=0.006)  # reports round to 0.01
    js = rel.to_json()
    assert js["tasks"] == ["mov1", "mov2", "mov3", "overall"]
    d = js["shoulder_relief_springs_only_pct"]["overall"]
    assert d["n"] == 12
    assert d["p50"] == pytest.approx(np.percentile(ref[:, -1], 50), abs=0.006)
    assert d["min"] == pytest.approx(ref[:, -1].min(), abs=0.006)
    if springs == "kept":  # one device for all: the relief spreads with the body
        assert np.ptp(ref[:, -1]) > 5.0
    else:  # springs re-synthesised per arm: nearly the same share for everyone
        assert np.ptp(ref[:, -1]) < 1.0


def test_population_wearer_cli(capsys, tmp_path):
    out = tmp_path / "people.csv"
    main(["population", "--wearer", "--n", "6", "--json", "--out", str(out)])
    js = json.loads(capsys.readouterr().out)
    assert js["people"] == 6 and js["tasks"] == ["mov1", "mov2", "mov3", "overall"]
    rows = out.read_text().splitlines()
    assert len(rows) == 7 and rows[0].startswith("sex,stature_m,body_mass_kg,mov1_shoulder")
    main(["population", "--wearer", "--n", "6"])
    text = capsys.readouterr().out
    assert "share of the shoulder moment the springs take off the wearer" in text
    assert "overall" in text
    assert js["coupling"] == "rigid" and "rigid reading" in " ".join(text.split())


def test_population_says_its_rigid_reading_is_the_upper_one():
    """The population's note: the rigid reading it uses gives more relief than one person's
    elastic equilibrium (the paper's design, Mov 1-3 coarsely sampled)."""
    x = np.vstack([m.dtheta_rad for m in paper_movements(11).values()])
    relief = {
        c: wearer_report(PAPER, x, coupling=c)["relief"]["shoulder_springs_only"]["mean_pct"]
        for c in ("rigid", "elastic")
    }
    assert relief["rigid"] > relief["elastic"] + 10.0, relief
    assert "upper bound" in population.RIGID_NOTE


@pytest.mark.parametrize(
    "args, words",
    [
        (["--wearer", "--retune-d0"], "--retune-d0"),
        (["--wearer", "--chunk", "5"], "--chunk"),
        (["--keep-stiffness", "--n", "5"], "--keep-stiffness is for --wearer"),
    ],
)
def test_population_wearer_refusals(capsys, args, words):
    code = main(["population", *args])
    assert code not in (0, None)
    assert words in capsys.readouterr().err
