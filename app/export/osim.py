"""OpenSim model (.osim) of the exoskeleton and its arm, springs and closed loops included.

    from app.export import write_osim_folder
    path = write_osim_folder(Design.paper(), Path("out"))     # out/exoskeleton.osim (+ meshes/)

The same device as the MJCF (``mjcf.py``), in OpenSim 4's XML (SI units; gravity -z as in the
paper, so the model stands with z up, not OpenSim's customary y up):
- bodies of the URDF writer's tree (``app.model.tree``); pin joints ``R0``..``R5`` whose
  coordinates are the increments dth_i (default 0 = Table 2's initial pose, th_i0 baked into
  the joint frames) within Table 2's ranges, and the loop joints ``R1_coupler``, ``R1_aux``,
  ``R4_coupler``, ``R4_aux``; fixed parts are weld joints;
- each parallelogram closed by two ``CoordinateCouplerConstraint``s, ``R1_loop_coupler``
  (q_coupler = -q_R1) and ``R1_loop_aux`` (q_aux = +q_R1), likewise for R4: exactly the planar
  loop's two independent closure equations (a 3-D point tie on a planar loop has 3 equations of
  rank 2, which OpenSim's forward dynamics cannot tell apart); on them the auxiliary link's
  far end meets the coupler's pivot (the sites of ``mjcf.spring_sites``, checked in the tests);
- the springs ``spring_R1``, ``spring_R4``, ``spring_R5`` between the anchor (c up the mounting
  frame's z axis) and the attachment (b along the driven link): a ``PathSpring`` (k N/m,
  resting length d0 m) where the spring stays stretched over the whole permitted range, which
  a balancing extension spring must; a PathSpring goes slack below its resting length, so a
  design whose spring would be compressed somewhere gets an ``ExpressionBasedPointToPointForce``
  k (d - d0) instead (the model's two-sided spring); a catalogue part is its rate and
  equivalent free length, its number and working span written beside it as a comment;
- m1 and m2 on the human upper arm and forearm (centres on the human arm line through S), and
  the device masses the design gives (app.design.bodies; none for the paper);
- ``CoordinateActuator``s ``motor_R2``..``motor_R5`` (optimal force 1 N*m, controls limited to
  the peak torque of the motor sized for the design, as the URDF's joint effort);
- a ``CoordinateLimitForce`` ``limit_R0``..``limit_R5`` on each joint: zero within Table 2's
  range, a stiff spring-damper beyond it (``clamped`` alone only binds the assembly and IK, a
  forward run passed R2's limit by 43 deg).
- optionally the URDF's STL meshes attached to the bodies for the GUI.

The exoskeleton links are massless, as in the paper. OpenSim refuses massless bodies at the end
of a chain and its forward dynamics needs a non-singular mass matrix, so each such body gets
LINK_KG at its origin with a real rotational inertia LINK_INERTIA: rotational inertia never
enters the statics, and all 13 masses together move a torque by < 13 LINK_KG g (0.6 m) =
8e-8 N*m. In motion they add what ``crosscheck``'s dynamics part reports. Note that
``Model.getPotentialEnergy`` leaves out the PathSprings' energy (it sums gravity and the
forces that define one; PathSpring does not): add 0.5 k (d - d0)^2 per spring yourself.

Static torques (the trap, see ``loops.py``): ``InverseDynamicsSolver.solve(state, udot = 0)``
returns the open tree's generalized forces, one per coordinate, constraint forces left out; the
device's joint torques are ``loops.project_to_independent(names, tau)`` = G^T tau.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from app.core.errors import choice_error
from app.core.units import MM_PER_M
from app.design.design import Design
from app.export.loops import LOOP_JOINTS
from app.export.mjcf import (
    LOOPS,
    carried_inertial,
    motor_limits_nm,
    spring_sites,
    working_span_m,
)
from app.export.motors import joint_motor_limits, motor_comment
from app.export.urdf.writer import MESH_DIR, write_atomic, write_meshes
from app.model import springs
from app.model.tree import ROOT_LINK, build_tree, mannequin_height_m

OSIM_NAME = "exoskeleton.osim"
# Bodies the design leaves massless (see the module): a tiny mass, a real rotational inertia.
LINK_KG = 1e-9
LINK_INERTIA = 2e-5  # kg*m^2 about each axis, as the MJCF's 20 g link bodies
# Joint limits in forward runs (CoordinateLimitForce; its rotational units are degrees):
# 100 N*m/deg beyond the limit (an unpowered fall of the loaded arm stops 1.2 deg past it),
# reached over a 1 deg transition, damping 0.1 N*m per deg/s beyond the limit.
LIMIT_STIFFNESS_NM_PER_DEG = 100.0
LIMIT_DAMPING_NMS_PER_DEG = 0.5
LIMIT_TRANSITION_DEG = 1.0
SPRING_FORCES = ("auto", "PathSpring", "ExpressionBasedPointToPointForce")
GROUND = "ground"
# the rotation taking a joint frame's z (OpenSim's pin axis) onto the URDF joint axis
_TO_AXIS: dict[tuple[float, ...], np.ndarray] = {
    (1.0, 0.0, 0.0): np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),  # Ry(+90)
    (0.0, 1.0, 0.0): np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),  # Rx(-90)
    (0.0, 0.0, 1.0): np.eye(3),
}


def _fmt(values) -> str:
    return " ".join("0" if float(v) == 0.0 else repr(float(v)) for v in np.ravel(values))


def _rpy_matrix(rpy) -> np.ndarray:
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def body_fixed_xyz(R: np.ndarray) -> tuple[float, float, float]:
    """Angles (a, b, c) with R = Rx(a) Ry(b) Rz(c): OpenSim's frame ``orientation``."""
    s = float(np.clip(R[0, 2], -1.0, 1.0))
    if abs(s) >= 1.0 - 1e-15:  # gimbal: b = +-90 deg exactly; put everything in a
        b = math.copysign(math.pi / 2, s)
        return math.atan2(R[2, 1], R[1, 1]), b, 0.0
    return math.atan2(-R[1, 2], R[2, 2]), math.asin(s), math.atan2(-R[0, 1], R[0, 0])


