"""The moving shoulder: the wearer's glenohumeral centre follows the arm's elevation
(scapulohumeral rhythm), the device's shoulder centre S follows R0 and R1 only. Metres inside,
mm at the edges.

Rhythm (Klopcar & Lenarcic, "Kinematical shoulder complex model", 5th International Shoulder
Complex Conference, 2004, the bilateral fits of their slides; the model itself: Klopcar, Tomsic
& Lenarcic, J Biomech 40:86, 2007, whose inner shoulder joint has an elevation/depression and a
retraction/protraction rotation that depend on the humeral elevation only). With phi the
humeral elevation, signed + for an arm in front of the frontal plane and - behind it, deg:

    girdle elevation    e = 0 for 0 <= phi < 30,  0.31 phi - 9.3 above,  -0.23 phi below 0
    girdle protraction  p = 0 for 0 <= phi < 70,  -0.21 phi + 14.7 above (retraction),
                            0.3 phi below 0 (retraction)

(the slides' text lost some signs; these readings are the ones continuous at 0, 30 and 70 deg).
The slides' small change of the girdle's length with elevation (under 0.7% per 10 deg) is left
out.

Geometry (assumptions, stated): the girdle is a lever from the sternoclavicular joint to the
glenohumeral centre, pointing laterally (-y for the right arm) at rest, of length
``GIRDLE_LENGTH_M`` x (body height / 1.8 m) (170 mm at 1.8 m: a clavicle of about 150 mm plus
the acromion-to-centre offset). It turns by e about the anterior axis and p about the vertical:
GH = SC + L (sin p cos e, -cos p cos e, sin e).

Fitting (``fitted``): 'initial' (the default) puts the glenohumeral centre on the device's S at
the paper's initial pose (th = th0 of Table 2: 74 deg of elevation, the girdle already raised
13.6 deg), the pose the device's geometry is drawn for, as if it were strapped on in that pose;
'rest' puts it on S with the girdle at rest (humeral elevation under 30 deg) and R0, R1 at their
initial angles (then the paper's initial pose itself is 40 mm off). The
misalignment, and with it the cuffs' forces, depend on this choice: say which one you use.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.core.units import MM
from app.design.body import body_height_m
from app.design.design import Design
from app.design.kinematics import as_batch, forward, theta_rad
from app.wearer.arm_angles import Angles
from app.wearer.poses import Poses

GIRDLE_LENGTH_M = 0.170  # at a body height of 1.8 m (an assumption, see the module)
_REFERENCE_HEIGHT_M = 1.8
FITTINGS = ("rest", "initial")


def girdle_angles_deg(signed_elevation_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(elevation, protraction) of the shoulder girdle, deg, from the signed humeral elevation
    (deg: + in front of the frontal plane, - behind), Klopcar & Lenarcic's rhythm."""
    phi = np.asarray(signed_elevation_deg, dtype=float)
    elevation = np.where(phi < 0, -0.23 * phi, np.where(phi < 30.0, 0.0, 0.31 * phi - 9.3))
    protraction = np.where(phi < 0, 0.3 * phi, np.where(phi < 70.0, 0.0, -0.21 * phi + 14.7))
    return elevation, protraction


def girdle_length_m(design: Design) -> float:
    """Sternoclavicular joint to glenohumeral centre, m, scaled with the design's body height."""
    return GIRDLE_LENGTH_M * body_height_m(design) / _REFERENCE_HEIGHT_M


def _lever(e_rad: np.ndarray, p_rad: np.ndarray) -> np.ndarray:
    """Unit vector from the sternoclavicular joint to the glenohumeral centre, (N, 3)."""
    return np.stack(
        [np.sin(p_rad) * np.cos(e_rad), -np.cos(p_rad) * np.cos(e_rad), np.sin(e_rad)], axis=-1
    )


