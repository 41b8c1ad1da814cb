"""The published arm model the muscles come from: MyoArm (``myoarm_r`` of MyoHub's myo_sim,
package ``myo-sim`` 0.2.3, Apache-2.0; derived from MoBL-ARMS, Holzbaur, Murray & Delp, Ann Biomed
Eng 33:829, 2005, whose own terms are non-commercial), compiled once in MuJoCo and kept. SI
throughout (m, rad, N, N*m).

The wearer's posture (app.wearer.arm_angles: the humerus in the thorax, ISB, and elbow flexion)
is put on the model's coordinates: elv_angle, shoulder_elv and shoulder_rot are solved so that
the model's humerus takes the wearer's orientation in the thorax exactly (a few Gauss-Newton
steps from the direct reading elv_angle = plane of elevation, shoulder_elv = elevation,
shoulder_rot = plane + axial rotation, which is off by up to 8 deg: the model's axes are not
exactly ISB's); elbow_flexion is the wearer's; the girdle (clavicle and scapula) follows
shoulder_elv by the model's own rhythm (its equality constraints, linear in shoulder_elv);
forearm rotation (pro_sup) and the wrist and fingers stay at the model's 0.

Per pose :func:`mechanics` gives what static optimisation needs: the muscles' moment arms on the
four coordinates (minus the tendon length's derivative, the girdle's share included through the
rhythm), each muscle's force at full activation at its length (MuJoCo's force-length curve, no
velocity: statics) and its passive force, the gravity of the model's own segments as the moments
the muscles must supply, the Jacobians of the humerus and the ulna (for the device's forces), and
the change of each muscle's length with a translation of the humeral head (for the
glenohumeral joint's reaction force).
"""

from __future__ import annotations

import contextlib
import functools
import threading
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.core.errors import ExoProtoError, InputError
from app.wearer.muscles import geometry

PACKAGE = "myo-sim"
PACKAGE_VERSION = "0.2.3"
MODEL = "myoarm_r"
INSTALL = "pip install 'exoproto[muscles]' (or: pip install myo-sim==0.2.3)"
# the model's coordinates this module solves for, in order (their joint names end in "_r")
COORDINATES = ("elv_angle", "shoulder_elv", "shoulder_rot", "elbow_flexion")
COORDINATE_WORDS = {  # what each is on the wearer's side (app.wearer.arm_angles)
    "elv_angle": "plane of elevation",
    "shoulder_elv": "humeral elevation",
    "shoulder_rot": "plane of elevation + axial rotation",
    "elbow_flexion": "elbow flexion",
}
# (muscle, group): every MyoArm muscle that crosses the shoulder or the elbow; the forearm's and
# the hand's muscles (pronators aside, their moment arms at the elbow are millimetres) are left
# to hold the forearm and the wrist, which this module keeps at the model's 0. MoBL-ARMS has no
# scapulothoracic muscle: no trapezius, serratus or rhomboid (the girdle is driven by the rhythm)
MUSCLES = (
    ("DELT1", "deltoid anterior"),
    ("DELT2", "deltoid middle"),
    ("DELT3", "deltoid posterior"),
    ("SUPSP", "rotator cuff"),
    ("INFSP", "rotator cuff"),
    ("SUBSC", "rotator cuff"),
    ("TMIN", "rotator cuff"),
    ("TMAJ", "teres major, latissimus"),
    ("PECM1", "pectoralis"),
    ("PECM2", "pectoralis"),
    ("PECM3", "pectoralis"),
    ("LAT1", "teres major, latissimus"),
    ("LAT2", "teres major, latissimus"),
    ("LAT3", "teres major, latissimus"),
    ("CORB", "coracobrachialis"),
    ("TRIlong", "triceps"),
    ("TRIlat", "triceps"),
    ("TRImed", "triceps"),
    ("ANC", "elbow other"),
    ("SUP", "elbow other"),
    ("BIClong", "biceps"),
    ("BICshort", "biceps"),
    ("BRA", "elbow other"),
    ("BRD", "elbow other"),
    ("PT", "elbow other"),
)
GROUPS = (
    "deltoid anterior",
    "deltoid middle",
    "deltoid posterior",
    "rotator cuff",
    "trapezius",
    "pectoralis",
    "biceps",
    "triceps",
    "teres major, latissimus",
    "coracobrachialis",
    "elbow other",
)
ABSENT_GROUPS = {"trapezius": "not in MyoArm (MoBL-ARMS has no scapulothoracic muscles)"}
GRAVITY = np.array([0.0, 0.0, -9.81])  # the model's world: z up (it also has forward = -y)


