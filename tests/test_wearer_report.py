"""The wearer's JSON document (app.wearer.wearer_report) and the ``wearer`` command
(app.cli.wearer, run through its own parser)."""

from __future__ import annotations

import argparse
import csv
import json

import numpy as np
import pytest

from app.cli import wearer as command
from app.cli.common import CliError
from app.core.errors import ExoProtoError, InputError, TrajectoryError
from app.design.design import Design, G
from app.design.kinematics import forward, theta_rad
from app.wearer import wearer_report

PAPER = Design.paper()
KEYS = (
    "elbow_flexion_deg",
    "humeral_elevation_deg",
    "within_rom",
    "rom",
    "shoulder_moment_nmm",
    "elbow_moment_nmm",
    "misalignment_mm",
    "cuffs",
)


def test_report_has_the_issue_keys_one_entry_per_pose():
    x = np.radians([[0, 0, 0, 0, 0, 0], [-5, -10, -20, -40, -20, -10], [0, 0, 0, 0, 0, -140]])
    doc = wearer_report(PAPER, x)
    for key in KEYS:
        assert key in doc, key
    n = len(x)
    assert len(doc["elbow_flexion_deg"]) == n and len(doc["misalignment_mm"]) == n
    assert doc["within_rom"] == [True, True, False]  # the last flexes the elbow past 150 deg
    assert doc["elbow_flexion_deg"][2] == pytest.approx(156.0)  # 106 - (90 - 140)
    assert doc["rom"]["elbow_flexion_deg"] == [0.0, 150.0]
    for part in ("shoulder_moment_nmm", "elbow_moment_nmm"):
        assert set(doc[part]) == {"unassisted", "springs_only", "device"}
        assert all(len(v) == n for v in doc[part].values())
    for cuff in ("upper_arm", "forearm"):
        c = doc["cuffs"][cuff]
        assert set(c) >= {"force_n", "pressure_kpa", "area_mm2"}
        np.testing.assert_allclose(
            c["pressure_kpa"], np.asarray(c["force_n"]) / c["area_mm2"] * 1e3, atol=2e-3
        )
    # the unassisted shoulder moment at the initial pose, |sum (c - S) x m g|, in N*mm
    kin = forward(PAPER, theta_rad(PAPER, np.zeros((1, 6))))
    g = np.array([0.0, 0.0, -G])
    m = np.cross(kin.com_arm - kin.S, PAPER.m1 * g) + np.cross(
        kin.com_forearm - kin.S, PAPER.m2 * g
    )
    assert doc["shoulder_moment_nmm"]["unassisted"][0] == pytest.approx(
        np.linalg.norm(m) * 1e3, abs=1e-3
    )
    json.dumps(doc)  # plain JSON


def _parser():
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="command")
    command.register(sub).set_defaults(run=command.run)
    return p


def _run(*argv):
    args = _parser().parse_args([command.NAME, *argv])
    return args.run(args)


def test_command_json_over_the_movements(capsys):
    assert command.NAME == "wearer" and command.HELP
    _run("--json", "--coupling", "rigid")
    doc = json.loads(capsys.readouterr().out)
    assert doc["poses"] == 3003 and all(doc["within_rom"])
    assert set(doc["tasks"]) == {"mov1", "mov2", "mov3"}
    relief = doc["relief"]["shoulder_springs_only"]["mean_pct"]
    assert relief == pytest.approx(68.9, abs=0.05)  # as tests/test_wearer_moments.py states


def test_command_text_and_csv(tmp_path, capsys):
    _run("--dtheta", "0", "0", "0", "0", "0", "-40")
    text = capsys.readouterr().out
    assert "elbow flexion 56.0 to 56.0 deg" in text and "cuff" in text
    out = tmp_path / "w.csv"
    _run("--tasks", "workspace", "--preset", "female_p5", "--out", str(out))
    rows = list(csv.DictReader(out.open()))
    assert len(rows) > 3000
    assert all(r["within_rom"] == "1.0" for r in rows)
    lo, hi = -2.0, 149.0  # the female table, chosen by the preset
    flex = np.array([float(r["elbow_flexion_deg"]) for r in rows])
    assert flex.min() >= lo and flex.max() <= hi
    assert {"shoulder_springs_only_nmm", "upper_arm_pressure_kpa", "misalignment_mm"} <= set(
        rows[0]
    )


def test_command_refusals(tmp_path):
    traj = tmp_path / "t.csv"
    traj.write_text("dtheta0,dtheta1,dtheta2,dtheta3,dtheta4,dtheta5\n0,0,0,0,0,0\n0,0,0,0,-30,0\n")
    # a trajectory the wearer cannot follow: one message naming the row, the angle, the range
    with pytest.raises(InputError, match=r"trajectory t.csv pose\[1\] \(elbow flexion\) = -14.0"):
        _run("--trajectory", str(traj))
    traj.write_text("dtheta0,dtheta1,dtheta2,dtheta3,dtheta4,dtheta5\n0,0,0,0,0,5\n")
    with pytest.raises(TrajectoryError):  # outside Table 2 (R5 may only decrease)
        _run("--trajectory", str(traj))
    with pytest.raises(CliError, match=r"--dtheta D5 = 10 is invalid"):
        _run("--dtheta", "0", "0", "0", "0", "0", "10")
    with pytest.raises(InputError, match="rom = 'child' is invalid"):
        _run("--rom", "child")


