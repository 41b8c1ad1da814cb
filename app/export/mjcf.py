"""MuJoCo model (MJCF) of the exoskeleton and the arm it carries, springs and closed loops included.

    from app.export import write_mjcf_folder
    path = write_mjcf_folder(Design.paper(), Path("out"))     # out/exoskeleton.xml (+ meshes/)

What the file carries (SI units: m, kg, rad, N, N*m):
- the kinematic tree of the URDF writer (``app.model.tree``): hinges ``R0``..``R5`` whose values
  are the increments dth_i (qpos0 = 0 = Table 2's initial pose; each th_i0 is baked into the
  body's orientation), plus the parallelograms' loop joints ``R1_coupler``, ``R1_aux``,
  ``R4_coupler``, ``R4_aux``;
- the loops closed by ``connect`` equality constraints between two sites that coincide on the
  closed loop (``R1_loop`` ties the auxiliary link's far end to the coupler; ``R4_loop``
  likewise), so MuJoCo's URDF import, which ignores mimic joints, is not needed;
- the three springs as spatial tendons ``spring_R1``, ``spring_R4``, ``spring_R5`` with the
  design's stiffness (N/m) and free length d0 (``springlength``, m), strung between the sites
  ``R*_anchor`` (c up the mounting frame's z axis) and ``R*_attach`` (b along the driven link),
  the geometry of ``app.model.springs`` (its d is the tendon length); a catalogue part
  (app.springs.parts) is its rate and equivalent free length, with its working span
  recorded as the tendon's ``range`` (not enforced: ``limited="false"``);
- m1 and m2 on the human upper arm and forearm (centres on the human arm line through S, as in
  the model notes), with the URDF's segment inertias;
- the device masses the design gives (app.design.bodies: links, motors, payload; none for the
  paper);
- torque motors ``motor_R2``..``motor_R5`` (gear 1) limited to the peak torque of the motor
  sized for the design (the URDF's joint effort; ``ctrlrange`` and ``forcerange``), and the
  joints limited to Table 2's ranges. R0 and R1 are passive, as in the paper.
- optionally the URDF's meshes (exoskeleton and mannequin) as visual-only geoms (no contact, no
  mass).

- collision geometry (``contact=True``, the default): capsules for the human upper arm and
  forearm, the exoskeleton's bars and a box inside the mannequin's torso; the arm touches the
  torso and the device, the device and the torso do not touch each other (the back plate is
  strapped on), and nothing is in contact on the design's permitted poses of Mov 1-3;
- the payload drawn at Q (a visual sphere of steel's density; its mass is the inertial above).

The paper's exoskeleton links are massless. MuJoCo refuses moving bodies without mass, so
each link that carries none in the design gets a small real body of LINK_KG (an aluminium
part's inertia LINK_INERTIA) whose weight is cancelled with ``gravcomp="1"``: the static
torques are the model's exactly. In motion those bodies and the armature below add up to
~210 N*mm to inverse-dynamics torques of up to 5000 N*mm (1.5 rad/s, 6 rad/s^2); with them
taken out (``crosscheck``'s dynamics part) MuJoCo equals the model to 5e-6 N*mm.

Static torques (the trap, see ``loops.py``): ``mj_inverse`` at qvel = qacc = 0 returns
qfrc_inverse = gravity - springs for the ten joints of the open tree. The torque the device's
joints supply is ``loops.project_to_independent(names, qfrc_inverse)`` = G^T qfrc_inverse;
reading the R1 or R4 entry alone is wrong by the loop's share.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from app.core.errors import ExportError
from app.core.units import MM, MM_PER_M
from app.design import actuators
from app.design.bodies import BAR_T, BAR_W, MOTOR_11, MOTOR_14
from app.design.design import Design
from app.design.proportions import Proportions
from app.export.motors import joint_motor_limits, motor_comment
from app.export.urdf.exo import ARM_PLANE_Y, FOREARM_PLANE_Y
from app.export.urdf.writer import MESH_DIR, write_atomic, write_meshes
from app.model import springs
from app.model.tree import (
    MATERIALS,
    ROOT_LINK,
    Inertial,
    build_tree,
    mannequin_height_m,
    parallelogram_offsets,
)

MJCF_NAME = "exoskeleton.xml"
LINK_KG = 0.02  # kg, each otherwise massless moving link: a small real part, weight cancelled
LINK_INERTIA = 2e-5  # kg*m^2 about each axis, a 20 g bar of ~0.1 m
SPRING_RGBA = {"R1": (0.85, 0.2, 0.2, 1), "R4": (0.2, 0.7, 0.2, 1), "R5": (0.9, 0.6, 0.1, 1)}
# Numerical settings for forward simulation only (they do not enter the statics, qacc = 0).
# ARMATURE on every hinge: MuJoCo applies qfrc_applied (a hand-written PD) explicitly, stable
# while h Kd < 2 M for the lightest mass M a joint sees; with h = 1 ms and Kd up to 10 N*m*s/rad
# that needs M >= 0.005 kg*m^2, and the loop joints' own bodies weigh grams. 0.01 kg*m^2 is about
# a geared motor's reflected rotor inertia (1e-6 kg*m^2 x 100^2). It also keeps MuJoCo's
# constraint softness, which it scales by each dof's open-tree inverse inertia (R2 hangs on the
# coupler, a body of grams), small enough for the joint limits to hold. Loop ties: the stiffest
# solref MuJoCo allows at a 1 ms step (time constant 2 steps), impedance near 1; joint limits
# likewise (2 ms, impedance 0.99-0.999: MuJoCo's default 20 ms let a falling arm pass its limit
# by 25 deg).
# What they give (tests/test_mjcf_sim.py: paper, a random design, the loaded realistic.json): 2 s
# unpowered fall from rest with damping 0, 1 or 10 N*m*s/rad on every joint: loop ties within
# 3.2e-5 m, joints within 0.6 deg of their ranges; position servos kp = 300, kv = 10: 1.5e-5 m,
# 0.02 deg. The cost of the soft ties: holding a loaded pose still they sag by 1e-8 m.
ARMATURE = 0.01  # kg*m^2
LOOP_SOLREF = "0.002 1"
LOOP_SOLIMP = "0.9999 0.99999 0.001"
LIMIT_SOLREF = "0.002 1"
LIMIT_SOLIMP = "0.99 0.999 0.001"
TIMESTEP = "0.001"
STEEL_KG_M3 = 7850.0  # density of the drawn payload sphere
# collision bitmasks: the arm touches the torso and the device; torso and device never touch
ARM_BIT, TORSO_BIT, DEVICE_BIT = 1, 2, 4
LOOPS = {"R1": ("exo_link1_aux", "exo_frame1"), "R4": ("exo_link4_aux", "exo_frame4")}


def _fmt(values) -> str:
    return " ".join("0" if float(v) == 0.0 else repr(float(v)) for v in np.ravel(values))


def _quat_from_rpy(rpy) -> np.ndarray:
    """URDF rpy (fixed axes X, then Y, then Z) as a MuJoCo quaternion (w, x, y, z)."""
    r, p, y = (0.5 * float(a) for a in rpy)
    qx = np.array([math.cos(r), math.sin(r), 0, 0])
    qy = np.array([math.cos(p), 0, math.sin(p), 0])
    qz = np.array([math.cos(y), 0, 0, math.sin(y)])
    return _qmul(qz, _qmul(qy, qx))


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


def spring_sites(design: Design) -> dict[str, tuple[str, tuple[float, float, float]]]:
    """Site name -> (body, position in the body's frame, m) of each spring end and loop tie.

    Anchors: c along the z axis of the frame the spring is mounted on (frame 0 for R1, the
    link-3 frame for R4, frame 4, which keeps the link-3 orientation, for R5). Attachments: b
    along the driven link (link 1 hangs along its -y, links 4 and 5 run along their z).
    """
    d1, d4 = parallelogram_offsets(design)
    return {
        "R1_anchor": ("exo_frame0", (0.0, 0.0, design.c1 * MM)),
        "R1_attach": ("exo_link1", (0.0, -design.b1 * MM, 0.0)),
        "R4_anchor": ("exo_frame3", (0.0, 0.0, design.c4 * MM)),
        "R4_attach": ("exo_link4", (0.0, 0.0, design.b4 * MM)),
        "R5_anchor": ("exo_frame4", (0.0, 0.0, design.c5 * MM)),
        "R5_attach": ("exo_link5", (0.0, 0.0, design.b5 * MM)),
        # loop ties: the auxiliary link's far end, and the matching pivot on the coupler
        "R1_loop_aux": ("exo_link1_aux", (0.0, -design.l1 * MM, 0.0)),
        "R1_loop_coupler": ("exo_frame1", (float(d1[0]), float(d1[1]), float(d1[2]))),
        "R4_loop_aux": ("exo_link4_aux", (0.0, 0.0, design.l4 * MM)),
        "R4_loop_coupler": ("exo_frame4", (float(d4[0]), float(d4[1]), float(d4[2]))),
        "Q": ("exo_frame5", (0.0, 0.0, 0.0)),
    }


def working_span_m(design: Design, joint: str) -> tuple[float, float] | None:
    """(shortest, longest) anchor-to-attachment distance, m, of the catalogue part at
    ``joint`` behind its cable (app.springs.parts), or None for an idealised spring."""
    part, cable = design.spring_part(joint)
    if part is None:
        return None
    lo, hi = part.span_mm(cable)
    return float(lo) * MM, float(hi) * MM


def motor_limits_nm(joints) -> dict[str, float]:
    """Peak torque (N*m) of the motor at R2..R5: the URDF tree's joint effort, i.e. the motor
    the design is sized for (app.studies.sizing over Mov 1-3, from ``assets/actuators.json``)."""
    effort = {j.name: j.limit[2] for j in joints if j.limit is not None and j.mimic is None}
    out = {name: float(effort[name]) for name in actuators.MOTOR_JOINTS}
    bad = [name for name, v in out.items() if not v > 0]
    if bad:
        raise ExportError(f"no motor torque for {bad}: the actuator catalogue gives none")
    return out


def carried_inertial(inertial: Inertial | None) -> Inertial | None:
    """The tree's inertial, or None where it carries no mass (the paper's links)."""
    return inertial if inertial is not None and inertial[0] > 0 else None


def collision_capsules(design: Design, height_m: float) -> dict[str, list[tuple]]:
    """Body -> [(from (3,), to (3,), radius, bit)] capsules in the body's frame, m: the human
    upper arm and forearm (ARM_BIT) and the exoskeleton's bars where ``app.export.urdf.exo`` draws
    them (DEVICE_BIT). The arm's capsules start clear of the shoulder and the elbow."""
    mm = MM
    l1, r1, r2, r3 = design.l1 * mm, design.r1 * mm, design.r2 * mm, design.r3 * mm
    l4, l5 = design.l4 * mm, design.l5 * mm
    s = Proportions(height_m).scale
    bar = 0.5 * BAR_T + 0.003
    x_up = -r1 + MOTOR_14[1] + 0.004 + 0.5 * BAR_W
    z2 = r3 + 0.5 * MOTOR_14[1] + 0.5 * BAR_W
    z3 = r3 - 0.5 * MOTOR_14[1] - 0.5 * BAR_W
    y3 = -r2 - MOTOR_11[1] - 0.5 * BAR_T
    return {
        "human_r_upper_arm": [((0, 0, 0.25 * l4), (0, 0, 0.9 * l4), 0.0415 * s, ARM_BIT)],
        "human_r_forearm": [((0, 0, 0.15 * l5), (0, 0, l5), 0.0325 * s, ARM_BIT)],
        "exo_link1": [((0, 0, 0), (0, -l1, 0), bar, DEVICE_BIT)],
        "exo_link1_aux": [((0, 0, 0), (0, -l1, 0), bar, DEVICE_BIT)],
        "exo_link2": [
            ((x_up, 0, -0.02), (x_up, 0, z2), bar, DEVICE_BIT),
            ((x_up, 0, z2), (0, 0, z2), bar, DEVICE_BIT),
        ],
        "exo_link3": [
            ((0, 0, z3), (0, y3, z3), bar, DEVICE_BIT),
            ((0, y3, z3), (0, y3, 0), bar, DEVICE_BIT),
        ],
        "exo_link4": [((0, ARM_PLANE_Y, 0), (0, ARM_PLANE_Y, l4), bar, DEVICE_BIT)],
        "exo_link4_aux": [((0, ARM_PLANE_Y, 0), (0, ARM_PLANE_Y, l4), bar, DEVICE_BIT)],
        "exo_link5": [((0, FOREARM_PLANE_Y, 0), (0, FOREARM_PLANE_Y, l5), bar, DEVICE_BIT)],
    }


