"""Tasks from the wearer's side (app.wearer.tasks, app.io.tasks, ``wearer --task``): postures to
increments and back through the wearer's angles, the library within Table 2 and the range of
motion, refusals naming the field, the share-weighted summary against a hand computation."""

from __future__ import annotations

import argparse
import json
from dataclasses import replace

import numpy as np
import pytest

from app.cli import wearer as command
from app.core.errors import InputError
from app.design.design import Design
from app.io.tasks import library, load_task, parse_task_csv, task_names
from app.wearer import wearer_report
from app.wearer.anatomy import angles, humerus_in_thorax, within_rom
from app.wearer.tasks import (
    TASKS,
    Posture,
    posture_increments,
    postures_of,
    task_relief,
    task_summary,
)

DESIGN = Design()
HEADER = "plane_of_elevation_deg,elevation_deg,axial_rotation_deg,elbow_flexion_deg,share\n"


def _angles_of(p: np.ndarray) -> np.ndarray:
    a = angles(DESIGN, p)
    return np.column_stack(
        [
            a.plane_of_elevation_deg,
            a.humeral_elevation_deg,
            a.isb_axial_rotation_deg,
            a.elbow_flexion_deg,
        ]
    )


def _table(postures) -> np.ndarray:
    return np.array(
        [
            [q.plane_of_elevation_deg, q.elevation_deg, q.axial_rotation_deg, q.elbow_flexion_deg]
            for q in postures
        ]
    )


def test_initial_pose_is_the_posture_typed_in():
    # the paper's initial pose (Table 2): forward flexion 74 deg, ISB axial -90 (humeral
    # rotation 0), elbow 16 deg: its increments are all zero
    x = posture_increments(DESIGN, [Posture(90.0, 74.0, -90.0, 16.0)])
    np.testing.assert_allclose(x, np.zeros((1, 6)), atol=1e-12)


def test_round_trip_posture_increments_angles():
    rng = np.random.default_rng(3)
    lo, hi = np.radians(DESIGN.dtheta_min_deg), np.radians(DESIGN.dtheta_max_deg)
    dx = rng.uniform(lo, hi, (500, 6))
    dx[:, :2] = 0.0  # R0, R1 at their initial angles, as posture_increments puts them
    dx = dx[within_rom(DESIGN, dx)]
    postures = postures_of(DESIGN, dx)
    assert sum(q.share for q in postures) == pytest.approx(1.0, abs=1e-12)
    x = posture_increments(DESIGN, postures)
    np.testing.assert_allclose(x, dx, atol=1e-11)  # the same device pose, rad
    np.testing.assert_allclose(_angles_of(x), _table(postures), atol=1e-9)  # deg


