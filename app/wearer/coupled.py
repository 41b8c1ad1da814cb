"""The worn device as one system: the device's joints at their static equilibrium against the
wearer's arm through elastic cuffs. SI inside (m, rad, N, N*m); mm, N*mm, kPa at the edges.

The wearer holds a posture: the arm's orientation and elbow flexion of the slider pose (the
device aligned with it, as the rigid reading has it) and the wearer's own glenohumeral centre G
(app.wearer.shoulder: it moves with the scapulohumeral rhythm, fitted as ``fitted``). The device
is free where nothing drives it and settles where the generalised forces balance:

    dV_dev/dth - tau_spring + dU_cuffs/dth - tau_motor = 0      at every free joint

V_dev the gravity of the device's own links, motors and spring parts (not the arm, not the
payload: both are the wearer's); tau_spring the springs' torques (app.model); U_cuffs the cuffs'
elastic energy; tau_motor what the motors deliver. **What the motors do is said here and only
here**: with ``motors="on"`` each motor at R2..R5 delivers the model's balanced torque at the
posture (the gravity compensation of app.model, holding - spring, for the pose the device is
worn in), held constant while the device settles; with ``motors="off"`` it delivers nothing
(springs only). Every joint is free in both and finds its angle: the equilibrium is the minimum
of the total potential E = V_dev + U_springs + U_cuffs - tau_motor . th (the motors' constant
torque does work like a weight), found by Newton's method from the aligned pose.
R0 and R1 carry no motor: they are free in both. A joint that reaches its Table 2 stop stays
there and the stop carries the rest of its torque (``at_stop``, ``stop_torque_nm``).

Each cuff is a compliant connection between a point of the wearer's segment and the matching
point of the device's: three zero-length springs, at the cuff's centre on the segment's axis
(stiffness k/2) and at two points +/- rho across it along the joint axis (k/4 each), so that the
cuff resists translation with k (Schiebl et al., Sensors 25:4605, 2025: 2.1-4.5 N/mm) and
rotation about the limb's long axis with k rho^2 / 2; rho is chosen so that this equals the
measured torsional stiffness (about 0.03 N*m/deg, the same source). A zero-length spring is what
an engine's tendon with rest length 0 is, so an engine can settle the same system (tests).

Out come the device's angles, the misalignment |G - S|, each cuff's force on the device (world
frame) and its point, the cuffs' pressures, and the moments the wearer's muscles supply about G
and at the elbow: the negative of the moments of every external force on the arm (gravity on the
segments and the payload, the cuffs' forces on the arm). Where a joint's torque has no motor to
take it (R1's spring, the device's weight), it goes through the cuffs into the arm and so into
these moments; the base's reactions go into the harness. Unassisted: no cuff forces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.core.units import MM, G
from app.design import bodies
from app.design.design import Design
from app.design.kinematics import as_batch, forward, theta_rad
from app.model import springs as model_springs
from app.model import statics
from app.model.evaluate import within_limits
from app.model.torques import torques_numpy
from app.wearer import shoulder
from app.wearer.cuffs import Cuffs

MOTORS = ("off", "on")
COUPLINGS = ("elastic", "rigid")  # elastic: this module; rigid: app.wearer.moments' mapping
TORSION_NM_PER_DEG = 0.03  # Schiebl et al. 2025, upper-arm cuff about the arm's long axis
STEP_RAD = 1e-6  # central differences of the generalised forces (their Jacobian)
TOL_NM = 1e-5  # converged: every free joint's net torque below this, N*m (0.01 N*mm)
MAX_STEP_RAD = 0.05  # and no step turns a joint further (3 deg)
MAX_ITER = 300
UNSETTLED_NM = 1e-3  # a pose with more net torque left at a free joint is said not to settle
# The path from the aligned pose (pseudo-transient continuation): steps start as implicit
# Euler steps of the gradient flow with the shift MU_START x the Hessian's scale (short, along
# the way a released, damped device moves, so that it settles in the rest that device reaches
# where there are several) and become Newton's as the shift shrinks by MU_DOWN per step taken
MU_START = 10.0
MU_DOWN = 0.3
MU_UP = 4.0
MU_EXACT = 1e-3  # below this shift the steps use the exact Hessian
STOP_GAP_RAD = 1e-4  # a joint this close to its stop and pressed against it rests on it
_N_POINTS = 6  # three per cuff: centre, +rho, -rho


@dataclass(frozen=True)
class Equilibrium:
    """The worn device at rest, N poses. Angles rad; lengths m; forces N; moments N*m.

    dtheta_wearer (N, 6): the posture's pose (the sliders); dtheta (N, 6): the device's angles
    at equilibrium (every joint free to find it); at_stop (N, 6) bool and
    stop_torque_nm (N, 6): joints held by a Table 2 stop and the torque the stop carries;
    centre_m (N, 3): the wearer's glenohumeral centre G; misalignment_m (N, 3): G - S;
    cuff_force_n (N, 2, 3): each cuff's force on the device (upper arm, forearm), world frame;
    cuff_point_m (N, 2, 3): its point (the cuff's centre on the device); cuff_couple_nm
    (N, 2, 3): the couple it adds about that point (the torsion springs); shoulder_nm (N, 3)
    and elbow_nm (N,): what the wearer's muscles supply about G (on the arm) and at the elbow
    (flexor +); residual_nm (N,): the largest free joint's net torque left; iterations."""

    motors: str
    dtheta_wearer: np.ndarray
    dtheta: np.ndarray
    at_stop: np.ndarray
    stop_torque_nm: np.ndarray
    centre_m: np.ndarray
    misalignment_m: np.ndarray
    cuff_force_n: np.ndarray
    cuff_point_m: np.ndarray
    cuff_couple_nm: np.ndarray
    shoulder_nm: np.ndarray
    elbow_nm: np.ndarray
    residual_nm: np.ndarray
    iterations: int

    @property
    def misalignment_mm(self) -> np.ndarray:
        return np.linalg.norm(self.misalignment_m, axis=1) / MM

    def pressure_kpa(self, cuffs: Cuffs) -> np.ndarray:
        """(N, 2) each cuff's |force| over its contact area, kPa (upper arm, forearm)."""
        area = np.asarray(cuffs.areas_mm2())
        return np.linalg.norm(self.cuff_force_n, axis=2) / area * 1e3

    def stops(self) -> list[str]:
        """One line per joint held by a stop, with the share of poses, and one for the poses
        that did not settle (a net torque above UNSETTLED_NM left: a catalogue spring at its
        slack length, where its force jumps, has no exact rest)."""
        n = max(len(self.at_stop), 1)
        out = []
        bad = self.residual_nm > UNSETTLED_NM
        if bad.any():
            out.append(
                f"{int(bad.sum())} of {n} poses did not settle: up to "
                f"{self.residual_nm.max() * 1e3:.1f} N*mm left at a joint"
            )
        for j in range(6):
            k = int(self.at_stop[:, j].sum())
            if k:
                out.append(f"R{j} at its Table 2 stop in {k} of {n} poses ({100 * k / n:.0f}%)")
        return out


@dataclass(frozen=True)
class WearerArm:
    """The wearer's side of a posture: the six spring points on the arm (N, 6, 3), the
    upper-arm frame (origin G, axes) and the forearm's, the loads on the arm."""

    points: np.ndarray
    centre: np.ndarray
    elbow: np.ndarray
    flex_axis: np.ndarray
    loads: list[tuple[np.ndarray, float]]  # (point (N, 3), mass kg): segments and payload


def cuff_springs(
    cuffs: Cuffs, torsion_nm_per_deg: float = TORSION_NM_PER_DEG
) -> tuple[np.ndarray, float]:
    """Spring stiffness of the six points (N/m) and the rim's radius rho (m)."""
    k = cuffs.stiffness_n_per_mm * 1e3
    rho = math.sqrt(2.0 * torsion_nm_per_deg * 180.0 / math.pi / k)
    per = np.array([0.5 * k, 0.25 * k, 0.25 * k])
    return np.concatenate([per, per]), rho


def _rot(axis: int, t: np.ndarray) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    rows = {
        0: (o, z, z, z, c, -s, z, s, c),
        1: (c, z, s, z, o, z, -s, z, c),
        2: (c, -s, z, s, c, z, z, z, o),
    }[axis]
    return np.stack(rows, axis=-1).reshape(t.shape + (3, 3))


def _points_jacobian(design: Design, theta, cuffs: Cuffs, rho: float, shift=None):
    """The six cuff points (N, 6, 3) of the chain at ``theta`` and their Jacobian (N, 6, 3, 6)
    (d point / d th_i), m and m/rad. The chain in closed form (the A matrices of Sect. 4.1
    multiplied out; tests/test_coupled.py checks it against them): S = Rz(th0) (r1, -l1 c1,
    -l1 s1), the upper arm R3 Ry(th4) with R3 = Rz(th0) Rx(th2) Rz(th3), the forearm R3 Ry(th5)
    from the elbow (the parallelogram keeps its angle when th4 turns). ``shift`` (N, 3): the
    points moved by it (the wearer's centre G in place of S), Jacobian then unused."""
    l1, r1, l4 = design.l1 * MM, design.r1 * MM, design.l4 * MM
    up, fore = (x * MM for x in cuffs.positions_mm(design))
    t = theta
    rz0 = _rot(2, t[:, 0])
    rzx = rz0 @ _rot(0, t[:, 2])
    r3 = rzx @ _rot(2, t[:, 3])
    c1, s1 = np.cos(t[:, 1]), np.sin(t[:, 1])
    S = np.einsum("nij,nj->ni", rz0, np.stack([np.full_like(c1, r1), -l1 * c1, -l1 * s1], -1))
    if shift is not None:
        S = S + shift
    y3 = r3[:, :, 1]
    z = np.zeros_like(c1)
    u4 = np.einsum("nij,nj->ni", r3, np.stack([np.sin(t[:, 4]), z, np.cos(t[:, 4])], -1))
    u5 = np.einsum("nij,nj->ni", r3, np.stack([np.sin(t[:, 5]), z, np.cos(t[:, 5])], -1))
    elbow = S + l4 * u4
    c_u, c_f = S + up * u4, elbow + fore * u5
    rim = rho * y3
    pts = np.stack([c_u, c_u + rim, c_u - rim, c_f, c_f + rim, c_f - rim], axis=1)
    if shift is not None:
        return pts, None
    ez = np.array([0.0, 0.0, 1.0])
    a2, a3 = rz0[:, :, 0], rzx[:, :, 2]  # the R2 and R3 axes; R4's and R5's are y3
    from_s = pts - S[:, None]
    jac = np.zeros(pts.shape + (6,))
    jac[..., 0] = np.cross(ez, pts)  # Rz(th0) turns everything about the vertical
    ds1 = np.einsum("nij,nj->ni", rz0, np.stack([z, l1 * s1, -l1 * c1], -1))
    jac[..., 1] = ds1[:, None]  # th1 moves S only (the scapular parallelogram)
    jac[..., 2] = np.cross(a2[:, None], from_s)
    jac[..., 3] = np.cross(a3[:, None], from_s)
    jac[:, :3, :, 4] = np.cross(y3[:, None], from_s[:, :3])
    jac[:, 3:, :, 4] = np.cross(y3, elbow - S)[:, None]  # th4 carries the elbow, not the angle
    jac[:, 3:, :, 5] = np.cross(y3[:, None], pts[:, 3:] - elbow[:, None])
    return pts, jac


def wearer_arm(
    design: Design, theta: np.ndarray, cuffs: Cuffs, rho: float, fitted: str
) -> WearerArm:
    """The wearer's side of postures at absolute angles ``theta`` (N, 6): the six cuff points
    on the arm, its centre G, elbow, flexion axis and loads (segments and payload)."""
    kin = forward(design, theta)
    centre = shoulder.centre_m(design, theta, fitted)
    shift = centre - kin.S
    y3 = kin.T_base_frame[:, 3, :3, 1]
    loads = [(kin.com_arm + shift, design.m1), (kin.com_forearm + shift, design.m2)]
    if design.payload_kg > 0:  # the tool in the hand: where the model puts it, moved with G
        loads.append((kin.Q + shift, design.payload_kg))
    points = _points_jacobian(design, theta, cuffs, rho, shift)[0]
    return WearerArm(points, centre, kin.elbow + shift, -y3, loads)


def device_bodies(design: Design) -> list[bodies.Body]:
    """The device's own bodies: every one of app.design.bodies but the payload (the wearer's)."""
    return [b for b in bodies.device_bodies(design) if b.name != "payload"]


def device_points(design: Design, theta: np.ndarray, cuffs: Cuffs, rho: float) -> np.ndarray:
    """The six cuff points (N, 6, 3) on the device at absolute angles ``theta`` (N, 6), m."""
    return _points_jacobian(design, theta, cuffs, rho, np.zeros((len(theta), 3)))[0]


def _cuff_energy(design, theta, arm_points, k, cuffs, rho) -> np.ndarray:
    """U = sum k_j / 2 |P_dev,j - P_arm,j|^2, J, (N,)."""
    d = _points_jacobian(design, theta, cuffs, rho, np.zeros((len(theta), 3)))[0] - arm_points
    return 0.5 * np.einsum("j,nj->n", k, np.sum(d * d, axis=-1))


def _joint_forces(design, theta, device) -> np.ndarray:
    """dV_dev/dth - tau_spring (N, 6), N*m: the device's own weight and its springs."""
    n = theta.shape[0]
    s, c = np.sin(theta), np.cos(theta)
    out = statics.bodies_holding(design, device, s, c) if device else np.zeros((n, 6))
    out[:, model_springs.SPRING_COLUMNS] -= model_springs.torques_from_sincos(design, s, c)
    return out


def _forces(design, theta, arm, k, cuffs, rho, tau_motor, device, jac_out=None) -> np.ndarray:
    """Net generalised force on the device (N, 6), N*m, holding convention: dE/dth (zero at
    equilibrium for the joints off their stops); ``tau_motor`` (N, 6) the motors' torque.
    ``jac_out``: a list that receives the cuff points' Jacobian."""
    pts, jac = _points_jacobian(design, theta, cuffs, rho)
    if jac_out is not None:
        jac_out.append(jac)
    cuff = np.einsum("j,njc,njci->ni", k, pts - arm.points, jac)  # dU_cuffs/dth
    return _joint_forces(design, theta, device) + cuff - tau_motor


def _energy(design, theta, arm, k, cuffs, rho, tau_motor, device) -> np.ndarray:
    """E = V_dev + U_springs + U_cuffs - tau_motor . th, J, (N,) (up to a constant)."""
    e = model_springs.spring_energy(design, theta) - np.sum(tau_motor * theta, axis=1)
    if device:
        e = e + statics.bodies_potential(design, device, theta)
    return e + _cuff_energy(design, theta, arm.points, k, cuffs, rho)


def equilibrium(
    design: Design,
    dtheta_rad,
    motors: str = "off",
    cuffs: Cuffs | None = None,
    fitted: str = "initial",
    torsion_nm_per_deg: float = TORSION_NM_PER_DEG,
) -> Equilibrium:
    """The device at rest on the wearer holding the posture of increments ``dtheta_rad``
    ((6,) or (N, 6) rad, within Table 2), ``motors`` 'off' or 'on' (see the module), the cuffs
    ``cuffs`` (default Cuffs()), the shoulder fitted as ``fitted``. From the aligned pose along
    the gradient flow (implicit Euler steps that become Newton's, see MU_START), each joint
    kept within its Table 2 range; every joint is free (R0 and R1 have no motor, the motors
    deliver a torque)."""
    if motors not in MOTORS:
        raise InputError("motors", motors, f"one of {', '.join(repr(m) for m in MOTORS)}")
    if not (isinstance(torsion_nm_per_deg, int | float) and torsion_nm_per_deg > 0):
        raise InputError("torsion_nm_per_deg", torsion_nm_per_deg, "a stiffness > 0 N*m/deg")
    cuffs = Cuffs() if cuffs is None else cuffs
    dth_w = within_limits(design, as_batch(dtheta_rad))
    th_w = theta_rad(design, dth_w)
    th0 = np.radians(np.asarray(design.theta0_deg))
    lo, hi = th0 + np.radians(design.dtheta_min_deg), th0 + np.radians(design.dtheta_max_deg)
    k, rho = cuff_springs(cuffs, torsion_nm_per_deg)
    arm = wearer_arm(design, th_w, cuffs, rho, fitted)
    device = device_bodies(design)
    tau_m = np.zeros_like(th_w)
    if motors == "on":
        tau_m[:, 2:6] = torques_numpy(design, dth_w, th0)[2][:, 2:6]
    th = th_w.copy()
    mu = np.full(len(th), MU_START)
    args = (k, cuffs, rho)
    it = 0
    f = _forces(design, th, arm, *args, tau_m, device)
    for it in range(1, MAX_ITER + 1):  # noqa: B007 (the count is reported)
        at_lo, at_hi = _held(f, th, lo, hi)
        th = np.where(at_lo, lo, np.where(at_hi, hi, th))  # a pressed joint sits on its stop
        if np.any(at_lo | at_hi):
            f = _forces(design, th, arm, *args, tau_m, device)
        r = _projected(f, th, lo, hi)
        todo = np.flatnonzero(np.abs(r).max(axis=1) >= TOL_NM)
        if not len(todo):
            break
        sub, tm = _subset(arm, todo), tau_m[todo]
        t, ft, rt = th[todo], f[todo], r[todo]
        step = _newton_step(design, t, sub, *args, tm, device, ft, rt, mu[todo])
        e0 = _energy(design, t, sub, *args, tm, device)
        trial = np.clip(t + step, lo, hi)
        e = _energy(design, trial, sub, *args, tm, device)
        ok = e <= e0 + 1e-4 * np.sum(ft * (trial - t), axis=1)  # Armijo: enough decrease
        t[ok] = trial[ok]
        mu[todo] = np.where(ok, mu[todo] * MU_DOWN, mu[todo] * MU_UP)
        th[todo] = t
        f[todo] = _forces(design, t, sub, *args, tm, device)
    at_lo, at_hi = _held(f, th, lo, hi)
    at_stop = at_lo | at_hi
    residual = np.abs(np.where(at_stop, 0.0, f)).max(axis=1)

    return _result(design, motors, dth_w, th, th0, at_stop, f, arm, k, cuffs, rho, residual, it)


def _held(f: np.ndarray, th: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """(held at the lower stop, at the upper stop): joints within STOP_GAP_RAD of a stop whose
    net torque presses them against it."""
    return (th - lo < STOP_GAP_RAD) & (f > 0), (hi - th < STOP_GAP_RAD) & (f < 0)


def _projected(f: np.ndarray, th: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The net torques with those of joints pressed against their stop set to 0."""
    at_lo, at_hi = _held(f, th, lo, hi)
    return np.where(at_lo | at_hi, 0.0, f)


def _subset(arm: WearerArm, idx: np.ndarray) -> WearerArm:
    return WearerArm(arm.points[idx], arm.centre[idx], arm.elbow[idx], arm.flex_axis[idx],
                [(p[idx], m) for p, m in arm.loads])  # fmt: skip


def _newton_step(design, th, arm, k, cuffs, rho, tau_motor, device, f, r, mu) -> np.ndarray:
    """A step on the joints not held by a stop: implicit Euler on the gradient flow
    dth/dt = -grad E with time step 1 / (mu scale), i.e. (H + mu scale I) step = -grad E, H the
    Hessian of E (the springs' and the device's weight by central differences, the cuffs' by
    Gauss-Newton until mu < MU_EXACT, then exact) shifted to be positive definite where the
    energy is not convex. ``mu`` (n,) large: the device follows the flow a released, damped
    device takes; mu -> 0: Newton's method."""
    n = len(th)
    shifts = np.concatenate([np.eye(6), -np.eye(6)]) * STEP_RAD
    big = (th[None] + shifts[:, None, :]).reshape(12 * n, 6)
    fb = _joint_forces(design, big, device).reshape(12, n, 6)
    hess = np.transpose((fb[:6] - fb[6:]) / (2 * STEP_RAD), (1, 2, 0))  # (n, 6, 6)
    # the cuffs' part: Gauss-Newton, sum k J^T J, on the way (the term in the stretch times the
    # points' curvature left out: stretches are millimetres on levers of decimetres); the exact
    # Hessian (central differences of the cuffs' forces) once the steps have become Newton's
    gn = mu > MU_EXACT
    jac = _points_jacobian(design, th, cuffs, rho)[1]
    hess[gn] += np.einsum("j,njci,njcl->nil", k, jac[gn], jac[gn])
    if not gn.all():
        ex = np.flatnonzero(~gn)
        m = len(ex)
        big = (th[ex][None] + shifts[:, None, :]).reshape(12 * m, 6)
        rep = np.broadcast_to(ex, (12, m)).reshape(-1)
        pts, jb = _points_jacobian(design, big, cuffs, rho)
        fc = np.einsum("j,njc,njci->ni", k, pts - arm.points[rep], jb).reshape(12, m, 6)
        hess[ex] += np.transpose((fc[:6] - fc[6:]) / (2 * STEP_RAD), (1, 2, 0))
    hess = 0.5 * (hess + np.swapaxes(hess, 1, 2))
    active = ~((r == 0.0) & (f != 0.0))
    mask = active[:, :, None] & active[:, None, :]
    a = np.where(mask, hess, 0.0) + np.where(active, 0.0, 1.0)[:, :, None] * np.eye(6)
    low = np.linalg.eigvalsh(a)[:, 0]
    scale = np.abs(a).max(axis=(1, 2))
    shift = np.where(low < 1e-6 * scale, 1e-3 * scale - low, 0.0) + mu * scale
    step = np.linalg.solve(a + shift[:, None, None] * np.eye(6), -r[..., None])[..., 0]
    largest = np.abs(step).max(axis=1, keepdims=True)
    return step * np.minimum(1.0, MAX_STEP_RAD / np.maximum(largest, 1e-300))


def _result(design, motors, dth_w, th, th0, at_stop, f, arm, k, cuffs, rho, residual, it):
    kin = forward(design, th)
    p_dev = _points_jacobian(design, th, cuffs, rho, np.zeros((len(th), 3)))[0]
    f_dev = -k[None, :, None] * (p_dev - arm.points)  # on the device, per spring point
    f_arm = -f_dev
    n = len(th)
    cuff_force = f_dev.reshape(n, 2, 3, 3).sum(axis=2)
    centres = p_dev[:, [0, 3]]
    arms = p_dev.reshape(n, 2, 3, 3) - centres[:, :, None, :]
    couple = np.cross(arms, f_dev.reshape(n, 2, 3, 3)).sum(axis=2)
    shoulder_m, elbow_m = wearer_moments(design, arm, f_arm)
    return Equilibrium(
        motors=motors,
        dtheta_wearer=dth_w,
        dtheta=th - th0,
        at_stop=at_stop,
        stop_torque_nm=np.where(at_stop, f, 0.0),
        centre_m=arm.centre,
        misalignment_m=arm.centre - kin.S,
        cuff_force_n=cuff_force,
        cuff_point_m=centres,
        cuff_couple_nm=couple,
        shoulder_nm=shoulder_m,
        elbow_nm=elbow_m,
        residual_nm=residual,
        iterations=it,
    )


def wearer_moments(design: Design, arm: WearerArm, f_arm: np.ndarray | None):
    """(shoulder (N, 3), elbow (N,)) N*m the muscles supply: minus the moments about G of
    gravity on the arm's segments and payload and of the cuffs' forces ``f_arm`` (N, 6, 3) on
    the arm's points (None: no device); the elbow's about the flexion axis, forearm side."""
    gravity = np.array([0.0, 0.0, -G])
    m_sh = np.zeros_like(arm.centre)
    m_el = np.zeros_like(arm.centre)
    for i, (point, mass) in enumerate(arm.loads):
        torque = np.cross(point - arm.centre, mass * gravity)
        m_sh += torque
        if i > 0:  # the forearm and the payload
            m_el += np.cross(point - arm.elbow, mass * gravity)
    if f_arm is not None:
        m_sh += np.cross(arm.points - arm.centre[:, None], f_arm).sum(axis=1)
        m_el += np.cross(arm.points[:, 3:] - arm.elbow[:, None], f_arm[:, 3:]).sum(axis=1)
    return -m_sh, -np.einsum("ni,ni->n", m_el, arm.flex_axis)


def unassisted(design: Design, dtheta_rad, fitted: str = "initial"):
    """(shoulder (N, 3), elbow (N,)) N*m the muscles supply with no device, about G."""
    th = theta_rad(design, within_limits(design, as_batch(dtheta_rad)))
    k, rho = cuff_springs(Cuffs(), TORSION_NM_PER_DEG)
    return wearer_moments(design, wearer_arm(design, th, Cuffs(), rho, fitted), None)
