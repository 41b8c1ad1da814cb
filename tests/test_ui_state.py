"""The browser prototype's state transitions, without a browser or a server."""

from __future__ import annotations

import numpy as np
import pytest

from app import Design
from app.core.errors import InputError
from app.design.body import PRESETS, body_height_m, fit_to_body, preset, segments_for_body
from app.ui.state import PrototypeState


@pytest.fixture
def state() -> PrototypeState:
    return PrototypeState(design=Design.paper())


def test_joint_change_is_clipped_to_the_permitted_range(state):
    # R4 first, so that R5 at its Table 2 end is a wearable elbow (at most 150 deg bent)
    s = state.with_joint(4, -10.0).with_joint(5, -500.0)
    assert s.dtheta_deg[5] == Design.paper().dtheta_min_deg[5]
    s = s.with_joint(0, 12.5)
    assert s.dtheta_deg == (12.5, 0, 0, 0, -10.0, -140.0)
    assert s.revision == state.revision + 3


def test_invalid_spring_keeps_the_last_valid_design_and_says_why(state):
    good = state.with_design_values("springs", d04=40.0)
    bad = good.with_design_values("springs", d04=200.0)
    assert bad.design == good.design  # nothing changed in the model
    msg = bad.messages["springs"]
    assert "d04" in msg and "200" in msg and "sqrt(b4^2 + c4^2)" in msg and "40" in msg
    # readouts of the bad state equal those of the last valid one
    np.testing.assert_array_equal(bad.evaluation().balanced, good.evaluation().balanced)
    # a later valid change clears the message
    assert "springs" not in bad.with_design_values("springs", d04=45.0).messages


def test_zfl_switch_zeroes_free_lengths_and_restores_them(state):
    s = state.with_design_values("springs", d01=25.0).with_zfl(True)
    assert (s.design.d01, s.design.d04, s.design.d05) == (0.0, 0.0, 0.0)
    # ZFL balances R1 exactly, whatever the pose
    s = s.with_joint(1, -30.0)
    assert abs(s.evaluation().balanced[0, 1]) < 1e-12
    back = s.with_zfl(False)
    assert (back.design.d01, back.design.d04, back.design.d05) == (25.0, 50.0, 35.0)


def test_body_scaling_reproduces_the_paper_subject_and_scales_torques(state):
    same = state.with_body(80.0, 1.8)
    assert same.design == state.design
    heavy = state.with_body(120.0, 1.8)
    # masses x1.5 at the same lengths: R1 holding torque x1.5 (Eq. 20 is linear in m)
    np.testing.assert_allclose(
        heavy.evaluation().holding[0, 1], 1.5 * state.evaluation().holding[0, 1], rtol=1e-12
    )
    bad = state.with_body(500.0, 1.8)
    assert bad.design == state.design and "500" in bad.messages["body"]


def test_segments_for_body_follow_height_and_mass():
    seg = segments_for_body(60.0, 1.62)
    assert seg["m1"] == pytest.approx(2.1 * 60 / 80)
    assert seg["l4"] == pytest.approx(307 * 1.62 / 1.8)


def test_a_preset_refits_the_device_and_the_springs_by_the_stated_rule():
    p = PRESETS["female_p5"]  # 48 kg, 1.52 m
    d = fit_to_body(Design.paper(), p.body_mass_kg, p.height_m)
    hs = 1.52 / 1.8
    # typed in from app/design/body.py's rule: masses by Dempster's fractions, lengths by height
    expected = dict(m1=2.1 * 0.6, m2=1.2 * 0.6, l1=121 * hs, r1=125 * hs, r2=75 * hs, r3=95 * hs)
    expected |= dict(l4=307 * hs, l5=225 * hs, b1=60.5 * hs, b4=0.44 * 307 * hs)
    expected |= dict(b5=0.425 * 225 * hs, c1=30, c4=30, c5=30, d01=20, d04=50, d05=35)
    for key, value in expected.items():
        assert getattr(d, key) == pytest.approx(value, rel=1e-12), key
    assert body_height_m(d) == pytest.approx(1.52, rel=1e-12)
    # back to the paper's man: the paper's design again (to rounding, a few ulp)
    back = fit_to_body(d, 80.0, 1.8)
    for key, value in Design.paper().to_dict().items():
        if isinstance(value, float):
            assert getattr(back, key) == pytest.approx(value, rel=1e-14), key


def test_body_changes_in_the_browser_refit_the_design_they_started_from(state):
    # the browser keeps the design before the first body change, so a round trip is exact
    woman = state.with_body(48.0, 1.52)
    assert woman.design == fit_to_body(Design.paper(), 48.0, 1.52)
    assert woman.with_body(80.0, 1.8).design == Design.paper()
    # a design change in between becomes the new starting point
    edited = woman.with_design_values("springs", d04=45.0)
    assert edited.with_body(80.0, 1.8).design == fit_to_body(edited.design, 80.0, 1.8)


def test_bodies_outside_the_adult_range_are_refused_with_the_range():
    with pytest.raises(InputError, match=r"body mass = 30.0 is invalid: expected 40 to 140 kg"):
        fit_to_body(Design.paper(), 30.0, 1.7)
    with pytest.raises(InputError, match=r"height = 2.5 is invalid: expected 1.4 to 2.1 m"):
        fit_to_body(Design.paper(), 70.0, 2.5)
    with pytest.raises(InputError, match=r"'female_p5', 'male_p50', 'male_p95'"):
        preset("child")


def test_pose_playback_state_gives_the_notes_test_vector(state):
    # Mov 3's end pose: the holding torques of the model notes (typed in, N*mm, no springs),
    # reached through the state's own pose transition (clipping included)
    pose = (0.0, -15.0, -5.0, 15.0, -45.0, -100.0)
    s = state.with_pose(pose)
    assert s.dtheta_deg == pose
    expected_nmm = [0.0, -2357.39, 1759.03, -454.54, -5643.42, 169.72]
    np.testing.assert_allclose(s.evaluation().holding[0] * 1e3, expected_nmm, rtol=0, atol=0.01)
    # a pose beyond the limits is clipped onto them, not refused
    assert state.with_pose((0, 0, 0, 0, 90.0, -150.0)).dtheta_deg[4:] == (75.0, -140.0)
