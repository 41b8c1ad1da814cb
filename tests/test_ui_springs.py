"""Springs that can be built, in the browser (issue 9): a real ViserServer, no browser.

A spring out of its working span at the shown pose is drawn red in the scene, labelled, and
explained in the springs readout; the expected status of each case is worked out here by hand
from the part's numbers (span = cable + L0 .. cable + L_max) and the length ``evaluate`` gives.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from helpers_ui import running_app

from app import Design, evaluate
from app.springs.catalogue import default_catalogue
from app.springs.parts import STATUS_WORDS
from app.ui.colours import tension_colors
from app.ui.readouts.spans import OUT_OF_SPAN_RGB

PAPER = Design.paper()
PART = "ES-1.80-14.4-12"  # L0 45 mm, L_max 66.8 mm, F0 21.8 N, k 4.455 N/mm, F_max 119 N


@pytest.fixture
def fresh():
    """A fresh app showing the paper's design, per test (tests/helpers_ui.py)."""
    with running_app(PAPER) as proto:
        yield proto


def _span(app, joint: str) -> tuple[str, str] | None:
    """(data-status, text) of ``joint``'s out-of-span line in the springs readout, or None."""
    pattern = rf'data-testid="span-{joint}" data-status="([^"]*)"[^>]*>([^<]*)<'
    m = re.search(pattern, app.live.h_springs.content)
    return (m.group(1), m.group(2)) if m else None


def _cell(html: str, testid: str) -> str:
    m = re.search(rf'data-testid="{testid}"[^>]*>([^<]*)<', html)
    assert m, f"{testid} not in readout"
    return m.group(1)


def _d4_mm(design: Design, dtheta_deg=(0.0,) * 6) -> float:
    return float(evaluate(design, np.radians(dtheta_deg)).spring_length[0, 1] * 1e3)


def test_paper_design_has_no_span_marks(fresh):
    assert all(_span(fresh, j) is None for j in ("R1", "R4", "R5"))
    assert not any(h.visible for h in fresh.scene.span_labels.values())
    assert not fresh.scene.springs_out_of_span.visible
    force = evaluate(PAPER, np.zeros(6)).spring_force[0]
    np.testing.assert_array_equal(fresh.scene.spring_colors[:, 0], tension_colors(force))
    assert 'data-testid="span-list"></div>' in fresh.live.h_springs.content


def test_slack_part_is_red_labelled_and_explained(fresh):
    part = default_catalogue().parts[PART]
    d4 = _d4_mm(PAPER)
    cable = round(d4 - part.free_length_mm + 5.0, 1)  # span starts 5 mm beyond d: slack
    assert d4 < cable + part.free_length_mm  # by hand
    design = PAPER.replace(part4=PART, cable4=cable)
    fresh.apply(lambda s: s.with_design(design), sync="all")
    status, text = _span(fresh, "R4")
    assert status == "slack"
    assert "slack" in text and PART in text and f"d = {d4:.1f} mm" in text
    assert STATUS_WORDS["slack"] in text
    assert tuple(fresh.scene.spring_colors[1, 0]) == OUT_OF_SPAN_RGB
    label = fresh.scene.span_labels["R4"]
    assert label.visible and "R4" in label.text and "slack" in label.text
    thick = fresh.scene.springs_out_of_span  # drawn again, thick, over the R4 line only
    assert thick.visible and np.asarray(thick.points).shape == (1, 2, 3)
    np.testing.assert_allclose(thick.points[0], fresh.scene.spring_points[1])
    assert "slack" in _cell(fresh.live.h_springs.content, "force-R4")
    assert 'title="the rate of catalogue part ES-1.80-14.4-12"' in fresh.live.h_springs.content
    assert not fresh.scene.span_labels["R1"].visible


