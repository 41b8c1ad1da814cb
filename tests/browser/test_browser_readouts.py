"""The page, driven in headless Chromium, shows what the model computes (issue 4, "Done when").

Every expected number comes from an independent call of ``evaluate`` for the state the test
put the page in; cells are compared to the display's rounding (whole N*mm: +-0.5).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from exo_page import JOINT_LABELS, NMM_TOL, expected_springs, expected_torques_nmm

from app import Design, evaluate
from app.design.body import segments_for_body
from app.studies.movements import paper_movements

pytestmark = pytest.mark.browser

PAPER = Design.paper()
POSE = (5.0, -10.0, 20.0, 15.0, -30.0, -60.0)  # a pose where every joint carries load


def test_initial_readouts_equal_evaluate(exo):
    exo.wait_torques(expected_torques_nmm(PAPER, np.zeros(6)))
    shown = exo.cells()
    for k, v in expected_springs(PAPER, np.zeros(6)).items():
        assert shown[k] == v, k


def test_joint_slider_readouts_equal_evaluate(exo):
    exo.tab("Pose")
    exo.fill(JOINT_LABELS[4], -10)  # with R5 at 0 the elbow is bent 6 deg (wearable)
    exo.wait_torques(expected_torques_nmm(PAPER, (0, 0, 0, 0, -10, 0)))
    exo.set_joints(POSE)
    exo.wait_torques(expected_torques_nmm(PAPER, POSE))
    shown = exo.cells()
    for k, v in expected_springs(PAPER, POSE).items():
        assert shown[k] == v, k
    # the change must be visible: R4's holding torque moved by far more than the rounding
    assert (
        abs(
            exo.torques_nmm()["holding-R4"] - expected_torques_nmm(PAPER, np.zeros(6))["holding-R4"]
        )
        > 100
    )


def test_spring_slider_readouts_equal_evaluate(exo):
    exo.set_joints(POSE)
    exo.tab("Springs")
    exo.fill("b4 · along arm, mm", 150)
    design = PAPER.replace(b4=150.0)
    exo.wait_torques(expected_torques_nmm(design, POSE))
    shown = exo.cells()
    for k, v in expected_springs(design, POSE).items():
        assert shown[k] == v, k
    assert (
        shown["k-R4"] != expected_springs(PAPER, POSE)["k-R4"]
    )  # the stiffness was re-synthesised


@pytest.mark.parametrize(
    ("label", "value", "design"),
    [
        ("m1 · upper arm mass, kg", 3.0, PAPER.replace(m1=3.0)),
        ("Body mass, kg", 60.0, PAPER.replace(**segments_for_body(60.0, 1.8))),
    ],
    ids=["m1", "body-mass"],
)
def test_body_slider_readouts_equal_evaluate(exo, label, value, design):
    exo.set_joints(POSE)
    exo.tab("Body")
    exo.fill(label, value)
    exo.wait_torques(expected_torques_nmm(design, POSE))
    assert exo.torques_nmm()["holding-R4"] != pytest.approx(
        expected_torques_nmm(PAPER, POSE)["holding-R4"], abs=5
    )


def test_invalid_spring_shows_message_and_keeps_last_valid_readouts(exo):
    exo.set_joints(POSE)
    exo.wait_torques(expected_torques_nmm(PAPER, POSE))
    before = exo.cells()
    exo.tab("Springs")
    exo.fill("d01 · free length, mm", 150)  # >= sqrt(b1^2 + c1^2) = 67.5 mm: no spring fits
    message = exo.wait_text("springs-error-R1", "d01")
    assert "150" in message and "67.5" in message, message
    assert "Keeping the last valid value, d01 = 20" in message, message
    assert exo.cells() == before
    exo.wait_torques(expected_torques_nmm(PAPER, POSE))
    assert "NaN" not in exo.panel_text()
    # a valid value clears the message and is used
    exo.fill("d01 · free length, mm", 30)
    exo.page.wait_for_function(
        "() => !document.querySelector('[data-testid=\"springs-error-R1\"]').textContent.trim()"
    )
    exo.wait_torques(expected_torques_nmm(PAPER.replace(d01=30.0), POSE))


def _upload_design(exo, name: str, content: bytes) -> None:
    exo.tab("Files")
    exo.page.locator('input[type="file"][accept="application/json"]').set_input_files(
        files=[{"name": name, "mimeType": "application/json", "buffer": content}]
    )


BAD_DESIGNS = (
    # (file content, what the message must say)
    (json.dumps({**PAPER.to_dict(), "d01": 150.0}), "d01 = 150.0 is invalid"),
    ("{not json", "expected valid JSON"),
    (json.dumps({**PAPER.to_dict(), "m1": -3}), "m1 = -3.0 is invalid"),
    (b"\xff\xfe\x00bin", "not a UTF-8 text file"),
)


def test_invalid_design_upload_changes_nothing_and_says_why(exo):
    exo.set_joints(POSE)
    exo.wait_torques(expected_torques_nmm(PAPER, POSE))
    before = exo.cells()
    for n, (content, why) in enumerate(BAD_DESIGNS):
        name = f"bad-design-{n}.json"
        data = content if isinstance(content, bytes) else content.encode()
        _upload_design(exo, name, data)
        message = exo.wait_text("files-error", name)
        assert why in message and "othing was changed" in message, message
        assert exo.cells() == before
    exo.tab("Pose")  # the pose was kept too (a valid upload resets it)
    assert [exo.number_box(lbl).input_value() for lbl in JOINT_LABELS] == [f"{v:g}" for v in POSE]


def test_valid_design_upload_is_used(exo):
    """The counterpart of the test above: the upload path does change the design when valid."""
    exo.set_joints(POSE)
    design = PAPER.replace(m1=3.0)
    _upload_design(exo, "heavier-arm.json", design.to_json().encode())
    exo.wait_text("files-error", "Loaded design heavier-arm.json")
    exo.wait_torques(expected_torques_nmm(design, np.zeros(6)))  # an upload resets the pose


def test_playing_mov3_ends_at_its_end_pose_with_its_torques(exo):
    mov3 = paper_movements()["mov3"]
    end = mov3.dtheta_deg[-1]
    assert tuple(end) == (0.0, -15.0, -5.0, 15.0, -45.0, -100.0)
    exo.tab("Movements")
    time_box = exo.number_box("Time, s")
    assert time_box.input_value() == "0"
    exo.page.get_by_role("button", name="Play", exact=True).click()
    t_end = float(mov3.t_s[-1])
    exo.wait_number_at_least("Time, s", t_end, timeout_s=t_end + 30)
    exo.wait_torques(expected_torques_nmm(PAPER, end))
    # the maxima beside the charts are those of the whole movement
    ev = evaluate(PAPER, mov3.dtheta_rad)
    for j in (1, 2, 3, 4, 5):
        shown = float(exo.text(f"mov-max-R{j}"))
        assert shown == pytest.approx(np.abs(ev.balanced[:, j]).max() * 1e3, abs=NMM_TOL)
    exo.tab("Pose")
    assert [float(exo.number_box(lbl).input_value()) for lbl in JOINT_LABELS] == list(end)
