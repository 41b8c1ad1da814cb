"""Every mass the joints carry: the arm segments, the exoskeleton's links and motors,
and a tool in the hand, as rigid bodies fixed to the chain's frames. SI units (kg, m, kg*m^2).

One list, :func:`bodies`, is read by the URDF (its ``<inertial>`` elements, hence Pinocchio's
dynamics) and, through their first moments (:func:`moments`), by the statics of app.model, so
the two cannot drift apart.

Frames are the URDF links of ``app.model.tree`` (each one a frame of the A0..A5 chain):

    exo_link1   origin R1 axis (base origin), turns with th1; link 1 runs along its -y
    exo_frame1  frame 1 (A0 A1): parallelogram coupler, base orientation; carries the R2 motor
    exo_link2   origin S, turns with th2 (R0 Rx(th2)); the R3 axis is its +z
    exo_frame2  frame 2: r3 above S on the R3 axis; carries the R3 motor
    exo_link3   origin S, frame-3 orientation R3 = R0 Rx(th2) Rz(th3); link 3 runs out along -y
    exo_frame3  frame 3: on the R4 axis, r2 lateral of S; carries the R4 motor
    exo_link4   origin on the R4 axis, R3 Ry(th4); the arm link runs along +z
    human_r_upper_arm  origin S, R3 Ry(th4)
    exo_frame4  frame 4: the elbow end of the arm parallelogram, frame-3 orientation; R5 motor
    exo_link5   origin on the R5 axis, R3 Ry(th5); the forearm link runs along +z
    human_r_forearm    origin the elbow, R3 Ry(th5)
    exo_frame5  frame 5: the end effector Q, where the payload sits

Inertia about each body's centre of mass, principal axes along its frame's axes:
arm segments from radii of gyration (I = m (r L)^2, rg4 / rg5 of the design); links as uniform
bars of their length (m L^2 / 12 across, m (w^2 + t^2) / 12 along, w x t the bar section);
motors as solid cylinders of their housing; the payload as a point.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from app.core.units import MM, MM_PER_M
from app.design.actuators import MOTOR_JOINTS, load_catalogue
from app.design.design import Design

# Bar section (in-plane width, thickness) and motor housings (radius, length), m. The drawn
# geometry (app.export.urdf.exo) uses the same figures.
BAR_W, BAR_T = 0.024, 0.010
MOTOR_14 = (0.034, 0.050)  # Harmonic Drive size 14, at R2 and R3
MOTOR_11 = (0.028, 0.045)  # size 11, at R4 and R5
R2_MOTOR_X = 0.5 * MOTOR_14[1] + 0.004  # R2 housing centre along x from frame 1, m

X, Y, Z = 0, 1, 2


@dataclass(frozen=True)
class Body:
    """A rigid body fixed to URDF link ``link``: mass (kg), centre of mass in that link's frame
    (m, (3,)) and principal moments about it along the frame's x, y, z (kg*m^2, (3,))."""

    name: str
    link: str
    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_kgm2: tuple[float, float, float]


def _bar(mass: float, length: float, axis: int) -> tuple[float, float, float]:
    across = mass * length**2 / 12.0
    along = mass * (BAR_W**2 + BAR_T**2) / 12.0
    return tuple(along if i == axis else across for i in range(3))  # type: ignore[return-value]


def _cylinder(mass: float, size: tuple[float, float], axis: int) -> tuple[float, float, float]:
    r, length = size
    across = mass * (3.0 * r**2 + length**2) / 12.0
    along = 0.5 * mass * r**2
    return tuple(along if i == axis else across for i in range(3))  # type: ignore[return-value]


def motor_masses_kg(design: Design) -> dict[str, float]:
    """Mass of the motor at R2..R5, kg: the catalogue's fitted actuators when
    ``design.motor_masses``, else 0 (the paper)."""
    if not design.motor_masses:
        return dict.fromkeys(MOTOR_JOINTS, 0.0)
    cat = load_catalogue()
    return {j: cat.fitted_actuator(j).mass_kg for j in MOTOR_JOINTS}


def arm_segments(design: Design) -> list[Body]:
    """The human upper arm (m1 at a4) and forearm + hand (m2 at a5), de Leva's radii."""
    out = []
    for name, link, m, com, length, (rt, rl) in (
        ("upper arm", "human_r_upper_arm", design.m1, design.a4, design.l4, design.rg4),
        ("forearm + hand", "human_r_forearm", design.m2, design.a5, design.l5, design.rg5),
    ):
        it, il = m * (rt * length * MM) ** 2, m * (rl * length * MM) ** 2
        out.append(Body(name, link, m, (0.0, 0.0, com * MM), (it, it, il)))
    return out