def test_over_extending_cable_is_refused_and_the_design_kept(fresh):
    """Issue 19: a part stretched past its maximum extension is refused as a design (it used to
    be drawn over-extended): typing such a cable shows the design's words, nothing changes."""
    part = default_catalogue().parts[PART]
    d_max = 165.08  # R4's longest over its range (b4, c4 of the paper), see test_spring_slack
    fresh.apply(lambda s: s.with_design(PAPER.replace(part4=PART, cable4=120.0)), sync="all")
    cable = round(d_max - part.max_extended_length_mm - 5.0, 1)  # span ends 5 mm short
    fresh.springs.h_fields["cable4"].value = cable
    assert fresh.state.design.cable4 == 120.0
    err = fresh.springs.h_errors["R4"].content  # in the R4 spring's folder
    assert "part4" in err and "maximum extension" in err and "margin -5.0 mm" in err
    assert "part4" not in fresh.springs.h_error.content


def test_compressed_idealised_spring_from_the_slider(fresh):
    """d04 = 130 mm (the issue's example): fine at the initial pose, compressed at -75 deg."""
    fresh.springs.h_fields["d04"].value = 130.0
    assert fresh.state.design.d04 == 130.0
    lo = _d4_mm(fresh.state.design, (0, 0, 0, 0, -75.0, 0))
    assert lo < 130.0  # by hand: the spring is shorter than its free length there
    assert _d4_mm(fresh.state.design) > 130.0  # ... but not at the initial pose
    status, text = _span(fresh, "R4")
    assert status == "ok" and "elsewhere in the R4 range" in text and "compressed" in text
    assert not fresh.scene.span_labels["R4"].visible  # not out of span at this pose
    # where: from the range's end to the angle where d4 = d04, solved here by hand from
    # d^2 = b^2 + c^2 - 2 b c cos(th4), th4 = theta0 + increment (th4 = 106 deg at the initial pose)
    d = fresh.state.design
    cos_edge = (d.b4**2 + d.c4**2 - 130.0**2) / (2 * d.b4 * d.c4)
    edge_deg = np.degrees(np.arccos(cos_edge)) - d.theta0_deg[4]  # -32.1 deg
    m = re.search(r"at Δθ4 from ([-+]\d+)° to ([-+]\d+)°", text)
    assert m and int(m.group(1)) == -75, text
    assert abs(int(m.group(2)) - edge_deg) <= 1.0, (text, edge_deg)
    fresh.pose.h_joints[5].value = -70.0  # the elbow bent: R4 at -75 is then wearable
    fresh.pose.h_joints[4].value = -75.0
    status, text = _span(fresh, "R4")
    assert status == "compressed" and f"d = {lo:.1f} mm" in text
    assert tuple(fresh.scene.spring_colors[1, 0]) == OUT_OF_SPAN_RGB
    assert fresh.scene.span_labels["R4"].visible
    fresh.pose.h_joints[4].value = 0.0
    fresh.springs.h_fields["d04"].value = 50.0
    assert _span(fresh, "R4") is None and not fresh.scene.span_labels["R4"].visible


# ---- catalogue parts on the Springs tab ----------------------------------------------------------
def test_parts_design_loads_with_its_part(fresh):
    part = default_catalogue().parts[PART]
    cable = 120.0  # issue 19: within its maximum extension over R4's range (80 was not)
    design = PAPER.replace(part4=PART, cable4=cable)
    fresh.apply(lambda s: s.with_design(design), sync="all")
    sp = fresh.springs
    assert fresh.state.design.spring_part("R4")[0] == part
    assert sp.h_part["R4"].value == PART and sp.h_part["R1"].value == ""
    # d0 and k come from the part: shown read-only (d0 = L_c + L0 - F0/k by hand)
    d0 = cable + 45.0 - 21.8 / 4.455
    assert sp.h_fields["d04"].value == pytest.approx(d0, abs=1e-9)
    assert sp.h_fields["d04"].disabled and sp.h_fields["k4"].disabled
    assert sp.h_fields["k4"].value == pytest.approx(4.455)
    assert not sp.h_fields["cable4"].disabled and sp.h_fields["cable4"].value == cable
    assert sp.h_fields["cable1"].disabled and not sp.h_fields["d01"].disabled
    assert sp.h_ideal["R4"].visible and not sp.h_ideal["R1"].visible
    info = sp.h_part_info["R4"].content
    assert f'data-part="{PART}"' in info and "120.0 mm" in info
    assert f"{cable + 45.0:.1f}–{cable + 66.8:.1f} mm" in info  # the working span, by hand
    assert f"d04 = {d0:.1f} mm" in info and 'Max load</td><td class="l">119.0 N' in info
    assert 'data-part=""' in sp.h_part_info["R1"].content  # R1 stays idealised
    # the cable box changes the part's span
    sp.h_fields["cable4"].value = 130.0
    assert fresh.state.design.cable4 == 130.0
    assert f"{130.0 + 45.0:.1f}–{130.0 + 66.8:.1f} mm" in sp.h_part_info["R4"].content


