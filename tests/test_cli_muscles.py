"""``python -m app wearer --muscles``: the document's fields, its numbers re-checked from its own
fields, the text, the CSV's columns and the refusals (a pose outside the model's range, the
optional package missing), each one line."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip(
    "myo_sim", reason="the optional muscles extra (myo-sim) is not installed: "
    "pip install 'exoproto[muscles]'"
)  # fmt: skip

POSE = ("--dtheta", "0", "0", "0", "0", "0", "0")
CASES = ("unassisted", "springs_only", "motors_on")
COORDINATES = ("elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion")


def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "app", *args], capture_output=True, text=True, timeout=300,
        check=check,
    )  # fmt: skip


def test_json_has_the_issues_fields_and_rechecks():
    doc = json.loads(run("wearer", "--muscles", "--json", *POSE).stdout)
    m = doc["muscles"]  # one pose: one object
    assert {"model", "coordinates_rad", "net_moment_nm", "muscles", "joint_reaction_n"} <= set(m)
    assert {"name", "version", "package"} <= set(m["model"])
    assert set(m["coordinates_rad"]) == set(COORDINATES)
    assert set(m["net_moment_nm"]) == set(CASES)
    assert set(m["joint_reaction_n"]) == set(CASES)
    assert all(len(v) == 3 for v in m["joint_reaction_n"].values())
    names = [e["name"] for e in m["muscles"]]
    assert {"DELT1", "DELT2", "DELT3", "SUPSP", "INFSP", "BIClong", "TRIlong"} <= set(names)
    for e in m["muscles"]:
        assert set(e) == {"name", "group", "activation", "force_n", "moment_arm_m"}
        assert set(e["activation"]) == set(CASES) and set(e["moment_arm_m"]) == set(COORDINATES)
        assert all(0.0 <= a <= 1.0 for a in e["activation"].values())
    for case in CASES:  # anyone can re-check the optimisation: the moments balance
        for c in COORDINATES:
            total = sum(e["moment_arm_m"][c] * e["activation"][case] * e["force_n"]
                        for e in m["muscles"])  # fmt: skip
            assert total == pytest.approx(m["net_moment_nm"][case][c], abs=1e-4)
        a = np.array([e["activation"][case] for e in m["muscles"]])
        # and it is the least sum of squares: no feasible direction lowers it (KKT: a is the
        # clipped r F lambda of some lambda; least squares for lambda on the free muscles)
        rf = np.array([[e["moment_arm_m"][c] * e["force_n"] for c in COORDINATES]
                       for e in m["muscles"]])  # fmt: skip
        free = (a > 1e-5) & (a < 1 - 1e-5)
        lam = np.linalg.lstsq(rf[free], a[free], rcond=None)[0]
        assert np.abs(rf[free] @ lam - a[free]).max() < 1e-4
        assert (rf[a <= 1e-5] @ lam <= 1e-4).all()  # the idle ones would not help


def test_text_names_the_groups_units_and_says_activation_is_not_emg():
    out = run("wearer", "--muscles", *POSE).stdout
    assert "model activation, not EMG" in out
    for group in ("deltoid anterior", "deltoid middle", "deltoid posterior", "rotator cuff",
                  "trapezius", "pectoralis", "biceps", "triceps"):  # fmt: skip
        assert group in out
    assert "not in MyoArm" in out  # the trapezius: said, not invented
    assert "glenohumeral force" in out and " N mean" in out


def test_csv_gets_the_groups(tmp_path):
    path = tmp_path / "m.csv"
    run("wearer", "--muscles", *POSE, "--out", str(path))
    header = path.read_text().splitlines()[0].split(",")
    assert "muscles_deltoid_middle_springs_only" in header
    assert "glenohumeral_force_unassisted_n" in header


def test_a_pose_outside_the_model_is_one_line():
    res = run("wearer", "--muscles", "--dtheta", "10", "-10", "-15", "35", "-30", "-25",
              check=False)  # fmt: skip
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "elv_angle (plane of elevation, deg) = 136.1" in lines[0]
    assert "-95.0 to 130.0 deg" in lines[0]


def test_without_the_package_one_line_says_how_to_install():
    probe = (
        "import sys\nsys.modules['myo_sim'] = None\nfrom app.cli.main import main\n"
        "sys.exit(main(['wearer', '--muscles', '--dtheta', '0', '0', '0', '0', '0', '0']))"
    )
    res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "pip install 'exoproto[muscles]'" in lines[0]
    # the rest of the app works without it
    res = subprocess.run([sys.executable, "-c", probe.replace("'--muscles', ", "")],
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert res.returncode == 0, res.stderr


def test_a_model_that_will_not_load_is_one_line():
    """Issue 26, item 7: the model file there but not compiling (here its composer made to
    fail) is one clear line naming the model, not a traceback."""
    probe = (
        "import sys\nimport myo_sim.build.compose as c\n"
        "def broken(name): raise ValueError('XML parse error at line 3')\n"
        "c.build_spec = broken\nfrom app.cli.main import main\n"
        "sys.exit(main(['wearer', '--muscles', '--dtheta', '0', '0', '0', '0', '0', '0']))"
    )
    res = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert "myoarm_r" in lines[0] and "will not load" in lines[0] and "XML parse" in lines[0]
