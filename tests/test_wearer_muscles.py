"""The wearer's muscles (app.wearer.muscles) against independent routes.

- The net moments against MuJoCo's own inverse dynamics (mj_inverse on a separately compiled
  model, constraints off, the device's cuff wrenches and the payload applied with mj_applyFT),
  projected on the four coordinates through the model's rhythm: to 1e-6 N*m.
- The activations against a general minimiser (scipy's SLSQP on the same problem written again
  here): within 0.02; the module's own satisfy moment equality to 1e-6 N*m and 0 <= a <= 1.
- The moment arms against central differences of the model's tendon lengths across the range
  (the girdle moved by the rhythm too); the humeral head's pull against differences of the
  lengths with the humeral head moved; the force-length curves against mju_muscleGain and
  mju_muscleBias; the humerus's orientation against the wearer's.
- Plausibility against published EMG and joint-force figures (docs/wearer.md, "Muscles").
- A pose the muscles cannot hold is a result; a pose outside the model's range one InputError.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip(
    "myo_sim", reason="the optional muscles extra (myo-sim) is not installed: "
    "pip install 'exoproto[muscles]'"
)  # fmt: skip
mujoco = pytest.importorskip("mujoco")

from scipy.optimize import linprog, minimize  # noqa: E402

from app import Design  # noqa: E402
from app.core.errors import InputError  # noqa: E402
from app.design.kinematics import theta_rad  # noqa: E402
from app.studies.movements import paper_movements  # noqa: E402
from app.wearer import coupled  # noqa: E402
from app.wearer.arm_angles import Angles  # noqa: E402
from app.wearer.cuffs import Cuffs  # noqa: E402
from app.wearer.muscles import model as mm  # noqa: E402
from app.wearer.muscles import optimise, readout  # noqa: E402

MOMENT_TOL_NM = 1e-6  # the moment equality
ACTIVATION_TOL = 0.02  # the activations
N_POSES = 6


@pytest.fixture(scope="module")
def design() -> Design:
    return Design(payload_kg=1.0)  # a tool in the hand: the payload's route is checked too


@pytest.fixture(scope="module")
def poses(design) -> np.ndarray:
    """Six poses of Mov 1 and Mov 3 (Mov 2 leaves the model's range of plane of elevation):
    elevation 74-117 deg, plane 47-108 deg, elbow flexion 6-71 deg."""
    mov = paper_movements(11)
    return np.vstack([mov["mov1"].dtheta_rad[[0, 5, 10]], mov["mov3"].dtheta_rad[[3, 7, 10]]])


@pytest.fixture(scope="module")
def result(design, poses):
    return readout.muscles(design, poses)


@pytest.fixture(scope="module")
def engine():
    """The model compiled again here, not the module's cached one."""
    from myo_sim.build.compose import build_spec

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = build_spec(mm.MODEL).compile()
    return m, mujoco.MjData(m)


def _full_q(m, q4):
    """qpos of the model from the four coordinates: the couplings read from the model's
    equality constraints here (q_dependent = c0 + c1 q_independent)."""
    qpos = m.qpos0.copy()
    names = [c + "_r" for c in mm.COORDINATES]
    for name, v in zip(names, q4, strict=True):
        qpos[m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)]] = v
    for e in range(m.neq):
        c = m.eq_data[e]
        j1, j2 = m.eq_obj1id[e], m.eq_obj2id[e]
        qpos[m.jnt_qposadr[j1]] = c[0] + c[1] * qpos[m.jnt_qposadr[j2]]
    return qpos


def _projection(m):
    """(nv, 4) d qpos / d q4 by differences of _full_q (the rhythm is linear: exact)."""
    base = _full_q(m, np.zeros(4))
    return np.stack([_full_q(m, np.eye(4)[k]) - base for k in range(4)], axis=1)


