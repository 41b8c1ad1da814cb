"""The model's geometry that app.wearer.muscles.model reads: the shoulder's chain (the humerus's
orientation in the torso for any coordinates, all poses at once, and the coordinates that give a
wearer's orientation) and the muscles' paths (their pull on the arm where they cross the
glenohumeral joint). SI (m, rad). Plain arrays in and out: the model module holds the state."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_IK_TOL_RAD = 1e-11
_IK_ITER = 30


def chain_of(m, torso: int, humerus: int, basis: np.ndarray) -> tuple:
    """The humerus's orientation in the torso as MuJoCo composes it: per body from the torso's
    child down to the humerus, its fixed rotation (body_quat) then its hinges' rotations about
    their axes, in order (successive fixed rotations merged). Returns ((R, None) or (None,
    hinge), ...) with R (3, 3) and hinge (axis (3,), K, K @ K (the axis's cross-product matrix
    and its square), d angle / d q4 (4,) from ``basis`` (nv, 4))."""
    import mujoco

    bodies = []
    b = humerus
    while b != torso:
        bodies.append(b)
        b = m.body_parentid[b]
    steps: list = []
    fixed = np.eye(3)
    for b in reversed(bodies):
        r = np.zeros(9)
        mujoco.mju_quat2Mat(r, m.body_quat[b])
        fixed = fixed @ r.reshape(3, 3)
        for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]):
            if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
                raise ValueError(f"muscles: joint {j} on the shoulder's chain is no hinge")
            axis = m.jnt_axis[j].copy()
            k = np.array(
                [[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]]
            )
            steps += [(fixed, None), (None, (axis, k, k @ k, basis[m.jnt_dofadr[j]].copy()))]
            fixed = np.eye(3)
    steps.append((fixed, None))
    return tuple(steps)


def humerus_in_torso(chain: tuple, q4: np.ndarray, jacobian: bool = False):
    """The model's humerus orientation in its torso (N, 3, 3) at coordinates ``q4`` (N, 4):
    the ``chain`` of :func:`chain_of` (hinge angles from the model's qpos0 = 0), all poses at
    once (tests check it against MuJoCo's). ``jacobian``: also d omega / d q4[:3] (N, 3, 3),
    the humerus's angular velocity in the torso per shoulder coordinate."""
    n = len(q4)
    out = np.broadcast_to(np.eye(3), (n, 3, 3))
    jac = np.zeros((n, 3, 3)) if jacobian else None
    for fixed, hinge in chain:
        if hinge is None:
            out = out @ fixed
            continue
        axis, k, k2, rate = hinge
        if jac is not None:
            jac += (out @ axis)[:, :, None] * rate[None, None, :3]
        angle = q4 @ rate
        s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
        out = out @ (np.eye(3) + s * k + (1.0 - c) * k2)
    return (out, jac) if jacobian else out


def _rot_to_vec(r: np.ndarray) -> np.ndarray:
    """Rotation vectors (N, 3) (axis x angle) of rotation matrices ``r`` (N, 3, 3), angles
    below pi."""
    c = np.clip((np.trace(r, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(c)
    w = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], 1)
    s = np.sin(angle)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(angle < 1e-8, 0.5, angle / (2.0 * s))
    return w * f[:, None]


def coordinates(chain: tuple, r_ht: np.ndarray, start: np.ndarray) -> np.ndarray:
    """The model's four coordinates (N, 4) rad for humerus orientations ``r_ht`` (N, 3, 3)
    (ISB, thorax axes) and the direct reading ``start`` (N, 4) (plane, elevation,
    plane + axial, elbow flexion): Gauss-Newton on the three shoulder coordinates, all poses
    at once, the chain's own Jacobian, until the orientation is matched to
    _IK_TOL_RAD."""
    q = start.astype(float).copy()
    for _ in range(_IK_ITER):
        now, jac = humerus_in_torso(chain, q, jacobian=True)
        err = _rot_to_vec(r_ht @ np.swapaxes(now, 1, 2))
        todo = np.abs(err).max(axis=1) >= _IK_TOL_RAD
        if not todo.any():
            break
        jac = jac[todo]
        # Levenberg-Marquardt with a damping that vanishes with the error (Yamashita &
        # Fukushima): where the arm hangs the orientation fixes no plane of elevation, and the
        # damping keeps the plane near the start there
        jt = np.swapaxes(jac, 1, 2)
        mu = 1e-4 * np.linalg.norm(err[todo], axis=1)[:, None, None] * np.eye(3)
        step = np.linalg.solve(jt @ jac + mu, jt @ err[todo][..., None])[..., 0]
        q[todo, :3] += step
        if np.abs(step).max() < 1e-13:
            break
    q[:, 0] = (q[:, 0] + np.pi) % (2 * np.pi) - np.pi
    return q


def carried_bodies(m, root: int) -> np.ndarray:
    out = np.zeros(m.nbody, dtype=bool)
    out[root] = True
    for b in range(root + 1, m.nbody):  # MuJoCo orders bodies parents first
        out[b] = out[m.body_parentid[b]]
    return out


@dataclass(frozen=True)
class Paths:
    """What reading the muscles' paths needs, fixed by the model: per muscle the carried flag
    (on the humerus or below) of each site of its tendon's path in order, flattened
    (``site_carried``, muscle j's from ``site_offset[j]``), and each geom's carried flag."""

    site_carried: np.ndarray
    site_offset: np.ndarray
    geom_carried: np.ndarray


def paths_of(m, tendons: np.ndarray, distal: np.ndarray) -> Paths:
    import mujoco

    flags: list[bool] = []
    offsets: list[int] = []
    for t in tendons:
        offsets.append(len(flags))
        for w in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t]):
            kind, oid = int(m.wrap_type[w]), int(m.wrap_objid[w])
            if kind == mujoco.mjtWrap.mjWRAP_PULLEY:
                raise ValueError(f"muscles: tendon {t} has a pulley (not handled)")
            if kind == mujoco.mjtWrap.mjWRAP_SITE:
                flags.append(bool(distal[m.site_bodyid[oid]]))
    return Paths(np.array(flags, dtype=bool), np.array(offsets), distal[m.geom_bodyid].astype(bool))


def head_pull(d, tendons: np.ndarray, paths: Paths) -> np.ndarray:
    """dL_j/dx (3, m) for a translation x (world axes) of the humerus and all it carries, from
    each tendon's path at the pose (mj_tendon done): minus the sum, over the path's segments
    from a point on the trunk or girdle to one on the arm, of the unit vector from the arm's
    point to the other (a muscle pulls the arm along it). The path's points are its sites (in
    order) and, where it wraps a geom, the two tangent points on it. tests check it against
    finite differences of the tendon lengths with the humeral head moved."""
    starts, lens = d.ten_wrapadr[tendons], d.ten_wrapnum[tendons]
    first = np.cumsum(lens) - lens  # each muscle's first point in the gathered list
    owner = np.repeat(np.arange(len(lens)), lens)
    idx = np.repeat(starts - first, lens) + np.arange(lens.sum())
    pts = d.wrap_xpos.reshape(-1, 3)[idx]
    obj = d.wrap_obj.reshape(-1)[idx]
    site = obj == -1
    count = np.cumsum(site)
    rank = count - 1 - np.repeat(count[first] - site[first], lens)  # the site's, in its muscle
    at = np.minimum(paths.site_offset[owner] + rank, len(paths.site_carried) - 1)
    carried = np.where(site, paths.site_carried[at], paths.geom_carried[np.maximum(obj, 0)])
    cross = np.flatnonzero((owner[:-1] == owner[1:]) & (carried[:-1] != carried[1:]))
    u = pts[cross + 1] - pts[cross]  # from point i to i + 1
    u *= np.where(carried[cross], 1.0, -1.0)[:, None]  # from the arm's point to the other
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    out = np.zeros((len(lens), 3))
    np.add.at(out, owner[cross], -u)
    return out.T