def test_increments_give_the_isb_matrix_built_independently():
    # R_h/t = Ry(plane) Rx(-elevation) Ry(axial), built here with scalar matrices, against
    # humerus_in_thorax (app.wearer.arm_angles' closed form) of the increments
    def ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def rx(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    n = len(TASKS)
    postures = [replace(t.postures[0], share=1 / n) for t in TASKS.values()]
    x = posture_increments(DESIGN, postures)
    got = humerus_in_thorax(np.radians(DESIGN.theta0_deg) + x)
    for q, r in zip(postures, got, strict=True):
        a, b, c = np.radians([q.plane_of_elevation_deg, q.elevation_deg, q.axial_rotation_deg])
        np.testing.assert_allclose(r, ry(a) @ rx(-b) @ ry(c), atol=1e-12)


@pytest.mark.parametrize("name", task_names())
def test_each_library_task_within_table2_and_the_rom(name):
    task = library(DESIGN)[name]
    assert task.source and len(task.postures) >= 1
    assert sum(q.share for q in task.postures) == pytest.approx(1.0, abs=1e-9)
    x = posture_increments(DESIGN, task.postures)
    assert np.all(x >= np.radians(DESIGN.dtheta_min_deg) - 1e-12)
    assert np.all(x <= np.radians(DESIGN.dtheta_max_deg) + 1e-12)
    assert np.all(x[:, :2] == 0.0)  # R0, R1 at their initial angles
    assert within_rom(DESIGN, x).all()
    np.testing.assert_allclose(_angles_of(x), _table(task.postures), atol=1e-9)


def test_library_names_and_what_the_issue_asks():
    assert set(task_names()) == {
        "overhead_90",
        "overhead_120",
        "overhead_150",
        "reach_forward",
        "chest_height",
        "arm_at_rest",
        "mov1",
        "mov2",
        "mov3",
    }
    for name, elevation in (("overhead_90", 90), ("overhead_120", 120), ("overhead_150", 150)):
        assert TASKS[name].postures[0].elevation_deg == elevation
    for name in TASKS:  # each says whether its postures are published or chosen
        assert "chosen example" in TASKS[name].source
    mov = library(DESIGN)["mov3"]
    assert len(mov.postures) == 21
    # the movement's arm and elbow, R0 and R1 put back: the same wearer angles as Table 3's poses
    final = np.radians([[0.0, -15.0, -5.0, 15.0, -45.0, -100.0]])
    want = _angles_of(final)[0]
    got = _table(mov.postures[-1:])[0]
    np.testing.assert_allclose(got, want, atol=1e-9)


@pytest.mark.parametrize(
    ("posture", "field", "text"),
    [
        (Posture(90.0, 90.0, -90.0, 160.0), "postures[0].elbow_flexion_deg", r"\[0, 150\] deg"),
        (Posture(-90.0, 70.0, 0.0, 90.0), "postures[0].elevation_deg", r"<= 60 deg"),
        (Posture(90.0, 190.0, 0.0, 90.0), "postures[0].elevation_deg", r"\[0, 180\] deg"),
        (Posture(90.0, 90.0, -90.0, 90.0, 0.0), "postures[0].share", "> 0"),
        (Posture(90.0, 90.0, -90.0, 90.0, 0.9), "share", "summing to 1"),
        # the device's reach (Table 2): the angle to change and the range it reaches
        (
            Posture(90.0, 150.0, -90.0, 45.0),
            "postures[0].axial_rotation_deg",
            r"\[-163, -107\], \[-73, -17\]",
        ),
        (Posture(0.0, 120.0, 0.0, 60.0), "postures[0].elevation_deg", "reaches"),
        (Posture(90.0, 10.0, -90.0, 15.0), "postures[0].elbow_flexion_deg", r"\[80, 150\]"),
    ],
)
def test_bad_postures_refused_naming_the_field(posture, field, text):
    given = [posture]
    with pytest.raises(InputError, match=text) as err:
        posture_increments(DESIGN, given)
    assert err.value.field == field
    assert str(err.value).count("\n") == 0  # one line
    assert given == [posture]  # nothing the user had is changed


def test_the_reach_named_in_a_refusal_is_the_reach():
    # the ends of the ranges named above are reached, a degree past them is not
    for axial in (-163.0, -107.0, -73.0, -17.0):
        posture_increments(DESIGN, [Posture(90.0, 150.0, axial, 45.0)])
    for axial in (-164.0, -106.0, -74.0, -16.0):
        with pytest.raises(InputError):
            posture_increments(DESIGN, [Posture(90.0, 150.0, axial, 45.0)])
    posture_increments(DESIGN, [Posture(90.0, 10.0, -90.0, 80.0)])
    with pytest.raises(InputError):
        posture_increments(DESIGN, [Posture(90.0, 10.0, -90.0, 79.9)])


def test_a_task_file_with_text_in_a_number_column(tmp_path):
    f = tmp_path / "drill.csv"
    f.write_text(HEADER + "90,90,-90,90,0.5\n90,high,-90,60,0.5\n")
    before = f.read_bytes()
    with pytest.raises(InputError) as err:
        load_task(DESIGN, str(f))
    assert err.value.field == f"task {f} row 3, column elevation_deg"
    assert err.value.value == "high" and "a number (deg)" in str(err.value)
    assert f.read_bytes() == before
    with pytest.raises(InputError, match="columns plane_of_elevation_deg"):
        parse_task_csv("plane,elevation\n1,2\n")
    with pytest.raises(InputError) as err:  # a posture of the file out of the ROM: its row
        t = parse_task_csv(HEADER + "90,90,-90,90,0.5\n90,90,-90,170,0.5\n", what="t.csv")
        posture_increments(DESIGN, t.postures, where=t.labels)
    assert err.value.field == "t.csv row 3, column elbow_flexion_deg"
    with pytest.raises(InputError, match="task = 'nope'"):
        load_task(DESIGN, "nope")


def test_weighted_summary_equals_a_hand_computation():
    postures = [Posture(90.0, 90.0, -90.0, 10.0, 0.25), Posture(60.0, 45.0, -60.0, 90.0, 0.75)]
    got = task_relief(DESIGN, postures)
    doc = wearer_report(DESIGN, posture_increments(DESIGN, postures))  # the elastic default
    assert doc["coupling"] == "elastic" and got["coupling"] == "elastic"
    w = np.array([0.25, 0.75])
    for part in ("shoulder", "elbow"):
        m = doc[f"{part}_moment_nmm"]
        alone = 0.25 * m["unassisted"][0] + 0.75 * m["unassisted"][1]
        springs = 0.25 * m["springs_only"][0] + 0.75 * m["springs_only"][1]
        motors = 0.25 * m["device"][0] + 0.75 * m["device"][1]
        assert got[part]["unassisted_nmm"] == pytest.approx(alone, abs=1e-3)
        assert got[part]["springs_only_nmm"] == pytest.approx(springs, abs=1e-3)
        assert got[part]["relief_springs_only_pct"] == pytest.approx(
            100 * (1 - springs / alone), abs=0.01
        )
        assert got[part]["relief_device_pct"] == pytest.approx(100 * (1 - motors / alone), abs=0.01)
    for cuff in ("upper_arm", "forearm"):
        kpa = doc["cuffs"][cuff]["pressure_kpa"]
        assert got["cuffs"][cuff]["peak_kpa"] == pytest.approx(max(kpa), abs=1e-3)
        assert got["cuffs"][cuff]["mean_kpa"] == pytest.approx(w @ kpa, abs=1e-3)
    mis = doc["misalignment_mm"]
    assert got["misalignment_mm"]["mean"] == pytest.approx(0.25 * mis[0] + 0.75 * mis[1], abs=1e-3)
    assert got["misalignment_mm"]["max"] == pytest.approx(max(mis), abs=1e-3)
    # the shares matter: equal shares give another answer
    assert task_summary(doc, [0.5, 0.5])["shoulder"]["unassisted_nmm"] != pytest.approx(
        got["shoulder"]["unassisted_nmm"], abs=1.0
    )


def _run(*argv):
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="command")
    command.register(sub).set_defaults(run=command.run)
    args = p.parse_args([command.NAME, *argv])
    return args.run(args)