class MuscleModelError(ExoProtoError):
    """The muscle model cannot be used: the optional package is missing or will not load."""


@dataclass(frozen=True)
class ArmModel:
    """The compiled MyoArm and the indices this module reads. ``lock``: the one MjData is
    shared; every computation on it holds the lock."""

    m: Any  # mujoco.MjModel
    d: Any  # mujoco.MjData
    lock: threading.Lock
    qadr: np.ndarray  # (4,) qpos address of each coordinate (hinges: also its dof)
    basis: np.ndarray  # (nv, 4): dq_full / dq of the four (the rhythm's couplings)
    ranges: np.ndarray  # (4, 2) the model's ranges, rad
    actuators: np.ndarray  # (m,) actuator ids of MUSCLES
    tendons: np.ndarray  # (m,) their tendon ids
    f0: np.ndarray  # (m,) peak isometric force, N
    lengthrange: np.ndarray  # (m, 2) actuator length range, m
    gainprm: np.ndarray  # (m, 10) the active curve's parameters
    biasprm: np.ndarray  # (m, 10) the passive curve's (MyoArm's differ for some muscles)
    torso: int
    humerus: int
    ulna: int
    hand: int
    scapula: int
    head_body: int  # the body whose origin is the humeral head's centre (humphant_r)
    distal_mass: float  # the humerus and everything it carries, kg
    distal: np.ndarray  # (nbody,) bool: the humerus or a body it carries
    paths: geometry.Paths  # what reading the tendons' paths needs
    chain: tuple  # the shoulder's chain, torso to humerus (see _chain)
    total_mass: float
    torso_rot: np.ndarray  # (3, 3) thorax axes (X forward, Y up, Z right) in the model's world
    scapula_rot0: np.ndarray  # (3, 3) the scapula's orientation at the model's 0
    version: str


def _import():
    try:
        import mujoco
        from myo_sim.build.compose import build_spec
    except ImportError as e:
        raise MuscleModelError(
            f"muscles: the model package {PACKAGE} is not installed ({e}); "
            f"install it with {INSTALL}"
        ) from e
    return mujoco, build_spec


def available() -> bool:
    """Whether the optional model package is installed (nothing loaded)."""
    try:
        _import()
    except MuscleModelError:
        return False
    return True


def loaded() -> bool:
    """Whether :func:`load` has compiled the model in this process (a readout that must not
    wait seconds for it, demo mode's, shows its figure once it has)."""
    return load.cache_info().currsize > 0


@contextlib.contextmanager
def _quiet_stderr():
    """File descriptor 2 sent to /dev/null for the block (MuJoCo prints its warnings there)."""
    import os
    import sys

    try:
        fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # no real stderr (a test's capture)
        yield
        return
    sys.stderr.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)


