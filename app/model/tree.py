"""Write the URDF (+ STL meshes) of the exoskeleton worn by a standing mannequin, for any design.

Joint values are the increments dth_i in radians (zero = Table 2's initial pose): each joint's
initial angle th_i0 is baked into its origin. The chain is A0..A5 of Sect. 4.1 exactly:

    A0 = Rz(th0)                                   R0 about z
    A1 = Rx(th1) Trans(0, -l1, 0) Rx(-th1)         R1 about x, then a mimic joint (x -1)
    A2 = Trans(r1, 0, 0) Rx(th2) Trans(0, 0, r3)   R2 about x
    A3 = Trans(0, 0, -r3) Rz(th3) Trans(0, -r2, 0) R3 about z
    A4 = Ry(th4) Trans(0, 0, l4) Ry(-th4)          R4 about y, then a mimic joint (x -1)
    A5 = Ry(th5) Trans(0, 0, l5)                   R5 about y

The parallelograms' auxiliary links are mimic joints (x +1) on a parallel pivot. The human
upper arm and forearm hang on the links that turn with th4 and th5, offset r2 from the
exoskeleton bars onto the arm line through S, and carry m1 and m2 at a4 and a5 with de Leva's
inertia. The exoskeleton's links and motors and a payload at Q carry the masses the design gives
them (app.design.bodies; none for the paper), so the URDF's generalized gravity is the model's
holding
torque and its inverse dynamics the model's dynamics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from app.core.errors import ExportError
from app.core.units import MM
from app.design.bodies import bodies
from app.design.body import HEIGHT_RANGE_M, body_height_m
from app.design.design import JOINTS, Design
from app.design.kinematics import forward, theta_rad
from app.design.proportions import Proportions

ROOT_LINK = "world"
BASE_LINK = "exo_base"
# FRAME_LINKS[i] has the pose A0 A1 ... Ai (kinematics.Kinematics.T_base_frame[:, i]).
FRAME_LINKS = tuple(f"exo_frame{i}" for i in range(6))
ACTUATED_JOINTS = JOINTS
HUMAN_LINKS = ("human_r_shoulder", "human_r_upper_arm", "human_r_forearm")  # origins S, S, elbow
PARALLELOGRAM_OFFSET = 0.045  # m, pivot of each auxiliary link from its main link

MATERIALS = {
    "exo_aluminium": (0.66, 0.69, 0.73, 1.0),
    "exo_motor": (0.16, 0.36, 0.78, 1.0),
    "exo_plate": (0.24, 0.28, 0.34, 1.0),
    "exo_strap": (0.15, 0.16, 0.18, 1.0),
    "skin": (0.90, 0.78, 0.68, 1.0),
}


def mannequin_height_m(design: Design, height_m: float | None = None) -> float:
    """``height_m`` checked against the adult range, or the design's own body height (kept
    within that range: the mannequin is a picture around the arm the design carries)."""
    lo, hi = HEIGHT_RANGE_M
    if height_m is None:
        return min(max(body_height_m(design), lo), hi)
    ok = isinstance(height_m, int | float) and math.isfinite(height_m) and lo <= height_m <= hi
    if not ok:
        raise ExportError(
            f"mannequin height = {height_m!r} m is invalid: expected {lo:g} to {hi:g} m "
            f"(an adult wearer; this design's arm stands for {body_height_m(design):.2f} m)"
        )
    return float(height_m)


def T_world_base(design: Design, height_m: float | None = None) -> np.ndarray:  # noqa: N802
    """(4, 4) pose of the exoskeleton base (CS0) in the URDF root ``world`` (floor, between the
    feet, z up). A pure translation: it puts S of the initial pose on the mannequin's right
    glenohumeral centre. ``height_m``: see :func:`mannequin_height_m`."""
    height_m = mannequin_height_m(design, height_m)
    kin = forward(design, theta_rad(design, np.zeros((1, 6))))
    T = np.eye(4)
    T[:3, 3] = Proportions(height_m).right_shoulder - kin.S[0]
    return T


def parallelogram_offsets(design: Design) -> tuple[np.ndarray, np.ndarray]:
    """Aux-link pivots d1 (frame-0 coordinates) and d4 (frame-3), m: perpendicular to the main
    link at mid-range, on the side away from the spring anchors."""
    lo, hi, t0 = design.dtheta_min_deg, design.dtheta_max_deg, design.theta0_deg
    t1 = math.radians(t0[1] + 0.5 * (lo[1] + hi[1]))
    t4 = math.radians(t0[4] + 0.5 * (lo[4] + hi[4]))
    e = PARALLELOGRAM_OFFSET
    return np.array([0.0, e * math.sin(t1), -e * math.cos(t1)]), np.array(
        [e * math.cos(t4), 0.0, -e * math.sin(t4)]
    )


@dataclass
class Joint:
    name: str
    kind: str  # "fixed" or "revolute"
    parent: str
    child: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] | None = None
    limit: tuple[float, float, float, float] | None = None  # lower, upper, effort, velocity
    mimic: tuple[str, float] | None = None  # joint, multiplier
    comment: str = ""


# (mass kg, centre of mass (3,) m, principal moments of inertia (3,) kg*m^2)
Inertial = tuple[float, tuple[float, float, float], tuple[float, float, float]]


@dataclass
class Link:
    name: str
    visuals: list[tuple[str, str]] = field(default_factory=list)  # (mesh part, material)
    inertial: Inertial | None = None


MotorLimits = dict[str, tuple[float, float]]  # joint -> (effort N*m, velocity rad/s)


def _limits(
    design: Design, motor_limits: MotorLimits | None
) -> list[tuple[float, float, float, float]]:
    """(lower, upper, effort N*m, velocity rad/s) of R0..R5: Table 2's range of the design, and
    the effort and speed of each joint's motor as ``motor_limits`` gives them (the export layer
    sizes them: app.export.motors); 0 where none is given (R0, R1 have no motor)."""
    motor_limits = motor_limits or {}
    out = []
    for i, joint in enumerate(JOINTS):
        lo, hi = math.radians(design.dtheta_min_deg[i]), math.radians(design.dtheta_max_deg[i])
        effort, velocity = motor_limits.get(joint, (0.0, 0.0))
        out.append((lo, hi, float(effort), float(velocity)))
    return out


def build_tree(
    design: Design, height_m: float | None = None, motor_limits: MotorLimits | None = None
) -> tuple[list[Link], list[Joint]]:
    """The URDF's links and joints for ``design`` (a mannequin of ``height_m``, see
    :func:`mannequin_height_m`); joint efforts and speeds from ``motor_limits``."""
    height_m = mannequin_height_m(design, height_m)
    mm = MM
    l1, r1, r2, r3 = design.l1 * mm, design.r1 * mm, design.r2 * mm, design.r3 * mm
    l4, l5 = design.l4 * mm, design.l5 * mm
    t0, t1, t2, t3, t4, t5 = (math.radians(a) for a in design.theta0_deg)
    d1, d4 = parallelogram_offsets(design)
    lim = _limits(design, motor_limits)
    neg = [(-hi, -lo, e, v) for lo, hi, e, v in lim]
    base_xyz = tuple(T_world_base(design, height_m)[:3, 3])
    f0, f1, f2, f3, f4, f5 = FRAME_LINKS
    al, mo, pl, st, sk = "exo_aluminium", "exo_motor", "exo_plate", "exo_strap", "skin"
    links = [
        Link(ROOT_LINK),
        Link("mannequin", [("mannequin_body", sk), ("mannequin_left_arm", sk)]),
        Link(BASE_LINK, [("base_plate", pl), ("base_belt", st), ("base_r0", al)]),
        Link(f0, [("frame0", al)]),
        Link("exo_link1", [("link1", al)]),
        Link("exo_link1_aux", [("link1_aux", al)]),
        Link(f1, [("frame1", al), ("frame1_r2_motor", mo)]),
        Link("human_r_shoulder", [("human_r_shoulder", sk)]),
        Link("exo_link2", [("link2", al)]),
        Link(f2, [("frame2_r3_motor", mo)]),
        Link("exo_link3", [("link3", al)]),
        Link(f3, [("frame3", al), ("frame3_r4_motor", mo)]),
        Link("exo_link4", [("link4", al), ("link4_cuff", st)]),
        Link("exo_link4_aux", [("link4_aux", al)]),
        Link("human_r_upper_arm", [("human_r_upper_arm", sk)]),
        Link(f4, [("frame4", al), ("frame4_r5_motor", mo)]),
        Link("exo_link5", [("link5", al), ("link5_cuff", st)]),
        Link("human_r_forearm", [("human_r_forearm", sk)]),
        Link(f5),
    ]
    by_name = {link.name: link for link in links}
    for body in bodies(design):  # one body per link at most (app.design.bodies places them so)
        link = by_name[body.link]
        if link.inertial is not None:
            raise ValueError(
                f"two bodies on URDF link {body.link}: merge them in app.design.bodies"
            )
        link.inertial = (body.mass_kg, body.com_m, body.inertia_kgm2)
    X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
    joints = [
        Joint("world_to_mannequin", "fixed", ROOT_LINK, "mannequin"),
        Joint(
            "world_to_base",
            "fixed",
            ROOT_LINK,
            BASE_LINK,
            xyz=base_xyz,
            comment="base plate CS0: S of the initial pose on the right glenohumeral centre",
        ),
        Joint("R0", "revolute", BASE_LINK, f0, rpy=(0, 0, t0), axis=Z, limit=lim[0]),
        Joint("R1", "revolute", f0, "exo_link1", rpy=(t1, 0, 0), axis=X, limit=lim[1]),
        Joint(
            "R1_aux",
            "revolute",
            f0,
            "exo_link1_aux",
            xyz=tuple(d1),
            rpy=(t1, 0, 0),
            axis=X,
            limit=lim[1],
            mimic=("R1", 1.0),
            comment="scapular parallelogram: auxiliary link",
        ),
        Joint(
            "R1_coupler",
            "revolute",
            "exo_link1",
            f1,
            xyz=(0, -l1, 0),
            rpy=(-t1, 0, 0),
            axis=X,
            limit=neg[1],
            mimic=("R1", -1.0),
            comment="scapular parallelogram: the coupler keeps the frame-0 orientation",
        ),
        Joint("frame1_to_shoulder", "fixed", f1, "human_r_shoulder", xyz=(r1, 0, 0)),
        Joint(
            "R2", "revolute", f1, "exo_link2", xyz=(r1, 0, 0), rpy=(t2, 0, 0), axis=X, limit=lim[2]
        ),
        Joint("link2_to_frame2", "fixed", "exo_link2", f2, xyz=(0, 0, r3)),
        Joint(
            "R3", "revolute", f2, "exo_link3", xyz=(0, 0, -r3), rpy=(0, 0, t3), axis=Z, limit=lim[3]
        ),
        Joint("link3_to_frame3", "fixed", "exo_link3", f3, xyz=(0, -r2, 0)),
        Joint("R4", "revolute", f3, "exo_link4", rpy=(0, t4, 0), axis=Y, limit=lim[4]),
        Joint(
            "R4_aux",
            "revolute",
            f3,
            "exo_link4_aux",
            xyz=tuple(d4),
            rpy=(0, t4, 0),
            axis=Y,
            limit=lim[4],
            mimic=("R4", 1.0),
            comment="arm parallelogram: auxiliary link",
        ),
        Joint(
            "link4_to_upper_arm",
            "fixed",
            "exo_link4",
            "human_r_upper_arm",
            xyz=(0, r2, 0),
            comment="human arm line through S, offset r2 from the exoskeleton bar",
        ),
        Joint(
            "R4_coupler",
            "revolute",
            "exo_link4",
            f4,
            xyz=(0, 0, l4),
            rpy=(0, -t4, 0),
            axis=Y,
            limit=neg[4],
            mimic=("R4", -1.0),
            comment="arm parallelogram: the coupler keeps the frame-3 orientation",
        ),
        Joint("R5", "revolute", f4, "exo_link5", rpy=(0, t5, 0), axis=Y, limit=lim[5]),
        Joint(
            "link5_to_frame5",
            "fixed",
            "exo_link5",
            f5,
            xyz=(0, 0, l5),
            comment="exo_frame5 origin: the end effector Q (Eq. 18)",
        ),
        Joint(
            "link5_to_forearm",
            "fixed",
            "exo_link5",
            "human_r_forearm",
            xyz=(0, r2, 0),
            comment="elbow on the R5 axis, r2 from the exoskeleton bar",
        ),
    ]
    return links, joints
