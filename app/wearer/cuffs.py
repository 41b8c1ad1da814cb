"""The two cuffs that tie the arm to the device (the paper's "Arm Holder" and "Forearm Holder",
Sect. 2): per pose, each cuff's force and its pressure on the skin. N, mm, kPa at the edges.

Statics of the arm (two segments, the glenohumeral centre S and the elbow): the device's
support on the arm is what gravity asks less what the wearer's muscles still supply,
M_support = M_unassisted - M_wearer about S (3-D) and the same for the elbow's flexion moment
(app.wearer.moments). The cuffs carry it: forces F_u at the upper-arm cuff and F_f at the forearm
cuff, each across its segment (a strap presses, it does not pull along the limb), and a twist
T_u of the upper-arm cuff about the arm's long axis u4 (Schiebl et al. measured the cuff's
torsional stiffness too, about 0.03 N*m/deg), such that
(p_u - S) x F_u + (p_f - S) x F_f + T_u u4 = M_support and ((p_f - E) x F_f) . flexion axis =
elbow support. Six equations, seven unknowns: the least-norm solution, with the twist counted as
its shear force T_u / rho at the skin (rho the arm's radius), so that forces and twist share the
load evenly. Without the twist a nearly straight elbow would need a forearm-cuff force of
hundreds of newtons to turn the arm about its own axis.

Misalignment's share: where the wearer's glenohumeral centre is off the device's S by delta
(app.wearer.shoulder), the arm sits delta away from the device's arm, and each cuff, a compliant
connection of stiffness k (Schiebl et al., Sensors 25:4605, 2025: 2.1-4.5 N/mm in translation at
the upper arm, 21 subjects), pulls it back by -k delta_perp (the part of delta across its
segment). That share is added to the support's; its own moment about the wearer's centre is not
fed back into the muscles' moment (a first-order model: the cuffs' compliance is the only
compliance).

Pressure = |force| / contact area, the area the cuff's width times the share of the limb's
circumference it bears on. Thresholds (no upper-arm threshold was found; these are from other
body sites and say so): Kermavnar et al., Ergonomics 63:618, 2020 (circumferential cuff
compression at the lower limb, at the knee): discomfort 13.7-30.4 kPa, pain 52.9-60.6 kPa;
Huysamen et al., Appl Ergon 68:125, 2018: 47.6-51.7 kPa measured at the shoulders under an
active lifting exoskeleton (a reference of what a worn device applies, not a threshold).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.core.units import MM
from app.design.design import Design
from app.wearer import moments, shoulder
from app.wearer.poses import Poses

MODES = ("springs_only", "device")


@dataclass(frozen=True)
class Threshold:
    name: str
    lo_kpa: float
    hi_kpa: float
    site: str
    source: str


_KERMAVNAR = "Kermavnar et al., Ergonomics 63:618, 2020"
THRESHOLDS: tuple[Threshold, ...] = (
    Threshold("discomfort", 13.7, 30.4, "lower limb, cuff at the knee", _KERMAVNAR),
    Threshold("pain", 52.9, 60.6, "lower limb, cuff at the knee", _KERMAVNAR),
    Threshold(
        "measured under a lifting exoskeleton (reference, not a threshold)",
        47.6,
        51.7,
        "shoulders",
        "Huysamen et al., Appl Ergon 68:125, 2018",
    ),
)


def pressure_level(kpa: np.ndarray) -> np.ndarray:
    """'below discomfort', 'discomfort' or 'pain' per pressure (kPa), from the lower ends of
    Kermavnar et al.'s ranges (13.7 and 52.9 kPa)."""
    kpa = np.asarray(kpa, dtype=float)
    return np.where(
        kpa >= THRESHOLDS[1].lo_kpa,
        "pain",
        np.where(kpa >= THRESHOLDS[0].lo_kpa, "discomfort", "below discomfort"),
    )


