"""The A/B readouts in words (issue 29), on typed-in numbers: the change in size is the headline,
a sign change is said, differences are those of the numbers shown, design keys carry their unit
and precision, and A has a colour of its own."""

from __future__ import annotations

import re

import numpy as np
import pytest

from app import Design, evaluate
from app.ui.colours import A_HEX, A_RGB
from app.ui.readouts.compare import (
    ab_table,
    changed_words,
    design_value_text,
    points_change,
    size_change,
    size_change_words,
)
from app.ui.readouts.movements import movement_maxima_html

JOINTS = ("R0", "R1", "R2", "R3", "R4", "R5")


def test_a_reversed_torque_reads_as_its_change_in_size_and_says_it_reversed():
    # the example: +187 -> -197 N*mm is 5% larger (197 / 187 = 1.053), not -384
    assert size_change_words("R4 motor", 187.0, -197.0) == (
        "R4 motor: +187 → −197 N·mm, 5% larger, direction reversed"
    )
    assert size_change(187.0, -197.0) == (10.0, pytest.approx(100 * 10 / 187), True)
    assert size_change_words("R5 motor", 162.0, 81.0) == "R5 motor: +162 → +81 N·mm, 50% smaller"
    assert size_change_words("R2 motor", -40.2, -39.8) == "R2 motor: −40 → −40 N·mm, the same size"
    assert size_change_words("R3 motor", 0.3, 12.0) == "R3 motor: 0 → +12 N·mm, +12 N·mm from 0"
    assert (
        size_change_words("R4 motor", 400.0, 402.0) == "R4 motor: +400 → +402 N·mm, under 1% larger"
    )


def test_differences_are_those_of_the_displayed_numbers():
    # 186.6 shows 187 and 91.4 shows 91: the change reads -96 (187 - 91), not the raw -95.2
    assert size_change(186.6, 91.4)[0] == -96.0
    # 6.4% shows 6% and 6.6% shows 7%: +1 pt, not the raw +0.2 that printed "+0 pt"
    assert points_change(6.4, 6.6) == "+1 pt"
    assert points_change(7.0, 7.0) == "0 pt"
    assert points_change(12.6, 9.4) == "−4 pt"


def test_design_values_carry_their_unit_and_precision_and_none_its_meaning():
    assert design_value_text("b4", 276.29999999999995) == "276.3 mm"
    assert design_value_text("k1", None) == "synthesised"
    assert design_value_text("k1", 4.4722823175072115) == "4.472 N/mm"
    assert design_value_text("m1", 3.0) == "3.00 kg"
    assert design_value_text("a4_frac", 0.44) == "0.440"
    assert design_value_text("part4", None) == "idealised (no part)"
    assert design_value_text("part4", "EXT-0450-3200") == "EXT-0450-3200"
    assert design_value_text("link1_com_mm", None) == "l1 / 2"
    assert design_value_text("motor_masses", True) == "on"
    assert design_value_text("theta0_deg", [0.0, -30.0, 0.0, 0.0, 106.0, 90.0]) == (
        "[0.0, −30.0, 0.0, 0.0, 106.0, 90.0] deg"
    )
    changed = {
        "b4": {"A": 135.08, "B": 276.29999999999995},
        "k1": {"A": None, "B": 4.4722823175072115},
    }
    assert changed_words(changed) == "b4 135.1 → 276.3 mm, k1 synthesised → 4.472 N/mm"
    assert changed_words({}) == "none (B = A)"


def _typed_comparison() -> dict:
    """A comparison dict as app.studies.compare.compare makes it, with typed-in numbers."""
    zero = dict.fromkeys(JOINTS, 0.0)
    a = {
        "holding_nmm": {**zero, "R4": 3000.0},
        "balanced_nmm": {**zero, "R2": 186.6, "R4": 187.0, "R5": 50.0},
        "motor_use_pct": {"R2": 6.4, "R3": 0.0, "R4": 10.0, "R5": 3.0},
        "spring_share_pct": 93.4,
    }
    b = {
        "holding_nmm": {**zero, "R4": 3000.2},  # the same once rounded: one folded line
        "balanced_nmm": {**zero, "R2": 91.4, "R4": -197.0, "R5": 50.0},
        "motor_use_pct": {"R2": 6.6, "R3": 0.0, "R4": 10.4, "R5": 3.0},
        "spring_share_pct": 92.6,
    }
    return {
        "at_pose": {"A": a, "B": b},
        "changed_keys": {"k1": {"A": None, "B": 4.4722823175072115}},
    }


