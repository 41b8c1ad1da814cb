"""The Wearer tab in headless Chromium: opened like a user does, its numbers read back from the
page equal an independent call of app.wearer.wearer_report for the pose set with the sliders."""

from __future__ import annotations

import numpy as np
import pytest

from app import Design
from app.wearer import wearer_report

pytestmark = pytest.mark.browser

POSE = (5.0, -10.0, 20.0, 15.0, -30.0, -60.0)


def _num(text: str) -> float:
    return float(text.replace("°", " ").split()[0])


def test_wearer_tab_shows_wearer_report(exo, proto):
    exo.set_joints(POSE)
    assert proto.state.dtheta_deg == POSE  # wearable: the sliders took every value
    proto.wearer.wait()
    exo.tab("Wearer")
    doc = wearer_report(Design.paper(), np.radians(POSE))
    unassisted = doc["shoulder_moment_nmm"]["unassisted"][0]
    shown = exo.wait_text("wearer-shoulder-unassisted", f"{unassisted:.0f} N·mm")
    assert _num(shown) == pytest.approx(unassisted, abs=0.5 + 1e-6)
    mis = _num(exo.text("wearer-misalignment-mm"))
    assert mis == pytest.approx(doc["misalignment_mm"][0], abs=0.05 + 1e-9)
    assert _num(exo.text("wearer-elbow-deg")) == pytest.approx(
        doc["elbow_flexion_deg"][0], abs=0.5 + 1e-9
    )
    kpa = _num(exo.text("wearer-upper_arm-pressure"))
    assert kpa == pytest.approx(doc["cuffs"]["upper_arm"]["pressure_kpa"][0], abs=0.05 + 1e-9)
    relief = doc["relief"]["shoulder_springs_only"]["mean_pct"]
    assert exo.text("wearer-relief-shoulder") == (
        f"The springs take {relief:.0f}% of the effort off the shoulder."
    )


def test_wearer_tab_draws_the_muscle_chart(exo, proto):
    """The bar chart's figures read back from the page equal an independent call of
    app.wearer.muscles for the pose set with the sliders (the muscles extra installed)."""
    pytest.importorskip("myo_sim", reason="the optional muscles extra (myo-sim) is not installed")
    from app.wearer.muscles import muscles

    exo.set_joints(POSE)
    proto.wearer.wait()
    exo.tab("Wearer")
    res = muscles(Design.paper(), np.radians(POSE))
    for group, testid in (("deltoid middle", "deltoid-middle"), ("rotator cuff", "rotator-cuff")):
        for case in ("unassisted", "springs_only", "motors_on"):
            want = 100 * res.group_activation(case)[group][0]
            shown = exo.wait_text(f"muscle-{testid}-{case}", f"{want:.1f}%", timeout_s=30)
            assert float(shown.rstrip("%")) == pytest.approx(want, abs=0.051)
    assert "less with the springs" in exo.text("wearer-muscles-less")
