"""Springs at R1, R4, R5: stiffness synthesis, lengths, torques and balance.

References: Eqs. 42-44 typed again in helpers_model; spring lengths as 3D distances between end
points built from the notes' geometry (not the law of cosines the code uses); spring torque as
-dU/dth and balanced torque as d(V + U)/dth by complex step.

Torque tolerance: 1e-9 of max(torque scale, max k b c) (see test_statics for why one scale);
k b c is the spring torque's size. Measured: <= 3e-15 of it.
"""

from __future__ import annotations

import math

import helpers_model as ref
import numpy as np
import pytest

from app import Design, evaluate
from app.design import kinematics
from app.model import springs

RTOL = 1e-9
DESIGN_SEEDS = (21, 22, 23)
SPRING_COLS = [1, 4, 5]


def designs() -> list[Design]:
    return [Design.paper()] + [ref.random_design(np.random.default_rng(s)) for s in DESIGN_SEEDS]


IDS = ["paper"] + [f"random{s}" for s in DESIGN_SEEDS]


def poses(design: Design, seed: int, n: int = 1000) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.radians(design.theta0_deg) + ref.random_increments(design, rng, n)


def k_si(design: Design) -> np.ndarray:
    return np.array(springs.stiffness_n_per_mm(design)) * 1e3


# ---- stiffness synthesis ------------------------------------------------------------------------
def test_paper_stiffness_by_hand():
    # Eqs. 42-44 with Sect. 4.3's installation, written out in N and mm:
    g = 9.81
    k1 = 121 * (2.1 + 1.2) * g / (60.5 * 30 * (1 - 20 / math.sqrt(60.5**2 + 30**2)))
    a4, a5 = 0.44 * 307, 0.425 * 225
    k4 = (a4 * 2.1 * g + 307 * 1.2 * g) / (a4 * 30 * (1 - 50 / math.sqrt(a4**2 + 30**2)))
    k5 = a5 * 1.2 * g / (a5 * 30 * (1 - 35 / math.sqrt(a5**2 + 30**2)))
    got = springs.synthesised_stiffness_n_per_mm(Design.paper())
    np.testing.assert_allclose(got, [k1, k4, k5], rtol=1e-14)  # same formula: a few ulp
    assert springs.stiffness_n_per_mm(Design.paper()) == got  # no override in the paper design


@pytest.mark.parametrize("design", designs(), ids=IDS)
def test_synthesis_follows_eqs_42_44(design):
    np.testing.assert_allclose(
        springs.synthesised_stiffness_n_per_mm(design), ref.stiffness_eqs_42_44(design), rtol=1e-14
    )


def test_zfl_synthesis_is_eq_4():
    # d0 = 0: k = m g a / (b c) (Eq. 4), with the load m g a of each joint (Eqs. 42-44)
    d = Design.paper().replace(d01=0, d04=0, d05=0)
    g = 9.81
    loads = (121 * 3.3 * g, (d.a4 * 2.1 + 307 * 1.2) * g, d.a5 * 1.2 * g)
    bc = (d.b1 * d.c1, d.b4 * d.c4, d.b5 * d.c5)
    expected = [load / x for load, x in zip(loads, bc, strict=True)]
    np.testing.assert_allclose(springs.stiffness_n_per_mm(d), expected, rtol=1e-14)


def test_stiffness_scales_with_the_masses():
    d = Design.paper()
    k = np.array(springs.stiffness_n_per_mm(d))
    k2 = np.array(springs.stiffness_n_per_mm(d.replace(m1=2 * d.m1, m2=2 * d.m2)))
    np.testing.assert_allclose(k2, 2 * k, rtol=1e-15)
    th = poses(d, seed=4, n=300)
    ev = evaluate(d, th - np.radians(d.theta0_deg))
    ev2 = evaluate(d.replace(m1=2 * d.m1, m2=2 * d.m2), th - np.radians(d.theta0_deg))
    tol = 1e-15 * ref.torque_scale(d)
    np.testing.assert_allclose(ev2.spring, 2 * ev.spring, rtol=0, atol=tol)
    np.testing.assert_allclose(ev2.balanced, 2 * ev.balanced, rtol=0, atol=tol)


def test_override_is_used_where_given():
    d = Design.paper()
    synth = springs.synthesised_stiffness_n_per_mm(d)
    over = d.replace(k4=2.5)
    assert springs.stiffness_n_per_mm(over) == (synth[0], 2.5, synth[2])
    assert springs.synthesised_stiffness_n_per_mm(over) == synth  # synthesis ignores overrides
    dth = ref.random_increments(d, np.random.default_rng(5), 200)
    ev, ev_over = evaluate(d, dth), evaluate(over, dth)
    # N/mm -> N/m is one multiplication: exact to an ulp
    expected = [synth[0] * 1e3, 2500.0, synth[2] * 1e3]
    np.testing.assert_allclose(ev_over.stiffness, expected, rtol=1e-15)
    # the R4 spring torque is proportional to k (a few ulp: 1e-14); R1 and R5 are untouched
    np.testing.assert_allclose(ev_over.spring[:, 1], ev.spring[:, 1] * 2.5 / synth[1], rtol=1e-14)
    np.testing.assert_array_equal(ev_over.spring[:, [0, 2]], ev.spring[:, [0, 2]])


# ---- lengths and torques ------------------------------------------------------------------------
@pytest.mark.parametrize("design", designs(), ids=IDS)
def test_lengths_equal_3d_distance_between_end_points(design):
    th = poses(design, seed=6)
    s, c = np.sin(th), np.cos(th)
    np.testing.assert_allclose(
        springs.lengths_from_sincos(design, s, c),
        ref.spring_lengths(design, th),
        rtol=0,
        atol=1e-15,  # m; lengths <= 0.4 m, a few ulp
    )


