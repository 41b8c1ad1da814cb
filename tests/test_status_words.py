"""A check that fails never prints OK (issue 29): every status a spring's span check and a
motor's verdict can take, made from typed-in numbers, through every line that prints it (the
report's text, the Springs tab's verdict, the motor sizing and duty lines, the Design tools'
sizing table, the load rings and the Movements tab's duty)."""

from __future__ import annotations

import re

import pytest

from app import Design
from app.io.report import duty_dict, motor_sizing_dict
from app.io.report_text import format_duty, format_motor_sizing
from app.io.spring_table import format_spring_table, spring_check_dict
from app.springs.parts import (
    COMPRESSED,
    FAILED,
    OK,
    OVER_EXTENDED,
    OVER_LOAD,
    PASSED,
    PLAUSIBLE_STRETCH_RATIO,
    RULE_BROKEN,
    SLACK,
    WARNED,
    SpringPart,
    check_ideal,
    check_outcome,
    check_part,
    outcome_word,
)
from app.springs.rules import InstallRules
from app.studies.sizing import motor_level, motor_verdict, motor_word
from app.ui.readouts.springs import check_html

# A typed-in part: L0 40 mm, F0 5 N, k 1 N/mm, maximum load 50 N, L_max 100 mm. Behind a 20 mm
# cable its span is d in [60, 120] mm and F = 5 + (d - 60) N: 50 N is reached at d = 105 mm.
WEAK = SpringPart("T-weak", 1.0, 8.0, 20.0, 40.0, 5.0, 1.0, 50.0, 100.0, "music wire")
STRONG = SpringPart("T-strong", 1.0, 8.0, 20.0, 40.0, 5.0, 1.0, 500.0, 100.0, "music wire")
CABLE = 20.0
EASY = InstallRules(load_fraction=1.0, margin_mm=0.0, clearance_mm=0.0, adjuster_min_mm=0.0,
                    adjuster_max_mm=100.0, adjuster_travel_mm=0.0, force_max_n=1e9)  # fmt: skip

# (name, the check, its status code, its outcome): every status code and every outcome
CASES = [
    ("part in span", check_part("R4", WEAK, CABLE, 70.0, 100.0, EASY, 50.0), OK, PASSED),
    ("part slack", check_part("R4", WEAK, CABLE, 50.0, 100.0), SLACK, FAILED),
    ("part over-extended", check_part("R4", STRONG, CABLE, 70.0, 125.0), OVER_EXTENDED, FAILED),
    ("part over its load", check_part("R4", WEAK, CABLE, 70.0, 110.0), OVER_LOAD, FAILED),
    # in span, but the anchor 5 mm from the axis against outer_d/2 + 20 mm clearance = 24 mm
    (
        "part breaks a rule",
        check_part("R4", WEAK, CABLE, 70.0, 100.0, InstallRules(), 5.0),
        OK,
        RULE_BROKEN,
    ),  # fmt: skip
    ("ideal in range", check_ideal("R1", 3.0, 20.0, 31.8, 53.4), OK, PASSED),
    ("ideal compressed", check_ideal("R1", 3.0, 40.0, 31.8, 53.4), COMPRESSED, FAILED),
    # 5.2 times its free length, the report's line of issue 29, and a ZFL spring (d0 = 0)
    ("ideal stretched", check_ideal("R4", 2.0, 30.0, 60.0, 156.0), OK, WARNED),
    ("ideal zero free length", check_ideal("R4", 2.0, 0.0, 60.0, 156.0), OK, WARNED),
]
WORDS = {PASSED: "OK", WARNED: "WARNING", RULE_BROKEN: "RULE NOT MET", FAILED: "NOT BUILDABLE"}


def test_the_cases_cover_every_status_and_every_outcome():
    assert {c[2] for c in CASES} == {OK, SLACK, COMPRESSED, OVER_EXTENDED, OVER_LOAD}
    assert {c[3] for c in CASES} == {PASSED, WARNED, RULE_BROKEN, FAILED}
    # the stretched case is the one of issue 29: 156 / 30 = 5.2 > 4.5
    assert PLAUSIBLE_STRETCH_RATIO < 156.0 / 30.0


