"""What an exported file says, against what the design says: masses, centres and inertias,
joint ranges, motor limits, spring parameters and end points, loop ties. Read from the file's
XML as written (URDF, MJCF, .osim), so a hand-edited or stale file is caught even where its
statics would not show it (an inertia, a motor limit, a range).

Each ``check_*`` returns a list of findings, one sentence each naming the item, the file's
value and the design's; an empty list is agreement. Relative tolerance REL_TOL on masses,
inertias, stiffnesses and motor limits, ABS_TOL_M on lengths and positions, ABS_TOL_RAD on
ranges: the writers print repr() floats, so a fresh export agrees exactly.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.core.errors import ExportError
from app.design import actuators
from app.design.design import JOINTS, Design
from app.export import mjcf as mj
from app.export import osim as osim_export
from app.export.motors import joint_motor_limits
from app.export.urdf.writer import FLOOR_KG, FLOOR_KGM2
from app.model import springs
from app.model.tree import Inertial, build_tree

REL_TOL = 1e-9
ABS_TOL_M = 1e-9
ABS_TOL_RAD = 1e-9
LOOP_SITES = ("R1_loop_aux", "R1_loop_coupler", "R4_loop_aux", "R4_loop_coupler")


@dataclass(frozen=True)
class Expected:
    """The design's side (SI units): inertials by link, ranges and motor limits by joint,
    springs (k N/m, d0 m), site positions (body, (3,) m)."""

    inertials: dict[str, Inertial]
    ranges: dict[str, tuple[float, float]]
    motors: dict[str, tuple[float, float]]  # R2..R5: (peak torque N*m, speed rad/s)
    springs: dict[str, tuple[float, float]]
    sites: dict[str, tuple[str, tuple]]


def expected(design: Design) -> Expected:
    limits = joint_motor_limits(design)
    links, _ = build_tree(design, None, limits)
    inertials = {
        lk.name: inertial
        for lk in links
        if (inertial := mj.carried_inertial(lk.inertial)) is not None
    }
    ranges = {
        j: (math.radians(design.dtheta_min_deg[i]), math.radians(design.dtheta_max_deg[i]))
        for i, j in enumerate(JOINTS)
    }
    spring = {s.joint: (float(s.k_n_per_m), float(s.d0_m)) for s in springs.installations(design)}
    motors = {j: limits[j] for j in actuators.MOTOR_JOINTS}
    return Expected(inertials, ranges, motors, spring, mj.spring_sites(design))


def _close(a: float, b: float, rel: float = REL_TOL) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def _child(el: ET.Element, tag: str) -> ET.Element:
    """``el``'s first ``tag`` child; a file without it is refused, naming both."""
    found = el.find(tag)
    if found is None:
        raise ExportError(f"<{el.tag} name={el.get('name')!r}> has no <{tag}>")
    return found


def _number(el: ET.Element, key: str) -> float:
    """The number in ``el``'s attribute ``key``; a file without it is refused, naming both."""
    text = el.get(key)
    if text is None:
        raise ExportError(f"<{el.tag} name={el.get('name')!r}> has no {key}=")
    return float(text)


def _floats(text: str | None) -> list[float]:
    return [float(v) for v in (text or "").split()]


def _vec_close(a, b, tol: float = ABS_TOL_M) -> bool:
    return len(a) == len(b) and bool(np.abs(np.subtract(a, b)).max(initial=0.0) <= tol)


def _inertial_findings(where: str, found: dict, want: Expected, aid) -> list[str]:
    """``found``: link -> (mass, com (3,), tensor (3, 3)); ``aid(link, mass, tensor)`` says
    whether a body the design leaves massless carries the export's numerical aid."""
    out = []
    for link, (mass, com, diag) in want.inertials.items():
        if link not in found:
            out.append(f"{where}: {link} carries no mass; the design gives it {mass:g} kg")
            continue
        fm, fcom, ft = found[link]
        if not _close(fm, mass):
            out.append(f"{where}: mass of {link} is {fm:.9g} kg; the design's is {mass:.9g} kg")
        if not _vec_close(fcom, com):
            out.append(f"{where}: centre of mass of {link} is {list(fcom)} m; design {list(com)}")
        scale = max(abs(float(v)) for v in diag) or 1.0
        if np.abs(np.asarray(ft) - np.diag(diag)).max() > REL_TOL * scale + 1e-18:
            got = np.round(np.diag(ft), 12).tolist()
            out.append(f"{where}: inertia of {link} is {got} kg*m^2; the design's {list(diag)}")
    for link, (fm, _, ft) in found.items():
        if link not in want.inertials and fm > 0 and not aid(link, fm, ft):
            out.append(f"{where}: {link} carries {fm:.9g} kg the design does not have")
    return out


