"""The worn device as one system (app.wearer.coupled) against independent routes.

- A general minimiser (scipy's L-BFGS-B, within Table 2's box) on the total potential energy
  written again here from the printed A matrices (tests/helpers_model.py): the device's cuff
  points from those frames, the springs' energy from their 3D end points, the device's bodies
  from their positions, the motors' constant torque from ``evaluate`` at the posture. The same
  equilibrium: cuff points within 0.1 mm, the wearer's moments (recomputed here from the forces)
  within 0.5%, the same joints on their stops.
- With no device the wearer's moments are the rigid reading's unassisted ones (app.wearer.moments).
- The wearer's moments balance: gravity, the cuffs' forces and the muscles' moment sum to zero.
"""

from __future__ import annotations

import math

import helpers_model as ref
import numpy as np
import pytest
from scipy.optimize import minimize

from app import Design, evaluate
from app.core.errors import InputError
from app.core.paths import example
from app.model import springs
from app.studies.workspace import sample_increments
from app.wearer import coupled, moments, shoulder
from app.wearer.cuffs import Cuffs

MM = 1e-3
G = 9.81
POS_TOL_M = 0.1e-3  # the 0.1 mm
MOMENT_TOL = 0.005  # the 0.5%


def _postures(design: Design) -> np.ndarray:
    fixed = np.radians(
        [[0, 0, 0, 0, 0, 0], [0, -15, -5, 15, -45, -100], [5, -10, 20, -20, 30, -60]]
    )
    rng = sample_increments(design, 3, all_joints=True, seed=4)
    return np.vstack([fixed, rng])


def _frames(design: Design, theta: np.ndarray):
    """(S, u4, u5, y3) of the chain typed again from the printed A matrices."""
    T = ref.chained_frames(design, theta)
    R3 = T[3][:, :3, :3]
    y3 = R3[:, :, 1]
    S = T[3][:, :3, 3] + design.r2 * MM * y3
    t4, t5 = theta[:, 4], theta[:, 5]
    z = 0 * t4
    u4 = np.einsum("nij,nj->ni", R3, np.stack([np.sin(t4), z, np.cos(t4)], -1))
    u5 = np.einsum("nij,nj->ni", R3, np.stack([np.sin(t5), z, np.cos(t5)], -1))
    return S, u4, u5, y3, T


def _cuff_points(design, theta, origin, cuffs: Cuffs, rho: float) -> np.ndarray:
    S, u4, u5, y3, _ = _frames(design, theta)
    origin = S if origin is None else origin
    up, fore = cuffs.positions_mm(design)
    c_u = origin + up * MM * u4
    c_f = origin + design.l4 * MM * u4 + fore * MM * u5
    return np.stack([c_u, c_u + rho * y3, c_u - rho * y3, c_f, c_f + rho * y3, c_f - rho * y3], 1)


def _setup(design: Design, dq: np.ndarray, cuffs: Cuffs, motors: str):
    k = cuffs.stiffness_n_per_mm * 1e3
    kt = coupled.TORSION_NM_PER_DEG * 180.0 / math.pi  # N*m/rad
    rho = math.sqrt(2.0 * kt / k)  # three springs k/2, k/4, k/4: torsion k rho^2 / 2
    stiff = np.array([k / 2, k / 4, k / 4, k / 2, k / 4, k / 4])
    th_w = np.radians(design.theta0_deg) + dq[None]
    centre = shoulder.centre_m(design, th_w, "initial")
    arm_pts = _cuff_points(design, th_w, centre, cuffs, rho)
    k_spring = np.array(springs.stiffness_n_per_mm(design)) * 1e3
    tau = np.zeros(6)
    if motors == "on":
        tau[2:6] = evaluate(design, dq).balanced[0, 2:6]
    payload = design.payload_kg

    def energy(theta_flat):
        th = np.atleast_2d(theta_flat)
        d = _cuff_points(design, th, None, cuffs, rho) - arm_pts
        e = 0.5 * np.einsum("j,nj->n", stiff, np.sum(d * d, axis=-1))
        e = e + ref.spring_energy(design, th, k_spring) - th @ tau
        device = ref.total_potential(design, th) - ref.potential(design, th)
        if payload:  # the payload is the wearer's: at Q, the origin after A5
            device = device - G * payload * ref.chained_frames(design, th)[5][:, 2, 3]
        return e + device

    return energy, stiff, rho, th_w, centre, arm_pts


