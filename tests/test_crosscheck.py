"""``python -m app crosscheck``: every engine listed with its differences; a missing package is
reported as skipped (never as passed); a wrong projection is caught; and a hand-edited file
fails for each kind of edit issue 20 names (spring stiffness +10%, a loop anchor moved 1 mm, a
body mass +10%, a joint range widened 10 deg, an inertia x10; a motor limit, the armature),
each by the check that should see it, while the untouched exports pass."""

from __future__ import annotations

import importlib.util
import json
import math
import shutil
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from app import Design
from app.cli.main import main
from app.export import crosscheck as cc
from app.export import loops, write_mjcf_folder, write_osim_folder
from app.export.urdf import write_urdf_folder


def _run(capsys, *args: str) -> tuple[int, str]:
    code = main(["crosscheck", *args])
    return code, capsys.readouterr().out


def test_json_lists_every_engine_with_its_differences(capsys):
    code, out = _run(capsys, "--json", "--n", "40")
    rep = json.loads(out)
    assert rep["poses"]["n"] == 63 + 40
    engines = {e["engine"]: e for e in rep["engines"]}
    assert set(engines) == {"pinocchio", "mujoco", "opensim"}
    for name, e in engines.items():
        # Pinocchio is a dependency (pyproject's `pin`): always compared; the others are extras
        if name != "pinocchio" and importlib.util.find_spec(name) is None:
            assert e["status"] == "skipped" and "within_tolerance" not in e
            continue
        assert e["status"] == "ok", e
        assert set(e["max_diff_nmm"]) == {"R0", "R1", "R2", "R3", "R4", "R5"}
        assert e["worst_nmm"] < cc.TOLERANCE_NMM and e["within_tolerance"] is True
        if name != "pinocchio":
            assert e["loop_residual_m"] < 1e-9
    assert engines["pinocchio"].get("springs_from", "").startswith("exoproto")
    assert code == 0
    # the torques compared are not trivially small: N*mm to thousands of N*mm
    assert rep["max_abs_balanced_nmm"] > 1000.0


def test_missing_package_is_skipped_not_passed(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco -> ImportError
    monkeypatch.setitem(sys.modules, "opensim", None)
    code, out = _run(capsys, "--n", "3")
    assert "mujoco     SKIPPED: not installed" in out
    assert "opensim    SKIPPED: not installed" in out
    assert code == 0
    rep = cc.crosscheck(Design.paper(), cc.poses(Design.paper(), n_random=2))
    skipped = [e for e in rep["engines"] if e["engine"] in ("mujoco", "opensim")]
    assert all(e["status"] == "skipped" and "within_tolerance" not in e for e in skipped)


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="mujoco not installed")
def test_reading_the_open_tree_without_the_loop_projection_is_caught(capsys, monkeypatch):
    """The trap: take the open tree's own R0..R5 entries instead of G^T tau."""

    def no_projection(names, tau_all):
        return np.asarray(tau_all)[:, [list(names).index(j) for j in cc.JOINTS]]

    monkeypatch.setattr(cc, "project_to_independent", no_projection)
    code, out = _run(capsys, "--n", "3")
    assert code == 2
    assert "DISAGREES" in out
    rep = cc.crosscheck(Design.paper(), cc.poses(Design.paper(), n_random=3), ("mujoco",))
    diff = rep["engines"][0]["max_diff_nmm"]
    assert diff["R1"] > 10 and diff["R4"] > 10 and diff["R2"] < 1e-6
    assert loops.project_to_independent is not no_projection


# ---- the crosscheck reads the files it is given (issue 20) --------------------------------------
FEW = {"n_random": 6, "per_movement": 4}
ENGINE_OF = {"mjcf": "mujoco", "osim": "opensim", "urdf": "pinocchio"}


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
    root = tmp_path_factory.mktemp("exports")
    design = Design.paper()
    return {
        "mjcf": write_mjcf_folder(design, root / "mjcf", meshes=False),
        "osim": write_osim_folder(design, root / "osim", meshes=False),
        "urdf": write_urdf_folder(design, root / "urdf"),
    }


def _find(root, tag: str, name: str):
    (el,) = [e for e in root.iter(tag) if e.get("name") == name]
    return el


def _scale_attr(el, attr: str, factor: float, index: slice = slice(None)) -> None:
    v = [float(x) for x in el.get(attr).split()]
    v[index] = [x * factor for x in v[index]]
    el.set(attr, " ".join(repr(x) for x in v))


