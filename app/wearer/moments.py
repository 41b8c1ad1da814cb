"""The wearer's load: the moment the wearer's muscles supply about the shoulder centre and at the
elbow to hold the arm (and a payload), without the device, with it worn with the motors off
(springs only), and with the motors on. SI units (N*m); the designer's N*mm at the edges.

The wearer's coordinates (static, the device aligned: S is the glenohumeral centre): the
glenohumeral orientation (th2, th3, th4 with the elbow held, i.e. th5 turning with th4) and the
elbow flexion phi = th4 - th5 (app.wearer.anatomy). By virtual work the wearer's generalised
torques are the exoskeleton's joint torques tau mapped through that change of coordinates
(th5 = th4 - phi): about the R4 axis the shoulder carries tau4 + tau5 (the parallelogram passes
R5's torque to the shoulder), and the elbow flexion moment is dV/dphi = -tau5.

As a 3-D moment about S: A^T M = (tau2, tau3, tau4 + tau5), A's columns the unit axes of R2, R3
and R4 (the upper arm's angular velocity per unit th2, th3, th4 with the elbow held; they meet
at S). With the holding torques of the arm and payload, M = -sum (c_i - S) x m_i g exactly (the
tests check it); with the balanced torques (springs on, motors off) M is what the wearer still
supplies. det A = -cos th3 (the R2, R3, R4 axes are coplanar at th3 = +/-90 deg): there the
springs' torque at R4 maps to a large moment, which is physics, not a numerical fault; Table 2
keeps th3 within -70..80 deg (|1/cos th3| <= 5.8).

Published relief for comparison (README): Huysamen et al., Appl Ergon 70:148, 2018 (a passive
industrial arm support, 2 kg overhead): medial deltoid EMG -62%, biceps -49%; Gillette et al.,
Wearable Technol 2022 (field study): anterior deltoid -3.2 %MVC overall.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from app.core.units import NMM_PER_NM
from app.design import bodies
from app.design.design import Design
from app.design.kinematics import Kinematics, forward
from app.model import statics
from app.wearer.poses import Poses


@dataclass(frozen=True)
class WearerLoad:
    """What the wearer's muscles supply at N poses. shoulder_nm: (N, 3) moment about S on the
    upper arm, global axes, N*m; elbow_nm: (N,) elbow flexion moment, N*m (flexor positive)."""

    shoulder_nm: np.ndarray
    elbow_nm: np.ndarray

    @cached_property
    def shoulder_magnitude_nmm(self) -> np.ndarray:
        """|M| about S, N*mm, (N,) (computed once: a report reads it several times)."""
        return np.linalg.norm(self.shoulder_nm, axis=1) * NMM_PER_NM

    @cached_property
    def elbow_magnitude_nmm(self) -> np.ndarray:
        """|elbow flexion moment|, N*mm, (N,)."""
        return np.abs(self.elbow_nm) * NMM_PER_NM


def _axes(kin: Kinematics) -> np.ndarray:
    T = kin.T_base_frame
    return np.stack([T[:, 0, :3, 0], T[:, 2, :3, 2], T[:, 3, :3, 1]], axis=-1)


def shoulder_axes(design: Design, theta: np.ndarray) -> np.ndarray:
    """A (N, 3, 3): columns the unit axes of R2 (x of frame 0), R3 (z of frame 2) and R4 (y of
    frame 3), global frame, at absolute angles ``theta`` (N, 6) rad."""
    return _axes(forward(design, theta))


def from_joint_torques(
    design: Design, theta: np.ndarray, tau_nm: np.ndarray, axes: np.ndarray | None = None
) -> WearerLoad:
    """The wearer's load for exoskeleton joint torques ``tau_nm`` (N, 6) in the holding-torque
    convention (what must be supplied about each joint), at absolute angles ``theta`` (N, 6);
    ``axes``: :func:`shoulder_axes` at them if already known."""
    generalised = np.stack([tau_nm[:, 2], tau_nm[:, 3], tau_nm[:, 4] + tau_nm[:, 5]], axis=-1)
    A = shoulder_axes(design, theta) if axes is None else axes
    M = np.linalg.solve(np.swapaxes(A, 1, 2), generalised[..., None])[..., 0]
    return WearerLoad(shoulder_nm=M, elbow_nm=-tau_nm[:, 5])


def _arm_and_payload_holding(design: Design, theta: np.ndarray) -> np.ndarray:
    """Holding torques (N*m, (N, 6)) of the arm (m1, m2) and the payload alone: no device."""
    payload = [b for b in bodies.device_bodies(design) if b.name == "payload"]
    return statics.bodies_holding(design, payload, np.sin(theta), np.cos(theta), arm=True)


def _load(p: Poses, tau_nm: np.ndarray) -> WearerLoad:
    """from_joint_torques at the poses ``p`` (checked against Table 2), the axes kept."""
    theta = p.checked_theta
    axes = p.once("shoulder_axes", lambda: _axes(p.kinematics))
    return from_joint_torques(p.design, theta, tau_nm, axes)


def unassisted(design: Design, dtheta_rad) -> WearerLoad:
    """No device: the wearer holds the arm and the payload (at the hand, Q) alone.
    ``dtheta_rad``: (6,) or (N, 6) rad, or app.wearer.poses.Poses (then kept there)."""
    p = Poses.of(design, dtheta_rad)
    return p.once("unassisted", lambda: _load(p, _arm_and_payload_holding(design, p.checked_theta)))


def springs_only(design: Design, dtheta_rad) -> WearerLoad:
    """The device worn with its motors off: the wearer supplies what R2..R5 still need after
    the springs (the balanced torques: arm, payload and the device's own links and motors,
    less the springs at R4 and R5), mapped to the wearer's joints."""
    p = Poses.of(design, dtheta_rad)
    return p.once("springs_only", lambda: _load(p, p.evaluation.balanced))