def test_endpoints_match_the_notes_geometry():
    d = Design.paper()
    th = poses(d, seed=7)
    T = kinematics.forward(d, th).T_base_frame
    np.testing.assert_allclose(springs.endpoints(d, T, th), ref.spring_points(d, th), atol=1e-15)


def test_paper_lengths_by_hand_at_the_initial_pose():
    # d1^2 = b1^2 + c1^2 + 2 b1 c1 sin th1, d4^2 = b^2 + c^2 - 2 b c cos th4, d5 likewise (mm)
    d = Design.paper()
    t1, t4, t5 = np.radians([-38, 106, 90])
    d1 = math.sqrt(60.5**2 + 30**2 + 2 * 60.5 * 30 * math.sin(t1))
    b4, b5 = 0.44 * 307, 0.425 * 225
    d4 = math.sqrt(b4**2 + 30**2 - 2 * b4 * 30 * math.cos(t4))
    d5 = math.sqrt(b5**2 + 30**2 - 2 * b5 * 30 * math.cos(t5))
    ev = evaluate(d, np.zeros(6))
    np.testing.assert_allclose(ev.spring_length[0] * 1e3, [d1, d4, d5], rtol=1e-14)
    # force k (d - d0), positive in tension
    k = np.array(springs.stiffness_n_per_mm(d))
    expected_n = k * (np.array([d1, d4, d5]) - [20, 50, 35])  # N/mm * mm
    np.testing.assert_allclose(ev.spring_force[0], expected_n, rtol=1e-13)  # d - d0 ~ 10 mm


@pytest.mark.parametrize("design", designs(), ids=IDS)
def test_spring_torque_is_minus_du_dtheta(design):
    th = poses(design, seed=8)
    s, c = np.sin(th), np.cos(th)
    k = k_si(design)
    tau_s = springs.torques_from_sincos(design, s, c)
    grad_ref = ref.complex_step_gradient(lambda t: ref.spring_energy(design, t, k), th)
    grad_app = ref.complex_step_gradient(lambda t: springs.spring_energy(design, t), th)
    tol = RTOL * max(ref.torque_scale(design), ref.spring_scale(design, k))
    np.testing.assert_allclose(tau_s, -grad_ref[:, SPRING_COLS], rtol=0, atol=tol)
    np.testing.assert_allclose(tau_s, -grad_app[:, SPRING_COLS], rtol=0, atol=tol)
    # U depends on th1, th4, th5 only
    np.testing.assert_allclose(grad_ref[:, [0, 2, 3]], 0.0, rtol=0, atol=tol)


@pytest.mark.parametrize("design", designs(), ids=IDS)
def test_balanced_is_d_of_v_plus_u(design):
    th = poses(design, seed=9)
    k = k_si(design)
    ev = evaluate(design, th - np.radians(design.theta0_deg))
    grad = ref.complex_step_gradient(
        lambda t: ref.potential(design, t) + ref.spring_energy(design, t, k), th
    )
    tol = RTOL * max(ref.torque_scale(design), ref.spring_scale(design, k))
    np.testing.assert_allclose(ev.balanced, grad, rtol=0, atol=tol)


# ---- zero free length: exact planar balance -----------------------------------------------------
# "To rounding": torques are sums of two terms of size <= the torque scale that cancel, so the
# residue is a few ulp of the scale; the bound 1e-14 of the scale (~2e-13 N*m) allows ~50 ulp.
ZFL_ATOL_REL = 1e-14


def test_zfl_balances_r1_over_its_whole_range():
    d = Design.paper().replace(d01=0.0)
    th1 = np.radians(np.linspace(-38 - 40, -38 + 10, 5001))
    dth = np.zeros((th1.size, 6))
    dth[:, 1] = th1 - np.radians(-38)
    rng = np.random.default_rng(10)  # the other joints anywhere in their ranges
    other = ref.random_increments(d, rng, th1.size)
    dth[:, [0, 2, 3, 4, 5]] = other[:, [0, 2, 3, 4, 5]]
    ev = evaluate(d, dth)
    scale = ref.torque_scale(d)
    assert np.max(np.abs(ev.holding[:, 1])) > 0.1 * scale  # there is something to balance
    assert np.max(np.abs(ev.balanced[:, 1])) <= ZFL_ATOL_REL * scale


@pytest.mark.parametrize("seed", (None, 31, 32))
def test_zfl_balances_r4_and_r5_in_the_vertical_plane(seed):
    # th2 = th3 = 0 keeps the arm in a vertical plane: the planar 1-DoF balancer of Sect. 3.1
    base = Design.paper() if seed is None else ref.random_design(np.random.default_rng(seed))
    d = base.replace(d01=0.0, d04=0.0, d05=0.0)
    rng = np.random.default_rng(33)
    dth = ref.random_increments(d, rng, 3000)
    dth[:, 2:4] = 0.0  # th2,0 = th3,0 = 0 in every design used here
    assert d.theta0_deg[2] == d.theta0_deg[3] == 0.0
    ev = evaluate(d, dth)
    scale = ref.torque_scale(d)
    assert np.max(np.abs(ev.holding[:, [4, 5]])) > 0.01 * scale
    assert np.max(np.abs(ev.balanced[:, [1, 4, 5]])) <= ZFL_ATOL_REL * scale


def test_nzfl_does_not_balance_exactly():
    # the paper's NZFL springs leave a residue (Sect. 4.3): the ZFL tests above are not trivial
    d = Design.paper()
    dth = ref.random_increments(d, np.random.default_rng(34), 500)
    dth[:, 2:4] = 0.0
    ev = evaluate(d, dth)
    assert np.max(np.abs(ev.balanced[:, [1, 4, 5]])) > 0.05  # N*m