# field: (unit, description, lo, hi, reason)
CUFF_FIELDS: dict[str, tuple[str, str, float, float, str]] = {
    "upper_arm_mm": ("mm", "upper-arm cuff centre from S along the arm", 0, 450, "on the arm"),
    "upper_arm_width_mm": ("mm", "upper-arm cuff width", 20, 200, "a strap to a wide shell"),
    "forearm_mm": ("mm", "forearm cuff centre from the elbow along the forearm", 0, 350, "on it"),
    "forearm_width_mm": ("mm", "forearm cuff width", 20, 200, "a strap to a wide shell"),
    "stiffness_n_per_mm": (
        "N/mm",
        "cuff stiffness in translation",
        0.5,
        20,
        "soft tissue and padding; measured 2.1-4.5 N/mm (Schiebl et al. 2025)",
    ),
    "upper_arm_circumference_mm": ("mm", "upper arm at the cuff", 180, 500, "adult arms"),
    "forearm_circumference_mm": ("mm", "forearm at the cuff", 140, 400, "adult forearms"),
    "contact_fraction": (
        "-",
        "share of the circumference the cuff bears on",
        0.1,
        1.0,
        "a half shell presses on about half the limb",
    ),
}


@dataclass(frozen=True)
class Cuffs:
    """The two cuffs. Positions None: the middle of the upper arm (0.5 l4) and 0.6 l5 from the
    elbow (over the forearm's muscle belly). Stiffness: the middle of Schiebl et al.'s range.
    Circumferences: assumptions for an adult man at the cuffs (not cited figures; set your own)."""

    upper_arm_mm: float | None = None
    upper_arm_width_mm: float = 60.0
    forearm_mm: float | None = None
    forearm_width_mm: float = 60.0
    stiffness_n_per_mm: float = 3.3
    upper_arm_circumference_mm: float = 300.0
    forearm_circumference_mm: float = 250.0
    contact_fraction: float = 0.5

    def __post_init__(self) -> None:
        for key, (unit, what, lo, hi, reason) in CUFF_FIELDS.items():
            value = getattr(self, key)
            if value is None and key in ("upper_arm_mm", "forearm_mm"):
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(key, value, f"a number in {unit} ({what})")
            if not (math.isfinite(value) and lo <= value <= hi):
                raise InputError(key, value, f"{lo:g} <= value <= {hi:g} {unit} ({what}: {reason})")

    def positions_mm(self, design: Design) -> tuple[float, float]:
        """(upper-arm cuff from S, forearm cuff from the elbow), mm, checked to sit on the links:
        a cuff off its link is refused naming the field, the value and the range."""
        up = 0.5 * design.l4 if self.upper_arm_mm is None else self.upper_arm_mm
        fore = 0.6 * design.l5 if self.forearm_mm is None else self.forearm_mm
        for key, pos, width, link, length in (
            ("upper_arm_mm", up, self.upper_arm_width_mm, "l4", design.l4),
            ("forearm_mm", fore, self.forearm_width_mm, "l5", design.l5),
        ):
            lo, hi = 0.5 * width, length - 0.5 * width
            if not lo <= pos <= hi:
                raise InputError(
                    key,
                    pos,
                    f"{lo:g} <= value <= {hi:g} mm: the cuff ({width:g} mm wide) on its link "
                    f"({link} = {length:g} mm)",
                )
        return up, fore

    def areas_mm2(self) -> tuple[float, float]:
        """Contact areas (upper arm, forearm), mm^2: width x circumference x contact share."""
        f = self.contact_fraction
        return (
            self.upper_arm_width_mm * self.upper_arm_circumference_mm * f,
            self.forearm_width_mm * self.forearm_circumference_mm * f,
        )


@dataclass(frozen=True)
class CuffLoads:
    """Per pose: force vectors on the arm, N, (N, 3) global frame (support and misalignment
    shares, and their sum), magnitudes, pressures (kPa) and areas (mm^2) of the two cuffs;
    upper_twist_nm (N,): the upper-arm cuff's moment about the arm's long axis, N*m;
    residual_nm (N,): the support the cuffs could not carry (0 but for rounding)."""

    upper_support_n: np.ndarray
    fore_support_n: np.ndarray
    upper_misalignment_n: np.ndarray
    fore_misalignment_n: np.ndarray
    area_mm2: tuple[float, float]
    upper_twist_nm: np.ndarray
    residual_nm: np.ndarray

    @property
    def upper_n(self) -> np.ndarray:
        return self.upper_support_n + self.upper_misalignment_n

    @property
    def fore_n(self) -> np.ndarray:
        return self.fore_support_n + self.fore_misalignment_n

    def force_n(self, cuff: str) -> np.ndarray:
        """|force| of 'upper_arm' or 'forearm', N, (N,)."""
        return np.linalg.norm(self.upper_n if cuff == "upper_arm" else self.fore_n, axis=1)

    def pressure_kpa(self, cuff: str) -> np.ndarray:
        area = self.area_mm2[0 if cuff == "upper_arm" else 1]
        return self.force_n(cuff) / area * 1e3  # N/mm^2 = MPa; x 1000 = kPa