def torso_box(height_m: float) -> tuple[np.ndarray, np.ndarray]:
    """(centre (3,), half sizes (3,)) of the torso's collision box in the world frame, m: inside
    the mannequin's chest and belly (app.design.proportions), below the shoulders, so a hanging
    arm is clear of it and an arm swung across the body meets it."""
    p = Proportions(height_m)
    z0, z1 = 0.95 * p.scale, 1.40 * p.scale
    sections = np.array([p.torso_section(z) for z in np.linspace(z0, z1, 10)])
    hd, hw, xc = sections[:, 0].min(), sections[:, 1].min(), sections[:, 2].mean()
    return np.array([xc, 0.0, 0.5 * (z0 + z1)]), np.array([0.85 * hd, 0.75 * hw, 0.5 * (z1 - z0)])


def _add_collision(bodies: dict[str, ET.Element], design: Design, height_m: float) -> None:
    centre, half = torso_box(height_m)
    ET.SubElement(
        bodies["mannequin"],
        "geom",
        {"name": "torso_collision", "type": "box", "pos": _fmt(centre), "size": _fmt(half)},
        contype=str(TORSO_BIT),
        conaffinity="0",
        group="3",
        rgba="0.9 0.78 0.68 0.3",
    )
    for body, capsules in collision_capsules(design, height_m).items():
        for n, (p0, p1, radius, bit) in enumerate(capsules):
            ET.SubElement(
                bodies[body],
                "geom",
                name=f"{body}_collision{n}",
                type="capsule",
                fromto=_fmt([*p0, *p1]),
                size=_fmt([radius]),
                contype=str(bit),
                conaffinity=str(TORSO_BIT | DEVICE_BIT) if bit == ARM_BIT else "0",
                group="3",
                rgba="0.2 0.6 0.9 0.3",
            )