def device(design: Design, dtheta_rad, motor_limits_nm: np.ndarray | None = None) -> WearerLoad:
    """Motors on. The motors at R2..R5 supply the balanced torques, up to ``motor_limits_nm``
    ((4,) N*m, R2..R5; None: unlimited, then the wearer supplies nothing statically); the
    wearer supplies what is past a limit."""
    p = Poses.of(design, dtheta_rad)

    def compute() -> WearerLoad:
        balanced = p.evaluation.balanced
        left = np.zeros_like(balanced)
        if motor_limits_nm is not None:
            lim = np.asarray(motor_limits_nm, dtype=float).reshape(4)
            motor = np.clip(balanced[:, 2:6], -lim, lim)
            left[:, 2:6] = balanced[:, 2:6] - motor
        return _load(p, left)

    return p.once("device", compute) if motor_limits_nm is None else compute()


RELIEF_MIN_NMM = 1.0  # an unassisted moment below this is "nothing needed": no share of it


def relief_pct(unassisted_nmm: np.ndarray, assisted_nmm: np.ndarray) -> np.ndarray:
    """Per pose, 100 (1 - assisted / unassisted) of two magnitudes; NaN where nothing is
    needed unassisted (below RELIEF_MIN_NMM: a share of a rounding error means nothing;
    negative: the device adds load)."""
    u = np.asarray(unassisted_nmm, dtype=float)
    a = np.asarray(assisted_nmm, dtype=float)
    need = u >= RELIEF_MIN_NMM
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(need, 100.0 * (1.0 - a / np.where(need, u, 1.0)), np.nan)


def task_relief(design: Design, dtheta_rad) -> dict[str, dict[str, float]]:
    """Relief over a task (poses (N, 6) rad) in %, of the mean and of the peak magnitude, for
    the shoulder and the elbow, springs only and with the motors on (unlimited)."""
    p = Poses.of(design, dtheta_rad)
    un, so, dev = unassisted(design, p), springs_only(design, p), device(design, p)
    out: dict[str, dict[str, float]] = {}
    for part in ("shoulder", "elbow"):
        base = getattr(un, f"{part}_magnitude_nmm")
        for name, load in (("springs_only", so), ("device", dev)):
            m = getattr(load, f"{part}_magnitude_nmm")
            out[f"{part}_{name}"] = {
                "mean_pct": float(relief_pct(base.mean(), m.mean())),
                "peak_pct": float(relief_pct(base.max(), m.max())),
            }
    return out