def _path(body: str) -> str:
    return f"/{GROUND}" if body == ROOT_LINK else f"/bodyset/{body}"


def _offset_frame(parent: ET.Element, name: str, body: str, xyz, R: np.ndarray) -> None:
    f = ET.SubElement(parent, "PhysicalOffsetFrame", name=name)
    ET.SubElement(f, "socket_parent").text = _path(body)
    ET.SubElement(f, "translation").text = _fmt(xyz)
    ET.SubElement(f, "orientation").text = _fmt(body_fixed_xyz(R))


def spring_kinds(design: Design) -> dict[str, str]:
    """'PathSpring' for each spring stretched (d > d0) over its whole permitted range, else
    'ExpressionBasedPointToPointForce'. The range is sampled finely and at the ends."""
    out = {}
    lo = np.radians(np.add(design.theta0_deg, design.dtheta_min_deg))
    hi = np.radians(np.add(design.theta0_deg, design.dtheta_max_deg))
    t = lo + np.linspace(0.0, 1.0, 2001)[:, None] * (hi - lo)
    d = springs.lengths_from_sincos(design, np.sin(t), np.cos(t))
    for n, spring in enumerate(springs.installations(design)):
        joint, d0 = spring.joint, spring.d0_m
        stretched = d[:, n].min() > d0 * (1.0 + 1e-9)
        out[joint] = "PathSpring" if stretched else "ExpressionBasedPointToPointForce"
    return out