def test_net_moments_against_mj_inverse(design, poses, result, engine):
    m, d = engine
    proj = _projection(m)
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    body = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in
            ("torso", "humphant_r", "humerus_r", "ulna_r", "thirdmc_r")}  # fmt: skip
    mujoco.mj_kinematics(m, d)
    to_model = d.xmat[body["torso"]].reshape(3, 3) @ np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    th = theta_rad(design, poses)
    k, rho = coupled.cuff_springs(Cuffs(), coupled.TORSION_NM_PER_DEG)
    arm = coupled.wearer_arm(design, th, Cuffs(), rho, "initial")
    eqs = {c: coupled.equilibrium(design, poses, mo) for c, mo in
           (("springs_only", "off"), ("motors_on", "on"))}  # fmt: skip
    for i in range(len(poses)):
        d.qpos[:] = _full_q(m, result.q[i])
        d.qvel[:] = 0.0
        d.qacc[:] = 0.0
        mujoco.mj_inverse(m, d)
        needed = d.qfrc_inverse.copy()
        applied = np.zeros(m.nv)
        hand = d.xipos[body["thirdmc_r"]].copy()
        mujoco.mj_applyFT(m, d, np.array([0, 0, -9.81 * design.payload_kg]), np.zeros(3), hand,
                          body["thirdmc_r"], applied)  # fmt: skip
        got = proj.T @ (needed - applied)
        assert np.abs(got - result.net_nm["unassisted"][i]).max() < MOMENT_TOL_NM
        for case, eq in eqs.items():
            p_dev = coupled.device_points(
                design,
                eq.dtheta[i : i + 1] + th[i] * 0 + np.radians(design.theta0_deg),
                Cuffs(),
                rho,
            )[0]
            f = k[:, None] * (p_dev - arm.points[i])  # each cuff point's force on the arm
            dev = np.zeros(m.nv)
            for j in range(6):  # each point's force, moved to the model's joint of its segment
                seg, joint, origin = (
                    ("humerus_r", "humphant_r", arm.centre[i]) if j < 3
                    else ("ulna_r", "ulna_r", arm.elbow[i])
                )  # fmt: skip
                point = d.xpos[body[joint]].copy()
                torque = to_model @ np.cross(arm.points[i, j] - origin, f[j])
                mujoco.mj_applyFT(m, d, to_model @ f[j], torque, point, body[seg], dev)
            got = proj.T @ (needed - applied - dev)
            assert np.abs(got - result.net_nm[case][i]).max() < MOMENT_TOL_NM, case
    m.opt.disableflags = 0


def _slsqp(r, f, p, tau):
    a_mat = r * f[None, :]
    b = tau - r @ p
    res = minimize(
        lambda x: x @ x, np.full(len(f), 0.1), jac=lambda x: 2 * x, method="SLSQP",
        bounds=[(0.0, 1.0)] * len(f),
        constraints=[{"type": "eq", "fun": lambda x: a_mat @ x - b, "jac": lambda x: a_mat}],
        options={"ftol": 1e-12, "maxiter": 1000},
    )  # fmt: skip
    assert res.success, res.message
    return res.x


def test_activations_against_slsqp(result):
    for case in readout.CASES:
        a = result.activation[case]
        assert result.feasible[case].all()
        assert (a >= 0).all() and (a <= 1).all()
        for i in range(len(result.q)):
            r, f, p = result.moment_arm[i], result.force[i], result.passive[i]
            moment = r @ (a[i] * f + p)
            assert np.abs(moment - result.net_nm[case][i]).max() < MOMENT_TOL_NM
            ref = _slsqp(r, f, p, result.net_nm[case][i])
            assert np.abs(ref - a[i]).max() < ACTIVATION_TOL, (case, i)


def test_moment_arms_against_tendon_length_differences(engine):
    m, d = engine
    arm = mm.load()
    proj = _projection(m)
    tendons = [m.actuator_trnid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n), 0]
               for n, _ in mm.MUSCLES]  # fmt: skip
    rng = np.random.default_rng(3)
    lo, hi = arm.ranges[:, 0] + 0.05, arm.ranges[:, 1] - 0.05
    h = 1e-6

    def lengths(q4):
        d.qpos[:] = _full_q(m, q4)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_tendon(m, d)
        return d.ten_length[tendons].copy()

    worst = 0.0
    for q in rng.uniform(lo, hi, size=(40, 4)):
        with arm.lock:
            me = mm.mechanics(arm, q)
        fd = np.stack([(lengths(q + h * e) - lengths(q - h * e)) / (2 * h) for e in np.eye(4)])
        worst = max(worst, np.abs(-fd - me.moment_arm).max())
        assert np.allclose(me.length, lengths(q), atol=1e-12)
    assert worst < 1e-6  # m: against moment arms of up to 56 mm
    assert proj.shape == (m.nv, 4)