def _solve_independently(design, dq, cuffs, motors):
    energy, stiff, rho, th_w, centre, arm_pts = _setup(design, dq, cuffs, motors)
    th0 = np.radians(design.theta0_deg)
    bounds = list(zip(th0 + np.radians(design.dtheta_min_deg),
                      th0 + np.radians(design.dtheta_max_deg), strict=True))  # fmt: skip

    def fun(x):
        return float(energy(x)[0])

    def jac(x):
        return ref.complex_step_gradient(energy, x[None].astype(float))[0]

    res = minimize(fun, th_w[0], jac=jac, method="L-BFGS-B", bounds=bounds,
                   options={"ftol": 1e-16, "gtol": 1e-10, "maxiter": 5000})  # fmt: skip
    th = res.x[None]
    p_dev = _cuff_points(design, th, None, cuffs, rho)
    f_arm = stiff[None, :, None] * (p_dev - arm_pts)  # the device pulls the arm's points
    S, u4, u5, y3, T = _frames(design, th_w)
    shift = centre - S
    elbow = S + design.l4 * MM * u4 + shift
    grav = np.array([0, 0, -G])
    loads = [(S + design.a4 * MM * u4 + shift, design.m1),
             (S + design.l4 * MM * u4 + design.a5 * MM * u5 + shift, design.m2)]  # fmt: skip
    if design.payload_kg:
        loads.append((T[5][:, :3, 3] + shift, design.payload_kg))
    m_sh = sum(np.cross(p - centre, m * grav) for p, m in loads)
    m_sh = m_sh + np.cross(arm_pts - centre[:, None], f_arm).sum(axis=1)
    m_el = sum(np.cross(p - elbow, m * grav) for p, m in loads[1:])
    m_el = m_el + np.cross(arm_pts[:, 3:] - elbow[:, None], f_arm[:, 3:]).sum(axis=1)
    elbow_nm = -np.einsum("ni,ni->n", m_el, -y3)
    return res, th, p_dev, -m_sh, elbow_nm, jac


DESIGNS = {
    "paper": Design.paper(),
    "realistic + 1 kg": Design.load(example("realistic.json")).replace(payload_kg=1.0),
}


@pytest.mark.parametrize("motors", coupled.MOTORS)
@pytest.mark.parametrize("name", DESIGNS)
def test_the_equilibrium_is_the_minimum_of_the_total_potential(name, motors):
    design = DESIGNS[name]
    cuffs = Cuffs()
    dqs = _postures(design)
    eq = coupled.equilibrium(design, dqs, motors=motors, cuffs=cuffs)
    assert eq.residual_nm.max() <= 1e-4
    lo = np.radians(design.theta0_deg) + np.radians(design.dtheta_min_deg)
    hi = np.radians(design.theta0_deg) + np.radians(design.dtheta_max_deg)
    for i, dq in enumerate(dqs):
        res, th, p_dev, m_sh, m_el, jac = _solve_independently(design, dq, cuffs, motors)
        # the minimiser's own optimality: the gradient vanishes off the stops
        on_stop = (np.abs(th[0] - lo) < 1e-9) | (np.abs(th[0] - hi) < 1e-9)
        assert np.abs(jac(th[0])[~on_stop]).max() < 1e-5, res.message
        assert on_stop.tolist() == eq.at_stop[i].tolist()
        rho = coupled.cuff_springs(cuffs, coupled.TORSION_NM_PER_DEG)[1]
        th_i = np.radians(design.theta0_deg) + eq.dtheta[i : i + 1]
        ours = coupled._points_jacobian(design, th_i, cuffs, rho, np.zeros((1, 3)))[0]
        assert np.abs(ours - p_dev).max() <= POS_TOL_M
        scale = np.linalg.norm(m_sh[0])
        assert np.linalg.norm(eq.shoulder_nm[i] - m_sh[0]) <= MOMENT_TOL * scale
        assert abs(eq.elbow_nm[i] - m_el[0]) <= MOMENT_TOL * max(abs(m_el[0]), 0.05)