def osim_xml(
    design: Design, height_m: float | None = None, meshes: bool = True, spring_force: str = "auto"
) -> str:
    """The .osim text for ``design``; with ``meshes`` it references ``meshes/*.stl``.
    ``spring_force``: 'auto' (see ``spring_kinds``) or one OpenSim class for all three."""
    if spring_force not in SPRING_FORCES:
        raise choice_error("spring_force", spring_force, SPRING_FORCES)
    links, joints = build_tree(design, height_m, joint_motor_limits(design))
    link_by_name = {lk.name: lk for lk in links}
    doc = ET.Element("OpenSimDocument", Version="40600")
    doc.append(motor_comment(design))
    model = ET.SubElement(doc, "Model", name="exoproto_exoskeleton")
    ET.SubElement(model, "credits").text = (
        "Generated by ExoProto (app.export.osim) from a design; do not edit by hand. Units: m,"
        " kg, rad, N. Coordinates R0..R5 are the increments dth_i (0 = Table 2's initial pose)."
        " The parallelograms are closed by coordinate couplers: the torque a device joint"
        " supplies is G^T tau of inverse dynamics, G = dq_all/dq_R0..R5 (R1: tau[R1] -"
        " tau[R1_coupler] + tau[R1_aux]; R4 likewise). Motor limits: stand-in catalogue"
        " figures (assets/actuators.json). Exoskeleton links are massless, as in the paper"
        " (1e-9 kg bodies with 2e-5 kg*m^2 inertia: OpenSim refuses massless end bodies)."
        " getPotentialEnergy leaves out the PathSprings' energy."
    )
    ET.SubElement(model, "publications").text = (
        "Bilancia P., Berselli G. (2021) Conceptual design and virtual prototyping of a wearable"
        " upper limb exoskeleton for assisted operations. Int J Interact Des Manuf 15:525-539."
    )
    ET.SubElement(model, "length_units").text = "meters"
    ET.SubElement(model, "force_units").text = "N"
    ground = ET.SubElement(model, "Ground", name=GROUND)
    ET.SubElement(model, "gravity").text = "0 0 -9.81"
    bodyset = ET.SubElement(ET.SubElement(model, "BodySet", name="bodyset"), "objects")
    jointset = ET.SubElement(ET.SubElement(model, "JointSet", name="jointset"), "objects")

    def add_geometry(el: ET.Element, link_name: str) -> None:
        visuals = link_by_name[link_name].visuals
        if not (meshes and visuals):
            return
        geo = ET.SubElement(el, "attached_geometry")
        for part, _ in visuals:
            mesh = ET.SubElement(geo, "Mesh", name=f"{part}_geom")
            ET.SubElement(mesh, "socket_frame").text = ".."
            ET.SubElement(mesh, "mesh_file").text = f"{MESH_DIR}/{part}.stl"

    add_geometry(ground, ROOT_LINK)
    for j in joints:
        link = link_by_name[j.child]
        if j.child == "mannequin":  # welded to the world: its meshes go on ground
            add_geometry(ground, "mannequin")
            continue
        body = ET.SubElement(bodyset, "Body", name=j.child)
        add_geometry(body, j.child)
        inertial = carried_inertial(link.inertial)
        if inertial is not None:
            mass, com, diag = inertial
        else:
            mass, com, diag = LINK_KG, (0, 0, 0), (LINK_INERTIA,) * 3
        ET.SubElement(body, "mass").text = _fmt([mass])
        ET.SubElement(body, "mass_center").text = _fmt(com)
        ET.SubElement(body, "inertia").text = _fmt([*diag, 0, 0, 0])
        R_origin = _rpy_matrix(j.rpy)
        if j.kind == "revolute":
            assert j.axis is not None  # a revolute joint has one
            to_axis = _TO_AXIS[tuple(float(a) for a in j.axis)]
            el = ET.SubElement(jointset, "PinJoint", name=j.name)
            R_parent, R_child = R_origin @ to_axis, to_axis
        else:
            el = ET.SubElement(jointset, "WeldJoint", name=j.name)
            R_parent, R_child = R_origin, np.eye(3)
        ET.SubElement(el, "socket_parent_frame").text = f"{j.parent}_offset"
        ET.SubElement(el, "socket_child_frame").text = f"{j.child}_offset"
        if j.kind == "revolute":
            coord = ET.SubElement(ET.SubElement(el, "coordinates"), "Coordinate", name=j.name)
            ET.SubElement(coord, "default_value").text = "0"
            if j.mimic is None:
                assert j.limit is not None  # a revolute joint has one
                ET.SubElement(coord, "range").text = _fmt(j.limit[:2])
                ET.SubElement(coord, "clamped").text = "true"
            else:
                ET.SubElement(coord, "range").text = _fmt([-math.pi, math.pi])
                ET.SubElement(coord, "clamped").text = "false"
        frames = ET.SubElement(el, "frames")
        _offset_frame(frames, f"{j.parent}_offset", j.parent, j.xyz, R_parent)
        _offset_frame(frames, f"{j.child}_offset", j.child, (0, 0, 0), R_child)

    ET.SubElement(ET.SubElement(model, "ControllerSet", name="controllerset"), "objects")
    sites = spring_sites(design)
    constraints = ET.SubElement(
        ET.SubElement(model, "ConstraintSet", name="constraintset"), "objects"
    )
    for dependent, (independent, multiplier) in LOOP_JOINTS.items():
        part = dependent.split("_", 1)[1]  # "coupler" or "aux"
        cc = ET.SubElement(
            constraints, "CoordinateCouplerConstraint", name=f"{independent}_loop_{part}"
        )
        fn = ET.SubElement(ET.SubElement(cc, "coupled_coordinates_function"), "LinearFunction")
        ET.SubElement(fn, "coefficients").text = _fmt([multiplier, 0.0])
        ET.SubElement(cc, "independent_coordinate_names").text = independent
        ET.SubElement(cc, "dependent_coordinate_name").text = dependent

    forces = ET.SubElement(ET.SubElement(model, "ForceSet", name="forceset"), "objects")
    kinds = spring_kinds(design)
    if spring_force != "auto":
        kinds = dict.fromkeys(kinds, spring_force)
    for spring in springs.installations(design):
        joint, k, d0 = spring.joint, spring.k_n_per_m, spring.d0_m
        (ba, pa), (bb, pb) = sites[f"{joint}_anchor"], sites[f"{joint}_attach"]
        span = working_span_m(design, joint)
        if span is not None:
            spring_part, cable = design.spring_part(joint)
            assert spring_part is not None  # a working span is a catalogue part's
            forces.append(
                ET.Comment(
                    f" spring_{joint}: catalogue part {spring_part.part} behind a {cable:g} mm"
                    " cable; equivalent free length {d0 * MM_PER_M:.6g} mm; working span d ="
                    f" {span[0] * MM_PER_M:.6g}..{span[1] * MM_PER_M:.6g} mm (outside it the part"
                    " goes slack or is over-extended; the force below does not know). "
                )
            )
        if kinds[joint] == "PathSpring":
            sp = ET.SubElement(forces, "PathSpring", name=f"spring_{joint}")
            gp = ET.SubElement(sp, "GeometryPath", name="path")
            pts = ET.SubElement(ET.SubElement(gp, "PathPointSet"), "objects")
            for label, end_body, pos in (("anchor", ba, pa), ("attach", bb, pb)):
                pp = ET.SubElement(pts, "PathPoint", name=label)
                ET.SubElement(pp, "socket_parent_frame").text = _path(end_body)
                ET.SubElement(pp, "location").text = _fmt(pos)
            ET.SubElement(sp, "resting_length").text = _fmt([d0])
            ET.SubElement(sp, "stiffness").text = _fmt([k])
            ET.SubElement(sp, "dissipation").text = "0"
        else:
            ef = ET.SubElement(forces, "ExpressionBasedPointToPointForce", name=f"spring_{joint}")
            ET.SubElement(ef, "body1").text = ba
            ET.SubElement(ef, "point1").text = _fmt(pa)
            ET.SubElement(ef, "body2").text = bb
            ET.SubElement(ef, "point2").text = _fmt(pb)
            ET.SubElement(ef, "expression").text = f"{float(k)!r}*(d-{float(d0)!r})"
    for j in joints:
        if j.kind == "revolute" and j.mimic is None:
            assert j.limit is not None  # a revolute joint has one
            lim = ET.SubElement(forces, "CoordinateLimitForce", name=f"limit_{j.name}")
            ET.SubElement(lim, "coordinate").text = j.name
            lo, hi = (math.degrees(v) for v in j.limit[:2])
            for side, value in (("upper", hi), ("lower", lo)):
                ET.SubElement(lim, f"{side}_stiffness").text = _fmt([LIMIT_STIFFNESS_NM_PER_DEG])
                ET.SubElement(lim, f"{side}_limit").text = _fmt([value])
            ET.SubElement(lim, "damping").text = _fmt([LIMIT_DAMPING_NMS_PER_DEG])
            ET.SubElement(lim, "transition").text = _fmt([LIMIT_TRANSITION_DEG])
    for joint, peak in motor_limits_nm(joints).items():
        act = ET.SubElement(forces, "CoordinateActuator", name=f"motor_{joint}")
        ET.SubElement(act, "min_control").text = _fmt([-peak])
        ET.SubElement(act, "max_control").text = _fmt([peak])
        ET.SubElement(act, "coordinate").text = joint
        ET.SubElement(act, "optimal_force").text = "1"
    ET.indent(doc, space="  ")
    return '<?xml version="1.0" encoding="UTF-8" ?>\n' + ET.tostring(doc, encoding="unicode") + "\n"