def test_head_pull_against_length_differences(engine):
    m, d = engine
    arm = mm.load()
    head = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "humphant_r")
    parent = m.body_parentid[head]
    tendons = [m.actuator_trnid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n), 0]
               for n, _ in mm.MUSCLES]  # fmt: skip
    pos0 = m.body_pos[head].copy()
    h = 1e-6
    for q in ([0.5, 1.2, 0.3, 1.0], [1.5, 0.4, -0.5, 0.2], [0.0, 2.0, 0.8, 1.8]):
        q = np.asarray(q)
        with arm.lock:
            me = mm.mechanics(arm, q)
        d.qpos[:] = _full_q(m, q)
        mujoco.mj_kinematics(m, d)
        rp = d.xmat[parent].reshape(3, 3).copy()
        fd = np.zeros((3, len(tendons)))
        for k in range(3):
            ls = []
            for s in (1.0, -1.0):
                m.body_pos[head] = pos0 + rp[k] * s * h  # world axis k in the parent's frame
                mujoco.mj_kinematics(m, d)
                mujoco.mj_tendon(m, d)
                ls.append(d.ten_length[tendons].copy())
            fd[k] = (ls[0] - ls[1]) / (2 * h)
        m.body_pos[head] = pos0
        assert np.abs(fd - me.head_arm).max() < 1e-6


def test_force_length_against_mujoco():
    arm = mm.load()
    m = arm.m
    lengths = np.linspace(arm.lengthrange[:, 0] - 0.03, arm.lengthrange[:, 1] + 0.03, 80)
    active, passive = mm.force_length(arm, lengths)
    for i in range(len(lengths)):
        for j, a in enumerate(arm.actuators):
            gain = mujoco.mju_muscleGain(
                lengths[i, j],
                0.0,
                m.actuator_lengthrange[a],
                m.actuator_acc0[a],
                m.actuator_gainprm[a][:9],
            )
            bias = mujoco.mju_muscleBias(
                lengths[i, j],
                m.actuator_lengthrange[a],
                m.actuator_acc0[a],
                m.actuator_biasprm[a][:9],
            )
            assert abs(-gain - active[i, j]) < 1e-9  # fmt: skip
            assert abs(-bias - passive[i, j]) < 1e-9


def test_humerus_takes_the_wearers_orientation(design, poses, result, engine):
    m, d = engine
    r_ht, start = readout.model_start(theta_rad(design, poses))
    torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
    hum = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "humerus_r")
    for i in range(len(poses)):
        d.qpos[:] = _full_q(m, result.q[i])
        mujoco.mj_kinematics(m, d)
        rel = d.xmat[torso].reshape(3, 3).T @ d.xmat[hum].reshape(3, 3)
        assert np.abs(rel - r_ht[i]).max() < 1e-8
        assert result.q[i, 3] == pytest.approx(start[i, 3])  # elbow flexion as the wearer's
    flex = Angles(theta_rad(design, poses)).elbow_flexion_deg
    assert np.degrees(result.q[:, 3]) == pytest.approx(flex, abs=1e-9)


def _alone(q):
    """Unassisted, no payload, at model coordinates: (activations by group, |reaction| N)."""
    arm = mm.load()
    with arm.lock:
        me = mm.mechanics(arm, np.asarray(q, dtype=float))
    f, p = mm.force_length(arm, me.length[None])
    p = p * readout.INCLUDE_PASSIVE
    sol = optimise.solve(me.moment_arm[None], f, p, me.gravity_nm[None])
    assert sol.feasible[0]
    a = sol.activation[0]
    groups = {}
    for g in mm.GROUPS:  # the share of the group's force at full activation that it uses
        idx = [j for j, (_, gj) in enumerate(mm.MUSCLES) if gj == g]
        if idx:
            groups[g] = float(a[idx] @ f[0, idx] / f[0, idx].sum())
    tension = a * f[0] + p[0]
    jrf = arm.distal_mass * mm.GRAVITY - me.head_arm @ tension
    return groups, float(np.linalg.norm(jrf))


