"""The three balancing springs at R1, R4 and R5 (Sects. 3, 4.2), SI units.

Geometry (see the project's model notes): each spring's fixed end sits at distance c from its
joint axis along the "up" axis of the frame it is mounted on (z of the base frame for R1, z of
the link-3 frame for R4, and for R5, whose auxiliary link keeps the link-3 orientation); its
moving end sits at distance b along the driven link. Hence

    d1^2 = b1^2 + c1^2 + 2 b1 c1 sin th1
    d4^2 = b4^2 + c4^2 - 2 b4 c4 cos th4
    d5^2 = b5^2 + c5^2 - 2 b5 c5 cos th5

With the spring energy U = sum k/2 (d - d0)^2, the *spring torque* is the torque the spring
applies about its joint, -dU/dth, in the holding-torque sign convention; the *balanced* torque
(what the motor still supplies) is holding - spring = d(V + U)/dth. Eq. 45 prints cos th1 (as
here); Eqs. 46-47 print cos th4 and cos th5 where the geometry gives sin: read literally they
do not balance at all where gravity peaks.
"""

from __future__ import annotations

import functools

import numpy as np

from app.core.joints import JOINT_COLUMN, SPRING_JOINT_COLUMNS, SPRING_JOINTS
from app.core.units import MM, MM_PER_M
from app.design import bodies
from app.design.design import Design
from app.springs import parts as spring_parts
from app.springs import synthesis
from app.springs.geometry import SpringInstallation, range_angles_rad
from app.springs.parts import SpanCheck

__all__ = [
    "SPRING_COLUMNS",
    "SPRING_JOINTS",
    "can_slack",
    "endpoints",
    "forces_from_lengths",
    "installation",
    "installations",
    "joint_range_rad",
    "length_range_mm",
    "lengths_from_sincos",
    "lever_arms_from_sincos",
    "pose_statuses",
    "spring_check",
    "spring_checks",
    "spring_energy",
    "stiffness_n_per_mm",
    "synthesised_stiffness_n_per_mm",
    "torques_from_sincos",
]

SPRING_COLUMNS = SPRING_JOINT_COLUMNS  # joint index of each spring, in SPRING_JOINTS order


def synthesised_stiffness_n_per_mm(design: Design) -> tuple[float, float, float]:
    """Eqs. 42-44 (NZFL; d0 = 0 gives the ZFL Eq. 4), N/mm, ignoring any override.

    The numerators are the arm's moments; with device masses (app.design.bodies) the springs also
    balance the links and motors that hang on their joint (not the payload). Zero for the paper.
    """
    moments = synthesis.balance_moments_nmm(
        design.l1, design.l4, design.a4, design.a5, design.m1, design.m2,
        bodies.spring_load_moments_kgmm(design),
    )  # fmt: skip
    out = []
    for joint, moment in zip(SPRING_JOINTS, moments, strict=True):
        b, c, d0, _ = design.spring(joint)
        out.append(synthesis.stiffness_n_per_mm(moment, b, c, d0))
    return tuple(float(k) for k in out)  # type: ignore[return-value]


def stiffness_n_per_mm(design: Design) -> tuple[float, float, float]:
    """The stiffness in use, N/mm: the override where the design gives one, else Eqs. 42-44."""
    return _cached(design)[1]


def installations(design: Design) -> tuple[SpringInstallation, ...]:
    """The design's three springs as installed (R1, R4, R5), SI: catalogue parts resolved to
    their rate and equivalent free length, overrides applied, the rest synthesised (Eqs.
    42-44). Worked out once per design (a one-pose evaluation reads them several times)."""
    return _cached(design)[0]


def installation(design: Design, joint: str) -> SpringInstallation:
    """The installed spring at ``joint`` ('R1', 'R4' or 'R5'): :func:`installations`."""
    return installations(design)[SPRING_JOINTS.index(joint)]


def _cached(design: Design) -> tuple:
    # the catalogue is no part of a Design's equality: it joins the key (held by the value, so
    # its id cannot be reused while cached)
    catalogue = design.catalogue
    return _installations_cached(design, id(catalogue), catalogue)


def _stiffness_in_use(design: Design) -> tuple[float, float, float]:
    synth = synthesised_stiffness_n_per_mm(design)
    chosen = []
    for joint, k_syn in zip(SPRING_JOINTS, synth, strict=True):
        k_override = design.spring(joint)[3]
        chosen.append(k_syn if k_override is None else float(k_override))
    return tuple(chosen)  # type: ignore[return-value]


@functools.lru_cache(maxsize=64)
def _installations_cached(design: Design, _catalogue_id: int, catalogue) -> tuple:
    stiffness = _stiffness_in_use(design)
    springs = []
    for joint, k in zip(SPRING_JOINTS, stiffness, strict=True):
        b, c, d0, _ = design.spring(joint)
        part, cable = design.spring_part(joint)
        slack = float("-inf") if part is None else cable + part.free_length_mm
        springs.append(SpringInstallation.from_mm(joint, b, c, d0, k, slack))
    return tuple(springs), stiffness, catalogue