def write_osim_folder(
    design: Design,
    out_dir: Path,
    height_m: float | None = None,
    meshes: bool = True,
    spring_force: str = "auto",
) -> Path:
    """Write ``out_dir/exoskeleton.osim`` (and ``out_dir/meshes/*.stl`` with ``meshes``).
    Returns the .osim path."""
    height_m = mannequin_height_m(design, height_m)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if meshes:
        write_meshes(design, out_dir / MESH_DIR, height_m)
    path = out_dir / OSIM_NAME
    write_atomic(path, osim_xml(design, height_m, meshes, spring_force).encode("utf-8"))
    return path


def loop_gap_m(model, state, design: Design) -> float:
    """Largest distance (m) between each parallelogram's auxiliary link end and its coupler's
    pivot in a loaded OpenSim ``model`` at ``state``: the loops' closure in OpenSim's own
    kinematics (the crosscheck, the forward example and the tests read it here)."""
    import opensim

    sites, bodies, out = spring_sites(design), model.getBodySet(), 0.0
    for j in LOOPS:
        ends = []
        for key in (f"{j}_loop_aux", f"{j}_loop_coupler"):
            body, pos = sites[key]
            p = bodies.get(body).findStationLocationInGround(state, opensim.Vec3(*pos))
            ends.append([p.get(i) for i in range(3)])
        out = max(out, float(np.linalg.norm(np.subtract(ends[0], ends[1]))))
    return out