# ---- MJCF -------------------------------------------------------------------------------------
def _quat_matrix(q) -> np.ndarray:
    w, x, y, z = (float(v) for v in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def check_mjcf(m, want: Expected) -> list[str]:
    """Findings on a compiled ``mujoco.MjModel`` (read from the file)."""
    out = []
    found = {}
    for b in range(1, m.nbody):
        if m.body_mass[b] > 0:
            R = _quat_matrix(m.body_iquat[b])
            found[m.body(b).name] = (
                float(m.body_mass[b]),
                m.body_ipos[b].tolist(),
                R @ np.diag(m.body_inertia[b]) @ R.T,
            )

    def aid(link, mass, tensor):
        b = m.body(link).id
        return (
            m.body_gravcomp[b] == 1.0
            and _close(mass, mj.LINK_KG)
            and np.allclose(np.diag(tensor), mj.LINK_INERTIA, rtol=REL_TOL, atol=0)
        )

    out += _inertial_findings("MJCF", found, want, aid)
    for i in range(m.njnt):
        if not _close(float(m.dof_armature[m.jnt_dofadr[i]]), mj.ARMATURE):
            out.append(
                f"MJCF: armature of {m.joint(i).name} is {m.dof_armature[m.jnt_dofadr[i]]:g}"
                f" kg*m^2; the export's is {mj.ARMATURE:g}"
            )
    for j, (lo, hi) in want.ranges.items():
        jm = m.joint(j)
        got = jm.range.tolist()
        if not jm.limited[0] or not _vec_close(got, [lo, hi], ABS_TOL_RAD):
            out.append(
                f"MJCF: range of {j} is {np.degrees(got).round(6).tolist()} deg"
                f" (limited={bool(jm.limited[0])}); the design's is"
                f" {[round(math.degrees(lo), 6), round(math.degrees(hi), 6)]} deg"
            )
    for j, (peak, _) in want.motors.items():
        a = m.actuator(f"motor_{j}")
        for what, got in (("forcerange", a.forcerange), ("ctrlrange", a.ctrlrange)):
            if not (_close(got[0], -peak) and _close(got[1], peak)):
                out.append(f"MJCF: motor_{j} {what} is {got.tolist()} N*m; the motor's +-{peak:g}")
        if a.gear[0] != 1.0:
            out.append(f"MJCF: motor_{j} gear is {a.gear[0]:g}; the export's is 1")
    for j, (k, d0) in want.springs.items():
        t = m.tendon(f"spring_{j}").id
        stiffness, rest = float(m.tendon_stiffness[t]), m.tendon_lengthspring[t].tolist()
        if not _close(stiffness, k):
            out.append(f"MJCF: spring_{j} stiffness is {stiffness:.9g} N/m; design {k:.9g}")
        if not _vec_close(rest, [d0, d0]):
            out.append(f"MJCF: spring_{j} springlength is {rest} m; the design's d0 is {d0!r}")
    for name, (body, pos) in want.sites.items():
        s = m.site(name)
        if m.body(s.bodyid[0]).name != body or not _vec_close(s.pos.tolist(), pos):
            out.append(
                f"MJCF: site {name} is at {s.pos.tolist()} m on {m.body(s.bodyid[0]).name};"
                f" the design's is {list(pos)} on {body}"
            )
    return out


# ---- OpenSim ----------------------------------------------------------------------------------
def _osim_body(path: str) -> str:
    return path.rsplit("/", 1)[-1]


def check_osim(path: Path, want: Expected) -> list[str]:
    """Findings on a .osim file's XML."""
    root = ET.parse(path).getroot()
    out = []
    found = {}
    for b in root.iter("Body"):
        mass = _floats(b.findtext("mass"))[0]
        ixx, iyy, izz, ixy, ixz, iyz = _floats(b.findtext("inertia"))
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        found[b.get("name")] = (mass, _floats(b.findtext("mass_center")), tensor)

    def aid(link, mass, tensor):
        return _close(mass, osim_export.LINK_KG) and np.allclose(
            np.diag(tensor), osim_export.LINK_INERTIA, rtol=REL_TOL, atol=0
        )

    out += _inertial_findings("OpenSim", found, want, aid)
    coords = {c.get("name"): c for c in root.iter("Coordinate")}
    limit_forces = {f.findtext("coordinate"): f for f in root.iter("CoordinateLimitForce")}
    for j, (lo, hi) in want.ranges.items():
        got = _floats(coords[j].findtext("range")) if j in coords else []
        if not _vec_close(got, [lo, hi], ABS_TOL_RAD):
            out.append(f"OpenSim: range of {j} is {got} rad; the design's is {[lo, hi]} rad")
        f = limit_forces.get(j)
        lim = [_floats(f.findtext(f"{s}_limit"))[0] for s in ("lower", "upper")] if f else []
        if not _vec_close(lim, [math.degrees(lo), math.degrees(hi)], 1e-7):
            out.append(f"OpenSim: limit force of {j} acts beyond {lim} deg; range {[lo, hi]} rad")
    motors = {a.findtext("coordinate"): a for a in root.iter("CoordinateActuator")}
    for j, (peak, _) in want.motors.items():
        a = motors.get(j)
        got = [_floats(a.findtext(t))[0] for t in ("min_control", "max_control")] if a else []
        gain = _floats(a.findtext("optimal_force"))[0] if a else 0.0
        if not (got and _close(got[0], -peak) and _close(got[1], peak) and gain == 1.0):
            out.append(
                f"OpenSim: motor_{j} controls {got} x {gain:g} N*m; the motor's +-{peak:g} x 1"
            )
    for j, (k, d0) in want.springs.items():
        out += _osim_spring(root, j, k, d0, want.sites)
    return out


def _osim_spring(root, j: str, k: float, d0: float, sites) -> list[str]:
    name = f"spring_{j}"
    ends = [sites[f"{j}_anchor"], sites[f"{j}_attach"]]
    ps = [el for el in root.iter("PathSpring") if el.get("name") == name]
    ef = [el for el in root.iter("ExpressionBasedPointToPointForce") if el.get("name") == name]
    if ps:
        el = ps[0]
        got_k, got_d0 = (
            _floats(el.findtext("stiffness"))[0],
            _floats(el.findtext("resting_length"))[0],
        )
        pts = [
            (_osim_body(p.findtext("socket_parent_frame")), _floats(p.findtext("location")))
            for p in el.iter("PathPoint")
        ]
    elif ef:
        el = ef[0]
        match = re.fullmatch(
            r"\s*([-+0-9.eE]+)\s*\*\s*\(\s*d\s*-\s*([-+0-9.eE]+)\s*\)\s*",
            el.findtext("expression") or "",
        )
        if match is None:
            return [f"OpenSim: {name} expression {el.findtext('expression')!r} is not k*(d-d0)"]
        got_k, got_d0 = float(match.group(1)), float(match.group(2))
        pts = [(el.findtext(f"body{n}"), _floats(el.findtext(f"point{n}"))) for n in (1, 2)]
    else:
        return [f"OpenSim: no force {name}"]
    out = []
    if not _close(got_k, k):
        out.append(f"OpenSim: {name} stiffness is {got_k:.9g} N/m; the design's is {k:.9g}")
    if abs(got_d0 - d0) > ABS_TOL_M:
        out.append(f"OpenSim: {name} resting length is {got_d0!r} m; the design's d0 is {d0!r}")
    for (body, pos), (wb, wp) in zip(pts, ends, strict=False):
        if body != wb or not _vec_close(pos, wp):
            out.append(f"OpenSim: {name} end at {pos} m on {body}; the design's {list(wp)} on {wb}")
    if len(pts) != 2:
        out.append(f"OpenSim: {name} has {len(pts)} path points; expected 2")
    return out


# ---- URDF -------------------------------------------------------------------------------------
def check_urdf(path: Path, want: Expected) -> list[str]:
    """Findings on a URDF file's XML (it has no springs; the loop ties are its mimic joints)."""
    root = ET.parse(path).getroot()
    found = {}
    for link in root.iter("link"):
        el = link.find("inertial")
        if el is None:
            continue
        inertia = _child(el, "inertia")
        ixx, iyy, izz, ixy, ixz, iyz = (
            _number(inertia, k) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        )
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        origin = el.find("origin")
        com = _floats(origin.get("xyz")) if origin is not None else [0.0] * 3
        found[link.get("name")] = (_number(_child(el, "mass"), "value"), com, tensor)

    def aid(link, mass, tensor):
        return _close(mass, FLOOR_KG) and np.allclose(np.diag(tensor), FLOOR_KGM2, rtol=REL_TOL)

    out = _inertial_findings("URDF", found, want, aid)
    joints = {j.get("name"): j for j in root.iter("joint")}
    for j, (lo, hi) in want.ranges.items():
        lim = joints[j].find("limit") if j in joints else None
        got = [_number(lim, "lower"), _number(lim, "upper")] if lim is not None else []
        if not _vec_close(got, [lo, hi], ABS_TOL_RAD):
            out.append(f"URDF: range of {j} is {got} rad; the design's is {[lo, hi]} rad")
        peak, speed = want.motors.get(j, (0.0, 0.0))
        if lim is not None:
            effort, velocity = _number(lim, "effort"), _number(lim, "velocity")
            if not (_close(effort, peak) and _close(velocity, speed)):
                out.append(
                    f"URDF: {j} effort {effort:g} N*m, velocity {velocity:g} rad/s; the motor's"
                    f" {peak:g} N*m, {speed:g} rad/s"
                )
    return out