def test_fit_a_part_and_back_to_an_idealised_spring(fresh):
    sp = fresh.springs
    sp.h_part["R5"].value = "NO-SUCH-PART"
    sp.h_fit["R5"].value = True
    assert fresh.state.design == PAPER  # refused: nothing changed
    assert "part5" in sp.h_errors["R5"].content and "NO-SUCH-PART" in sp.h_errors["R5"].content
    assert sp.h_part["R5"].value == ""  # shows the spring in use again
    sp.h_part["R5"].value = PART
    sp.h_fit["R5"].value = True
    d = fresh.state.design
    assert d.part5 == PART and d.d05 is None and d.k5 is None
    assert "part5" not in sp.h_errors["R5"].content
    # cable 0 would over-extend it (R5's longest 100.2 mm against L_max 66.8 mm): Fit set the
    # shortest cable with the design's 5 mm margin, by hand
    assert d.cable5 == pytest.approx(round(100.22 - 66.8 + 5.0 + 0.05, 1), abs=1e-9)
    # back to the idealised spring the part stands for: same k and d0, same torques where the
    # part is taut (issue 19: where it is slack it gives none, the idealised spring does)
    pose = np.radians([0, 10, 0, 0, -30, -5])
    assert evaluate(d, pose).spring_force[0, 2] > 0
    # R5's own spring (the part's mass goes with it, issue 19, and R1, R4 are synthesised
    # to carry it, so they differ)
    with_part = evaluate(d, pose).spring[:, 2]
    sp.h_ideal["R5"].value = True
    d = fresh.state.design
    assert d.part5 is None and d.cable5 == 0.0 and d.k5 == pytest.approx(4.455)
    assert not sp.h_fields["d05"].disabled and sp.h_fields["d05"].value == pytest.approx(d.d05)
    np.testing.assert_allclose(evaluate(d, pose).spring[:, 2], with_part, rtol=0, atol=1e-12)


def test_zfl_switch_with_a_part_gives_idealised_springs(fresh):
    # a part whose idealised twin is a valid spring (d0 < sqrt(b^2 + c^2)) within its maximum
    # extension over R4's range (issue 19): ES-3.20-35.2-12 behind 10 mm, d0 = 96.28 mm
    part = default_catalogue().parts["ES-3.20-35.2-12"]
    design = PAPER.replace(part4=part.part, cable4=10.0)
    fresh.apply(lambda s: s.with_design(design), sync="all")
    fresh.springs.h_zfl.value = True
    d = fresh.state.design
    assert d.part4 is None and (d.d01, d.d04, d.d05) == (0.0, 0.0, 0.0)
    assert not any(k.split("/")[0] == "springs" for k in fresh.state.messages)  # nor springs/R4
    fresh.springs.h_zfl.value = False
    d0 = 10.0 + part.free_length_mm - part.initial_tension_n / part.rate_n_per_mm
    assert fresh.state.design.d04 == pytest.approx(d0)


# ---- a vendor's catalogue upload ---------------------------------------------------------------
def _shipped_rows(n: int, extra: tuple[str, ...] = ()) -> str:
    from app.springs.catalogue import SPRINGS_PATH

    lines = SPRINGS_PATH.read_text(encoding="utf-8").splitlines()
    keep = [ln for ln in lines[1:] if ln.split(",")[0] in extra]
    return "\n".join([lines[0], *lines[1 : 1 + n], *keep]) + "\n"


def test_shipped_catalogue_is_said_to_be_generated(fresh):
    html = fresh.springs.h_catalogue.content
    assert 'data-source="springs.csv"' in html and "generated" in html
    assert "not a vendor" in html and f"{len(default_catalogue())} extension springs" in html


