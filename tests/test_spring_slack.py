"""Issue 19, item 1: a spring at its span's ends. A slack catalogue part (cable loose, or below
its body length) gives no force and no torque; over-extension is refused as a design; the
idealised springs keep the paper's law F = k (d - d0). The rule lives in
app.springs.geometry.SpringInstallation; the model, the compiled kernel (which refuses such a
design by name), the report and the readouts follow it.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from app import Design, evaluate
from app.core.errors import DesignError
from app.model import kernel, springs
from app.model.torques import torques_numpy
from app.springs.geometry import SpringInstallation

PAPER = Design.paper()
# R4 behind 120 mm: span 165.0-186.8 mm, slack below about +69 deg of increment (the readout's
# case); R5 ES-0.50-5.5-22 behind 52 mm: slack around the arms' alignment (th5 = 0)
SLACK4 = PAPER.replace(part4="ES-1.80-14.4-12", cable4=120.0)


def test_force_and_torque_at_the_exact_slack_boundary():
    """Built by hand: b = 0.2, c = 0.03, slack below d_s = 0.19 m, k = 1000 N/m, d0 = 0.17 m.
    At d = d_s the part is in its span (F = k (d_s - d0) = 20 N = its F0); one ulp shorter
    it is slack: force 0 and torque 0 exactly."""
    sp = SpringInstallation("R4", 0.2, 0.03, 0.17, 1000.0, slack_below_m=0.19)
    # the arm cosine at which d = d_s exactly (d^2 = b^2 + c^2 - 2 b c cos)
    cos_s = (0.2**2 + 0.03**2 - 0.19**2) / (2 * 0.2 * 0.03)
    d_s = float(sp.length_from_arm(cos_s))
    assert d_s == pytest.approx(0.19, abs=1e-15)
    at = float(sp.force_from_length(np.float64(0.19)))
    below = float(sp.force_from_length(np.nextafter(0.19, 0.0)))
    assert at == pytest.approx(20.0, abs=1e-9) and below == 0.0
    # torque: a pose just on the slack side (cos a hair larger: shorter) and one in the span
    th_in = np.arccos(cos_s) + 1e-9  # longer than d_s
    th_out = np.arccos(cos_s) - 1e-9  # shorter
    assert sp.length_m(th_out) < 0.19 < sp.length_m(th_in)
    assert sp.torque_nm(th_out) == 0.0 and sp.force_n(th_out) == 0.0
    t_in = float(sp.torque_nm(th_in))
    # in the span: force x lever arm, the paper's law
    assert t_in == pytest.approx(float(sp.force_n(th_in) * sp.lever_arm_m(th_in)), rel=1e-12)
    assert t_in != 0.0


def test_torque_is_minus_the_energy_slope_on_both_sides():
    """-dU/dth by central differences (h = 1e-6 rad) equals the torque, slack side included."""
    sp = SpringInstallation("R4", 0.2, 0.03, 0.17, 1000.0, slack_below_m=0.19)
    edge = np.arccos((0.2**2 + 0.03**2 - 0.19**2) / (2 * 0.2 * 0.03))
    th = np.array([edge - 0.3, edge - 0.01, edge + 0.01, edge + 0.4])
    h = 1e-6
    slope = -(sp.energy_j(th + h) - sp.energy_j(th - h)) / (2 * h)
    assert np.allclose(slope, sp.torque_nm(th), rtol=1e-7, atol=1e-9)
    assert sp.torque_nm(th[:2]).tolist() == [0.0, 0.0]


def test_idealised_springs_keep_the_paper_law_even_below_d0():
    sp = SpringInstallation("R4", 0.2, 0.03, 0.19, 1000.0)  # no slack length
    th = 0.0  # d = 0.17 < d0: the paper's law continues (its springs are checked elsewhere)
    assert float(sp.force_n(th)) == pytest.approx(1000.0 * (0.17 - 0.19), abs=1e-12)


def test_a_slack_part_in_the_model_gives_zero_force_and_torque_where_slack():
    inc = np.zeros((5, 6))
    inc[:, 4] = [-75.0, -20.0, 60.0, 70.0, 75.0]
    ev = evaluate(SLACK4, np.radians(inc))
    part, cable = SLACK4.spring_part("R4")
    d = ev.spring_length[:, 1] * 1e3
    slack = d < cable + part.free_length_mm
    assert slack.tolist() == [True, True, True, False, False]
    assert np.all(ev.spring_force[slack, 1] == 0.0) and np.all(ev.spring[slack, 1] == 0.0)
    hand = part.initial_tension_n + part.rate_n_per_mm * (d - cable - part.free_length_mm)
    assert np.allclose(ev.spring_force[~slack, 1], hand[~slack], rtol=1e-12)
    assert np.all(ev.spring[~slack, 1] != 0)  # (its sign turns where the arms point apart)
    # the balanced torque where slack is the bare holding torque
    assert np.array_equal(ev.balanced[slack, 4], ev.holding[slack, 4])


@pytest.mark.parametrize("design", [SLACK4, PAPER.replace(part4="ES-3.20-35.2-12", cable4=10.0)])
def test_the_compiled_kernel_applies_the_slack_rule_as_numpy_does(design):
    """The slack rule is part of the spring law (app.springs.law) that both routes compile or
    call: where a part goes slack the compiled spring torque is exactly 0 as on numpy, and
    elsewhere the two agree to 1e-12 of the spring torque scale. The second design (ES-3.20
    behind 10 mm) stays taut over R4's range."""
    if not kernel.fast_available():
        pytest.skip(f"compiled kernel not in use: {kernel.backend()}")
    rng = np.random.default_rng(3)
    lo, hi = np.asarray(design.dtheta_min_deg), np.asarray(design.dtheta_max_deg)
    dtheta = np.radians(rng.uniform(lo, hi, (4000, 6)))
    dtheta[:, 4] = np.radians(np.linspace(-75, 75, 4000))
    theta0 = np.radians(np.asarray(design.theta0_deg))
    compiled = [np.empty((4000, 6)), np.empty((4000, 3)), np.empty((4000, 6))]
    kernel.torques_into(design, dtheta, theta0, *compiled)
    numpy_route = torques_numpy(design, dtheta, theta0)
    slack = numpy_route[1][:, 1] == 0.0
    assert slack.any() == springs.can_slack(design)
    assert np.all(compiled[1][slack, 1] == 0.0)
    scale = float(np.abs(numpy_route[1]).max())
    for ours, ref in zip(compiled, numpy_route, strict=True):
        assert np.abs(ours - ref).max() <= 1e-12 * scale


