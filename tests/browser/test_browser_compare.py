"""A/B in the page (issue 11, "Must show"): keep the design as A with its button, change a spring
of B with its slider; the A and B cells equal two independent ``evaluate`` calls, and the
change in size |B| - |A| those of the numbers shown (issue 29)."""

from __future__ import annotations

import numpy as np
import pytest

from app import Design, evaluate

pytestmark = pytest.mark.browser

POSE = (5.0, -10.0, 20.0, 15.0, -30.0, -60.0)
JOINTS = ("R0", "R1", "R2", "R3", "R4", "R5")


def _expected(a: Design, b: Design) -> dict[str, float]:
    ea, eb = evaluate(a, np.radians(POSE)), evaluate(b, np.radians(POSE))
    out = {}
    for i, j in enumerate(JOINTS):
        for kind in ("holding", "balanced"):
            va, vb = getattr(ea, kind)[0, i] * 1e3, getattr(eb, kind)[0, i] * 1e3
            out[f"ab-A-{kind}-{j}"], out[f"ab-B-{kind}-{j}"] = va, vb
            out[f"ab-size-{kind}-{j}"] = abs(round(vb)) - abs(round(va))
    return out


def test_ab_readouts_equal_two_evaluate_calls(exo, proto):
    exo.set_joints(POSE)
    exo.tab("Compare A/B")
    rev = exo.revision()
    exo.page.get_by_role("button", name="Keep this design as A").click()
    exo.page.wait_for_function(
        "r => +document.querySelector('[data-testid=\"status\"]').dataset.revision > r", arg=rev
    )
    exo.tab("Springs")
    exo.fill("d04 · free length, mm", 40)
    exo.fill("b4 · along arm, mm", 150)
    exo.tab("Body")
    exo.fill("m1 · upper arm mass, kg", 3.0)  # a heavier arm: the holding torques differ too
    a, b = Design.paper(), Design.paper().replace(d04=40.0, b4=150.0, m1=3.0)
    exo.tab("Compare A/B")
    exo.wait_torques(_expected(a, b))
    assert "d04 50.0 → 40.0 mm" in exo.text("ab-changed")
    r4 = exo.text("ab-words-R4")  # the headline, in words: R4's motor from A to B, size first
    assert r4.startswith("R4 motor: ") and ("larger" in r4 or "smaller" in r4), r4
    # B is the live design: the main table agrees with B
    ev_b = evaluate(b, np.radians(POSE))
    assert float(exo.text("balanced-R4")) == pytest.approx(ev_b.balanced[0, 4] * 1e3, abs=0.5)
    assert proto.scene.ghost is not None


def test_same_body_folds_the_equal_holding_rows(exo):
    exo.tab("Compare A/B")
    exo.page.get_by_role("button", name="Keep this design as A").click()
    exo.tab("Springs")
    exo.fill("d04 · free length, mm", 40)
    exo.tab("Compare A/B")
    exo.wait_text("ab-holding-same", "the same for A and B")
    ea = evaluate(Design.paper(), np.zeros(6))
    eb = evaluate(Design.paper().replace(d04=40.0), np.zeros(6))
    exo.wait_torques(
        {
            "ab-A-balanced-R4": ea.balanced[0, 4] * 1e3,
            "ab-B-balanced-R4": eb.balanced[0, 4] * 1e3,
            "ab-size-balanced-R4": abs(round(eb.balanced[0, 4] * 1e3))
            - abs(round(ea.balanced[0, 4] * 1e3)),
        }
    )
