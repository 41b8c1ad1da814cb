"""The one motor verdict (issue 19, app.studies.sizing.motor_verdict): the same motor per joint in
`report` (the sizing block and the duty table), the URDF efforts, the MJCF and OpenSim actuators,
over several designs including ones no catalogue motor fits; the choice checked against a hand
sizing from the catalogue file; exports that carry an unfit joint say so in the file and on
the terminal."""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from helpers_model import CATALOGUE

from app import Design, evaluate
from app.core.errors import InputError
from app.core.paths import example
from app.io.report import report
from app.studies.movements import paper_movements
from app.studies.sizing import motor_verdict

MOTORS = ("R2", "R3", "R4", "R5")
ACTUATORS = json.loads(CATALOGUE.read_text())["actuators"]
MARGIN = 1.25  # the sizing margin (app.studies.sizing.DEFAULT_MARGIN), typed in


def _designs() -> dict[str, Design]:
    return {
        "paper": Design.paper(),
        "long arm, heavy forearm": Design.paper().replace(l4=350.0, m2=1.5),  # R2: none fits
        "paper with a 1.5 kg tool": Design.paper().replace(payload_kg=1.5),  # R2: none fits
        "realistic device": Design.load(example("realistic.json")),
        "a 3 kg tool": Design.paper().replace(payload_kg=3.0),
    }


def _hand_choice(design: Design, duration_s: float = 5.0, profile: str = "linear") -> dict:
    """The verdict by hand: needs from evaluate over Mov 1-3 (balanced for holding, required =
    balanced + inertial for peak and, by the trapezoid rule over time, RMS), then the lightest
    (then weakest) catalogue model of the file that covers each pair R2-R3, R4-R5 with the
    margin, else each joint alone, else None."""
    req, bal, vel, sq, total = [], [], [], 0.0, 0.0
    for m in paper_movements(duration_s=duration_s, profile_kind=profile).values():
        ev = evaluate(design, m.dtheta_rad, m.velocity_rad_s, m.acceleration_rad_s2)
        req.append(ev.required)
        bal.append(ev.balanced)
        vel.append(m.velocity_rad_s)
        sq = sq + np.trapezoid(ev.required**2, m.t_s, axis=0)
        total += m.t_s[-1] - m.t_s[0]
    req, bal, vel = np.vstack(req), np.vstack(bal), np.vstack(vel)
    need = {}
    for j in MOTORS:
        i = int(j[1])
        need[j] = (
            np.abs(bal[:, i]).max(),
            np.abs(req[:, i]).max(),
            np.sqrt(sq[i] / total),
            np.abs(vel[:, i]).max(),
        )

    def covers(a, j) -> bool:
        hold, peak, rms, speed = need[j]
        cont, pk = a["continuous_torque_nm"], a["peak_torque_nm"]
        w = a["max_speed_rpm"] * 2 * np.pi / 60
        return hold * MARGIN <= cont and peak * MARGIN <= pk and rms * MARGIN <= cont and speed <= w

    order = sorted(ACTUATORS, key=lambda a: (a["mass_kg"], a["continuous_torque_nm"]))
    out = {}
    for pair in (("R2", "R3"), ("R4", "R5")):
        both = next((a["model"] for a in order if all(covers(a, j) for j in pair)), None)
        for j in pair:
            out[j] = both or next((a["model"] for a in order if covers(a, j)), None)
    return out


def _strongest() -> str:
    return max(ACTUATORS, key=lambda a: a["continuous_torque_nm"])["model"]


def _model_of(effort: float, speed: float) -> str:
    (a,) = [
        a["model"] for a in ACTUATORS
        if a["peak_torque_nm"] == effort
        and a["max_speed_rpm"] * 2 * np.pi / 60 == pytest.approx(speed, rel=1e-15)
    ]  # fmt: skip
    return a


@pytest.mark.parametrize("name", list(_designs()))
def test_one_motor_per_joint_in_report_duty_urdf_mjcf_and_osim(name):
    from app.export.mjcf import mjcf_xml
    from app.export.osim import osim_xml
    from app.export.urdf import urdf_xml

    design = _designs()[name]
    hand = _hand_choice(design)
    carried = {j: hand[j] or _strongest() for j in MOTORS}  # the strongest where none fits
    rep = report(design)
    assert {j: m["actuator"] for j, m in rep["motors"]["joints"].items()} == hand
    assert {j: m["actuator"] for j, m in rep["duty"]["joints"].items()} == carried
    assert {j: m["fits"] for j, m in rep["duty"]["joints"].items()} == {
        j: hand[j] is not None for j in MOTORS
    }
    assert rep["motors"]["all_fit"] == all(hand.values())
    urdf = ET.fromstring(urdf_xml(design))
    efforts = {}
    for joint in urdf.iter("joint"):
        if joint.get("name") in MOTORS:
            lim = joint.find("limit")
            efforts[joint.get("name")] = _model_of(
                float(lim.get("effort")), float(lim.get("velocity"))
            )
    assert efforts == carried
    mjcf = ET.fromstring(mjcf_xml(design, meshes=False))
    motors = {m.get("joint"): float(m.get("forcerange").split()[1]) for m in mjcf.iter("motor")}
    by_peak = {a["peak_torque_nm"]: a["model"] for a in ACTUATORS}
    assert {j: by_peak[v] for j, v in motors.items()} == carried
    # each export says which motors it carries, and which joint none fits, in a comment
    for text in (urdf_xml(design), mjcf_xml(design, meshes=False), osim_xml(design, meshes=False)):
        assert ", ".join(f"{j} {carried[j]}" for j in MOTORS) in text
        unfit = [j for j in MOTORS if hand[j] is None]
        assert ("WARNING" in text) == bool(unfit)
        for j in unfit:
            assert f"{j}: no catalogue motor fits" in text