# the arm's own bars ride beside it in parallel planes by construction: never a contact
RIDING_BARS = (
    ("human_r_upper_arm", "exo_link4_aux"),
    ("human_r_upper_arm", "exo_link5"),
    ("human_r_forearm", "exo_link4"),
    ("human_r_forearm", "exo_link4_aux"),
)


def _add_payload(body: ET.Element, payload_kg: float) -> None:
    """The payload at Q drawn as a steel sphere (visual: no contact, no mass; its mass is the
    inertial of exo_frame5)."""
    radius = (3.0 * payload_kg / (4.0 * math.pi * STEEL_KG_M3)) ** (1.0 / 3.0)
    ET.SubElement(
        body,
        "geom",
        name="payload",
        type="sphere",
        size=_fmt([radius]),
        contype="0",
        conaffinity="0",
        mass="0",
        group="1",
        rgba="0.35 0.35 0.38 1",
    )


def mjcf_xml(
    design: Design, height_m: float | None = None, meshes: bool = True, contact: bool = True
) -> str:
    """The MJCF text for ``design``; with ``meshes`` it references ``meshes/*.stl``; with
    ``contact`` the arm collides with the torso and the device (see the module)."""
    height_m = mannequin_height_m(design, height_m)
    links, joints = build_tree(design, height_m, joint_motor_limits(design))
    link_by_name = {lk.name: lk for lk in links}
    root = ET.Element("mujoco", model="exoproto_exoskeleton")
    root.append(
        ET.Comment(
            " Generated by ExoProto (app.export.mjcf) from a design; do not edit by hand."
            " Units: m, kg, rad, N, N*m. Joints R0..R5 take the increments dth_i (qpos0 = Table 2's"
            " initial pose). The parallelograms are closed loops (R*_loop connect constraints):"
            " the torque a device joint supplies is G^T qfrc_inverse, G = dq_all/dq_R0..R5"
            " (R1: qfrc[R1] - qfrc[R1_coupler] + qfrc[R1_aux]; R4 likewise). Motor limits:"
            " stand-in catalogue figures (assets/actuators.json). Exoskeleton links are massless"
            " in the model: small real bodies (20 g) with their weight cancelled (gravcomp). "
        )
    )
    root.append(motor_comment(design))
    ET.SubElement(
        root,
        "compiler",
        angle="radian",
        meshdir=MESH_DIR,
        inertiafromgeom="false",
        autolimits="true",
    )
    ET.SubElement(root, "option", timestep=TIMESTEP, gravity="0 0 -9.81", integrator="implicitfast")
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="1600", offheight="1200")  # offscreen pictures
    default = ET.SubElement(root, "default")
    vis = ET.SubElement(default, "default", {"class": "visual"})
    ET.SubElement(vis, "geom", type="mesh", contype="0", conaffinity="0", group="1", mass="0")
    ET.SubElement(default, "site", size="0.005", group="3", rgba="0.9 0.1 0.1 1")
    asset = ET.SubElement(root, "asset")
    for name, rgba in MATERIALS.items():
        ET.SubElement(asset, "material", name=name, rgba=_fmt(rgba))
    if meshes:
        for lk in links:
            for part, _ in lk.visuals:
                ET.SubElement(asset, "mesh", name=part, file=f"{part}.stl")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="1 -1 3", dir="-0.3 0.3 -1", directional="true")
    bodies: dict[str, ET.Element] = {ROOT_LINK: world}
    sites = spring_sites(design)
    for j in joints:
        child = link_by_name[j.child]
        body = ET.SubElement(bodies[j.parent], "body", name=j.child, pos=_fmt(j.xyz))
        if any(j.rpy):
            body.set("quat", _fmt(_quat_from_rpy(j.rpy)))
        bodies[j.child] = body
        inertial = carried_inertial(child.inertial)
        if inertial is not None:
            mass, com, diag = inertial
            ET.SubElement(
                body, "inertial", pos=_fmt(com), mass=_fmt([mass]), diaginertia=_fmt(diag)
            )
        elif j.kind == "revolute":
            ET.SubElement(
                body,
                "inertial",
                pos="0 0 0",
                mass=_fmt([LINK_KG]),
                diaginertia=_fmt([LINK_INERTIA] * 3),
            )
            body.set("gravcomp", "1")
        if j.kind == "revolute":
            attrs = {"name": j.name, "type": "hinge", "axis": _fmt(j.axis)}
            attrs["armature"] = _fmt([ARMATURE])
            if j.mimic is None and j.limit is not None:
                attrs["range"] = _fmt(j.limit[:2])
                attrs["solreflimit"] = LIMIT_SOLREF
                attrs["solimplimit"] = LIMIT_SOLIMP
            ET.SubElement(body, "joint", attrs)
        if meshes:
            for mesh, material in child.visuals:
                ET.SubElement(body, "geom", {"class": "visual", "mesh": mesh, "material": material})
    for name, (site_body, pos) in sites.items():
        ET.SubElement(bodies[site_body], "site", name=name, pos=_fmt(pos))
    if contact:
        _add_collision(bodies, design, height_m)
    if design.payload_kg > 0:
        _add_payload(bodies["exo_frame5"], design.payload_kg)
    equality = ET.SubElement(root, "equality")
    for joint in LOOPS:
        ET.SubElement(
            equality,
            "connect",
            name=f"{joint}_loop",
            solref=LOOP_SOLREF,
            solimp=LOOP_SOLIMP,
            site1=f"{joint}_loop_aux",
            site2=f"{joint}_loop_coupler",
        )
    if contact:
        exclude = ET.SubElement(root, "contact")
        for b1, b2 in RIDING_BARS:
            ET.SubElement(exclude, "exclude", body1=b1, body2=b2)
    tendon = ET.SubElement(root, "tendon")
    for spring in springs.installations(design):
        joint, k, d0_m = spring.joint, spring.k_n_per_m, spring.d0_m
        span = working_span_m(design, joint)
        if span is not None:
            spring_part, cable = design.spring_part(joint)
            assert spring_part is not None  # a working span is a catalogue part's
            tendon.append(
                ET.Comment(
                    f" spring_{joint}: catalogue part {spring_part.part} behind a {cable:g} mm"
                    f" cable: k = {spring_part.rate_n_per_mm:g} N/mm, initial tension"
                    f" {spring_part.initial_tension_n:g}"
                    f" N, equivalent free length d0 = {d0_m * MM_PER_M:.6g} mm. Its working span"
                    f" d = {span[0] * MM_PER_M:.6g}..{span[1] * MM_PER_M:.6g} mm is the tendon's"
                    " range (limited=false: recorded, not enforced); outside it the part goes"
                    " slack or is over-extended. "
                )
            )
        sp = ET.SubElement(
            tendon,
            "spatial",
            name=f"spring_{joint}",
            stiffness=_fmt([k]),
            springlength=_fmt([d0_m]),
            width="0.003",
            rgba=_fmt(SPRING_RGBA[joint]),
        )
        if span is not None:
            sp.set("range", _fmt(span))
            sp.set("limited", "false")
        ET.SubElement(sp, "site", site=f"{joint}_anchor")
        ET.SubElement(sp, "site", site=f"{joint}_attach")
    act = ET.SubElement(root, "actuator")
    for joint, peak in motor_limits_nm(joints).items():
        lim = _fmt([-peak, peak])
        ET.SubElement(
            act,
            "motor",
            name=f"motor_{joint}",
            joint=joint,
            gear="1",
            ctrlrange=lim,
            forcerange=lim,
        )
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def write_mjcf_folder(
    design: Design,
    out_dir: Path,
    height_m: float | None = None,
    meshes: bool = True,
    contact: bool = True,
) -> Path:
    """Write ``out_dir/exoskeleton.xml`` (and ``out_dir/meshes/*.stl`` with ``meshes``; relative
    paths, so the folder loads from anywhere); ``contact``: see :func:`mjcf_xml`. Returns the
    MJCF path."""
    height_m = mannequin_height_m(design, height_m)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if meshes:
        write_meshes(design, out_dir / MESH_DIR, height_m)
    path = out_dir / MJCF_NAME
    write_atomic(path, mjcf_xml(design, height_m, meshes, contact).encode("utf-8"))
    return path