@functools.cache
def load() -> ArmModel:
    """The model, compiled once (about 1.3 s) and kept."""
    mujoco, build_spec = _import()
    try:
        with warnings.catch_warnings(), _quiet_stderr():  # the composer's note on an empty
            warnings.simplefilter("ignore")  # attach prefix (a warning and a printed line)
            m = build_spec(MODEL).compile()
    except Exception as e:  # a model that will not compile is a refusal, not a crash
        raise MuscleModelError(f"muscles: the model {MODEL} of {PACKAGE} will not load: {e}") from e
    from importlib.metadata import version

    def jid(name: str) -> int:
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if i < 0:
            raise MuscleModelError(f"muscles: joint {name} missing from {MODEL}")
        return i

    def bid(name: str) -> int:
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            raise MuscleModelError(f"muscles: body {name} missing from {MODEL}")
        return i

    if np.any(m.qpos0 != 0.0):
        raise MuscleModelError(f"muscles: {MODEL}'s reference pose is not at 0 (qpos0)")
    joints = [jid(c + "_r") for c in COORDINATES]
    qadr = np.array([m.jnt_qposadr[j] for j in joints])
    basis = np.zeros((m.nv, 4))
    for k, j in enumerate(joints):
        basis[m.jnt_dofadr[j], k] = 1.0
    for ieq in range(m.neq):  # joint couplings q1 = c0 + c1 q2 (+ higher terms: none here)
        c = m.eq_data[ieq]
        if m.eq_type[ieq] != mujoco.mjtEq.mjEQ_JOINT or np.any(c[[0, 2, 3, 4]] != 0.0):
            raise MuscleModelError(f"muscles: equality {ieq} of {MODEL} is not a linear coupling")
        j1, j2 = m.eq_obj1id[ieq], m.eq_obj2id[ieq]
        basis[m.jnt_dofadr[j1]] += c[1] * basis[m.jnt_dofadr[j2]]
    acts = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n, _ in MUSCLES])
    if np.any(acts < 0):
        raise MuscleModelError(f"muscles: a muscle of {[n for n, _ in MUSCLES]} missing")
    if np.any(m.actuator_gear[acts, 0] != 1.0):
        raise MuscleModelError("muscles: a muscle's gear is not 1")
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    torso, scapula = bid("torso"), bid("scapula_r")
    head = bid("humphant_r")
    return ArmModel(
        m=m,
        d=d,
        lock=threading.Lock(),
        qadr=qadr,
        basis=basis,
        ranges=np.array([m.jnt_range[j] for j in joints]),
        actuators=acts,
        tendons=m.actuator_trnid[acts, 0].copy(),
        f0=m.actuator_gainprm[acts, 2].copy(),
        lengthrange=m.actuator_lengthrange[acts].copy(),
        gainprm=m.actuator_gainprm[acts].copy(),
        biasprm=m.actuator_biasprm[acts].copy(),
        torso=torso,
        humerus=bid("humerus_r"),
        ulna=bid("ulna_r"),
        hand=bid("thirdmc_r"),
        scapula=scapula,
        head_body=head,
        distal_mass=float(m.body_subtreemass[head]),
        distal=geometry.carried_bodies(m, head),
        paths=geometry.paths_of(m, m.actuator_trnid[acts, 0], geometry.carried_bodies(m, head)),
        chain=geometry.chain_of(m, torso, bid("humerus_r"), basis),
        total_mass=float(m.body_subtreemass[0]),
        torso_rot=d.xmat[torso].reshape(3, 3).copy(),
        scapula_rot0=d.xmat[scapula].reshape(3, 3).copy(),
        version=version(PACKAGE),
    )


def force_length(arm: ArmModel, length: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(active force at full activation, passive force) (..., m), N, of the muscles at actuator
    lengths ``length`` (..., m), m: MuJoCo's muscle curves (mju_muscleGain / mju_muscleBias at
    zero velocity; tests check them against those functions)."""
    lr = arm.lengthrange

    def normalised(p: np.ndarray) -> np.ndarray:
        l0 = (lr[:, 1] - lr[:, 0]) / (p[:, 1] - p[:, 0])
        return p[:, 0] + (length - lr[:, 0]) / l0

    eps = 1e-15
    p = arm.gainprm
    x = normalised(p)
    lmin, lmax = p[:, 4], p[:, 5]
    a, b = 0.5 * (lmin + 1.0), 0.5 * (1.0 + lmax)
    fl = np.where(
        x <= a,
        0.5 * ((x - lmin) / np.maximum(eps, a - lmin)) ** 2,
        np.where(
            x <= 1.0,
            1.0 - 0.5 * ((1.0 - x) / np.maximum(eps, 1.0 - a)) ** 2,
            np.where(
                x <= b,
                1.0 - 0.5 * ((x - 1.0) / np.maximum(eps, b - 1.0)) ** 2,
                0.5 * ((lmax - x) / np.maximum(eps, lmax - b)) ** 2,
            ),
        ),
    )
    fl = np.where((x < lmin) | (x > lmax), 0.0, fl)
    # passive (its own parameters): 0 up to the optimal length, a quadratic up to b, then a line
    q = arm.biasprm
    x = normalised(q)
    y = (x - 1.0) / np.maximum(eps, 0.5 * (1.0 + q[:, 5]) - 1.0)
    fp = q[:, 7] * np.where(x <= 1.0, 0.0, np.where(y <= 1.0, 0.5 * y * y, y - 0.5))
    return p[:, 2] * fl, q[:, 2] * fp


def check_range(arm: ArmModel, q: np.ndarray, what: str = "pose") -> None:
    """A refusal naming the first coordinate of ``q`` (N, 4) outside the model's range."""
    for k, name in enumerate(COORDINATES):
        lo, hi = arm.ranges[k]
        bad = np.flatnonzero((q[:, k] < lo - 1e-9) | (q[:, k] > hi + 1e-9))
        if len(bad):
            i = int(bad[0])
            raise InputError(
                f"muscles: {what} {i} {name} ({COORDINATE_WORDS[name]}, deg)",
                round(float(np.degrees(q[i, k])), 1),
                f"{np.degrees(lo):.1f} to {np.degrees(hi):.1f} deg (the range of {MODEL})",
            )