def test_the_closed_form_points_and_their_jacobian_follow_the_printed_chain():
    """coupled's closed-form chain against the printed A matrices (helpers), and its Jacobian
    against complex-step derivatives of those points."""
    design = DESIGNS["realistic + 1 kg"]
    cuffs, rho = Cuffs(upper_arm_mm=120.0), 0.02
    th = np.radians(design.theta0_deg) + sample_increments(design, 40, all_joints=True, seed=3)
    pts, jac = coupled._points_jacobian(design, th, cuffs, rho)
    assert np.abs(pts - _cuff_points(design, th, None, cuffs, rho)).max() < 1e-15
    for j in range(6):
        h = 1e-30
        pert = th.astype(complex)
        pert[:, j] += 1j * h
        want = _cuff_points(design, pert, None, cuffs, rho).imag / h
        assert np.abs(jac[..., j] - want).max() < 1e-14, j


def test_the_device_moves_and_loads_the_cuffs():
    """Not a trivial equilibrium: the device leaves the aligned pose by degrees at the end of
    Mov 3, the cuffs carry tens of newtons, and the springs relieve the shoulder."""
    design = Design.paper()
    dq = np.radians([0, -15, -5, 15, -45, -100])
    eq = coupled.equilibrium(design, dq, motors="off")
    assert np.degrees(np.abs(eq.dtheta - eq.dtheta_wearer)).max() > 1.0
    assert np.linalg.norm(eq.cuff_force_n, axis=2).max() > 10.0
    alone = np.linalg.norm(coupled.unassisted(design, dq)[0], axis=1)
    assert np.linalg.norm(eq.shoulder_nm, axis=1)[0] < 0.8 * alone[0]


def test_without_the_device_the_wearer_holds_what_the_rigid_reading_says():
    design = DESIGNS["realistic + 1 kg"]
    dq = sample_increments(design, 50, all_joints=True, seed=9)
    sh, el = coupled.unassisted(design, dq)
    rigid = moments.unassisted(design, dq)
    scale = np.abs(rigid.shoulder_nm).max()
    assert np.abs(sh - rigid.shoulder_nm).max() <= 1e-12 * scale * 1e3
    assert np.abs(el - rigid.elbow_nm).max() <= 1e-12 * scale * 1e3


def test_the_arm_is_in_balance():
    """Muscles + gravity + the cuffs' forces on the arm: zero moment about G (the muscles'
    moment is what the equilibrium reports)."""
    design = DESIGNS["realistic + 1 kg"]
    dq = _postures(design)
    eq = coupled.equilibrium(design, dq, motors="on")
    sh_alone, _ = coupled.unassisted(design, dq)
    # the cuffs' moment on the arm about G, from the forces on the device and their points
    arms = eq.cuff_point_m - eq.centre_m[:, None]
    cuff_on_arm = -(np.cross(arms, eq.cuff_force_n).sum(axis=1) + eq.cuff_couple_nm.sum(axis=1))
    # the device-side points differ from the arm's by the cuffs' stretch (mm): 1% of the moment
    assert np.abs(sh_alone - cuff_on_arm - eq.shoulder_nm).max() <= 0.01 * np.abs(sh_alone).max()


def test_bad_input_is_refused_naming_the_field():
    design = Design.paper()
    with pytest.raises(InputError, match="motors"):
        coupled.equilibrium(design, np.zeros(6), motors="maybe")
    with pytest.raises(InputError, match="stiffness_n_per_mm"):
        Cuffs(stiffness_n_per_mm=0.0)
    with pytest.raises(InputError, match="torsion"):
        coupled.equilibrium(design, np.zeros(6), torsion_nm_per_deg=-1.0)
    with pytest.raises(InputError, match=r"dtheta\[0, 5\]"):
        coupled.equilibrium(design, np.radians([0, 0, 0, 0, 0, 30]))