def test_bad_catalogue_upload_changes_nothing(fresh):
    design = PAPER.replace(part4=PART, cable4=120.0)
    fresh.apply(lambda s: s.with_design(design), sync="all")
    before_cat = fresh.state.design.catalogue
    before_torques = fresh.live.h_torques.content
    text = _shipped_rows(3).replace("max_load_n", "max_load")  # a column missing
    fresh.springs.load_catalogue("vendor.csv", text.encode())
    msg = fresh.springs.h_catalogue_msg.content
    assert "max_load_n" in msg and "is missing" in msg and "Nothing was changed" in msg
    assert fresh.state.design == design and fresh.state.design.catalogue is before_cat
    assert 'data-source="springs.csv"' in fresh.springs.h_catalogue.content
    assert fresh.live.h_torques.content == before_torques
    # a well-formed file without the design's part: refused too, with the part named
    fresh.springs.load_catalogue("small.csv", _shipped_rows(3).encode())
    msg = fresh.springs.h_catalogue_msg.content
    assert "part4" in msg and PART in msg and "Nothing was changed" in msg
    assert fresh.state.design.catalogue is before_cat


def test_vendor_catalogue_upload_is_used(fresh):
    fresh.apply(lambda s: s.with_design(PAPER.replace(part4=PART, cable4=120.0)), sync="all")
    text = _shipped_rows(3, extra=(PART,))
    fresh.springs.load_catalogue("vendor.csv", text.encode())
    cat = fresh.state.design.catalogue
    assert cat is not None and cat.source == "vendor.csv" and len(cat) == 4
    assert "Loaded vendor.csv: 4 parts" in fresh.springs.h_catalogue_msg.content
    html = fresh.springs.h_catalogue.content
    assert 'data-source="vendor.csv"' in html and "4 extension springs" in html
    assert "not a vendor" not in html
    # part numbers are now looked up in it
    fresh.springs.h_part["R1"].value = "ES-0.50-2.5-6"
    fresh.springs.h_fit["R1"].value = True
    assert fresh.state.design.part1 == "ES-0.50-2.5-6"
    shipped_only = list(default_catalogue().parts)[10]
    assert shipped_only not in cat.parts
    fresh.springs.h_part["R1"].value = shipped_only  # a shipped part, not in vendor.csv
    fresh.springs.h_fit["R1"].value = True
    assert fresh.state.design.part1 == "ES-0.50-2.5-6"
    assert "vendor.csv" in fresh.springs.h_errors["R1"].content


def test_example_parts_design_is_realisable():
    """examples/springs-parts.json (the README's optimised design, shown in its picture) keeps
    its parts and stays in span over every joint's whole range; its cable4 = 80 mm variant is
    the picture's slack R4."""
    from pathlib import Path

    from app.model.springs import spring_checks

    path = Path(__file__).resolve().parent.parent / "examples" / "springs-parts.json"
    design = Design.load(path)
    assert all(design.spring_part(j)[0] is not None for j in ("R1", "R4", "R5"))
    assert all(chk.ok for chk in spring_checks(design))
    slack = design.replace(cable4=80.0)
    part = slack.spring_part("R4")[0]
    d4 = _d4_mm(slack, (0, -15, -5, 15, -45, -100))
    assert d4 < 80.0 + part.free_length_mm  # by hand: shorter than cable + closed coils


def test_installation_rule_boxes_set_the_design_keys_and_the_readout_names_broken_rules(fresh):
    """Issue 19: one number box per rule key; a part that breaks a rule is named in red, one
    that meets it with nothing to spare is said to bind."""
    sp = fresh.springs
    sp.h_fields["spring_force_max_n"].value = 250.0
    assert fresh.state.design.spring_force_max_n == 250.0
    sp.h_fields["adjuster_min_mm"].value = 999.0  # outside its range: refused, kept
    assert fresh.state.design.adjuster_min_mm == 15.0
    # ES-1.80-14.4-12 behind 120 mm: the adjuster setting (120 mm) is outside 15-40 mm
    fresh.apply(lambda s: s.with_design(PAPER.replace(part4=PART, cable4=120.0)), sync="all")
    info = sp.h_part_info["R4"].content
    assert 'data-accepted="0"' in info and "Rule not met: adjuster set to 120.0 mm" in info
    assert "Mass (wire)" in info
