"""Holding torques of the static model (Sect. 4.2, Eqs. 20-41), SI units.

Sign convention used everywhere in ExoProto: the *holding torque* tau_i = dV/dth_i with
V = g * (m1 z_arm + m2 z_forearm). It is the torque an actuator must supply about joint i
(positive about the joint's axis) to hold the pose; it equals Pinocchio's generalized gravity.
As printed, the paper's M1, M3, M4 and M5 are -tau and M2 is +tau: compare magnitudes.

The closed forms below keep the paper's intermediate quantities (h, v, f) and are made
quadrant-safe: Eq. 22's r cos(th2 + arctan(-v/h3)) is expanded to h3 cos th2 + v sin th2 (the
printed arctan fails at th3 = 0, the initial pose), and Eq. 37's square roots are replaced by
the signed lever arms they stand for.
"""

from __future__ import annotations

import numpy as np

from .design import Design, G
from .kinematics import forward


def sincos(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sin and cos of ``theta`` through the half-angle tangent.

    numpy's float64 sin and cos run a scalar loop; its tan is vectorised and about five times
    faster, so t = tan(th/2), sin = 2t/(1+t^2), cos = (1-t^2)/(1+t^2) is the cheaper route.
    The result agrees with np.sin/np.cos to a few ulp (tested).
    """
    t = np.tan(0.5 * theta)
    t2 = t * t
    inv = 1.0 / (1.0 + t2)
    return 2.0 * t * inv, (1.0 - t2) * inv


def holding_from_sincos(design: Design, s: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Holding torques tau0..tau5 in N*m, (N, 6), from sin/cos of the absolute angles (N, 6)."""
    mm = 1e-3
    m1, m2 = design.m1, design.m2
    l1, l4 = design.l1 * mm, design.l4 * mm
    a4, a5 = design.a4 * mm, design.a5 * mm
    s1, s2, s3, s4, s5 = (s[:, i] for i in range(1, 6))
    c1, c2, c3, c4, c5 = (c[:, i] for i in range(1, 6))
    out = np.empty(s.shape)
    out[:, 0] = 0.0  # R0 turns about the vertical: gravity does no work on it
    # Eq. 20 (M1 = -tau1): the scapular parallelogram leaves only th1.
    out[:, 1] = -l1 * (m1 + m2) * G * c1
    # Eqs. 26-33: lever arms in the link-4 / link-5 planes.
    h4_m1 = a4 * s4  # Eq. 28
    h4 = l4 * s4  # Eq. 29
    h5_m2 = a5 * s5  # Eq. 30
    v4_m1 = -a4 * c4  # Eq. 31
    v4 = -l4 * c4  # Eq. 32
    v5_m2 = -a5 * c5  # Eq. 33
    h3_m1 = h4_m1 * s3  # Eq. 26
    h3_m2 = (h4 + h5_m2) * s3  # Eq. 27
    # Eqs. 21-25, quadrant-safe: r cos(th2 + atan2(-v, h3)) = h3 cos th2 + v sin th2.
    h2_m1 = h3_m1 * c2 + v4_m1 * s2
    h2_m2 = h3_m2 * c2 + (v4 + v5_m2) * s2
    out[:, 2] = G * (m1 * h2_m1 + m2 * h2_m2)  # Eq. 21 (M2 = +tau2)
    # Eq. 34: gravity per unit mass in CS3, f = R3^T R2^T (0, 0, -g).
    fx3 = -G * s2 * s3
    fy3 = -G * s2 * c3
    fz3 = -G * c2
    # Eq. 37 (M3 = -tau3), with the signed lever arms h4_m1 and h4 + h5_m2.
    out[:, 3] = -(m1 * fy3 * h4_m1 + m2 * fy3 * (h4 + h5_m2))
    # Eqs. 35, 38 (M4 = -tau4): x component in CS4, f_x = cos th4 fx3 - sin th4 fz3.
    out[:, 4] = -(m1 * a4 + m2 * l4) * (c4 * fx3 - s4 * fz3)
    # Eqs. 36, 39 (M5 = -tau5).
    out[:, 5] = -m2 * a5 * (c5 * fx3 - s5 * fz3)
    return out


def holding_torques(design: Design, theta: np.ndarray) -> np.ndarray:
    """Holding torques in N*m, (N, 6), for absolute angles ``theta`` (N, 6) in radians."""
    s, c = sincos(np.asarray(theta, dtype=np.float64))
    return holding_from_sincos(design, s, c)


def potential_energy(design: Design, theta: np.ndarray) -> np.ndarray:
    """Gravitational potential V = g (m1 z_arm + m2 z_forearm), J, (N,), from the A chain.

    Independent of the closed forms above: it goes through the printed matrices and the mass
    positions. Works with complex ``theta`` (complex-step differentiation in the tests).
    """
    kin = forward(design, theta)
    return G * (design.m1 * kin.com_arm[:, 2] + design.m2 * kin.com_forearm[:, 2])