def test_a_design_no_motor_fits_is_one_the_hand_sizing_also_refuses():
    # not a test that cannot fail: the list above must hold designs of both kinds
    fits = {name: all(_hand_choice(d).values()) for name, d in _designs().items()}
    assert fits["paper"] and not fits["long arm, heavy forearm"]
    assert not fits["paper with a 1.5 kg tool"]


def test_the_paper_gets_the_papers_motors():
    """Sect. 4.3: FLA-14A-100FB at R2-R3, FLA-11A-50FB at R4-R5."""
    v = motor_verdict(Design.paper())
    assert {j: x.actuator.model for j, x in v.joints.items()} == {
        "R2": "FLA-14A-100FB", "R3": "FLA-14A-100FB", "R4": "FLA-11A-50FB", "R5": "FLA-11A-50FB"
    }  # fmt: skip
    assert v.all_fit and not v.warnings()


def test_none_fits_says_by_how_much():
    d = Design.paper().replace(l4=350.0, m2=1.5)
    v = motor_verdict(d)
    r2 = v.joints["R2"]
    assert not r2.fits and r2.chosen.model == _strongest()
    hold = np.abs(
        np.vstack([evaluate(d, m.dtheta_rad).balanced for m in paper_movements().values()])[:, 2]
    ).max()
    # the hold need x the margin against the strongest's continuous rating, in words
    rating = max(a["continuous_torque_nm"] for a in ACTUATORS)
    assert f"{hold:.3g} N*m x1.25 = {hold * MARGIN:.3g} N*m" in r2.shortfall()
    assert f"{hold * MARGIN / rating:.0%} of it" in r2.shortfall()
    assert r2.shortfall(typeset=True) == r2.shortfall().replace("N*m", "N·m").replace(
        " x1.25", " ×1.25"
    )
    assert v.warnings() == [r2.shortfall() + f"; {_strongest()} is used"]


def test_the_sizing_reads_the_tasks_duration():
    # a 3 kg tool moved in 0.4 s: the inertial torque enters the peak and RMS needs
    d = Design.paper().replace(payload_kg=3.0)
    slow = report(d, duration_s=5.0, profile_kind="minimum-jerk")  # the same poses, slower
    fast = report(d, duration_s=0.4, profile_kind="minimum-jerk")
    for j in MOTORS:
        s, f = slow["motors"]["joints"][j], fast["motors"]["joints"][j]
        assert s["peak_nmm"] == pytest.approx(f["peak_nmm"], rel=1e-12)  # holding: no time
        assert f["peak_required_nmm"] == pytest.approx(fast["duty"]["joints"][j]["peak_nmm"])
    assert fast["motors"]["joints"]["R5"]["peak_required_nmm"] > (
        1.05 * slow["motors"]["joints"]["R5"]["peak_required_nmm"]
    )
    assert {j: m["actuator"] for j, m in fast["motors"]["joints"].items()} == _hand_choice(
        d, 0.4, "minimum-jerk"
    )


def test_a_margin_below_one_is_refused():
    with pytest.raises(InputError, match="margin = 0.5 is invalid: expected a number >= 1"):
        motor_verdict(Design.paper(), margin=0.5)


def test_export_commands_warn_on_the_terminal_and_in_the_file(tmp_path):
    path = tmp_path / "d.json"
    path.write_text(json.dumps({"l4": 350, "m2": 1.5}))
    for cmd, name in (("mjcf", "exoskeleton.xml"), ("urdf", "exoskeleton_mannequin.urdf")):
        out_dir = tmp_path / cmd
        extra = ["--no-meshes"] if cmd == "mjcf" else []
        proc = subprocess.run(
            [sys.executable, "-m", "app", cmd, "--design", str(path), "--out", str(out_dir),
             *extra],
            capture_output=True, text=True, timeout=300, check=True,
        )  # fmt: skip
        warnings = [ln for ln in proc.stderr.splitlines() if ln.startswith("warning: ")]
        assert len(warnings) == 1 and "R2: no catalogue motor fits" in warnings[0]
        text = (out_dir / name).read_text()
        assert "<!-- Motors" in text and "WARNING: R2: no catalogue motor fits" in text
    proc = subprocess.run(
        [sys.executable, "-m", "app", "mjcf", "--out", str(tmp_path / "paper"), "--no-meshes"],
        capture_output=True, text=True, timeout=300, check=True,
    )  # fmt: skip
    assert "warning" not in proc.stderr
    rep = json.loads(
        subprocess.run(
            [sys.executable, "-m", "app", "report", "--design", str(path), "--json"],
            capture_output=True, text=True, timeout=300, check=True,
        ).stdout
    )  # fmt: skip
    assert rep["motors"]["joints"]["R2"]["actuator"] is None
    assert rep["duty"]["joints"]["R2"]["actuator"] == _strongest()
