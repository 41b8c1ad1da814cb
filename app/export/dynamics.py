"""Inverse dynamics of the whole load by Pinocchio on the generated URDF, SI units:
the reference route. ``evaluate`` runs ``app.model.rnea`` (no Pinocchio, batched); this module
stays the independent check it is tested against (tests/test_rnea.py, tests/test_dynamics.py)
and the Pinocchio model for the cross-checks and the benchmark.

The URDF of ``app.export.urdf`` carries every inertial of ``app.design.bodies`` (arm segments with
de Leva's tensors, the device's links and motors, the payload); Pinocchio loads it with mimic
joints, so the two parallelograms stay exact and the model has the six actuated joints only
(nq = nv = 6); the URDF's floor inertials for MuJoCo are taken out (:func:`design_urdf_xml`).
RNEA (the recursive Newton-Euler algorithm) on that model with gravity switched off gives the
part of the joint torque due to motion, M(q) a + C(q, v) v: the *inertial* torque. Gravity
stays with the closed forms of ``app.model.statics`` and ``app.design.bodies``.

Pinocchio is the one library this module uses; it builds one model per design (cached). Import
it only where Pinocchio may load (never on the ``report`` / ``torques`` path).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pinocchio as pin

from app.core.joints import JOINTS
from app.design.design import Design


@dataclass(frozen=True)
class RigidBodyModel:
    """Pinocchio's model of one design. ``iq`` / ``iv``: where joint R0..R5 sits in q / v."""

    model: pin.Model
    iq: np.ndarray
    iv: np.ndarray


def _build(design: Design, gravity: bool) -> RigidBodyModel:
    model = pin.buildModelFromXML(design_urdf_xml(design), mimic=True)
    if model.nq != 6 or model.nv != 6:
        raise RuntimeError(f"the URDF gives nq = {model.nq}, nv = {model.nv}: expected 6, 6")
    if not gravity:
        model.gravity = pin.Motion.Zero()
    iq = np.array([model.idx_qs[model.getJointId(j)] for j in JOINTS])
    iv = np.array([model.idx_vs[model.getJointId(j)] for j in JOINTS])
    return RigidBodyModel(model, iq, iv)


def design_urdf_xml(design: Design) -> str:
    """The design's URDF text without the floor inertials (FLOOR_KG on links a joint moves but
    the design leaves massless, there for MuJoCo, which refuses a massless moving body): the
    bodies of ``app.design.bodies`` only, as ``evaluate`` and ``app.model.rnea`` carry them.
    (With the floors, torques differ by up to ~5e-12 N*m at 10 rad/s^2.)"""
    from app.export.urdf import urdf_xml  # the URDF package draws meshes; imported when needed only
    from app.export.urdf.writer import FLOOR_KG, FLOOR_KGM2

    root = ET.fromstring(urdf_xml(design))
    for link in root.iter("link"):
        el = link.find("inertial")
        if el is None or _value(el, "mass", "value") != FLOOR_KG:
            continue
        moments = [_value(el, "inertia", k) for k in ("ixx", "iyy", "izz")]
        if moments == [FLOOR_KGM2] * 3:
            link.remove(el)
    return ET.tostring(root, encoding="unicode")


def _value(el: ET.Element, tag: str, key: str) -> float:
    """The number in ``<tag key=...>`` under ``el`` (the URDF writer writes both)."""
    child = el.find(tag)
    text = None if child is None else child.get(key)
    assert text is not None, f"<{el.tag}> has no <{tag} {key}=...>"
    return float(text)


@lru_cache(maxsize=16)
def rigid_body_model(design: Design, gravity: bool = False) -> RigidBodyModel:
    """The Pinocchio model of ``design`` (built once per design; gravity off by default)."""
    return _build(design, gravity)


def inverse_dynamics(
    design: Design,
    dtheta: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    gravity: bool = False,
) -> np.ndarray:
    """Joint torques (N, 6) in N*m by Pinocchio's RNEA, one ``pin.rnea`` call per pose, at
    increments ``dtheta`` (rad), joint velocities (rad/s) and accelerations (rad/s^2), each
    (N, 6), in the order R0..R5. Without gravity (the default) this is the inertial part
    M(q) a + C(q, v) v; with it, the whole torque. The reference of
    :func:`app.model.rnea.inverse_dynamics` (same arguments, same result to ~1e-15 relative)."""
    rb = rigid_body_model(design, gravity)
    model, data = rb.model, rb.model.createData()
    n = dtheta.shape[0]
    q = np.zeros((n, 6))
    v = np.zeros((n, 6))
    a = np.zeros((n, 6))
    q[:, rb.iq] = dtheta
    v[:, rb.iv] = velocity
    a[:, rb.iv] = acceleration
    out = np.empty((n, 6))
    for k in range(n):
        out[k] = pin.rnea(model, data, q[k], v[k], a[k])
    return out[:, rb.iv]


def mass_matrix(design: Design, dtheta: np.ndarray) -> np.ndarray:
    """Joint-space mass matrix M(q), (N, 6, 6) kg*m^2, by Pinocchio's CRBA (R0..R5 order).

    Trap (Pinocchio 4.1 with mimic joints): CRBA adds the mimic joints' blocks into ``data.M``
    without clearing them, so a Data reused from an earlier call gives a wrong M (off by
    0.4-1.3 kg*m^2 from the second pose on). A fresh Data per pose avoids it; RNEA is
    not affected (tests/test_dynamics.py checks both against an independent Lagrangian).
    """
    rb = rigid_body_model(design)
    model = rb.model
    out = np.empty((dtheta.shape[0], 6, 6))
    q = np.zeros(6)
    for k, dq in enumerate(dtheta):
        q[rb.iq] = dq
        M = np.array(pin.crba(model, model.createData(), q))
        M = np.triu(M) + np.triu(M, 1).T  # CRBA's defined part is the upper triangle
        out[k] = M[np.ix_(rb.iv, rb.iv)]
    return out