def _scale_text(el, factor: float, index: slice = slice(None)) -> None:
    v = [float(x) for x in el.text.split()]
    v[index] = [x * factor for x in v[index]]
    el.text = " ".join(repr(x) for x in v)


def _shift_text(el, index: int, delta: float) -> None:
    v = [float(x) for x in el.text.split()]
    v[index] += delta
    el.text = " ".join(repr(x) for x in v)


def _mjcf_edit(root, edit: str) -> None:
    if edit == "stiffness+10%":
        _scale_attr(_find(root, "spatial", "spring_R4"), "stiffness", 1.1)
    elif edit == "loop-anchor+1mm":
        site = _find(root, "site", "R1_loop_coupler")
        pos = [float(x) for x in site.get("pos").split()]
        site.set("pos", " ".join(repr(x) for x in (pos[0], pos[1] + 1e-3, pos[2])))
    elif edit == "mass+10%":
        _scale_attr(_find(root, "body", "human_r_upper_arm").find("inertial"), "mass", 1.1)
    elif edit == "range+10deg":
        joint = _find(root, "joint", "R2")
        lo, hi = (float(x) for x in joint.get("range").split())
        joint.set("range", f"{lo - math.radians(10)!r} {hi!r}")
    elif edit == "inertia-x10":
        _scale_attr(_find(root, "body", "human_r_forearm").find("inertial"), "diaginertia", 10)
    elif edit == "motor-limit-x10":
        for attr in ("forcerange", "ctrlrange"):
            _scale_attr(_find(root, "motor", "motor_R4"), attr, 10)
    elif edit == "armature-x1000":
        _scale_attr(_find(root, "joint", "R3"), "armature", 1000)


def _osim_edit(root, edit: str) -> None:
    if edit == "stiffness+10%":
        _scale_text(_find(root, "PathSpring", "spring_R4").find("stiffness"), 1.1)
    elif edit == "loop-anchor+1mm":  # the auxiliary link's pivot on frame 0
        frame = _find(root, "PinJoint", "R1_aux").find("frames").find("PhysicalOffsetFrame")
        _shift_text(frame.find("translation"), 1, 1e-3)
    elif edit == "mass+10%":
        _scale_text(_find(root, "Body", "human_r_upper_arm").find("mass"), 1.1)
    elif edit == "range+10deg":
        coord = _find(root, "Coordinate", "R2")
        _shift_text(coord.find("range"), 0, -math.radians(10))
        _shift_text(_find(root, "CoordinateLimitForce", "limit_R2").find("lower_limit"), 0, -10)
    elif edit == "inertia-x10":
        _scale_text(_find(root, "Body", "human_r_forearm").find("inertia"), 10, slice(0, 3))


def _urdf_edit(root, edit: str) -> None:
    if edit == "loop-anchor+1mm":
        origin = _find(root, "joint", "R1_aux").find("origin")
        xyz = [float(x) for x in origin.get("xyz").split()]
        origin.set("xyz", " ".join(repr(x) for x in (xyz[0], xyz[1] + 1e-3, xyz[2])))
    elif edit == "mass+10%":
        link = _find(root, "link", "human_r_upper_arm")
        _scale_attr(link.find("inertial").find("mass"), "value", 1.1)
    elif edit == "range+10deg":
        limit = _find(root, "joint", "R2").find("limit")
        limit.set("lower", repr(float(limit.get("lower")) - math.radians(10)))
    elif edit == "inertia-x10":
        inertia = _find(root, "link", "human_r_forearm").find("inertial").find("inertia")
        for k in ("ixx", "iyy", "izz"):
            _scale_attr(inertia, k, 10)


EDITS = {"mjcf": _mjcf_edit, "osim": _osim_edit, "urdf": _urdf_edit}
CASES = [
    (fmt, edit)
    for fmt in ("mjcf", "osim", "urdf")
    for edit in ("stiffness+10%", "loop-anchor+1mm", "mass+10%", "range+10deg", "inertia-x10")
    if not (fmt == "urdf" and edit == "stiffness+10%")  # a URDF has no springs
] + [("mjcf", "motor-limit-x10"), ("mjcf", "armature-x1000")]


