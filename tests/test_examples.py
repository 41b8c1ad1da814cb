"""examples/mujoco_gravity_comp.py: the short form runs (CI) and the model's feed-forward holds the
simulated device still, which it only does if ExoProto's torques equal MuJoCo's gravity and
springs on the exported MJCF."""

from __future__ import annotations

import csv
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from app import Design
from app.export import write_mjcf_folder

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "mujoco_gravity_comp.py"


@pytest.fixture(scope="module")
def example():
    pytest.importorskip("mujoco")  # the `engines` extra; the OpenSim example runs without it
    spec = importlib.util.spec_from_file_location("mujoco_gravity_comp", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_short_run_writes_csv_and_png(example, tmp_path, capsys):
    runs = example.main(["--short", "--out", str(tmp_path)])
    rows = list(csv.DictReader((tmp_path / "mujoco_gravity_comp.csv").open(encoding="utf-8")))
    assert {r["run"] for r in rows} == {"with_springs", "without_springs"}
    assert float(rows[-1]["t_s"]) == pytest.approx(example.SHORT_S, abs=0.011)
    for r in runs.values():
        assert np.abs(np.degrees(r["q_des"] - r["q"])).max() < 1.0
        assert r["saturated"].max() == 0.0  # the paper's motors never hit their peak here
        assert r["gap"].max() < 1e-4
    if importlib.util.find_spec("matplotlib") is not None:
        assert (tmp_path / "mujoco_gravity_comp.png").stat().st_size > 10_000
    assert "max tracking error" in capsys.readouterr().out


@pytest.mark.parametrize("springs", [True, False], ids=["springs", "no-springs"])
def test_model_feed_forward_holds_the_device_still(example, tmp_path, springs):
    """Holding the initial pose: a 1 N*mm error in the feed-forward would move a joint by
    1e-3 / Kp rad, >= 1.4e-3 deg; the drift stays far below."""
    path = write_mjcf_folder(Design.paper(), tmp_path, meshes=False)
    r = example.simulate(Design.paper(), path, springs, 0.25, move=False)
    drift_deg = np.abs(np.degrees(r["q"])).max()
    assert drift_deg < 1e-4, drift_deg
    motor_err_nmm = np.abs(r["u"][:, 2:] - r["ff"][:, 2:]).max() * 1e3
    assert motor_err_nmm < 1.0, motor_err_nmm  # measured 0.15 N*mm, in the first steps


OSIM_EXAMPLE = EXAMPLE.parent / "opensim_forward.py"


@pytest.fixture(scope="module")
def osim_example():
    pytest.importorskip("opensim")
    spec = importlib.util.spec_from_file_location("opensim_forward", OSIM_EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_opensim_forward_run_falls_unpowered_and_holds_with_the_model_torque(
    osim_example, tmp_path, capsys
):
    """Unpowered, the paper's arm falls onto its limits (the CoordinateLimitForces stop it
    within 2 deg); held by ExoProto's balanced torque as constant controls, it stays within
    0.01 deg, which it only does if OpenSim's gravity and springs are the model's."""
    fall = osim_example.main(["--out", str(tmp_path), "--duration", "0.3"])
    rows = list(csv.DictReader((tmp_path / "opensim_forward.csv").open(encoding="utf-8")))
    assert float(rows[-1]["t_s"]) == pytest.approx(0.3)
    assert np.abs(np.degrees(fall["q"][-1])).max() > 10.0
    assert fall["gap"] < 1e-6 and fall["over_deg"] < 2.0
    held = osim_example.main(["--out", str(tmp_path), "--duration", "0.3", "--hold"])
    assert np.abs(np.degrees(held["q"])).max() < 0.01
    assert "loop gap" in capsys.readouterr().out


def test_movement_and_duration_options(example, tmp_path, capsys):
    """--movement / --duration: the ramp reaches Table 3's end pose at --duration and holds it;
    the printed figures are those of the run (largest error, its joint and time)."""
    from app.studies.movements import TABLE3_DEG

    runs = example.main(["--movement", "mov1", "--duration", "0.3", "--out", str(tmp_path)])
    r = runs["with_springs"]
    assert r["t"][-1] == pytest.approx(0.8)
    end = np.radians(TABLE3_DEG["mov1"])
    held = r["t"] >= 0.3 - 1e-9
    assert np.allclose(r["q_des"][held], end, atol=1e-12)
    err = np.abs(np.degrees(r["q_des"] - r["q"]))
    assert r["max_error_deg"] == err.max() and r["max_error_at"][0] in example.JOINTS
    out = capsys.readouterr().out
    assert f"max tracking error {r['max_error_deg']:.3f} deg" in out
    with pytest.raises(SystemExit):
        example.main(["--duration", "0", "--out", str(tmp_path)])