def _girdle_rad(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e, p = girdle_angles_deg(signed_elevation_deg(theta))
    return np.radians(e), np.radians(p)


def sternoclavicular_m(design: Design, fitted: str = "initial") -> np.ndarray:
    """The wearer's sternoclavicular joint (3,), m, global frame, for a fitting (see the module)."""
    return _sternoclavicular_m(design, _fitting(fitted)).copy()


def _fitting(fitted: str) -> str:
    if fitted not in FITTINGS:
        raise InputError("fitted", fitted, f"one of {', '.join(repr(f) for f in FITTINGS)}")
    return fitted


@functools.lru_cache(maxsize=32)
def _sternoclavicular_m(design: Design, fitted: str) -> np.ndarray:
    """sternoclavicular_m, kept per design and fitting (it is the same at every pose: the
    kinematics of the initial pose, once rather than at every pose of a drag)."""
    th = np.radians(np.asarray(design.theta0_deg, dtype=float))[None, :]
    s0 = forward(design, th).S[0]  # R0, R1 (and the arm) at their initial angles
    e, p = _girdle_rad(th) if fitted == "initial" else (np.zeros(1), np.zeros(1))
    out = s0 - girdle_length_m(design) * _lever(e, p)[0]
    out.setflags(write=False)
    return out


def signed_elevation_deg(theta: np.ndarray) -> np.ndarray:
    """Humeral elevation, deg, + with the elbow in front of the frontal plane, - behind."""
    a = Angles(theta)
    elevation = a.humeral_elevation_deg
    forward_component = a.upper_arm[0]  # the upper arm along the thorax's X_t (global x)
    return np.where(forward_component < 0, -elevation, elevation)


def centre_m(design: Design, theta: np.ndarray, fitted: str = "initial") -> np.ndarray:
    """The wearer's glenohumeral centre (N, 3), m, global frame, at absolute angles ``theta``."""
    sc = _sternoclavicular_m(design, _fitting(fitted))
    e, p = _girdle_rad(theta)
    return sc + girdle_length_m(design) * _lever(e, p)


@dataclass(frozen=True)
class Misalignment:
    """Per pose: offset_m (N, 3) wearer's glenohumeral centre minus the device's S, m (global);
    mm (N,) its length."""

    offset_m: np.ndarray

    @property
    def mm(self) -> np.ndarray:
        return np.linalg.norm(self.offset_m, axis=1) * 1e3


def misalignment(design: Design, dtheta_rad, fitted: str = "initial") -> Misalignment:
    """The wearer's glenohumeral centre against the device's S at increments (6,) or (N, 6) rad
    (or app.wearer.poses.Poses, then kept there)."""
    p = Poses.of(design, dtheta_rad)
    return p.once(
        f"misalignment {fitted}",
        lambda: Misalignment(centre_m(design, p.theta, fitted) - p.kinematics.S),
    )


# ---- follow the shoulder ----------------------------------------------------------------------
@dataclass(frozen=True)
class Follow:
    """The poses with R0, R1 set from the rhythm. dtheta_rad (N, 6): the new increments (the
    wearer's arm and elbow kept by re-solving R2..R5 where the limits allow); at_limit (N, 6)
    bool: the joints clipped onto a Table 2 limit; misalignment_mm (N,) after following."""

    dtheta_rad: np.ndarray
    at_limit: np.ndarray
    misalignment_mm: np.ndarray

    def ran_out(self) -> list[str]:
        """One line per joint that ran out of its range, with the share of poses."""
        out = []
        n = max(len(self.at_limit), 1)
        for j in range(6):
            k = int(self.at_limit[:, j].sum())
            if k:
                out.append(f"R{j} at its Table 2 limit in {k} of {n} poses ({100 * k / n:.0f}%)")
        return out


def _wrap_near(angle: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return reference + (angle - reference + np.pi) % (2 * np.pi) - np.pi


def follow(design: Design, dtheta_rad, fitted: str = "initial") -> Follow:
    """Set R0 and R1 so that S comes as close as it can to the wearer's glenohumeral centre
    (S moves on a sphere of radius sqrt(r1^2 + l1^2) about the base: the nearest point of it);
    R0 turns the whole arm, so R2, R3, R4 are re-solved to keep the upper arm's orientation
    (R = Rz(th0) Rx(th2) Rz(th3) Ry(th4), an X-Z-Y split) and R5 to keep the elbow flexion.
    Every joint is clipped onto its Table 2 range; ``at_limit`` says where they ran out."""
    dtheta = as_batch(dtheta_rad)
    th = theta_rad(design, dtheta)
    target = centre_m(design, th, fitted)  # depends on the arm's orientation only, which is kept
    mm = MM
    l1, r1 = design.l1 * mm, design.r1 * mm
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    th_lo = np.radians(np.asarray(design.theta0_deg)) + lo
    th_hi = np.radians(np.asarray(design.theta0_deg)) + hi
    # R0: the azimuth of the sphere's nearest point; then R1 the nearest point of the circle
    # that R1 sweeps at that (clipped) R0, so that a clipped R0 still gets the best R1
    radius = np.hypot(l1, r1)
    z = radius * target[:, 2] / np.linalg.norm(target, axis=1)
    th1 = np.arcsin(np.clip(-z / l1, -1.0, 1.0))
    th0 = np.arctan2(target[:, 1], target[:, 0]) - np.arctan2(-l1 * np.cos(th1), r1)
    want0 = _wrap_near(th0, th[:, 0])
    th0 = np.clip(want0, th_lo[0], th_hi[0])
    local_y = -np.sin(th0) * target[:, 0] + np.cos(th0) * target[:, 1]  # Rz(-th0) target
    want1 = _wrap_near(np.arctan2(-target[:, 2], -local_y), th[:, 1])
    th1 = np.clip(want1, th_lo[1], th_hi[1])
    # the upper arm's orientation, kept: Rx(th2) Rz(th3) Ry(th4) = Rz(-th0') Rz(th0) (...)
    s, c = np.sin(th), np.cos(th)
    n = len(th)
    z0, o = np.zeros(n), np.ones(n)

    def rz(a):
        return np.stack([np.cos(a), -np.sin(a), z0, np.sin(a), np.cos(a), z0, z0, z0, o], -1)

    rx2 = np.stack([o, z0, z0, z0, c[:, 2], -s[:, 2], z0, s[:, 2], c[:, 2]], -1).reshape(n, 3, 3)
    ry4 = np.stack([c[:, 4], z0, s[:, 4], z0, o, z0, -s[:, 4], z0, c[:, 4]], -1).reshape(n, 3, 3)
    R = rz(th[:, 0] - th0).reshape(n, 3, 3) @ rx2 @ rz(th[:, 3]).reshape(n, 3, 3) @ ry4
    th3 = np.arcsin(np.clip(-R[:, 0, 1], -1.0, 1.0))
    th2 = np.arctan2(R[:, 2, 1], R[:, 1, 1])
    th4 = _wrap_near(np.arctan2(R[:, 0, 2], R[:, 0, 0]), th[:, 4])
    th5 = th4 - (th[:, 4] - th[:, 5])
    new = np.stack([th0, th1, _wrap_near(th2, th[:, 2]), th3, th4, th5], axis=-1)
    new[:, 0], new[:, 1] = want0, want1
    inc = new - np.radians(np.asarray(design.theta0_deg))
    at_limit = (inc < lo - 1e-12) | (inc > hi + 1e-12)
    inc = np.clip(inc, lo, hi)
    return Follow(inc, at_limit, misalignment(design, inc, fitted).mm)
