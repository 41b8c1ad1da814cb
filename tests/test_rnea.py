"""Inverse dynamics without Pinocchio (issue 21, item 1): app.model.rnea.

References:
- Pinocchio's RNEA on the design's URDF (``pin.buildModelFromXML(urdf_xml(design), mimic=True)``,
  app.export.dynamics), at random states: both routes of rnea (numpy, and compiled when numba is
  installed: one call, and chunks on threads ending in partial blocks)
  equal it to 1e-9 relative / 1e-12 N*m absolute (measured ~1e-15 relative), with and without
  gravity, for the paper's design and examples/realistic.json with a payload.
- With gravity and no motion: the closed-form holding torques of evaluate() (app.model.statics
  and app.design.bodies, no dynamics at all), to 1e-9 of the largest.
- Cases typed in by hand: the forearm alone turning about R5 (tau5 = (I_yy + m2 a5^2) qdd5, and
  0 for a steady spin), and a one-joint tree with an oblique axis and a point mass
  (tau = m |u x c|^2 qdd + u . I u qdd).
"""

from __future__ import annotations

import math
from pathlib import Path

import helpers_model as ref
import numpy as np
import pytest

from app import Design, evaluate
from app.core.errors import InputError
from app.design.bodies import bodies
from app.export import dynamics  # Pinocchio's route (a dependency, not an extra): the reference
from app.model import kernel, rnea

REPO = Path(__file__).resolve().parent.parent
RTOL, ATOL_NM = 1e-9, 1e-12


def realistic_with_payload() -> Design:
    return Design.load(REPO / "examples" / "realistic.json").replace(payload_kg=1.2)


DESIGNS = {"paper": Design.paper(), "realistic+payload": realistic_with_payload()}


def states(design: Design, n: int, seed: int):
    """Random increments within Table 2, velocities ~ 2 rad/s, accelerations ~ 10 rad/s^2."""
    rng = np.random.default_rng(seed)
    dq = ref.random_increments(design, rng, n)[-n:]
    return dq, rng.normal(0, 2.0, (n, 6)), rng.normal(0, 10.0, (n, 6))


def compiled(design, dq, v, a, gravity=False):
    """The compiled route: skipped without numba (or with EXOPROTO_KERNEL=numpy), failed when
    numba is there but the route fell back to numpy (e.g. its self-check failed)."""
    if kernel._mode() == "numpy" or not kernel._numba_installed():
        pytest.skip("numba not installed or refused: the numpy route only")
    assert rnea._jit() is not None, rnea.backend()
    return rnea._compiled(design, dq, v, a, gravity, any_size=True)


ROUTES = {"numpy": rnea.inverse_dynamics_numpy, "compiled": compiled}


@pytest.mark.parametrize("route", ROUTES)
@pytest.mark.parametrize("gravity", [False, True])
@pytest.mark.parametrize("name", DESIGNS)
def test_equals_pinocchio_rnea_on_the_urdf(name, gravity, route):
    design = DESIGNS[name]
    dq, v, a = states(design, 400, seed=11)
    expected = dynamics.inverse_dynamics(design, dq, v, a, gravity=gravity)
    got = ROUTES[route](design, dq, v, a, gravity=gravity)
    np.testing.assert_allclose(got, expected, rtol=RTOL, atol=ATOL_NM)
    assert np.abs(expected).max() > 1.0  # the states matter: not a comparison of zeros


@pytest.mark.parametrize("name", DESIGNS)
def test_compiled_route_on_threads_equals_numpy(name):
    design = DESIGNS[name]
    dq, v, a = states(design, rnea._PARALLEL_MIN_ROWS + 1234, seed=5)  # 3 chunks, blocks partial
    got = compiled(design, dq, v, a, gravity=True)
    expected = rnea.inverse_dynamics_numpy(design, dq, v, a, gravity=True)
    np.testing.assert_allclose(got, expected, rtol=RTOL, atol=ATOL_NM)


@pytest.mark.parametrize("name", DESIGNS)
def test_gravity_alone_is_the_holding_torque(name):
    design = DESIGNS[name]
    dq, v, a = states(design, 300, seed=3)
    holding = evaluate(design, dq).holding
    zero = np.zeros_like(dq)
    static = rnea.inverse_dynamics(design, dq, zero, zero, gravity=True)
    tol = 1e-9 * np.abs(holding).max()
    assert np.abs(static - holding).max() <= tol
    # and gravity adds: the whole torque is the holding plus the inertial part
    whole = rnea.inverse_dynamics(design, dq, v, a, gravity=True)
    ev = evaluate(design, dq, v, a)
    assert np.abs(whole - (ev.holding + ev.inertial)).max() <= tol


def test_evaluate_uses_rnea():
    design = DESIGNS["realistic+payload"]
    dq, v, a = states(design, 50, seed=9)
    ev = evaluate(design, dq, v, a)
    assert np.array_equal(ev.inertial, rnea.inverse_dynamics(design, dq, v, a))


