"""Independent references for the model tests, written from the paper and the model notes.

Nothing here imports app.design.kinematics, app.model.statics or app.model.springs: the A matrices
are typed again
from Sect. 4.1, the mass positions from the notes' formulas (S, u4, u5), and the spring lengths
from 3D end points instead of the law of cosines. Every function takes absolute angles
``theta`` (N, 6) in radians, real or complex (complex step), and returns SI values.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from app import Design
from app.design.design import FIELDS

G = 9.81  # m/s^2, typed again from the paper rather than imported
MM = 1e-3

# Complex-step increment: d f/dx = Im f(x + i h) / h exactly up to O(h^2) = 1e-60 and free of
# subtractive cancellation, so the derivative is as accurate as f itself.
COMPLEX_STEP = 1e-30


def torque_scale(design: Design) -> float:
    """g (m1 + m2) (l1 + l4 + l5) in N*m: the largest gravity torque the chain can produce.

    Torques cross zero inside the range, so per-element relative errors are meaningless there;
    every torque tolerance in the tests is relative to this one scale (about 21 N*m for the
    paper's design).
    """
    return G * (design.m1 + design.m2) * (design.l1 + design.l4 + design.l5) * MM


def spring_scale(design: Design, k_n_per_m: np.ndarray) -> float:
    """max k b c (N*m): the size of a spring torque, used beside torque_scale for balanced."""
    bc = np.array([design.b1 * design.c1, design.b4 * design.c4, design.b5 * design.c5]) * MM**2
    return float(np.max(k_n_per_m * bc))


def _batch(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.zeros_like(x), np.ones_like(x)


def rot_z(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    z, o = _batch(t)
    return np.stack(
        [np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2
    )


def rot_x(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    z, o = _batch(t)
    return np.stack(
        [np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2
    )


def rot_y(t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    z, o = _batch(t)
    return np.stack(
        [np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2
    )


def _hom(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    n = R.shape[0]
    T = np.zeros((n, 4, 4), dtype=np.result_type(R, p))
    T[:, :3, :3] = R
    T[:, :3, 3] = p
    T[:, 3, 3] = 1.0
    return T


def printed_a_matrices(design: Design, theta: np.ndarray) -> list[np.ndarray]:
    """A0..A5 exactly as printed in Sect. 4.1, each (N, 4, 4), metres."""
    l1, r1, r2, r3 = design.l1 * MM, design.r1 * MM, design.r2 * MM, design.r3 * MM
    l4, l5 = design.l4 * MM, design.l5 * MM
    t = [theta[:, i] for i in range(6)]
    z, o = _batch(t[0])
    eye = np.broadcast_to(np.eye(3), (theta.shape[0], 3, 3))
    s, c = np.sin, np.cos
    return [
        _hom(rot_z(t[0]), np.stack([z, z, z], -1)),
        _hom(eye, np.stack([z, -l1 * c(t[1]), -l1 * s(t[1])], -1)),
        _hom(rot_x(t[2]), np.stack([r1 * o, -r3 * s(t[2]), r3 * c(t[2])], -1)),
        _hom(rot_z(t[3]), np.stack([r2 * s(t[3]), -r2 * c(t[3]), -r3 * o], -1)),
        _hom(eye, np.stack([l4 * s(t[4]), z, l4 * c(t[4])], -1)),
        _hom(rot_y(t[5]), np.stack([l5 * s(t[5]), z, l5 * c(t[5])], -1)),
    ]


def chained_frames(design: Design, theta: np.ndarray) -> list[np.ndarray]:
    """A0, A0 A1, ..., A0 ... A5 by plain matmuls, each (N, 4, 4)."""
    out = []
    T = None
    for A in printed_a_matrices(design, theta):
        T = A if T is None else np.matmul(T, A)
        out.append(T)
    return out


def shoulder_centre(design: Design, theta: np.ndarray) -> np.ndarray:
    """S = Rz(th0) (r1, -l1 cos th1, -l1 sin th1), m, (N, 3) (notes, Frames)."""
    p = np.stack(
        [
            design.r1 * MM + 0 * theta[:, 1],
            -design.l1 * MM * np.cos(theta[:, 1]),
            -design.l1 * MM * np.sin(theta[:, 1]),
        ],
        -1,
    )
    return np.einsum("nij,nj->ni", rot_z(theta[:, 0]), p)


def arm_directions(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """R = Rz(th0) Rx(th2) Rz(th3) and the unit vectors u4, u5 of the notes, (N,3,3), (N,3)."""
    R = rot_z(theta[:, 0]) @ rot_x(theta[:, 2]) @ rot_z(theta[:, 3])
    z = 0 * theta[:, 4]
    u4 = np.einsum("nij,nj->ni", R, np.stack([np.sin(theta[:, 4]), z, np.cos(theta[:, 4])], -1))
    u5 = np.einsum("nij,nj->ni", R, np.stack([np.sin(theta[:, 5]), z, np.cos(theta[:, 5])], -1))
    return R, u4, u5


def mass_positions(design: Design, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """m1 at S + a4 u4, m2 at S + l4 u4 + a5 u5 (notes, Masses), m, (N, 3) each."""
    S = shoulder_centre(design, theta)
    _, u4, u5 = arm_directions(theta)
    a4, a5 = design.a4_frac * design.l4 * MM, design.a5_frac * design.l5 * MM
    return S + a4 * u4, S + design.l4 * MM * u4 + a5 * u5


def potential(design: Design, theta: np.ndarray) -> np.ndarray:
    """V = g (m1 z1 + m2 z2), J, (N,)."""
    p1, p2 = mass_positions(design, theta)
    return G * (design.m1 * p1[:, 2] + design.m2 * p2[:, 2])


def spring_points(design: Design, theta: np.ndarray) -> np.ndarray:
    """Spring (anchor, attachment) points from 3D geometry (notes, Springs), m, (N, 3, 2, 3).

    R1: joint at the base origin, anchor c1 up the global z, attachment b1 along link 1.
    R4: joint on the R4 axis at O3 = S - r2 y3, anchor c4 up z3, attachment b4 along u4.
    R5: joint at O4 = O3 + l4 u4, anchor c5 up z3, attachment b5 along u5.
    """
    n = theta.shape[0]
    R, u4, u5 = arm_directions(theta)
    y3, z3 = R[:, :, 1], R[:, :, 2]
    z = 0 * theta[:, 1]
    link1 = np.einsum(
        "nij,nj->ni",
        rot_z(theta[:, 0]),
        np.stack([z, -np.cos(theta[:, 1]), -np.sin(theta[:, 1])], -1),
    )
    up = np.stack([z, z, z + 1], -1)
    O3 = shoulder_centre(design, theta) - design.r2 * MM * y3
    O4 = O3 + design.l4 * MM * u4
    out = np.zeros((n, 3, 2, 3), dtype=np.result_type(theta, float))
    out[:, 0, 0] = design.c1 * MM * up
    out[:, 0, 1] = design.b1 * MM * link1
    out[:, 1, 0] = O3 + design.c4 * MM * z3
    out[:, 1, 1] = O3 + design.b4 * MM * u4
    out[:, 2, 0] = O4 + design.c5 * MM * z3
    out[:, 2, 1] = O4 + design.b5 * MM * u5
    return out


def spring_lengths(design: Design, theta: np.ndarray) -> np.ndarray:
    """|attachment - anchor| for the three springs, m, (N, 3). Complex-safe (no abs)."""
    p = spring_points(design, theta)
    diff = p[:, :, 1] - p[:, :, 0]
    return np.sqrt(np.sum(diff * diff, axis=-1))


def stiffness_eqs_42_44(design: Design) -> np.ndarray:
    """k1, k4, k5 in N/mm typed from Eqs. 42-44 (N*mm loads over mm^2)."""
    d = design
    a4, a5 = d.a4_frac * d.l4, d.a5_frac * d.l5
    k1 = d.l1 * (d.m1 + d.m2) * G / (d.b1 * d.c1 * (1 - d.d01 / np.sqrt(d.b1**2 + d.c1**2)))
    k4 = (a4 * d.m1 * G + d.l4 * d.m2 * G) / (
        d.b4 * d.c4 * (1 - d.d04 / np.sqrt(d.b4**2 + d.c4**2))
    )
    k5 = a5 * d.m2 * G / (d.b5 * d.c5 * (1 - d.d05 / np.sqrt(d.b5**2 + d.c5**2)))
    return np.array([k1, k4, k5])


def spring_energy(design: Design, theta: np.ndarray, k_n_per_m: np.ndarray) -> np.ndarray:
    """U = sum k/2 (d - d0)^2, J, (N,), with d from 3D end points."""
    d0 = np.array([design.d01, design.d04, design.d05]) * MM
    return 0.5 * np.sum(k_n_per_m * (spring_lengths(design, theta) - d0) ** 2, axis=-1)


def complex_step_gradient(f, theta: np.ndarray) -> np.ndarray:
    """dF/dtheta_j for a scalar-per-row f: (N, 6) -> (N,), by complex step; returns (N, 6).

    All six directions go through f in one batch of 6 N rows.
    """
    n = theta.shape[0]
    pert = np.repeat(theta.astype(complex)[None], 6, axis=0)  # (6, N, 6)
    for j in range(6):
        pert[j, :, j] += 1j * COMPLEX_STEP
    values = np.asarray(f(pert.reshape(6 * n, 6))).reshape(6, n)
    return (values.imag / COMPLEX_STEP).T


def paper_ranges_rad(design: Design) -> tuple[np.ndarray, np.ndarray]:
    return np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)


def random_increments(design: Design, rng: np.random.Generator, n: int) -> np.ndarray:
    """Uniform increments over the design's permitted ranges, rad, (n, 6), ends included.

    The first 2^6 rows are the corners of the range box, so the extremes are always checked.
    """
    lo, hi = paper_ranges_rad(design)
    corners = np.array(np.meshgrid(*[[0, 1]] * 6, indexing="ij")).reshape(6, -1).T
    u = np.concatenate([corners, rng.random((max(n - len(corners), 0), 6))])
    return lo + u * (hi - lo)


def random_design(rng: np.random.Generator) -> Design:
    """A valid design far from the paper's: every length and mass anywhere in its plausible
    range (app.design.design.FIELDS), COM fractions in (0.3, 0.8), spring arms b in 1.5-5 c but on
    the link (so a spring never nears zero length) and free lengths anywhere in
    [0, 0.9 sqrt(b^2 + c^2))."""
    base = Design.paper()
    ch: dict[str, float] = {}
    for key in ("l1", "r1", "r2", "r3", "l4", "l5", "m1", "m2", "a4_frac", "a5_frac"):
        rng_key = FIELDS[key][2]
        ch[key] = rng.uniform(rng_key.lo, rng_key.hi)
    for n, link in (("1", "l1"), ("4", "l4"), ("5", "l5")):
        c = rng.uniform(15.0, 60.0)
        b = min(c * rng.uniform(1.5, 5.0), ch[link])
        c = min(c, b / 1.5)
        ch["c" + n], ch["b" + n] = c, b
        ch["d0" + n] = rng.uniform(0.0, 0.9) * np.hypot(b, c)
    return base.replace(**{k: float(v) for k, v in ch.items()})


# ---- the whole load (issue 10): device links, motors, payload ---------------------------------
CATALOGUE = Path(__file__).resolve().parent.parent / "assets" / "actuators.json"
# centres of the drawn motor housings in their frames, m: R2 on frame 1 (size 14, half its
# 50 mm length + 4 mm along x), R3 at frame 2's origin, R4 and R5 half their 45 mm length
# lateral (-y) of frames 3 and 4
MOTOR_CENTRES_M = {
    "R2": (0.029, 0, 0),
    "R3": (0, 0, 0),
    "R4": (0, -0.0225, 0),
    "R5": (0, -0.0225, 0),
}


def loaded_design(payload_kg: float = 1.5, **changes) -> Design:
    """A design with every kind of extra mass: links with off-middle centres, the catalogue's
    motors, a payload and non-default radii of gyration."""
    base = dict(
        payload_kg=payload_kg,
        link1_kg=0.15, link1_com_mm=50.0, link2_kg=0.12, link2_com_mm=40.0,
        link3_kg=0.14, link3_com_mm=30.0, link4_kg=0.35, link4_com_mm=140.0,
        link5_kg=0.22, link5_com_mm=None, motor_masses=True, rg4=[0.30, 0.12], rg5=[0.25, 0.10],
    )  # fmt: skip
    return Design.paper().replace(**{**base, **changes})


def catalogue_motor_masses() -> dict[str, float]:
    """Mass of the fitted motor at R2..R5, kg, read from the catalogue file itself."""
    data = json.loads(CATALOGUE.read_text(encoding="utf-8"))
    by_model = {a["model"]: a["mass_kg"] for a in data["actuators"]}
    return {j: float(by_model[data["fitted"][j]]) for j in ("R2", "R3", "R4", "R5")}


def _apply(T: np.ndarray, p) -> np.ndarray:
    return T[:, :3, :3] @ np.asarray(p, dtype=float) + T[:, :3, 3]


def extra_mass_points(design: Design, theta: np.ndarray) -> list[tuple[float, np.ndarray]]:
    """(mass kg, position m (N, 3)) of every device mass and the payload, from the printed A
    chain: link centres along their links, motors at their housings, the payload at Q."""
    T = chained_frames(design, theta)
    l1, r2, r3, l4, l5 = (x * MM for x in (design.l1, design.r2, design.r3, design.l4, design.l5))
    t1, t4 = theta[:, 1], theta[:, 4]

    def com(n: int, length: float) -> float:
        v = getattr(design, f"link{n}_com_mm")
        return 0.5 * length if v is None else v * MM

    c1, c2, c3, c4, c5 = com(1, l1), com(2, r3), com(3, r2), com(4, l4), com(5, l5)
    z = 0 * t1
    link1 = np.einsum(
        "nij,nj->ni", T[0][:, :3, :3], np.stack([z, -c1 * np.cos(t1), -c1 * np.sin(t1)], -1)
    )
    link4 = np.stack([c4 * np.sin(t4), z, c4 * np.cos(t4)], -1)
    pts = [
        (design.link1_kg, link1),
        (design.link2_kg, _apply(T[2], (0, 0, c2 - r3))),
        (design.link3_kg, _apply(T[3], (0, r2 - c3, 0))),
        (design.link4_kg, T[3][:, :3, 3] + np.einsum("nij,nj->ni", T[3][:, :3, :3], link4)),
        (design.link5_kg, _apply(T[5], (0, 0, c5 - l5))),
        (design.payload_kg, T[5][:, :3, 3]),
    ]
    if design.motor_masses:
        masses = catalogue_motor_masses()
        for joint, frame in (("R2", 1), ("R3", 2), ("R4", 3), ("R5", 4)):
            pts.append((masses[joint], _apply(T[frame], MOTOR_CENTRES_M[joint])))
    return pts


def total_potential(design: Design, theta: np.ndarray) -> np.ndarray:
    """V = g sum m z over the arm, the device and the payload, J, (N,)."""
    v = potential(design, theta)
    for m, p in extra_mass_points(design, theta):
        v = v + G * m * p[:, 2]
    return v


# ---- an independent Lagrangian of the whole load (issue 10) ----------------------------------
BAR_SECTION_M = (0.024, 0.010)  # width, thickness of the bars (app/export/urdf/exo.py)
MOTOR_HOUSINGS_M = {"R2": (0.034, 0.050), "R3": (0.034, 0.050), "R4": (0.028, 0.045),
                    "R5": (0.028, 0.045)}  # fmt: skip  # radius, length
MOTOR_AXES = {"R2": 0, "R3": 2, "R4": 1, "R5": 1}  # housing axis in its frame (x, y, z)


def _principal(along: float, across: float, axis: int) -> np.ndarray:
    return np.diag([along if i == axis else across for i in range(3)])


def rigid_bodies(design: Design, theta: np.ndarray) -> list[tuple[float, np.ndarray, np.ndarray,
                                                                  np.ndarray]]:  # fmt: skip
    """(mass, centre (N, 3), rotation of its principal frame (N, 3, 3), principal inertia (3, 3))
    of every body, typed from the issue: arm segments I = m (r L)^2, bars m L^2 / 12 across and
    m (w^2 + t^2) / 12 along, motors as solid cylinders, the payload a point."""
    T = chained_frames(design, theta)
    R, _, _ = arm_directions(theta)
    Ry4, Ry5 = rot_y(theta[:, 4]), rot_y(theta[:, 5])
    R_link1 = rot_z(theta[:, 0]) @ rot_x(theta[:, 1])
    p_arm, p_fore = mass_positions(design, theta)
    link_lengths = (design.l1, design.r3, design.r2, design.l4, design.l5)
    lengths = {n: x * MM for n, x in enumerate(link_lengths, start=1)}
    out = []
    for m, rg, p, rot, length in (
        (design.m1, design.rg4, p_arm, R @ Ry4, design.l4 * MM),
        (design.m2, design.rg5, p_fore, R @ Ry5, design.l5 * MM),
    ):
        it, il = m * (rg[0] * length) ** 2, m * (rg[1] * length) ** 2
        out.append((m, p, rot, np.diag([it, it, il])))
    points = extra_mass_points(design, theta)  # link1..5, payload, then motors R2..R5
    w, t = BAR_SECTION_M
    link_rot = [R_link1, T[2][:, :3, :3], T[3][:, :3, :3], R @ Ry4, T[5][:, :3, :3]]
    link_axis = [1, 2, 1, 2, 2]
    for i in range(5):
        m, p = points[i]
        along, across = m * (w * w + t * t) / 12, m * lengths[i + 1] ** 2 / 12
        out.append((m, p, link_rot[i], _principal(along, across, link_axis[i])))
    m, p = points[5]
    out.append((m, p, T[5][:, :3, :3], np.zeros((3, 3))))
    motor_frames = (("R2", 1), ("R3", 2), ("R4", 3), ("R5", 4)) if design.motor_masses else ()
    for (m, p), (joint, frame) in zip(points[6:], motor_frames, strict=True):
        r, length = MOTOR_HOUSINGS_M[joint]
        along, across = 0.5 * m * r * r, m * (3 * r * r + length**2) / 12
        out.append((m, p, T[frame][:, :3, :3], _principal(along, across, MOTOR_AXES[joint])))
    return out


def mass_matrix(design: Design, theta: np.ndarray) -> np.ndarray:
    """M(q) = sum m Jv^T Jv + Jw^T (R I R^T) Jw, (N, 6, 6), with Jv and Jw by complex step of
    the bodies' centres and rotations (omega_j = vee(dR/dq_j R^T))."""
    n = theta.shape[0]
    pert = np.repeat(theta.astype(complex)[None], 6, axis=0)
    for j in range(6):
        pert[j, :, j] += 1j * COMPLEX_STEP
    flat = pert.reshape(6 * n, 6)
    M = np.zeros((n, 6, 6))
    for (m, _, R0, inertia), (_, p, R, _) in zip(
        rigid_bodies(design, theta), rigid_bodies(design, flat), strict=True
    ):
        Jv = (np.asarray(p).imag / COMPLEX_STEP).reshape(6, n, 3).transpose(1, 2, 0)
        dR = (np.asarray(R).imag / COMPLEX_STEP).reshape(6, n, 3, 3)
        W = np.einsum("jnab,ncb->jnac", dR, R0)  # skew(omega_j)
        Jw = np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], -1).transpose(1, 2, 0)
        I_world = R0 @ inertia @ np.swapaxes(R0, 1, 2)
        M += m * np.swapaxes(Jv, 1, 2) @ Jv + np.swapaxes(Jw, 1, 2) @ I_world @ Jw
    return M


def lagrangian_torques(
    design: Design, theta: np.ndarray, qd: np.ndarray, qdd: np.ndarray, h: float = 1e-5
) -> tuple[np.ndarray, np.ndarray]:
    """(inertial M qdd + c(q, qd), gravity dV/dq) in N*m, (N, 6) each, from Lagrange's
    equations: c_i = sum_jk (dM_ij/dq_k - 1/2 dM_jk/dq_i) qd_j qd_k, dM/dq by central
    differences (step h), V the total potential by complex step."""
    dM = np.empty((6,) + (theta.shape[0], 6, 6))
    for k in range(6):
        e = np.zeros(6)
        e[k] = h
        dM[k] = (mass_matrix(design, theta + e) - mass_matrix(design, theta - e)) / (2 * h)
    dMdq = np.moveaxis(dM, 0, -1)  # (N, i, j, k) = dM_ij / dq_k
    c = np.einsum("nijk,nj,nk->ni", dMdq, qd, qd) - 0.5 * np.einsum("njki,nj,nk->ni", dMdq, qd, qd)
    inertial = np.einsum("nij,nj->ni", mass_matrix(design, theta), qdd) + c
    gravity = complex_step_gradient(lambda t: total_potential(design, t), theta)
    return inertial, gravity