def test_shared_poses_give_the_same_numbers():
    """app.wearer.poses.Poses only keeps what is computed: every function gives the same bits
    with it as with the bare increments (each of which recomputes everything), and poses of
    another design are refused."""
    from app.wearer import Poses, cuffs, moments, shoulder

    x = np.radians([[0, 0, 0, 0, 0, 0], [-5, -10, -20, -40, -20, -10], [10, 5, 30, 60, 40, -90]])
    p = Poses(PAPER, x)
    assert wearer_report(PAPER, p) == wearer_report(PAPER, x)
    for f in (moments.unassisted, moments.springs_only, moments.device):
        a, b = f(PAPER, p), f(PAPER, x)
        assert np.array_equal(a.shoulder_nm, b.shoulder_nm) and np.array_equal(
            a.elbow_nm, b.elbow_nm
        )
    limited = moments.device(PAPER, p, motor_limits_nm=[1.0, 1.0, 1.0, 1.0])  # not the kept one
    assert np.array_equal(
        limited.shoulder_nm, moments.device(PAPER, x, motor_limits_nm=[1.0] * 4).shoulder_nm
    )
    assert not np.array_equal(limited.shoulder_nm, moments.device(PAPER, p).shoulder_nm)
    for fitted in ("rest", "initial"):
        assert np.array_equal(
            shoulder.misalignment(PAPER, p, fitted).offset_m,
            shoulder.misalignment(PAPER, x, fitted).offset_m,
        )
    a, b = cuffs.cuff_loads(PAPER, p, mode="device"), cuffs.cuff_loads(PAPER, x, mode="device")
    assert np.array_equal(a.upper_n, b.upper_n) and np.array_equal(a.fore_n, b.fore_n)
    with pytest.raises(InputError, match="poses of another design"):
        moments.unassisted(PAPER.replace(l4=300.0), p)


def test_sternoclavicular_joint_kept_but_not_shared():
    from app.wearer import shoulder

    a = shoulder.sternoclavicular_m(PAPER)
    a[:] = 0.0  # the caller's copy
    b = shoulder.sternoclavicular_m(PAPER)
    assert np.abs(b).max() > 0.05
    other = shoulder.sternoclavicular_m(PAPER.replace(l4=300.0))
    assert not np.array_equal(other, b)  # kept per design
    with pytest.raises(InputError, match="fitted"):
        shoulder.sternoclavicular_m(PAPER, "standing")


def test_the_json_lets_anyone_check_the_balance_at_a_passive_joint(capsys):
    """From the document alone: R0 (no motor, no spring, the paper's device weightless) turns
    about the vertical through the base: the cuffs' forces on the device have no moment about
    that axis, unless R0 rests on a stop, which then carries it (stop_torque_nmm, holding sign:
    dE/dth0 = -z . sum(point x force + couple))."""
    _run("--dtheta", "0", "-15", "-5", "15", "-45", "-100", "--json")
    doc = json.loads(capsys.readouterr().out)
    assert doc["coupling"] == "elastic"
    eq = doc["equilibrium"]
    assert eq["passive"]["motors_on"] == ["R0", "R1"]
    for case in ("springs_only", "motors_on"):
        c = eq[case]
        moment_z = 0.0
        for cuff in ("upper_arm", "forearm"):
            f = np.array(c["cuffs"][cuff]["force_on_device_n"][0])
            p = np.array(c["cuffs"][cuff]["point_mm"][0])
            couple = np.array(c["cuffs"][cuff]["couple_on_device_nmm"][0])
            moment_z += np.cross(p, f)[2] + couple[2]  # N*mm
            area = doc["cuffs"][cuff]["area_mm2"]
            assert c["cuffs"][cuff]["pressure_kpa"][0] == pytest.approx(
                np.linalg.norm(f) / area * 1e3, abs=2e-3
            )
        stop = c["stop_torque_nmm"][0][0]
        assert -moment_z == pytest.approx(stop, abs=0.05)  # rounding of the printed figures
        assert abs(moment_z) > 10.0 or not c["at_stop"][0][0]
        # the shoulder figures the tables show are these vectors' lengths
        m = np.linalg.norm(c["shoulder_moment_nmm"][0])
        table = "springs_only" if case == "springs_only" else "device"
        assert m == pytest.approx(doc["shoulder_moment_nmm"][table][0], abs=2e-3)


def test_a_bad_coupling_is_refused_naming_it():
    with pytest.raises(ExoProtoError, match="coupling"):
        wearer_report(Design.paper(), np.zeros(6), coupling="glued")