def _cross_matrix(v: np.ndarray) -> np.ndarray:
    """[v]x (N, 3, 3): [v]x w = v x w."""
    z = np.zeros(len(v))
    return np.stack(
        [z, -v[:, 2], v[:, 1], v[:, 2], z, -v[:, 0], -v[:, 1], v[:, 0], z], axis=-1
    ).reshape(-1, 3, 3)


def support(
    design: Design, dtheta_rad, mode: str = "springs_only"
) -> tuple[np.ndarray, np.ndarray]:
    """The device's support on the arm: (moment about S (N, 3), elbow flexion moment (N,)), N*m:
    what gravity asks less what the wearer supplies in ``mode`` ('springs_only' or 'device').
    ``dtheta_rad``: (6,) or (N, 6) rad, or app.wearer.poses.Poses."""
    if mode not in MODES:
        raise InputError("mode", mode, f"one of {', '.join(repr(m) for m in MODES)}")
    p = Poses.of(design, dtheta_rad)
    un = moments.unassisted(design, p)
    worn = moments.springs_only(design, p) if mode == "springs_only" else moments.device(design, p)
    return un.shoulder_nm - worn.shoulder_nm, un.elbow_nm - worn.elbow_nm


def cuff_loads(
    design: Design,
    dtheta_rad,
    cuffs: Cuffs | None = None,
    mode: str = "springs_only",
    misaligned: bool = True,
    fitted: str = "initial",
) -> CuffLoads:
    """Each cuff's force at poses (6,) or (N, 6) rad: the support's share in equilibrium with
    the device's support (``mode``), plus, if ``misaligned``, the misalignment's share (the
    shoulder fitted as ``fitted``, app.wearer.shoulder). ``dtheta_rad`` may be a Poses
    (app.wearer.poses): the kinematics and loads kept there are used."""
    cuffs = Cuffs() if cuffs is None else cuffs
    up_mm, fore_mm = cuffs.positions_mm(design)
    poses = Poses.of(design, dtheta_rad)
    m_sup, e_sup = support(design, poses, mode)
    kin = poses.kinematics
    mm = MM
    u4 = (kin.elbow - kin.S) / (design.l4 * mm)
    u5 = (kin.com_forearm - kin.elbow) / (design.a5 * mm)
    flex_axis = -kin.T_base_frame[:, 3, :3, 1]
    r_u = up_mm * mm * u4  # from S
    r_fe = fore_mm * mm * u5  # from the elbow
    r_f = design.l4 * mm * u4 + r_fe
    n = len(poses)
    rho = cuffs.upper_arm_circumference_mm * mm / (2.0 * np.pi)  # the arm's radius, m
    A = np.zeros((n, 6, 7))
    A[:, 0:3, 0:3] = _cross_matrix(r_u)
    A[:, 0:3, 3:6] = _cross_matrix(r_f)
    A[:, 0:3, 6] = rho * u4  # the upper-arm cuff's twist, as a shear force t at the skin
    A[:, 3, 3:6] = np.einsum("ni,nij->nj", flex_axis, _cross_matrix(r_fe))
    A[:, 4, 0:3] = u4
    A[:, 5, 3:6] = u5
    b = np.concatenate([m_sup, e_sup[:, None], np.zeros((n, 2))], axis=1)
    # six equations, seven unknowns: the least-norm solution (forces and the twist's shear
    # force in N alike), per pose
    x = np.einsum("nij,nj->ni", np.linalg.pinv(A), b)
    residual = np.linalg.norm(np.einsum("nij,nj->ni", A, x) - b, axis=1)
    if misaligned:
        k = cuffs.stiffness_n_per_mm * 1e3  # N/m
        delta = shoulder.misalignment(design, poses, fitted).offset_m
        mis_u = -k * (delta - np.einsum("ni,ni->n", delta, u4)[:, None] * u4)
        mis_f = -k * (delta - np.einsum("ni,ni->n", delta, u5)[:, None] * u5)
    else:
        mis_u = mis_f = np.zeros((n, 3))
    return CuffLoads(x[:, :3], x[:, 3:6], mis_u, mis_f, cuffs.areas_mm2(), rho * x[:, 6], residual)