def device_bodies(design: Design) -> list[Body]:
    """The exoskeleton's links and motors, the catalogue springs and their adjusters
    (:func:`spring_bodies`) and the payload: only those with mass > 0, one body per link."""
    out = _merged(_links_and_motors(design) + spring_bodies(design))  # none on the payload's frame
    if design.payload_kg > 0:
        out.append(Body("payload", "exo_frame5", design.payload_kg, (0.0, 0.0, 0.0), (0, 0, 0)))
    return out


def _links_and_motors(design: Design) -> list[Body]:
    out = []
    # (key, URDF link, direction of the link in its frame (sign, axis), length, m)
    links = (
        ("link1", "exo_link1", (-1.0, Y), design.l1),
        ("link2", "exo_link2", (1.0, Z), design.r3),
        ("link3", "exo_link3", (-1.0, Y), design.r2),
        ("link4", "exo_link4", (1.0, Z), design.l4),
        ("link5", "exo_link5", (1.0, Z), design.l5),
    )
    for key, link, (sign, axis), length in links:
        m = getattr(design, f"{key}_kg")
        if m > 0:
            xyz = [0.0, 0.0, 0.0]
            xyz[axis] = sign * design.link_com_mm(key) * MM
            com = (xyz[0], xyz[1], xyz[2])
            out.append(Body(key, link, m, com, _bar(m, length * MM, axis)))
    motors = motor_masses_kg(design)
    placement = {
        "R2": ("exo_frame1", (R2_MOTOR_X, 0.0, 0.0), MOTOR_14, X),
        "R3": ("exo_frame2", (0.0, 0.0, 0.0), MOTOR_14, Z),
        "R4": ("exo_frame3", (0.0, -0.5 * MOTOR_11[1], 0.0), MOTOR_11, Y),
        "R5": ("exo_frame4", (0.0, -0.5 * MOTOR_11[1], 0.0), MOTOR_11, Y),
    }
    for joint, (motor_link, centre, size, motor_axis) in placement.items():
        m = motors[joint]
        if m > 0:
            out.append(
                Body(f"{joint} motor", motor_link, m, centre, _cylinder(m, size, motor_axis))
            )
    return out


def _merged(body_list: list[Body]) -> list[Body]:
    """One body per URDF link (app.model.tree's rule): bodies sharing a link combined into one
    (masses added, centre of mass the weighted mean, moments by the parallel-axis rule about
    the new centre along the frame's axes; the products of inertia the offsets add are dropped,
    which leaves gravity, the statics and the centres exact)."""
    out: dict[str, Body] = {}
    for b in body_list:
        a = out.get(b.link)
        if a is None:
            out[b.link] = b
            continue
        m = a.mass_kg + b.mass_kg
        com = (np.asarray(a.com_m) * a.mass_kg + np.asarray(b.com_m) * b.mass_kg) / m
        inertia = np.zeros(3)
        for x in (a, b):
            r = np.asarray(x.com_m) - com
            inertia += np.asarray(x.inertia_kgm2) + x.mass_kg * (r @ r - r * r)
        name = f"{a.name} + {b.name}"
        out[b.link] = Body(name, b.link, m, tuple(com.tolist()), tuple(inertia.tolist()))  # type: ignore[arg-type]
    return list(out.values())


# Where each spring's two ends sit (app.model.springs.endpoints): (URDF link, point) of the
# anchor and of the attachment, in that link's frame; R1's anchor is on the base (None: it
# loads no joint).
def _spring_ends(design: Design, joint: str):
    b, c = getattr(design, "b" + joint[1]) * MM, getattr(design, "c" + joint[1]) * MM
    if joint == "R1":
        return None, ("exo_link1", (0.0, -b, 0.0))
    anchor_link, attach_link = {
        "R4": ("exo_frame3", "exo_link4"),
        "R5": ("exo_frame4", "exo_link5"),
    }[joint]
    return (anchor_link, (0.0, 0.0, c)), (attach_link, (0.0, 0.0, b))


def spring_bodies(design: Design) -> list[Body]:
    """Each catalogue spring's wire mass (app.springs.parts.SpringPart.mass_kg) and
    its threaded adjuster (``adjuster_kg``) as point masses. A simpler placement than the
    spring's own mid-point, exact in statics for a uniform body along the line between its
    ends: half the spring's mass at its anchor, half at its attachment; the adjuster (in line
    at the anchor end) at the anchor. Idealised springs carry no mass (the paper)."""
    out = []
    for joint in ("R1", "R4", "R5"):
        part, _ = design.spring_part(joint)
        if part is None:
            continue
        anchor, attach = _spring_ends(design, joint)
        half = 0.5 * part.mass_kg
        out.append(Body(f"{joint} spring (attachment half)", attach[0], half, attach[1], (0, 0, 0)))
        if anchor is not None:
            out.append(Body(f"{joint} spring (anchor half)", anchor[0], half, anchor[1], (0, 0, 0)))
            if design.adjuster_kg > 0:
                adjuster = Body(
                    f"{joint} adjuster", anchor[0], design.adjuster_kg, anchor[1], (0, 0, 0)
                )
                out.append(adjuster)
    return out