def test_command_runs_a_library_task_and_a_csv(tmp_path, capsys):
    _run("--task", "overhead_90", "--json")
    doc = json.loads(capsys.readouterr().out)
    assert doc["task"]["name"] == "overhead_90" and doc["poses"] == 1
    assert doc["task"]["summary"] == task_relief(DESIGN, TASKS["overhead_90"].postures)
    f = tmp_path / "mix.csv"
    f.write_text(HEADER + "90,90,-90,10,0.25\n60,45,-60,90,0.75\n")
    _run("--task", str(f))
    text = capsys.readouterr().out
    assert text.startswith("task mix: 2 postures")
    want = task_relief(DESIGN, load_task(DESIGN, str(f)).postures)["shoulder"]
    assert f"(relief {want['relief_springs_only_pct']}%)" in text
    _run("--list-tasks")
    listed = capsys.readouterr().out
    assert all(f"{name} (" in listed for name in task_names())


def test_the_wearer_tab_task_picker_sets_the_first_posture():
    from helpers_ui import running_app

    with running_app(DESIGN) as proto:
        proto.wearer.wait()
        proto.wearer.h_task.value = "overhead_120"
        x = np.radians([proto.state.dtheta_deg])
        q = TASKS["overhead_120"].postures[0]
        np.testing.assert_allclose(_angles_of(x), _table([q]), atol=1e-9)
        proto.wearer.wait()
        shown = proto.wearer.doc
        assert shown is not None
        assert shown["humeral_elevation_deg"][0] == pytest.approx(120.0, abs=1e-4)