def _edited_copy(exports, tmp_path: Path, fmt: str, edit: str) -> Path:
    src = exports[fmt]
    folder = tmp_path / fmt
    shutil.copytree(src.parent, folder)
    path = folder / src.name
    tree = ET.parse(path)
    before = ET.tostring(tree.getroot())
    EDITS[fmt](tree.getroot(), edit)
    assert ET.tostring(tree.getroot()) != before, "the edit changed nothing"
    tree.write(path)
    return path


def _check(fmt: str, path: Path, dynamics: bool = False) -> dict:
    engine = ENGINE_OF[fmt]
    if engine != "pinocchio":  # a dependency; MuJoCo and OpenSim are the `engines` extra
        pytest.importorskip(engine)
    design = Design.paper()
    rep = cc.crosscheck(
        design, cc.poses(design, **FEW), (engine,), dynamics=dynamics, n_dynamics=6, **{fmt: path}
    )
    (e,) = rep["engines"]
    assert e["status"] == "ok", e
    assert e["file"] == str(path)
    return e


@pytest.mark.parametrize("fmt", ["mjcf", "osim", "urdf"])
def test_untouched_exports_pass_statics_and_dynamics(exports, fmt):
    e = _check(fmt, exports[fmt], dynamics=True)
    assert e["within_tolerance"] is True, e
    assert e["findings"] == [] and e["loop_residual_m"] < cc.LOOP_TOL_M
    assert e["dynamics"]["within_tolerance"] and e["dynamics"]["max_abs_inertial_nmm"] > 100


@pytest.mark.parametrize(("fmt", "edit"), CASES, ids=[f"{f}-{e}" for f, e in CASES])
def test_a_hand_edited_file_fails(exports, tmp_path, fmt, edit):
    e = _check(fmt, _edited_copy(exports, tmp_path, fmt, edit))
    assert e["within_tolerance"] is False, e
    findings = " | ".join(e["findings"])
    if edit == "stiffness+10%":
        assert "spring_R4 stiffness" in findings and e["max_diff_nmm"]["R4"] > 10
    elif edit == "loop-anchor+1mm":
        assert e["loop_residual_m"] == pytest.approx(1e-3, rel=0.05)
    elif edit == "mass+10%":
        assert "mass of human_r_upper_arm" in findings and e["worst_nmm"] > 10
    elif edit == "range+10deg":
        assert "range of R2" in findings
    elif edit == "inertia-x10":
        assert "inertia of human_r_forearm" in findings
    elif edit == "motor-limit-x10":
        assert "motor_R4 forcerange" in findings
    elif edit == "armature-x1000":
        assert "armature of R3" in findings


@pytest.mark.parametrize("fmt", ["mjcf", "osim"])
def test_dynamics_part_sees_an_inertia_that_statics_cannot(exports, tmp_path, fmt):
    e = _check(fmt, _edited_copy(exports, tmp_path, fmt, "inertia-x10"), dynamics=True)
    assert e["worst_nmm"] < cc.TOLERANCE_NMM  # statics are blind to it
    assert e["dynamics"]["within_tolerance"] is False
    assert max(e["dynamics"]["max_diff_nmm"].values()) > 10


def test_a_missing_file_is_an_error_not_a_pass(tmp_path):
    pytest.importorskip("mujoco")
    rep = cc.crosscheck(
        Design.paper(), cc.poses(Design.paper(), **FEW), ("mujoco",), mjcf=tmp_path / "none.xml"
    )
    assert rep["engines"][0]["status"] == "error"


def test_the_command_checks_the_given_file_and_fails_on_a_hand_edit(tmp_path):
    """`crosscheck --mjcf F`: an untouched export agrees (exit 0); the R4 spring 10% stiffer in
    the file is a failure (exit 2, one line naming the engine)."""
    import subprocess
    import sys

    pytest.importorskip("mujoco")
    folder = tmp_path / "mjcf"
    run = [sys.executable, "-m", "app"]
    subprocess.run([*run, "mjcf", "--out", str(folder), "--no-meshes"], check=True, timeout=120)
    path = folder / "exoskeleton.xml"
    args = [*run, "crosscheck", "--n", "0", "--mjcf", str(path)]
    ok = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    text = path.read_text()
    k4 = text.split('name="spring_R4" stiffness="')[1].split('"')[0]
    path.write_text(text.replace(f'stiffness="{k4}"', f'stiffness="{float(k4) * 1.1!r}"'))
    bad = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2
    assert "mujoco" in bad.stderr.strip().splitlines()[-1]
