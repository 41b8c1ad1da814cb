"""A/B comparison: each side equals its own independent ``evaluate``; the difference is B - A."""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest

from app import Design, evaluate
from app.studies.compare import compare, comparison_csv, comparison_json

A = Design.paper()
B = A.replace(d04=40.0, m1=2.5)
POSE = np.radians([0, -10, 30, 20, -40, -80])


def test_each_side_equals_evaluate_and_diff_is_b_minus_a():
    c = compare(A, B, POSE)
    ea, eb = evaluate(A, POSE), evaluate(B, POSE)
    for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
        a = c["at_pose"]["A"]["balanced_nmm"][j]
        b = c["at_pose"]["B"]["balanced_nmm"][j]
        assert a == pytest.approx(ea.balanced[0, i] * 1e3, abs=1e-9)
        assert b == pytest.approx(eb.balanced[0, i] * 1e3, abs=1e-9)
        assert c["at_pose"]["diff"]["balanced_nmm"][j] == pytest.approx(b - a, abs=1e-9)
    assert set(c["changed_keys"]) == {"d04", "m1"}
    # over the movements: B's peak motor torque at R4 on Mov 3, against evaluate of Mov 3
    from app.studies.movements import paper_movements

    mov3 = paper_movements()["mov3"]
    peak = np.abs(evaluate(B, mov3.dtheta_rad).balanced[:, 4]).max() * 1e3
    assert c["movement_max_balanced_nmm"]["B"]["mov3"]["R4"] == pytest.approx(peak, abs=1e-9)


def test_same_design_has_zero_difference_and_files_round_trip():
    c = compare(A, A, POSE, movements=False)
    assert all(v == 0 for v in c["at_pose"]["diff"]["holding_nmm"].values())
    assert json.loads(comparison_json(c))["at_pose"]["A"] == c["at_pose"]["A"]
    c = compare(A, B, POSE)
    rows = list(csv.DictReader(io.StringIO(comparison_csv(c))))
    r = next(
        r
        for r in rows
        if r["quantity"] == "balanced_nmm"
        and r["joint"] == "R4"
        and r["section"].startswith("pose")
    )
    assert float(r["B_minus_A"]) == pytest.approx(float(r["B"]) - float(r["A"]), abs=1e-3)
    assert any(r["section"] == "design" and r["quantity"] == "d04" for r in rows)


# ---- issue 29: the change in size is the headline -----------------------------------------------
def test_magnitude_change_is_abs_b_minus_abs_a_with_the_reversals_and_in_the_files():
    weak = A.replace(k4=1.0)  # R4's motor torque at POSE turns from +900 to -2384 N*mm
    c = compare(A, weak, POSE)
    ea, eb = evaluate(A, POSE), evaluate(weak, POSE)
    at = c["at_pose"]
    for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")):
        a, b = ea.balanced[0, i] * 1e3, eb.balanced[0, i] * 1e3
        assert at["magnitude_change"]["balanced_nmm"][j] == pytest.approx(abs(b) - abs(a), abs=1e-9)
        assert at["reversed"]["balanced_nmm"][j] == bool(a * b < 0)
    assert at["reversed"]["balanced_nmm"]["R4"] and not at["reversed"]["balanced_nmm"]["R5"]
    # typed in: +900.25 -> -2384.12, a change in size of 1483.87 N*mm (B - A reads -3284.37)
    assert at["magnitude_change"]["balanced_nmm"]["R4"] == pytest.approx(1483.87, abs=0.01)
    assert at["diff"]["balanced_nmm"]["R4"] == pytest.approx(-3284.37, abs=0.01)
    # over the movements the figures are maxima of |torque|: their change is B - A itself
    m = c["movement_max_balanced_nmm"]
    for name in m["A"]:
        for j, v in m["magnitude_change"][name].items():
            assert v == pytest.approx(m["B"][name][j] - m["A"][name][j], abs=1e-9)
    doc = json.loads(comparison_json(c))
    assert doc["at_pose"]["magnitude_change"]["balanced_nmm"]["R4"] == pytest.approx(
        1483.87, abs=0.01
    )
    rows = list(csv.DictReader(io.StringIO(comparison_csv(c))))
    r4 = next(r for r in rows if r["section"].startswith("pose") and r["quantity"] ==
              "balanced_nmm" and r["joint"] == "R4")  # fmt: skip
    assert float(r4["absB_minus_absA"]) == pytest.approx(1483.87, abs=0.01)
    assert r4["reversed"] == "1"
    assert float(r4["B_minus_A"]) == pytest.approx(-3284.37, abs=0.01)


def test_the_csv_quotes_a_changed_list_of_angles():
    b = A.replace(theta0_deg=[0.0, -30.0, 0.0, 0.0, 106.0, 90.0])
    rows = list(csv.DictReader(io.StringIO(comparison_csv(compare(A, b, POSE, movements=False)))))
    row = next(r for r in rows if r["section"] == "design")
    assert row["quantity"] == "theta0_deg" and row["B"] == "[0.0, -30.0, 0.0, 0.0, 106.0, 90.0]"
    assert None not in row  # no cell spilled into an unnamed column