def coordinates(arm: ArmModel, r_ht: np.ndarray, start: np.ndarray) -> np.ndarray:
    """The model's four coordinates (N, 4) rad for humerus orientations ``r_ht`` (N, 3, 3)
    (ISB, thorax axes), from the direct reading ``start`` (N, 4) (plane, elevation,
    plane + axial, elbow flexion): app.wearer.muscles.geometry.coordinates."""
    return geometry.coordinates(arm.chain, r_ht, start)


def humerus_in_torso(arm: ArmModel, q4: np.ndarray) -> np.ndarray:
    """The model's humerus orientation in its torso (N, 3, 3) at coordinates ``q4`` (N, 4)."""
    return geometry.humerus_in_torso(arm.chain, q4)


def _set(arm: ArmModel, q4: np.ndarray) -> None:
    """Write the four coordinates and the girdle's (the rhythm) into the shared MjData."""
    qpos = arm.m.qpos0 + arm.basis @ q4  # hinges only: qpos and dof coincide
    arm.d.qpos[:] = qpos


@dataclass(frozen=True)
class Mechanics:
    """One pose of the model, SI. moment_arm (4, m) m: r_ij = -dL_j/dq_i; length (m,) the
    muscles' (actuator) lengths, m (their forces: :func:`force_length`);
    gravity_nm (4,) the moments the muscles supply against the model's own weight;
    jac_* (6, 4): [linear at the point; angular] Jacobians on the four coordinates of the
    humerus at the humeral head and of the ulna at the elbow, jac_hand (3, 4) at the hand;
    head_m, elbow_m, hand_m (3,) points, world; head_arm (3, m): dL_j/dx of a translation
    of the humeral head (world axes) (the muscles' pull on the arm is -T_j dL_j/dx);
    scapula_rot (3, 3)."""

    q: np.ndarray
    moment_arm: np.ndarray
    length: np.ndarray
    gravity_nm: np.ndarray
    jac_humerus: np.ndarray
    jac_ulna: np.ndarray
    jac_hand: np.ndarray
    head_m: np.ndarray
    elbow_m: np.ndarray
    hand_m: np.ndarray
    head_arm: np.ndarray
    scapula_rot: np.ndarray


def _tendon_jac(arm: ArmModel) -> np.ndarray:
    import mujoco

    m, d = arm.m, arm.d
    dense = np.zeros((m.ntendon, m.nv))
    mujoco.mju_sparse2dense(dense, d.ten_J, m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind)
    return dense[arm.tendons]


def mechanics(arm: ArmModel, q4: np.ndarray) -> Mechanics:
    """The model at coordinates ``q4`` (4,) rad (see :class:`Mechanics`). Lock held by the
    caller or taken here."""
    import mujoco

    m, d = arm.m, arm.d
    _set(arm, q4)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_tendon(m, d)
    length = d.ten_length[arm.tendons].copy()
    r = -(_tendon_jac(arm) @ arm.basis).T  # (4, m)
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jacSubtreeCom(m, d, jacp, 0)
    gravity = -(arm.basis.T @ (jacp.T @ (arm.total_mass * GRAVITY)))
    jacs = []
    points = []
    for body, point in ((arm.humerus, d.xpos[arm.head_body]), (arm.ulna, d.xpos[arm.ulna])):
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jac(m, d, jp, jr, point, body)
        jacs.append(np.vstack([jp, jr]) @ arm.basis)
        points.append(point.copy())
    hand = d.xipos[arm.hand].copy()
    jh = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jh, None, hand, arm.hand)
    scap = d.xmat[arm.scapula].reshape(3, 3).copy()
    head_arm = geometry.head_pull(d, arm.tendons, arm.paths)
    return Mechanics(
        q=q4.copy(),
        moment_arm=r,
        length=length,
        gravity_nm=gravity,
        jac_humerus=jacs[0],
        jac_ulna=jacs[1],
        jac_hand=jh @ arm.basis,
        head_m=points[0],
        elbow_m=points[1],
        hand_m=hand,
        head_arm=head_arm,
        scapula_rot=scap,
    )