def test_plausible_against_published_emg():
    """Published, for the unloaded arm held still (EMG, not model activation: the bounds are
    wide, the order is what is checked): the middle deltoid's activity rises with elevation
    (Wickham et al., J Electromyogr Kinesiol 20:212, 2010; so does the rotator cuff's there,
    which static optimisation without a stability constraint does not reproduce: Belli et al.,
    PLOS ONE 2023, and docs/wearer.md); the middle deltoid
    leads in abduction, the anterior deltoid in flexion, the posterior deltoid stays low
    (Wickham 2010; Antony & Keir, Ergonomics 53:1429, 2010, 10-30 %MVC for the anterior and
    middle deltoid at 90 deg flexion, unloaded); the glenohumeral force at 90 deg abduction is
    about 0.9 body weights (Poppen & Walker, Clin Orthop 135:165, 1978; Bergmann et al.,
    J Biomech 44:1543, 2011: in vivo, about 0.7 body weights)."""
    rad = np.radians
    abd30, _ = _alone([0.0, rad(30), 0.0, rad(10)])
    abd90, jrf90 = _alone([0.0, rad(90), 0.0, rad(10)])
    flex90, _ = _alone([rad(90), rad(90), rad(90), rad(10)])
    assert abd90["deltoid middle"] > 2 * abd30["deltoid middle"]
    assert abd90["deltoid middle"] > abd90["deltoid anterior"]
    assert flex90["deltoid anterior"] > flex90["deltoid middle"]
    for pose in (abd90, flex90):
        assert pose["deltoid posterior"] < 0.05
    assert 0.05 < flex90["deltoid anterior"] < 0.6
    assert 0.05 < abd90["deltoid middle"] < 0.6
    body_weight_n = 75.0 * 9.81  # MoBL-ARMS: a 50th-percentile man's arm
    assert 0.4 * body_weight_n < jrf90 < 1.2 * body_weight_n


def test_the_springs_relieve_the_deltoid(design, poses, result):
    alone = result.group_activation("unassisted")
    springs = result.group_activation("springs_only")
    for g in ("deltoid anterior", "deltoid middle"):
        assert springs[g].mean() < alone[g].mean()  # the device takes part of the arm's weight
    assert alone["trapezius"] is None  # not in the model: said, not invented


def test_a_pose_the_muscles_cannot_hold_is_a_result(poses):
    heavy = Design(payload_kg=10.0)  # the design's largest payload, the arm overhead
    res = readout.muscles(heavy, poses[-1:])
    assert not res.feasible["unassisted"][0]
    a = res.activation["unassisted"][0]
    assert (a >= 0).all() and (a <= 1).all()
    # no activation in [0, 1] balances the moments: a linear programme says so independently
    a_mat = res.moment_arm[0] * res.force[0][None, :]
    lp = linprog(np.zeros(len(a)), A_eq=a_mat, b_eq=res.net_nm["unassisted"][0],
                 bounds=[(0.0, 1.0)] * len(a), method="highs")  # fmt: skip
    assert lp.status == 2  # infeasible
    assert np.abs(a_mat @ a - res.net_nm["unassisted"][0]).max() > 1e-3
    doc = readout.muscles_doc(res)[0]
    assert doc["feasible"]["unassisted"] is False


def test_a_pose_outside_the_model_is_one_clear_refusal():
    d = Design()
    mov2 = paper_movements(101)["mov2"].dtheta_rad  # ends at 136 deg of plane of elevation
    with pytest.raises(InputError) as e:
        readout.muscles(d, mov2[-1])
    msg = str(e.value)
    assert "elv_angle" in msg and "-95.0 to 130.0 deg" in msg and "\n" not in msg


def test_document_fields(result):
    doc = readout.muscles_doc(result)
    assert len(doc) == N_POSES
    first = doc[0]
    assert {"model", "coordinates_rad", "net_moment_nm", "muscles", "joint_reaction_n"} <= set(
        first
    )
    assert set(first["coordinates_rad"]) == set(mm.COORDINATES)
    assert set(first["net_moment_nm"]) == set(readout.CASES)
    entry = first["muscles"][0]
    assert {"name", "group", "activation", "force_n", "moment_arm_m"} <= set(entry)
    assert set(entry["activation"]) == set(readout.CASES)
    # the document re-checks: its numbers balance the moments (to its rounding)
    for case in readout.CASES:
        for c in mm.COORDINATES:
            total = sum(
                e["moment_arm_m"][c] * e["activation"][case] * e["force_n"]
                for e in first["muscles"]
            )
            assert total == pytest.approx(first["net_moment_nm"][case][c], abs=1e-3)
    assert len(first["joint_reaction_n"]["unassisted"]) == 3


def test_some_rows_of_shared_poses_are_those_poses_alone(poses):
    """wearer --muscles on a built-in set: the report's equilibria cut to the rows kept give
    what the poses alone give."""
    from app.wearer import wearer_report
    from app.wearer.poses import Poses

    d = Design()
    shared = Poses(d, poses[:4])
    wearer_report(d, shared)  # finds and keeps the equilibria
    cut = readout.muscles(d, shared, rows=np.array([True, False, True, False]))
    alone = readout.muscles(d, poses[[0, 2]])
    for case in readout.CASES:
        assert np.allclose(cut.activation[case], alone.activation[case], atol=1e-12)
        assert np.allclose(cut.net_nm[case], alone.net_nm[case], atol=1e-12)