def _cell(html: str, testid: str) -> str:
    m = re.search(rf"data-testid=\"{testid}\"[^>]*>([^<]*)<", html)
    assert m, testid
    return m.group(1)


def test_the_ab_table_heads_with_the_change_in_size_in_words():
    html = ab_table(_typed_comparison())
    # the headline: each motor in words, green where B's is smaller, red where larger
    assert _cell(html, "ab-words-R4") == "R4 motor: +187 → −197 N·mm, 5% larger, direction reversed"
    assert _cell(html, "ab-words-R2") == "R2 motor: +187 → +91 N·mm, 51% smaller"  # 96 / 187
    assert _cell(html, "ab-words-R5") == "R5 motor: +50 → +50 N·mm, the same size"
    assert 'data-testid="ab-words-R4" data-change="10" style="color:#e03131"' in html
    assert 'data-testid="ab-words-R2" data-change="-96" style="color:#2f9e44"' in html
    # the table's last column is |B| - |A| of the numbers shown, with the reversal marked
    assert _cell(html, "ab-size-balanced-R2") == "-96"
    assert _cell(html, "ab-size-balanced-R4").startswith("+10")
    assert "⇄" in html.split('data-testid="ab-size-balanced-R4"')[1].split("</td>")[0]
    assert "⇄" not in html.split('data-testid="ab-size-balanced-R2"')[1].split("</td>")[0]
    assert _cell(html, "ab-diff-use-R2") == "+1 pt" and _cell(html, "ab-diff-use-R4") == "0 pt"
    assert _cell(html, "ab-diff-share") == "0 pt"  # 93.4 and 92.6 both show 93% (raw: -0.8)
    assert 'data-testid="ab-holding-same"' in html  # 3000.0 and 3000.2 both show 3000
    assert "Changed from A: k1 synthesised → 4.472 N/mm." in html
    assert f'<th style="color:{A_HEX}">A</th>' in html and "B − A" not in html


def test_the_movements_figures_compare_with_a_when_a_is_kept():
    ev = evaluate(Design.paper(), np.zeros((1, 6)))
    figures = {"M1h": 1000.4, "M4b": 435.4, "M5b": 91.4}
    paper = {"M1h": 1000.0, "M4b": 435.0, "M5b": 90.0}
    a = {"M1h": 1000.4, "M4b": 400.6, "M5b": 186.6}
    against_paper = movement_maxima_html(ev, figures, paper, "Mov 1")
    assert "paper (Sect. 4.3)" in against_paper and "data-against" not in against_paper
    html = movement_maxima_html(ev, figures, paper, "Mov 1", figures_a=a)
    assert "data-against='A'" in html and "paper (Sect. 4.3)" not in html

    def cell(testid: str) -> str:
        return re.search(rf"data-testid='{testid}'[^>]*>([^<]*)<", html).group(1)

    assert (cell("a-max-M4b"), cell("paper-max-M4b")) == ("401", "435")
    assert cell("ab-size-M4b") == "+34 (+8%)"  # 435 - 401 = 34, 34 / 401 = 8.5%
    assert cell("ab-size-M5b") == "-96 (−51%)"  # 91 - 187, from the numbers shown
    assert cell("ab-size-M1h") == "0 (+0%)"
    assert f"color:{A_HEX}" in html


def test_a_has_a_colour_of_its_own():
    from app.ui.panels.movements import BALANCED_RGB, HOLDING_RGB, INERTIAL_RGB, REQUIRED_RGB
    from app.ui.scene import GHOST_RGB

    assert GHOST_RGB == A_RGB and "#{:02x}{:02x}{:02x}".format(*A_RGB) == A_HEX
    others = (HOLDING_RGB, BALANCED_RGB, INERTIAL_RGB, REQUIRED_RGB, "#e03131")
    rgb = [tuple(int(h[i : i + 2], 16) for i in (1, 3, 5)) for h in others]
    # far from every line of the charts: more than 100 (of 441) apart in RGB
    assert min(np.linalg.norm(np.subtract(A_RGB, c)) for c in rgb) > 100
