"""Holding torques of the static model (Sect. 4.2, Eqs. 20-41) for whole designs and for sets
of bodies, SI units, through the terms of app.model.terms; and the potential they derive from.

Sign convention used everywhere in ExoProto: the *holding torque* tau_i = dV/dth_i, the torque
an actuator must supply about joint i (positive about the joint's axis) to hold the pose; it
equals Pinocchio's generalized gravity. As printed, the paper's M1, M3, M4 and M5 are -tau and
M2 is +tau: compare magnitudes.
"""

from __future__ import annotations

import numpy as np

from app.core.units import MM, G
from app.design.bodies import Body, moments
from app.design.design import Design
from app.design.kinematics import forward
from app.model import terms
from app.model.extra_masses import moments_row
from app.model.params import params

__all__ = [
    "bodies_holding",
    "bodies_potential",
    "holding_from_sincos",
    "holding_torques",
    "potential_energy",
]


def holding_from_sincos(q, s: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Holding torques tau0..tau5 in N*m, (N, 6), of the parameter vector ``q``
    (app.model.params) from sin/cos of the absolute angles (N, 6; column 0 never read)."""
    out = np.zeros(s.shape, dtype=np.result_type(s, c))
    sc = [x[:, j] for j in range(1, 6) for x in (s, c)]
    for col, tau in enumerate(terms.holding(q, *sc), start=1):
        out[:, col] = tau
    return out


def holding_torques(design: Design, theta: np.ndarray) -> np.ndarray:
    """Holding torques in N*m, (N, 6), for absolute angles ``theta`` (N, 6) in radians: every
    mass of the design (the arm's two, the device's bodies and any payload)."""
    theta = np.asarray(theta, dtype=np.float64)
    return holding_from_sincos(params(design), np.sin(theta), np.cos(theta))


def bodies_parameters(design: Design, body_list: list[Body], arm: bool = True) -> np.ndarray:
    """``params(design)`` with the DEVICE block holding ``body_list`` only (app.design.bodies
    bodies on the chain's frames) and, unless ``arm``, the arm's two masses left out."""
    q = params(design).copy()
    block = slice(terms.DEVICE, terms.DEVICE + terms.N_DEVICE)
    q[block] = moments_row(moments(design, body_list), design.l1 * MM) if body_list else 0.0
    if not arm:
        q[[terms.GIRDLE, terms.ARM, terms.FORE]] = 0.0
    return q


def bodies_holding(
    design: Design, body_list: list[Body], s: np.ndarray, c: np.ndarray, arm: bool = False
) -> np.ndarray:
    """Holding torques (N*m, (N, 6)) of ``body_list`` alone (with ``arm``: plus the arm's two
    masses) from sin/cos of the absolute angles (N, 6)."""
    return holding_from_sincos(bodies_parameters(design, body_list, arm), s, c)


def bodies_potential(design: Design, body_list: list[Body], theta: np.ndarray) -> np.ndarray:
    """The gravitational potential (J, (N,), up to a constant) of ``body_list`` alone at
    absolute angles ``theta`` (N, 6): :func:`app.model.terms.device_potential`, whose gradient
    is :func:`bodies_holding`."""
    q = bodies_parameters(design, body_list, arm=False)
    s, c = np.sin(theta), np.cos(theta)
    sc = [x[:, j] for j in range(1, 6) for x in (s, c)]
    block = [q[terms.DEVICE + i] for i in range(terms.N_DEVICE)]
    return np.asarray(terms.device_potential(*block, *sc)) + 0.0 * theta[:, 0]


def potential_energy(design: Design, theta: np.ndarray) -> np.ndarray:
    """Gravitational potential V = g (m1 z_arm + m2 z_forearm), J, (N,), from the A chain.

    Independent of the terms: it goes through the printed matrices and the mass positions.
    Works with complex ``theta`` (complex-step differentiation in the tests).
    """
    kin = forward(design, theta)
    return G * (design.m1 * kin.com_arm[:, 2] + design.m2 * kin.com_forearm[:, 2])