def test_forearm_turning_alone_about_r5_by_hand():
    """Paper's design: R5 carries the forearm + hand alone (m2 at a5 = a5_frac l5 along the
    link, on the R5 axis's perpendicular; the arm line is offset r2 along the axis, which does
    not change the moment about it). Every other joint still: tau5 = (I_yy + m2 a5^2) qdd5,
    I_yy = m2 (rg5_transverse l5)^2; a steady spin about a fixed axis needs no torque."""
    d = Design.paper()
    m2, l5 = d.m2, d.l5 * 1e-3
    a5 = d.a5_frac * l5
    i_eff = m2 * (d.rg5[0] * l5) ** 2 + m2 * a5**2
    dq = np.radians([[0.0, -15.0, -5.0, 15.0, -45.0, -100.0], [0.0, 0.0, 0.0, 0.0, 0.0, -30.0]])
    zero = np.zeros_like(dq)
    qdd = np.zeros_like(dq)
    qdd[:, 5] = [3.0, -7.5]
    tau = rnea.inverse_dynamics(d, dq, zero, qdd)
    np.testing.assert_allclose(tau[:, 5], i_eff * qdd[:, 5], rtol=1e-13)
    spin = zero.copy()
    spin[:, 5] = 4.0
    assert np.abs(rnea.inverse_dynamics(d, dq, spin, zero)[:, 5]).max() <= 1e-15


def test_one_oblique_joint_with_a_point_mass_by_hand():
    """A tree typed in here: one revolute joint R2 about u = (1, 2, 2)/3 at origin xyz, turned by
    rpy, carrying a point mass m at c and a diagonal inertia. About the axis the torque is
    (m |u x c|^2 + u . I u) qdd, whatever the joint's angle (c and I in the link frame, where u
    is fixed)."""
    from app.model.tree import Joint, Link

    u = np.array([1.0, 2.0, 2.0]) / 3.0
    m, c, diag = 0.8, (0.10, -0.05, 0.20), (0.01, 0.02, 0.03)
    links = [Link("world"), Link("a"), Link("b", inertial=(m, c, diag))]
    joints = [
        Joint("j0", "fixed", "world", "a", xyz=(0.3, 0.1, -0.2), rpy=(0.4, -0.2, 0.9)),
        Joint("R2", "revolute", "a", "b", xyz=(0.0, 0.5, 0.0), rpy=(0.1, 0.2, 0.3), axis=(1, 2, 2)),
    ]
    ch = rnea.chain_from_tree(links, joints)
    assert len(ch) == 1 and not ch.plain[0]  # the general case: an axis onto z by a rotation
    c = np.array(c)
    i_axis = m * np.sum(np.cross(u, c) ** 2) + u @ np.diag(diag) @ u
    q = np.zeros((3, 6))
    q[:, 2] = [0.0, 0.7, -2.1]
    qdd = np.zeros((3, 6))
    qdd[:, 2] = [1.0, -4.0, 2.5]
    tau = np.empty((3, 6))
    rnea._block(ch, q, np.zeros((3, 6)), qdd, np.zeros(3), tau)
    np.testing.assert_allclose(tau[:, 2], i_axis * qdd[:, 2], rtol=1e-13)
    assert np.all(np.delete(tau, 2, axis=1) == 0.0)


def test_the_chain_of_the_paper():
    """Six actuated joints, the two couplers as mimic joints (x -1) of R1 and R4; the auxiliary
    links carry nothing, so they are dropped; every joint angle folds but R1, R3, R4's (whose
    axes turn from the parent's)."""
    ch = rnea.chain(Design.paper())
    assert ch.names == ("R0", "R1", "R1_coupler", "R2", "R3", "R4", "R4_coupler", "R5")
    assert list(ch.source) == [0, 1, 1, 2, 3, 4, 4, 5]
    assert list(ch.multiplier) == [1, 1, -1, 1, 1, 1, -1, 1]
    assert list(ch.parent) == [-1, 0, 1, 2, 3, 4, 5, 6]
    assert ch.mass.sum() == pytest.approx(Design.paper().m1 + Design.paper().m2, rel=1e-15)


def test_motion_of_the_wrong_shape_is_refused():
    d = Design.paper()
    with pytest.raises(InputError, match="acceleration"):
        rnea.inverse_dynamics(d, np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((2, 6)))
    with pytest.raises(InputError, match="dtheta"):
        rnea.inverse_dynamics(d, np.zeros((3, 5)), np.zeros((3, 5)), np.zeros((3, 5)))


def test_chain_is_read_once_per_design():
    d = DESIGNS["realistic+payload"]
    assert rnea.chain(d) is rnea.chain(d.replace())
    # every body of the design moves with some joint: the chain carries all of their mass
    total = sum(b.mass_kg for b in bodies(d))
    assert math.isclose(rnea.chain(d).mass.sum(), total, rel_tol=1e-15)


@pytest.mark.parametrize("name", DESIGNS)
def test_the_pinocchio_reference_carries_the_design_bodies_only(name):
    """The URDF gives every massless moved link a floor inertial for MuJoCo (FLOOR_KG); the
    reference takes exactly those out, so that it carries the tree's inertials, one per link."""
    import xml.etree.ElementTree as ET

    from app.export.urdf import urdf_xml
    from app.export.urdf.writer import FLOOR_KG
    from app.model.tree import build_tree

    def inertials(xml):
        links = [el for el in ET.fromstring(xml).iter("link") if el.find("inertial") is not None]
        return {link.get("name"): float(link.find("inertial/mass").get("value")) for link in links}

    design = DESIGNS[name]
    full, kept = inertials(urdf_xml(design)), inertials(dynamics.design_urdf_xml(design))
    tree = {link.name: link.inertial[0] for link in build_tree(design)[0] if link.inertial}
    assert kept == tree
    assert {k: v for k, v in full.items() if k not in kept} == dict.fromkeys(
        set(full) - set(kept), FLOOR_KG
    )
    assert set(full) - set(kept)  # there are floors to take out