def bodies(design: Design) -> list[Body]:
    """Every body of ``design``: the two arm segments, then the device's (see the module)."""
    return arm_segments(design) + device_bodies(design)


# ---- first moments of a set of bodies (the statics of app.model read them) ------------------
@dataclass(frozen=True)
class Moments:
    """First moments of a set of bodies in the chain's canonical frames (kg, kg*m).

    With p a body's centre in its link frame, V / g = sum m z reduces to
      link 1 (R0 Rx(th1), base origin):   s1 p1[y] + c1 p1[z]
      frame 1 (base orientation):         -l1 s1 m_f1 + const
      link 2 (R0 Rx(th2), origin S):      -l1 s1 m2 + s2 p2[y] + c2 p2[z]
      frame 3 side (R3, origin S):        -l1 s1 m3 + s2 (s3 W[x] + c3 W[y]) + c2 W[z],
                                          W = K + Ry(th4) U + Ry(th5) F
    (the paper's arm alone is U = (0, 0, m1 a4 + m2 l4), F = (0, 0, m2 a5), K = 0).
    """

    p1: np.ndarray  # (3,)
    m_f1: float
    m2: float
    p2: np.ndarray
    m3: float
    K: np.ndarray  # noqa: N815
    U: np.ndarray  # noqa: N815
    F: np.ndarray  # noqa: N815


def moments(design: Design, body_list: list[Body]) -> Moments:
    """First moments of ``body_list`` (see :class:`Moments`)."""
    l4, l5, r2, r3 = design.l4 * MM, design.l5 * MM, design.r2 * MM, design.r3 * MM
    p1, p2, K, U, F = (np.zeros(3) for _ in range(5))
    m_f1 = m2 = m3 = 0.0
    lateral = np.array([0.0, -r2, 0.0])  # frame 3 from S, in frame-3 axes
    elbow = np.array([0.0, 0.0, l4])  # the elbow from S, in the Ry(th4) frame
    for b in body_list:
        m, p = b.mass_kg, np.asarray(b.com_m, dtype=float)
        if b.link == "exo_link1":
            p1 += m * p
        elif b.link == "exo_frame1":
            m_f1 += m
        elif b.link == "exo_link2":
            m2, p2 = m2 + m, p2 + m * p
        elif b.link == "exo_frame2":
            m2, p2 = m2 + m, p2 + m * (p + [0.0, 0.0, r3])
        else:
            m3 += m
            if b.link == "exo_link3":
                K += m * p
            elif b.link == "exo_frame3":
                K += m * (p + lateral)
            elif b.link == "exo_link4":
                K += m * lateral
                U += m * p
            elif b.link == "human_r_upper_arm":
                U += m * p
            elif b.link == "exo_frame4":
                K += m * (p + lateral)
                U += m * elbow
            elif b.link == "exo_link5":
                K += m * lateral
                U += m * elbow
                F += m * p
            elif b.link == "human_r_forearm":
                U += m * elbow
                F += m * p
            elif b.link == "exo_frame5":
                K += m * lateral
                U += m * elbow
                F += m * (p + [0.0, 0.0, l5])
            else:
                raise KeyError(f"body {b.name!r} is on an unknown frame {b.link!r}")
    return Moments(p1, m_f1, m2, p2, m3, K, U, F)


@lru_cache(maxsize=64)
def extra_moments(design: Design) -> Moments:
    """First moments of the device's bodies and the payload (not the arm), cached per design."""
    return moments(design, device_bodies(design))


@lru_cache(maxsize=64)
def has_extra_masses(design: Design) -> bool:
    """True when the design carries any mass beyond the paper's m1 and m2 (cached per design:
    every evaluate asks)."""
    return bool(device_bodies(design))


def spring_load_moments_kgmm(design: Design) -> tuple[float, float, float]:
    """Extra first moments (kg*mm) the springs at R1, R4, R5 are synthesised to balance: those
    of the device's links and motors (not the payload, which comes and goes), in the form of the
    numerators of Eqs. 42-44 divided by g (not the springs' own masses). Zero for the paper."""
    # not the catalogue springs' own masses either: a part at one joint leaves the other springs'
    # synthesis as it was (they are in the load, app.model.statics, all the same)
    no_payload = _links_and_motors(design)
    if not no_payload:
        return 0.0, 0.0, 0.0
    mo = moments(design, no_payload)
    l1 = design.l1 * MM
    # tau1 amplitude: -(p1_y - l1 (m_f1 + m2 + m3)) c1; tau4, tau5 amplitudes: U_z and F_z
    r1 = l1 * (mo.m_f1 + mo.m2 + mo.m3) - mo.p1[Y]
    return float(r1 * MM_PER_M), float(mo.U[Z] * MM_PER_M), float(mo.F[Z] * MM_PER_M)  # kg*mm
