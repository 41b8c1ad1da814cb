"""The worn device settled to rest in MuJoCo: the engine's route to app.wearer.coupled's
equilibrium (issue 25 item 1), for the tests and for anyone who wants to see it move.

    from app.export.settle import settle_in_mujoco
    rest = settle_in_mujoco(Design.paper(), np.radians([0, -15, -5, 15, -45, -100]), "off")
    rest["dtheta_rad"], rest["device_points_m"], rest["force_on_device_n"]

The model is the exported MJCF (``mjcf_xml``, contact off: the coupled model knows none) with
the parallelograms as closed loops and the springs as tendons, changed in three ways:

- the wearer's masses come off the device: the human upper arm and forearm bodies, which ride
  on the device in the export, and the payload at Q get ~0 mass (they belong to the wearer,
  whose arm holds its posture);
- the wearer's arm is six sites fixed in the world at the posture's six spring points (the
  cuffs' centres and rims, ``coupled.wearer_arm``), and the device carries six sites at the matching
  points of its own segments, written in the human segment bodies' frames (upper arm: origin S,
  z along the arm, y the R4 axis; forearm: origin the elbow, z along the forearm) from the cuff
  positions alone, not from the model's kinematics;
- each pair is joined by a spatial tendon with the spring's stiffness and ``springlength`` 0:
  MuJoCo's tendon spring force is -stiffness (L - springlength), a zero-length spring of tension
  k L along the line between the sites (a value of -1 would mean the length at qpos0 instead).

Motors "on": the constant torques at R2..R5 are MuJoCo's own balanced torque at the posture
(mj_inverse at rest on the unmodified export, arm and payload included, projected through the
loops), applied as ``qfrc_applied`` on the R2..R5 dofs (each a tree joint whose column of the
loop matrix G is a unit vector, so the torque reaches the device's joint unchanged).

Settling: forward simulation from the aligned pose with joint damping (MuJoCo's implicit
integrator takes it stably), the joints limited by the export's Table 2 ranges (soft limits:
a joint pressed on its stop sinks in by the returned ``limit_penetration_rad``), until every
speed is below ``SPEED_TOL_RAD_S``. MuJoCo has no static solver. Numpy and mujoco only.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from app.core.errors import InputError
from app.design.design import JOINTS, Design
from app.design.kinematics import as_batch, theta_rad
from app.export.loops import project_to_independent, q_all
from app.export.mjcf import LOOPS, mjcf_xml
from app.model.tree import T_world_base
from app.wearer import coupled
from app.wearer.cuffs import Cuffs

DAMPING_NMS = 0.5  # N*m*s/rad on every hinge while settling
SPEED_TOL_RAD_S = 1e-9  # at rest: every joint slower than this
MAX_SECONDS = 60.0  # simulated time before giving up
_CHECK_EVERY = 100  # steps between rest checks
_ARM_BODIES = ("human_r_upper_arm", "human_r_forearm")
CUFF_TENDONS = tuple(
    f"cuff_{c}_{p}" for c in ("upper", "fore") for p in ("centre", "rim_p", "rim_m")
)


def cuff_model_xml(
    design: Design, arm_points_m: np.ndarray, cuffs: Cuffs, rho_m: float, k_n_per_m: np.ndarray
) -> str:
    """The export (contact off) with the wearer's six points ``arm_points_m`` (6, 3), in the
    model's frame CS0, as world sites, the device's six as sites on the human segment bodies
    (rim ``rho_m`` along their y), and six zero-length tendons of stiffness ``k_n_per_m`` (6,)."""
    root = ET.fromstring(mjcf_xml(design, meshes=False, contact=False))
    shift = T_world_base(design)[:3, 3]  # CS0 -> the MJCF's world: a translation
    world = root.find("worldbody")
    assert world is not None
    bodies = {b.get("name"): b for b in root.iter("body")}
    up, fore = (x * 1e-3 for x in cuffs.positions_mm(design))
    local = [(0.0, 0.0, up), (0.0, rho_m, up), (0.0, -rho_m, up)]
    local += [(0.0, 0.0, fore), (0.0, rho_m, fore), (0.0, -rho_m, fore)]
    tendon = root.find("tendon")
    assert tendon is not None
    for i, name in enumerate(CUFF_TENDONS):
        body = bodies[_ARM_BODIES[i // 3]]
        ET.SubElement(body, "site", name=f"{name}_device", pos=_fmt(local[i]))
        ET.SubElement(world, "site", name=f"{name}_arm", pos=_fmt(arm_points_m[i] + shift))
        stiffness = _fmt([k_n_per_m[i]])
        sp = ET.SubElement(tendon, "spatial", name=name, stiffness=stiffness, springlength="0")
        ET.SubElement(sp, "site", site=f"{name}_arm")
        ET.SubElement(sp, "site", site=f"{name}_device")
    return ET.tostring(root, encoding="unicode")


def _fmt(values) -> str:
    return " ".join(repr(float(v)) for v in np.ravel(values))


def balanced_torque_nm(design: Design, dtheta_rad: np.ndarray) -> np.ndarray:
    """(6,) N*m: MuJoCo's balanced torque (holding - springs) at increments ``dtheta_rad`` (6,)
    on the unmodified export (arm and payload included), projected through the loops."""
    import mujoco

    m = mujoco.MjModel.from_xml_string(mjcf_xml(design, meshes=False, contact=False))
    d = mujoco.MjData(m)
    names = [m.joint(i).name for i in range(m.njnt)]
    d.qpos[:] = q_all(names, dtheta_rad[None])[0]
    mujoco.mj_inverse(m, d)
    return project_to_independent(names, d.qfrc_inverse[None])[0]


def settle_in_mujoco(
    design: Design,
    dtheta_rad,
    motors: str = "off",
    cuffs: Cuffs | None = None,
    fitted: str = "initial",
    *,
    start_rad=None,
    damping_nms: float = DAMPING_NMS,
    stiffness_scale: float = 1.0,
) -> dict:
    """The device at rest in MuJoCo on the wearer holding the posture ``dtheta_rad`` (6,) rad,
    ``motors`` 'off' or 'on' (see the module), released at rest from ``start_rad`` (6,)
    increments (default: the aligned pose, the posture's own). ``stiffness_scale`` multiplies
    the cuff tendons' stiffness once the model is built (1: as the cuffs say; tests use it to
    see the comparison fail).

    Returns a dict, SI, the model's frame CS0: ``dtheta_rad`` (6,) the device's increments at
    rest; ``device_points_m`` (6, 3) and ``arm_points_m`` (6, 3) the tendons' ends on the device
    and on the wearer; ``force_on_device_n`` (6, 3) each tendon's pull on the device (from the
    tendon's own length and stiffness in the engine); ``motor_nm`` (6,) the torques applied;
    ``net_nm`` (6,) G^T (qfrc_bias - qfrc_passive - qfrc_applied) at rest, the holding
    convention's net torque on each device joint left to a stop (0 where free);
    ``limit_penetration_rad`` the deepest any joint sits past its range; ``loop_gap_m`` the
    worst loop tie; ``max_speed_rad_s``; ``seconds`` simulated; ``device_mass_kg`` the mass
    left on the device (the bodies whose weight the export does not cancel)."""
    import mujoco

    if motors not in coupled.MOTORS:
        raise InputError("motors", motors, f"one of {', '.join(map(repr, coupled.MOTORS))}")
    cuffs = Cuffs() if cuffs is None else cuffs
    dth_w = np.asarray(dtheta_rad, dtype=float).reshape(6)
    k, rho = coupled.cuff_springs(cuffs, coupled.TORSION_NM_PER_DEG)
    arm = coupled.wearer_arm(design, theta_rad(design, as_batch(dth_w)), cuffs, rho, fitted)
    m = mujoco.MjModel.from_xml_string(cuff_model_xml(design, arm.points[0], cuffs, rho, k))
    names = [m.joint(i).name for i in range(m.njnt)]
    if any(m.jnt_qposadr[i] != i or m.jnt_dofadr[i] != i for i in range(m.njnt)):
        raise RuntimeError("MJCF joints are not one hinge per qpos / dof in order")
    tendons = [m.tendon(n).id for n in CUFF_TENDONS]
    m.tendon_stiffness[tendons] *= stiffness_scale
    wearer = [m.body(b).id for b in _ARM_BODIES]
    if design.payload_kg > 0:
        wearer.append(m.body("exo_frame5").id)  # the payload is the only mass on Q's frame
    m.body_mass[wearer] = 0.0  # welded bodies (no joint of their own): MuJoCo accepts 0
    m.body_inertia[wearer] = 0.0
    if np.any(m.tendon_lengthspring[tendons] != 0.0):
        raise RuntimeError("the cuff tendons' springlength did not compile to 0")
    mujoco.mj_setConst(m, mujoco.MjData(m))  # recompute the derived masses after the change
    m.dof_damping[:] = damping_nms
    motor = np.zeros(6)
    if motors == "on":
        motor[2:6] = balanced_torque_nm(design, dth_w)[2:6]
    idx = [names.index(j) for j in JOINTS]
    d = mujoco.MjData(m)
    start = dth_w if start_rad is None else np.asarray(start_rad, dtype=float).reshape(6)
    d.qpos[:] = q_all(names, start[None])[0]
    d.qfrc_applied[idx] = motor
    steps = 0
    speed = np.inf
    while steps * m.opt.timestep < MAX_SECONDS:
        mujoco.mj_step(m, d, nstep=_CHECK_EVERY)
        steps += _CHECK_EVERY
        speed = float(np.abs(d.qvel).max())
        if not np.isfinite(speed):
            raise RuntimeError(f"the settling run diverged at {d.time:.3f} s")
        if speed < SPEED_TOL_RAD_S:
            break
    d.qvel[:] = 0.0
    mujoco.mj_forward(m, d)
    net = project_to_independent(names, (d.qfrc_bias - d.qfrc_passive - d.qfrc_applied)[None])
    dev = np.array([d.site(f"{n}_device").xpos for n in CUFF_TENDONS])
    arm_w = np.array([d.site(f"{n}_arm").xpos for n in CUFF_TENDONS])
    length = np.array([d.ten_length[t] for t in tendons])
    unit = (arm_w - dev) / np.maximum(length, 1e-300)[:, None]
    force = (m.tendon_stiffness[tendons] * (length - m.tendon_lengthspring[tendons, 0]))[:, None]
    q = d.qpos[idx]
    lo, hi = m.jnt_range[idx, 0], m.jnt_range[idx, 1]
    gaps = [
        np.linalg.norm(d.site(f"{j}_loop_aux").xpos - d.site(f"{j}_loop_coupler").xpos)
        for j in LOOPS
    ]
    shift = T_world_base(design)[:3, 3]
    return {
        "dtheta_rad": q.copy(),
        "device_points_m": dev - shift,
        "arm_points_m": arm_w - shift,
        "force_on_device_n": force * unit,
        "motor_nm": motor,
        "net_nm": net[0],
        "limit_penetration_rad": float(np.maximum(0.0, np.maximum(lo - q, q - hi)).max()),
        "loop_gap_m": float(max(gaps)),
        "max_speed_rad_s": speed,
        "seconds": float(d.time),
        "device_mass_kg": float(m.body_mass[m.body_gravcomp == 0.0].sum()),
    }