def _per_spring(design: Design, s: np.ndarray, c: np.ndarray, quantity, out=None) -> np.ndarray:
    """(N, 3): ``quantity(spring, cos_arm, dcos)`` of each installed spring, from sin/cos of the
    absolute angles (N, 6); ``out`` (N, 3) filled if given."""
    if out is None:
        out = np.empty((s.shape[0], 3), dtype=np.result_type(s, c))
    for n, spring in enumerate(installations(design)):
        col = spring.column
        out[:, n] = quantity(spring, *spring.arm_from_sincos(s[:, col], c[:, col]))
    return out


def lengths_from_sincos(design: Design, s: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Current spring lengths d1, d4, d5 in m, (N, 3), from sin/cos of the angles (N, 6)."""
    return _per_spring(design, s, c, lambda spring, cos_arm, _: spring.length_from_arm(cos_arm))


def torques_from_sincos(
    design: Design, s: np.ndarray, c: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """Spring torques about R1, R4, R5 in N*m, (N, 3): -dU/dth (Eqs. 45-47 read as in the notes;
    :meth:`SpringInstallation.torque_from_arm`). s and c are (N, 6). ``out``, if given, (N, 3),
    is filled and returned."""
    return _per_spring(design, s, c, SpringInstallation.torque_from_arm, out)


def forces_from_lengths(design: Design, spring_length_m: np.ndarray) -> np.ndarray:
    """Spring tensions (N, 3), N, from the lengths d (N, 3), m: k (d - d0), 0 where a part is
    slack (:meth:`SpringInstallation.force_from_length`)."""
    d = np.asarray(spring_length_m)
    return np.stack(
        [sp.force_from_length(d[:, n]) for n, sp in enumerate(installations(design))], axis=-1
    )


def can_slack(design: Design) -> bool:
    """True when a catalogue part of ``design`` goes slack somewhere in its joint's range."""
    if all(design.spring_part(j)[0] is None for j in SPRING_JOINTS):
        return False  # idealised springs only: the paper's law, nothing to ask
    return any(sp.can_slack(*design.joint_range_rad(sp.joint)) for sp in installations(design))


def spring_energy(design: Design, theta: np.ndarray) -> np.ndarray:
    """U = sum k/2 (d - d0)^2 in J, (N,). Works with complex theta (complex-step tests)."""
    theta = np.asarray(theta)
    energies = [spring.energy_j(theta[:, spring.column]) for spring in installations(design)]
    return np.sum(energies, axis=0)


def endpoints(design: Design, T_base_frame: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Spring end points in the base frame, metres, (N, 3, 2, 3): [spring, (anchor, attach), xyz].

    R1: the joint is the base origin rotated by th0; the anchor is c1 up the base z axis and the
    attachment b1 along link 1. R4: the joint is the link-3 frame origin; the anchor is c4 up its
    z axis, the attachment b4 along the arm link. R5: the same about the link-4 frame origin.
    """
    n = theta.shape[0]
    out = np.empty((n, 3, 2, 3))
    R0 = T_base_frame[:, 0, :3, :3]
    R3 = T_base_frame[:, 3, :3, :3]
    t1, t4, t5 = theta[:, 1], theta[:, 4], theta[:, 5]
    link1_dir = np.einsum("nij,nj->ni", R0, np.stack([0 * t1, -np.cos(t1), -np.sin(t1)], -1))
    up0 = R0[:, :, 2]
    out[:, 0, 0] = design.c1 * MM * up0
    out[:, 0, 1] = design.b1 * MM * link1_dir
    up3 = R3[:, :, 2]
    for row, (t, origin, bb, cc) in enumerate(
        (
            (t4, T_base_frame[:, 3, :3, 3], design.b4, design.c4),
            (t5, T_base_frame[:, 4, :3, 3], design.b5, design.c5),
        ),
        start=1,
    ):
        direction = np.einsum("nij,nj->ni", R3, np.stack([np.sin(t), 0 * t, np.cos(t)], -1))
        out[:, row, 0] = origin + cc * MM * up3
        out[:, row, 1] = origin + bb * MM * direction
    return out


# ---- the whole permitted range of a joint -------------------------------------------------------
def joint_range_rad(design: Design, joint: str) -> tuple[float, float]:
    """(lowest, highest) absolute angle of ``joint`` permitted by Table 2, rad
    (:meth:`Design.joint_range_rad`)."""
    return design.joint_range_rad(joint)


def length_range_mm(design: Design, joint: str) -> tuple[float, float]:
    """(shortest, longest) anchor-to-attachment distance of ``joint``'s spring over the whole
    permitted range of the joint, mm: exact (d falls as arm_cos rises)."""
    shortest, longest = installation(design, joint).length_span_m(*joint_range_rad(design, joint))
    return float(shortest * MM_PER_M), float(longest * MM_PER_M)


def spring_check(design: Design, joint: str) -> SpanCheck:
    """Does ``joint``'s spring stay in its working span over the whole range of its joint?
    A catalogue part: slack / compressed, over-extended, over its maximum load, with margins.
    An idealised spring: never shorter than d0 (and a warning past a plausible stretch)."""
    d_min, d_max = length_range_mm(design, joint)
    part, cable = design.spring_part(joint)
    if part is not None:
        c = design.spring(joint)[1]
        rules = design.install_rules()
        return spring_parts.check_part(joint, part, cable, d_min, d_max, rules, c)
    k = stiffness_n_per_mm(design)[SPRING_JOINTS.index(joint)]
    return spring_parts.check_ideal(joint, k, design.spring(joint)[2], d_min, d_max)


def spring_checks(design: Design) -> tuple[SpanCheck, ...]:
    """:func:`spring_check` of R1, R4 and R5."""
    return tuple(spring_check(design, j) for j in SPRING_JOINTS)


def out_of_span_increments_deg(design: Design, joint: str) -> tuple[tuple[float, float], ...]:
    """Where in its joint's permitted range ``joint``'s spring is out of its working span (the
    statuses of :func:`pose_statuses`): (from, to) stretches of the increment from the initial
    pose, deg, ascending; () when it stays in span. Exact to 1e-10 deg: d is monotone between
    the angles of the shortest and longest spring (in the grid of range_angles_rad, with the
    range's ends), so each side of the span (too short; too long or overloaded) holds one end of
    such a piece and is left at most once in it; that grid cell is bisected."""
    i = JOINT_COLUMN[joint]
    spring = installation(design, joint)

    def side(th: np.ndarray) -> np.ndarray:  # -1 too short, +1 too long or loaded, 0 in span
        status = _statuses(design, joint, spring.length_m(th) * MM_PER_M)
        short = (status == spring_parts.SLACK) | (status == spring_parts.COMPRESSED)
        return np.where(status == spring_parts.OK, 0, np.where(short, -1, 1))

    grid = np.unique(range_angles_rad(joint, *design.joint_range_rad(joint)))
    on = side(grid)
    cells = [(k, s) for s in (-1, 1) for k in np.flatnonzero((on[:-1] == s) != (on[1:] == s))]
    a = np.array([grid[k] for k, _ in cells])
    z = np.array([grid[k + 1] for k, _ in cells])
    first = np.array([on[k] == s for k, s in cells], dtype=bool)
    sides = np.array([s for _, s in cells])
    for _ in range(40 if cells else 0):  # a cell is < 1 deg: 2^-40 of it
        mid = 0.5 * (a + z)
        same = (side(mid) == sides) == first
        a, z = np.where(same, mid, a), np.where(same, z, mid)
    pts = np.unique(np.concatenate([grid[[0, -1]], a[first], z[~first]]))  # last bad angles
    out: list[list[float]] = []
    for lo, hi, bad in zip(pts[:-1], pts[1:], side(0.5 * (pts[:-1] + pts[1:])) != 0, strict=True):
        if bad and out and out[-1][1] == lo:
            out[-1][1] = hi
        elif bad:
            out.append([lo, hi])
    to_deg = lambda th: float(np.degrees(th) - design.theta0_deg[i])  # noqa: E731
    return tuple((to_deg(lo), to_deg(hi)) for lo, hi in out)


def pose_statuses(design: Design, spring_length_m: np.ndarray) -> np.ndarray:
    """Status code of each spring at each pose, (N, 3) str (spring_parts.OK, SLACK, ...), from
    the spring lengths d (N, 3) in m (Evaluation.spring_length)."""
    d_mm = np.asarray(spring_length_m, dtype=float) * MM_PER_M
    out = np.empty(d_mm.shape, dtype=object)
    for n, joint in enumerate(SPRING_JOINTS):
        out[:, n] = _statuses(design, joint, d_mm[:, n])
    return out


def _statuses(design: Design, joint: str, d_mm: np.ndarray) -> np.ndarray:
    part, cable = design.spring_part(joint)
    if part is None:
        return spring_parts.ideal_pose_status(design.spring(joint)[2], d_mm)
    return spring_parts.pose_status(part, cable, d_mm)


def lever_arms_from_sincos(design: Design, s: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Torque per newton of spring tension about R1, R4, R5, m, (N, 3): the spring torque is
    force x lever arm (:meth:`SpringInstallation.lever_arm_from_arm`)."""
    return _per_spring(design, s, c, SpringInstallation.lever_arm_from_arm)