def test_over_extension_is_refused_naming_spring_range_and_margin():
    with pytest.raises(DesignError) as info:
        PAPER.replace(part4="ES-1.80-14.4-12", cable4=80.0)
    text = str(info.value)
    assert info.value.key == "part4"
    assert "R4" in text and "31.0 to 181.0 deg" in text
    # d_max 165.1 mm against 80 + L_max 66.8 = 146.8 mm: margin -18.3 mm
    assert "146.8 mm" in text and "margin -18.3 mm" in text


def test_report_of_the_issue_design_prints_no_negative_force(tmp_path):
    path = tmp_path / "d.json"
    path.write_text(json.dumps({"part4": "ES-5.00-45.0-16"}))
    out = subprocess.run(
        [sys.executable, "-m", "app", "report", "--design", str(path), "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    rows = {r["joint"]: r for r in json.loads(out.stdout)["springs"]}
    r4 = rows["R4"]
    assert r4["force_min_n"] == 0.0 and r4["status"] == "slack"
    assert r4["force_max_n"] == pytest.approx(194.7, abs=0.05)
    assert all(r["force_min_n"] >= 0 for r in rows.values())


# ---- issue 19, item 2: the springs' and adjusters' masses join the load ------------------------
PARTS = PAPER.replace(
    part1="ES-2.50-22.5-9",
    cable1=16.4,
    b1=109.5,
    c1=32.0,
    part4="ES-3.20-35.2-30",
    cable4=15.1,
    b4=283.3,
    c4=43.2,
    part5="ES-1.60-24.0-16",
    cable5=24.9,
    b5=176.9,
    c5=32.8,
)  # fmt: skip  (a design the optimiser wrote: fixed test data)


def _spring_mass_potential(design: Design, theta: np.ndarray) -> np.ndarray:
    """g sum m z of each part's wire (half at each end: a uniform body along the line) and its
    adjuster (at the anchor), the ends from helpers_model.spring_points (3D, independent)."""
    from tests import helpers_model as ref

    pts = ref.spring_points(design, theta)  # (N, 3, 2, 3): spring, (anchor, attachment), xyz
    v = 0.0
    for n, joint in enumerate(("R1", "R4", "R5")):
        part = design.spring_part(joint)[0]
        m = part.mass_kg
        v = v + 9.81 * (
            0.5 * m * pts[:, n, 1, 2] + (0.5 * m + design.adjuster_kg) * pts[:, n, 0, 2]
        )
    return v


def test_spring_masses_by_hand_and_in_the_holding_torques_by_virtual_work():
    from app.core.units import G
    from app.design.bodies import spring_bodies
    from tests import helpers_model as ref

    # wire mass by hand: 7.85 g/cm^3 x pi/4 d^2 x pi D (n + 2), ES-3.20-35.2-30: D = 32 mm
    part = PARTS.spring_part("R4")[0]
    by_hand = 7.85e-6 * np.pi / 4 * 3.2**2 * np.pi * 32.0 * (part.active_coils + 2)
    assert part.mass_kg == pytest.approx(by_hand, rel=1e-12)
    assert 0.19 < part.mass_kg < 0.22
    total = sum(b.mass_kg for b in spring_bodies(PARTS))
    parts = [PARTS.spring_part(j)[0] for j in ("R1", "R4", "R5")]
    # R1's anchor half and adjuster sit on the base: no joint carries them
    assert total == pytest.approx(
        sum(p.mass_kg for p in parts) - 0.5 * parts[0].mass_kg + 2 * PARTS.adjuster_kg, rel=1e-12
    )
    assert G == 9.81
    rng = np.random.default_rng(11)
    lo, hi = np.asarray(PARTS.dtheta_min_deg), np.asarray(PARTS.dtheta_max_deg)
    dq = np.radians(rng.uniform(lo, hi, (200, 6)))
    theta = np.radians(np.asarray(PARTS.theta0_deg)) + dq
    expected = ref.complex_step_gradient(
        lambda t: ref.potential(PARTS, t) + _spring_mass_potential(PARTS, t), theta
    )
    ev = evaluate(PARTS, dq)
    assert np.abs(ev.holding - expected).max() <= 1e-9 * ref.torque_scale(PARTS)
    # the masses matter: the R4 spring alone adds ~0.1 kg at 283 mm
    assert np.abs(ev.holding - evaluate(PAPER, dq).holding)[:, 4].max() > 0.1


def test_spring_masses_in_the_urdf_give_pinocchio_the_same_gravity():
    from app.export.dynamics import inverse_dynamics

    design = PARTS.replace(motor_masses=True, link4_kg=0.3)  # shares links with motors/bars
    rng = np.random.default_rng(12)
    lo, hi = np.asarray(design.dtheta_min_deg), np.asarray(design.dtheta_max_deg)
    dq = np.radians(rng.uniform(lo, hi, (20, 6)))
    zero = np.zeros_like(dq)
    gravity = inverse_dynamics(design, dq, zero, zero, gravity=True)
    np.testing.assert_allclose(gravity, evaluate(design, dq).holding, rtol=0, atol=1e-9)