@pytest.mark.parametrize(("name", "chk", "status", "outcome"), CASES, ids=[c[0] for c in CASES])
def test_each_span_check_is_printed_with_the_word_of_its_outcome(name, chk, status, outcome):
    assert chk.status == status and check_outcome(chk) == outcome == chk.outcome
    word = WORDS[outcome]
    assert outcome_word(chk) == word
    # the report's (and the optimiser's) spring table: the line under the spring
    row = spring_check_dict(chk)
    assert row["verdict"] == word and row["outcome"] == outcome
    lines = format_spring_table([row])
    verdict_line = lines[3].strip()
    assert verdict_line.startswith(f"{word}: "), verdict_line
    printed = "\n".join(lines)
    assert ("OK:" in printed) == (outcome == PASSED), printed
    # the Springs tab: the verdict line under the part's table (or the idealised spring's line)
    part = {"T-weak": WEAK, "T-strong": STRONG}.get(chk.part)
    html = check_html(chk, part, CABLE if part else 0.0)
    verdict = re.search(r'data-testid="verdict-R\d" data-outcome="([^"]+)"[^>]*>([^<]*)<', html)
    if part is None and outcome == PASSED:  # an idealised spring that passes: its one line only
        assert verdict is None and "OK" not in html and "⚠" not in html, html
        return
    assert verdict is not None, html
    assert verdict.group(1) == outcome
    assert verdict.group(2).removeprefix("⚠ ").startswith(f"{word}: "), verdict.group(2)
    assert ("⚠" in verdict.group(2)) == (outcome != PASSED)
    assert ("OK:" in html) == (outcome == PASSED)


def test_the_stretched_idealised_spring_is_a_warning_in_the_report_never_ok():
    # the design of issue 29's report line: an idealised R4 spring stretched past 4.5 times
    design = Design.paper().replace(d04=20.0, k4=1.0)
    from app.io.spring_table import spring_table_dict

    lines = format_spring_table(spring_table_dict(design))
    r4 = lines[lines.index(next(x for x in lines if x.strip().startswith("R4"))) + 1].strip()
    assert r4.startswith("WARNING: stretched to ") and "times its free length" in r4, r4


@pytest.mark.parametrize("payload_kg", [0.0, 1.5, 8.0])
def test_each_motor_verdict_is_printed_with_the_word_of_its_outcome(payload_kg):
    import numpy as np

    from app.model.evaluate import evaluate
    from app.ui.panels.load import joint_loads
    from app.ui.readouts.movements import duty_html
    from app.ui.readouts.tools import sizing_html

    design = Design.paper().replace(payload_kg=payload_kg)
    verdict = motor_verdict(design)
    fits = {j: v.fits for j, v in verdict.joints.items()}
    sizing = "\n".join(format_motor_sizing(motor_sizing_dict(verdict)))
    duty = format_duty(duty_dict(design, verdict=verdict))
    cells = sizing_html(verdict, stand_in=True)
    rings = {j: level for j, (_, level, _) in zip(
        ("R0", "R1", "R2", "R3", "R4", "R5"),
        joint_loads(evaluate(design, np.zeros((1, 6))), "balanced", verdict),
        strict=True,
    )}  # fmt: skip
    for j, ok in fits.items():
        word = motor_word(ok, verdict.margin)
        assert word == (f"fits x{verdict.margin:g}" if ok else "NONE FITS")
        row = next(x for x in duty if x.strip().startswith(j))
        assert row.endswith(f"({word})" if ok else f"({word}: strongest shown)"), row
        assert (f"NONE FITS: {j}: no catalogue motor fits" in sizing) == (not ok), sizing
        cell = re.search(f"data-testid='size-{j}' data-fits='(\\w+)'[^>]*>([^<]*)<", cells)
        assert cell.group(1) == str(ok).lower()
        assert (cell.group(2) == "NONE FITS") == (not ok), cell.group(2)
        # the scene's ring and the Movements tab's duty: never "fine" where none fits
        assert motor_level(ok, 0.0) == ("ok" if ok else "over")
        if not ok:
            assert rings[j] == "over"
    html = duty_html({}, "Mov 1", "5 s", verdict)
    assert ("no catalogue motor fits" in html) == (not all(fits.values()))
    # the payloads reach both outcomes: all fit, none fits
    if payload_kg == 0.0:
        assert all(fits.values())
    if payload_kg == 8.0:
        assert not any(fits.values())
