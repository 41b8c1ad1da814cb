"""The wearer's muscles at poses, for the three cases (unassisted, springs only, motors on): the
moments they supply, their activations by static optimisation, per muscle and per group, and the
glenohumeral joint's reaction force with the glenoid's check. SI (m, rad, N, N*m).

Which moments the muscles supply (assumptions, stated):
- The arm is the model's own: its segments' weight (humerus, ulna, radius, hand: MyoArm's masses
  and centres, not the design's m1 and m2), and the payload (the design's payload_kg) at the
  model's hand (the third metacarpal's centre). The girdle is held on its rhythm by the model's
  coupling (MoBL-ARMS's girdle has no muscles): its weight is carried, through the rhythm, on
  shoulder_elv, as the model's reduced coordinates do.
- The device acts through its cuffs only. Its effect is taken from the coupled model
  (app.wearer.coupled.equilibrium, the same equilibria as wearer_report's elastic reading):
  each cuff's forces on the arm (the cuffs' springs, at the arm's points) are reduced to a
  wrench, the upper arm's about the wearer's glenohumeral centre G and the forearm's about the
  wearer's elbow; these are applied to the model's humerus at its humeral head and to its ulna
  at its elbow (the model's segments are not the design's: the wrench about each joint is
  kept, the lever between the model's joints is the model's). Their generalised forces on the
  four coordinates (Jacobians, the rhythm included) are taken off the moments gravity asks for.
- The forearm's rotation and the wrist are held (at the model's 0) by muscles not solved for;
  the elbow's share of those muscles is left out.
- Statics: no velocity, no acceleration; a muscle's force is a F0 fl(L) (MuJoCo's force-length
  curve, velocity 0). Passive fibre force is left out (INCLUDE_PASSIVE): MyoArm's MuJoCo passive
  curve reaches half of F0 x fpmax at 1.4 optimal lengths, so that with the arm near the side the
  middle deltoid alone pulls some 550 N passively (30 deg of abduction) and the solver spends the
  rotator cuff against it; the arm at rest is silent in EMG, and MoBL-ARMS's own (Thelen) passive
  curve is far softer. Model activation is not EMG.

The glenoid check (an assumption, stated): the force the humeral head puts on the glenoid must
point into the glenoid within a cone whose half-angles are those the glenoid's rim subtends at the
humeral head's centre (the RMR solver's construction, Belli et al., PLOS ONE 18:e0295003, 2023):
rim half-heights 19.5 mm superior-inferior and 13 mm anterior-posterior on a head of radius
24 mm (Iannotti et al., J Bone Joint Surg Am 74:491, 1992: glenoid 39 mm high, 23-29 mm wide,
head radius of curvature 24 mm); the glenoid's centre line points from the head medially and
30 deg posteriorly at the model's 0 (the scapular plane's angle to the frontal plane) and turns
with the model's scapula. MyoArm carries no glenoid geometry of its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from app.design.design import Design
from app.design.kinematics import as_batch, theta_rad
from app.model.evaluate import within_limits
from app.wearer import coupled
from app.wearer.arm_angles import Angles, humerus_in_thorax
from app.wearer.cuffs import Cuffs
from app.wearer.muscles import model as mm
from app.wearer.muscles import optimise
from app.wearer.poses import Poses

CASES = ("unassisted", "springs_only", "motors_on")
# wearer world (x forward, y left, z up) -> thorax axes (X forward, Y up, Z right)
_TO_THORAX = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
GLENOID_HALF_ANGLES_DEG = (
    math.degrees(math.asin(19.5 / 24.0)),  # superior-inferior
    math.degrees(math.asin(13.0 / 24.0)),  # anterior-posterior
)
SCAPULAR_PLANE_DEG = 30.0
INCLUDE_PASSIVE = False  # see the module: MyoArm's passive curve, left out


@dataclass(frozen=True)
class MuscleResult:
    """N poses. q (N, 4) the model's coordinates; moment_arm (N, 4, m) m; force, passive,
    length (N, m) (passive: zeros unless INCLUDE_PASSIVE); net_nm {case: (N, 4)}; activation
    {case: (N, m)}; feasible {case: (N,)};
    reaction_n {case: (N, 3)} the humeral head's force on the glenoid, thorax axes (X forward,
    Y up, Z right); glenoid_inside {case: (N,)}; glenoid_angle_deg {case: (N, 2)} the force's
    angle from the glenoid's centre line, superior-inferior (+ superior) and anterior-posterior
    (+ anterior)."""

    q: np.ndarray
    moment_arm: np.ndarray
    force: np.ndarray
    passive: np.ndarray
    length: np.ndarray
    net_nm: dict
    activation: dict
    feasible: dict
    reaction_n: dict
    glenoid_inside: dict
    glenoid_angle_deg: dict

    def group_activation(self, case: str) -> dict[str, np.ndarray | None]:
        """Per group (model.GROUPS), (N,): the share of the group's force at full activation
        (at the pose's lengths) that it uses, sum a_j F_j / sum F_j; None for a group the model
        lacks."""
        return group_activation(self.activation[case], self.force)


def group_activation(activation: np.ndarray, force: np.ndarray) -> dict[str, np.ndarray | None]:
    """Per group, sum a_j F_j / sum F_j (N,) of activations and forces (N, m) (see
    MuscleResult.group_activation)."""
    groups = [g for _, g in mm.MUSCLES]
    out: dict[str, np.ndarray | None] = {}
    for g in mm.GROUPS:
        idx = [j for j, gj in enumerate(groups) if gj == g]
        if not idx:
            out[g] = None
            continue
        f = force[:, idx]
        out[g] = np.einsum("nj,nj->n", activation[:, idx], f) / np.maximum(f.sum(axis=1), 1e-12)
    return out


def model_start(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the humerus in the thorax (N, 3, 3), the direct reading of the model's coordinates
    (N, 4) rad) at absolute joint angles ``theta`` (N, 6)."""
    a = Angles(theta)
    plane = np.radians(a.plane_of_elevation_deg)
    rot = np.radians(a.plane_of_elevation_deg + a.isb_axial_rotation_deg)
    rot = (rot + np.pi) % (2 * np.pi) - np.pi
    start = np.stack(
        [plane, np.radians(a.humeral_elevation_deg), rot, np.radians(a.elbow_flexion_deg)], axis=1
    )
    return humerus_in_thorax(theta), start


def _cuff_wrenches(design: Design, theta_w: np.ndarray, eqs: dict, cuffs: Cuffs, fitted: str):
    """Per equilibrium of ``eqs`` ({case: eq}), each cuff's wrench on the arm, wearer world:
    (F_u, M_u about G, F_f, M_f about the wearer's elbow), each (N, 3)."""
    k, rho = coupled.cuff_springs(cuffs, coupled.TORSION_NM_PER_DEG)
    arm = coupled.wearer_arm(design, theta_w, cuffs, rho, fitted)
    th0 = np.radians(np.asarray(design.theta0_deg))
    up, fore = slice(0, 3), slice(3, 6)
    out = {}
    for case, eq in eqs.items():
        p_dev = coupled.device_points(design, eq.dtheta + th0, cuffs, rho)
        f_arm = k[None, :, None] * (p_dev - arm.points)  # the cuffs' springs pull the arm
        f_u, f_f = f_arm[:, up].sum(axis=1), f_arm[:, fore].sum(axis=1)
        m_u = np.cross(arm.points[:, up] - arm.centre[:, None], f_arm[:, up]).sum(axis=1)
        m_f = np.cross(arm.points[:, fore] - arm.elbow[:, None], f_arm[:, fore]).sum(axis=1)
        out[case] = (f_u, m_u, f_f, m_f)
    return out


def _rows(eq: coupled.Equilibrium, rows) -> coupled.Equilibrium:
    """Some poses of an equilibrium (every per-pose array cut to ``rows``)."""
    n = len(eq.dtheta)
    return replace(
        eq,
        **{
            f.name: getattr(eq, f.name)[rows]
            for f in fields(eq)
            if isinstance(getattr(eq, f.name), np.ndarray) and len(getattr(eq, f.name)) == n
        },
    )


def _glenoid_axes(arm: mm.ArmModel, scap_rot: np.ndarray) -> np.ndarray:
    """(3, 3) rows: the glenoid's inward centre line, superior and anterior axes, model world."""
    c, s = math.cos(math.radians(SCAPULAR_PLANE_DEG)), math.sin(math.radians(SCAPULAR_PLANE_DEG))
    rest = np.array([[-s, 0.0, -c], [0.0, 1.0, 0.0], [c, 0.0, -s]])  # thorax axes, at the 0
    turn = scap_rot @ arm.scapula_rot0.T
    return (turn @ arm.torso_rot @ rest.T).T


def glenoid_check(force_world: np.ndarray, axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(inside the cone? (N,), (superior, anterior) angles (N, 2) deg) of forces on the glenoid
    (N, 3), world, with the glenoid's axes (N, 3, 3) (rows: inward, superior, anterior)."""
    fn, fs, fa = np.einsum("nij,nj->in", axes, force_world)
    ts, ta = (math.tan(math.radians(x)) for x in GLENOID_HALF_ANGLES_DEG)
    with np.errstate(divide="ignore", invalid="ignore"):
        inside = (fn > 0) & ((fs / (fn * ts)) ** 2 + (fa / (fn * ta)) ** 2 <= 1.0)
    return inside, np.degrees(np.stack([np.arctan2(fs, fn), np.arctan2(fa, fn)], axis=1))


def muscles(
    design: Design,
    dtheta_rad,
    cuffs: Cuffs | None = None,
    fitted: str = "initial",
    equilibria: dict | None = None,
    rows: np.ndarray | None = None,
) -> MuscleResult:
    """The muscles at poses ``dtheta_rad`` ((6,) or (N, 6) rad, within Table 2; or
    app.wearer.poses.Poses, whose equilibria wearer_report keeps are then shared, ``rows``
    (indices or a mask) then picking some of them), the device's cases from app.wearer.coupled
    (``equilibria``: {'off': eq, 'on': eq} already found, else found here), the cuffs ``cuffs``
    (default Cuffs()), the shoulder fitted as ``fitted``. Refuses (InputError) a pose outside
    the model's range, naming the coordinate."""
    arm = mm.load()
    cuffs = Cuffs() if cuffs is None else cuffs
    if isinstance(dtheta_rad, Poses):
        if equilibria is None:
            from app.wearer import _equilibrium  # wearer_report's, kept with the poses

            equilibria = {
                m: _equilibrium(design, dtheta_rad, m, cuffs, fitted) for m in ("off", "on")
            }
        dtheta_rad = dtheta_rad.dtheta
        if rows is not None:
            dtheta_rad = dtheta_rad[rows]
            equilibria = {m: _rows(eq, rows) for m, eq in equilibria.items()}
    dth = within_limits(design, as_batch(dtheta_rad))
    theta = theta_rad(design, dth)
    r_ht, start = model_start(theta)
    q = mm.coordinates(arm, r_ht, start)
    mm.check_range(arm, q)
    if equilibria is None:
        equilibria = {m: coupled.equilibrium(design, dth, m, cuffs, fitted) for m in ("off", "on")}
    wrench = _cuff_wrenches(
        design,
        theta,
        {"springs_only": equilibria["off"], "motors_on": equilibria["on"]},
        cuffs,
        fitted,
    )
    to_model = arm.torso_rot @ _TO_THORAX
    n, nm = len(q), len(mm.MUSCLES)
    moment_arm, length, pull = np.empty((n, 4, nm)), np.empty((n, nm)), np.empty((n, 3, nm))
    net = {c: np.empty((n, 4)) for c in CASES}
    outside = {c: np.empty((n, 3)) for c in CASES}  # the non-muscle forces on the arm, world
    axes = np.empty((n, 3, 3))
    g_pay = design.payload_kg * mm.GRAVITY
    with arm.lock:
        for i in range(n):
            me = mm.mechanics(arm, q[i])
            moment_arm[i], length[i] = me.moment_arm, me.length
            pull[i] = me.head_arm
            axes[i] = _glenoid_axes(arm, me.scapula_rot)
            base = me.gravity_nm - me.jac_hand.T @ g_pay
            weight = arm.distal_mass * mm.GRAVITY + g_pay
            net["unassisted"][i] = base
            outside["unassisted"][i] = weight
            for case, (f_u, m_u, f_f, m_f) in wrench.items():
                fu, mu, ff, mf = (to_model @ v[i] for v in (f_u, m_u, f_f, m_f))
                q_dev = me.jac_humerus.T @ np.r_[fu, mu] + me.jac_ulna.T @ np.r_[ff, mf]
                net[case][i] = base - q_dev
                outside[case][i] = weight + fu + ff
    force, passive = mm.force_length(arm, length)
    passive = passive if INCLUDE_PASSIVE else np.zeros_like(passive)
    activation, feasible, reaction, inside, angle = {}, {}, {}, {}, {}
    sol = optimise.solve(  # the three cases as one batch
        np.concatenate([moment_arm] * 3),
        np.concatenate([force] * 3),
        np.concatenate([passive] * 3),
        np.concatenate([net[c] for c in CASES]),
    )
    for c, case in enumerate(CASES):
        block = slice(c * n, (c + 1) * n)
        activation[case], feasible[case] = sol.activation[block], sol.feasible[block]
        tension = activation[case] * force + passive
        on_glenoid = outside[case] - np.einsum("nkm,nm->nk", pull, tension)
        inside[case], angle[case] = glenoid_check(on_glenoid, axes)
        reaction[case] = on_glenoid @ arm.torso_rot  # world -> thorax axes: R^T v, row-wise
    return MuscleResult(
        q, moment_arm, force, passive, length, net, activation, feasible, reaction, inside, angle
    )


def _r(x, nd: int = 6):
    return np.round(np.asarray(x, dtype=float), nd).tolist()


def model_info() -> dict:
    arm = mm.load()
    return {
        "name": f"MyoArm ({mm.MODEL})",
        "version": arm.version,
        "package": mm.PACKAGE,
        "licence": "Apache-2.0 (myo_sim); derived from MoBL-ARMS (Holzbaur et al. 2005), "
        "whose own terms are non-commercial",
        "citation": "Vittorio Caggiano et al., MyoSuite (2022); Holzbaur, Murray & Delp, "
        "Ann Biomed Eng 33:829 (2005)",
    }


def muscles_doc(result: MuscleResult) -> list[dict]:
    """One JSON object per pose (see docs/wearer.md): model, coordinates_rad, net_moment_nm,
    muscles (name, group, activation per case, force_n at full activation at that length,
    moment_arm_m per coordinate), joint_reaction_n per case (thorax axes),
    and glenoid (inside, angles) and feasible per case."""
    info = model_info()
    out = []
    for i in range(len(result.q)):
        coords = dict(zip(mm.COORDINATES, _r(result.q[i], 9), strict=True))
        entries = []
        for j, (name, group) in enumerate(mm.MUSCLES):
            entries.append(
                {
                    "name": name,
                    "group": group,
                    "activation": {c: round(float(result.activation[c][i, j]), 6) for c in CASES},
                    "force_n": round(float(result.force[i, j]), 6),
                    "moment_arm_m": dict(
                        zip(mm.COORDINATES, _r(result.moment_arm[i, :, j], 9), strict=True)
                    ),
                }
            )
        out.append(
            {
                "model": info,
                "coordinates_rad": coords,
                "net_moment_nm": {
                    c: dict(zip(mm.COORDINATES, _r(result.net_nm[c][i], 9), strict=True))
                    for c in CASES
                },
                "muscles": entries,
                "joint_reaction_n": {c: _r(result.reaction_n[c][i], 4) for c in CASES},
                "glenoid": {
                    c: {
                        "inside": bool(result.glenoid_inside[c][i]),
                        "angle_deg": _r(result.glenoid_angle_deg[c][i], 2),
                    }
                    for c in CASES
                },
                "feasible": {c: bool(result.feasible[c][i]) for c in CASES},
            }
        )
    return out


def within_model(design: Design, dtheta_rad) -> np.ndarray:
    """(N,) bool: the poses whose posture lies within the model's coordinate ranges."""
    arm = mm.load()
    dth = within_limits(design, as_batch(dtheta_rad))
    r_ht, start = model_start(theta_rad(design, dth))
    q = mm.coordinates(arm, r_ht, start)
    lo, hi = arm.ranges[:, 0] - 1e-9, arm.ranges[:, 1] + 1e-9
    return np.all((q >= lo) & (q <= hi), axis=1)
