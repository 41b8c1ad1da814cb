"""Inverse dynamics of the whole-load chain by a batched recursive Newton-Euler algorithm (SI).

The chain is the kinematic tree of ``app.model.tree`` (the one the URDF is written from): its
links' inertials (arm segments, the device's links and motors, a payload) and its revolute
joints, the parallelograms' auxiliary links and couplers as mimic joints of R1 and R4. It is read
once per design (:func:`chain`) into plain arrays, one row per moving body:

- every link fixed to a moving body (a fixed joint) is merged into that body's inertia;
- each body's *working frame* is its link frame turned by a constant rotation P that carries the
  joint axis onto z, so the joint turns about z: Rz(q), two products per vector;
- the constant rotation from the parent's working frame to the joint's (``rotation``) folds
  into the joint angle when it is itself a turn about z (``angle``): true of every joint here;
- a massless body without children is dropped (the paper's device links weigh nothing).

Joint i turns by q_i = m_i q[s_i] + angle_i (its source joint s_i in R0..R5 and multiplier m_i:
1 for an actuated joint, the mimic multiplier for the others), and its torque counts m_i times
into tau[s_i]: the generalized force of the six actuated joints, as Pinocchio's mimic model
gives it (tests/test_rnea.py checks both against each other).

The recursion (Luh, Walker and Paul's, in body coordinates; accelerations are the classical
ones of each body's origin, which lies on its joint axis):

    forward   w = Rz^T K^T w_p + z qd,  dw = Rz^T K^T dw_p + (Rz^T K^T w_p) x z qd + z qdd,
              a = Rz^T K^T (a_p + dw_p x r + w_p x (w_p x r))
    body      f = m a + dw x h + w x (w x h),   n = I_o dw + w x (I_o w) + h x a
    backward  tau_i = n_z;  f_p += K Rz f,  n_p += K Rz n + r x (K Rz f)

with h = m c the first moment and I_o the inertia about the body's origin. Gravity enters as
an upward acceleration G of the fixed root (off by default: the statics gives gravity).

Two routes compute it: numpy over blocks of poses (:func:`inverse_dynamics_numpy`, the
reference) and, when numba is installed, a compiled loop over poses on all cores
(``app.model._rnea_jit``), chosen as ``app.model.kernel`` chooses its kernel.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from app.core.errors import InputError
from app.core.joints import JOINTS
from app.core.units import G
from app.design.design import Design
from app.model import kernel

# poses per numpy block: large enough to amortise numpy's per-call cost, small enough that each
# body's arrays stay in the caches
_BLOCK = 2048
_PRUNE_TOL = 0.0  # a body counts as massless only when everything about it is exactly zero


@dataclass(frozen=True)
class Chain:
    """The whole-load chain of one design, one row per moving body, parents before children.

    parent: (B,) index of the parent body, -1 for the fixed root (the URDF's ``world``).
    offset: (B, 3) m, the joint's origin in the parent's working frame.
    rotation: (B, 3, 3) constant rotation K from the parent's working frame to the joint's
        frame before it turns (identity where ``plain``).
    plain: (B,) bool, K is the identity (folded into ``angle``).
    source: (B,) which of R0..R5 drives the joint; multiplier: (B,); angle: (B,) rad.
    mass: (B,) kg; first_moment: (B, 3) kg*m (m c); inertia: (B, 3, 3) kg*m^2 about the
        body's origin, all in the body's working frame.
    names: (B,) the URDF joint that moves each body.
    """

    parent: np.ndarray
    offset: np.ndarray
    rotation: np.ndarray
    plain: np.ndarray
    source: np.ndarray
    multiplier: np.ndarray
    angle: np.ndarray
    mass: np.ndarray
    first_moment: np.ndarray
    inertia: np.ndarray
    names: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.parent)


def _rpy(rpy) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y),
                              math.sin(y))  # fmt: skip
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])  # fmt: skip


def _onto_z(u: np.ndarray) -> np.ndarray:
    """A rotation P with P e_z = u (u a unit vector): a cyclic permutation for a coordinate
    axis, so that P introduces no rounding."""
    for k in range(3):
        e = np.zeros(3)
        e[k] = 1.0
        if np.array_equal(u, e):
            return np.roll(np.eye(3), k + 1, axis=0)  # columns e_{k+1}, e_{k+2}, e_k
    # any other axis: complete u to a right-handed orthonormal basis (x, y, u)
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, u)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(u, x), u])


def _z_turn(K: np.ndarray) -> float | None:
    """The angle phi if K = Rz(phi) exactly up to rounding, else None."""
    off_axis = max(np.abs(K[2, :2]).max(), np.abs(K[:2, 2]).max())
    if abs(K[2, 2] - 1.0) > 1e-14 or off_axis > 1e-14:
        return None
    return math.atan2(K[1, 0], K[0, 0])


def chain_from_tree(links, joints) -> Chain:
    """Read ``app.model.tree.build_tree``'s links and joints into a :class:`Chain`."""
    children: dict[str, list] = {}
    for joint in joints:
        children.setdefault(joint.parent, []).append(joint)
    child_links = {j.child for j in joints}
    roots = [link.name for link in links if link.name not in child_links]
    if len(roots) != 1:
        raise ValueError(f"the tree has {len(roots)} roots ({roots}): expected one")
    inertial = {link.name: link.inertial for link in links}
    bodies: list[dict] = []
    placed: dict[str, tuple[int, np.ndarray]] = {}  # link -> (body, 4x4 pose in its frame)
    stack = [(roots[0], -1, np.eye(4))]
    while stack:
        name, body, pose = stack.pop(0)
        placed[name] = (body, pose)
        for joint in children.get(name, []):
            step = np.eye(4)
            step[:3, :3] = _rpy(joint.rpy)
            step[:3, 3] = joint.xyz
            C = pose @ step
            if joint.kind == "fixed":
                stack.append((joint.child, body, C))
                continue
            if joint.kind not in ("revolute", "continuous"):
                raise ValueError(f"joint {joint.name}: kind {joint.kind!r} is not supported")
            u = np.asarray(joint.axis, dtype=float)
            u = u / np.linalg.norm(u)
            P = _onto_z(u)
            K = C[:3, :3] @ P
            phi = _z_turn(K)
            if joint.mimic is not None:
                src_name, mult = joint.mimic[0], float(joint.mimic[1])
                offset = float(joint.mimic[2]) if len(joint.mimic) > 2 else 0.0
            else:
                src_name, mult, offset = joint.name, 1.0, 0.0
            if src_name not in JOINTS:
                raise ValueError(f"joint {joint.name} is driven by {src_name}, not one of {JOINTS}")
            bodies.append({
                "name": joint.name,
                "parent": body,
                "offset": C[:3, 3].copy(),
                "rotation": np.eye(3) if phi is not None else K,
                "plain": phi is not None,
                "source": JOINTS.index(src_name),
                "multiplier": mult,
                "angle": (phi or 0.0) + offset,
                "mass": 0.0,
                "h": np.zeros(3),
                "I": np.zeros((3, 3)),
            })  # fmt: skip
            child_pose = np.eye(4)
            child_pose[:3, :3] = P.T  # the link frame in the body's working frame
            stack.append((joint.child, len(bodies) - 1, child_pose))
    for name, (body, pose) in placed.items():
        if body < 0 or inertial.get(name) is None:
            continue  # links fixed to the world do not move
        mass, com, diag = inertial[name]
        R = pose[:3, :3]
        c = R @ np.asarray(com, dtype=float) + pose[:3, 3]
        b = bodies[body]
        b["mass"] += mass
        b["h"] += mass * c
        b["I"] += R @ np.diag(diag) @ R.T + mass * (c @ c * np.eye(3) - np.outer(c, c))
    return _pack(_prune(bodies))


def _prune(bodies: list[dict]) -> list[dict]:
    """Drop massless bodies without children (repeatedly), renumbering the parents."""
    keep = list(range(len(bodies)))
    while True:
        parents = {bodies[i]["parent"] for i in keep}
        empty = [i for i in keep if i not in parents and bodies[i]["mass"] <= _PRUNE_TOL
                 and not np.any(bodies[i]["I"])]  # fmt: skip
        if not empty:
            break
        keep = [i for i in keep if i not in empty]
    index = {old: new for new, old in enumerate(keep)}
    out = []
    for i in keep:
        b = dict(bodies[i])
        b["parent"] = index[b["parent"]] if b["parent"] >= 0 else -1
        out.append(b)
    return out


def _pack(bodies: list[dict]) -> Chain:
    if not bodies:
        raise ValueError("the tree has no moving body with mass")

    def arr(key, dtype=float):
        return np.array([b[key] for b in bodies], dtype=dtype)

    return Chain(
        parent=arr("parent", np.int64),
        offset=arr("offset"),
        rotation=arr("rotation"),
        plain=arr("plain", bool),
        source=arr("source", np.int64),
        multiplier=arr("multiplier"),
        angle=arr("angle"),
        mass=arr("mass"),
        first_moment=arr("h"),
        inertia=arr("I"),
        names=tuple(b["name"] for b in bodies),
    )


@lru_cache(maxsize=16)
def chain(design: Design) -> Chain:
    """The :class:`Chain` of ``design`` (read from its tree once per design)."""
    from app.model.tree import build_tree  # the tree's geometry and inertials (not its limits)

    return chain_from_tree(*build_tree(design))


# ---- numpy route -------------------------------------------------------------------------------
def _cross(a, b):
    """a x b for 3-tuples of arrays (or floats)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _cross_const(a, r):
    """a x r for a 3-tuple of arrays and a constant (3,) r, skipping r's zero components."""
    out = []
    for j, k in ((1, 2), (2, 0), (0, 1)):  # (a x r)_i = a_j r_k - a_k r_j, i = 0, 1, 2
        term = 0.0
        if r[k] != 0.0:
            term = a[j] * r[k]
        if r[j] != 0.0:
            term = term - a[k] * r[j]
        out.append(term)
    return tuple(out)


def _matvec(M, v):
    """M v for a constant (3, 3) M and a 3-tuple v."""
    return tuple(M[i, 0] * v[0] + M[i, 1] * v[1] + M[i, 2] * v[2] for i in range(3))


def _block(ch: Chain, q, qd, qdd, a_root: np.ndarray, out: np.ndarray) -> None:
    """One block of poses: q, qd, qdd (n, 6) -> out (n, 6), N*m."""
    n = q.shape[0]
    nb = len(ch)
    # per body, set by the forward pass: (cos, sin), w, dw, a, f, n (3 components, each (n,))
    empty: list[Any] = [None] * nb
    cs, w, dw, acc, force, moment = (list(empty) for _ in range(6))
    zero = np.zeros(n)
    for i in range(nb):
        s_, m_ = ch.source[i], ch.multiplier[i]
        th = q[:, s_] * m_ + ch.angle[i] if m_ != 1.0 else q[:, s_] + ch.angle[i]
        c, s = np.cos(th), np.sin(th)
        cs[i] = (c, s)
        v = qd[:, s_] * m_
        dv = qdd[:, s_] * m_
        p = ch.parent[i]
        if p < 0:  # the root is still: only gravity, a constant
            a0 = ch.rotation[i].T @ a_root
            wx = wy = zero
            w_z = v
            dwp = (0.0, 0.0, 0.0)
            a_in = (a0[0] + zero, a0[1] + zero, a0[2] + zero)
        else:
            r = ch.offset[i]
            wp, dwp_, ap = w[p], dw[p], acc[p]
            ww = _cross(wp, _cross_const(wp, r))
            dr = _cross_const(dwp_, r)
            a_in = tuple(ap[k] + dr[k] + ww[k] for k in range(3))
            if not ch.plain[i]:
                Kt = ch.rotation[i].T
                wp, dwp_, a_in = _matvec(Kt, wp), _matvec(Kt, dwp_), _matvec(Kt, a_in)
            wx, wy, w_z = c * wp[0] + s * wp[1], c * wp[1] - s * wp[0], wp[2] + v
            dwp = (c * dwp_[0] + s * dwp_[1], c * dwp_[1] - s * dwp_[0], dwp_[2])
        a = (c * a_in[0] + s * a_in[1], c * a_in[1] - s * a_in[0], a_in[2])
        wi = (wx, wy, w_z)
        dwi = (dwp[0] + wy * v, dwp[1] - wx * v, dwp[2] + dv)
        w[i], dw[i], acc[i] = wi, dwi, a
        # the body's force and moment about its origin
        m, h, I = ch.mass[i], ch.first_moment[i], ch.inertia[i]
        dwh, wwh = _cross(dwi, h), _cross(wi, _cross(wi, h))
        f = tuple(m * a[k] + dwh[k] + wwh[k] for k in range(3))
        Iw = _matvec(I, wi)
        nI = _matvec(I, dwi)
        wIw = _cross(wi, Iw)
        ha = _cross(h, a)
        force[i] = list(f)
        moment[i] = [nI[k] + wIw[k] + ha[k] for k in range(3)]
    out[:] = 0.0
    for i in range(nb - 1, -1, -1):
        f, nn = force[i], moment[i]
        out[:, ch.source[i]] += ch.multiplier[i] * nn[2]
        p = ch.parent[i]
        if p < 0:
            continue
        c, s = cs[i]
        f = (c * f[0] - s * f[1], s * f[0] + c * f[1], f[2])
        nn = (c * nn[0] - s * nn[1], s * nn[0] + c * nn[1], nn[2])
        if not ch.plain[i]:
            f, nn = _matvec(ch.rotation[i], f), _matvec(ch.rotation[i], nn)
        rf = _cross_const(f, ch.offset[i])  # f x r = -(r x f)
        for k in range(3):
            force[p][k] = force[p][k] + f[k]
            moment[p][k] = moment[p][k] + nn[k] - rf[k]


def inverse_dynamics_numpy(
    design: Design,
    dtheta: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    gravity: bool = False,
) -> np.ndarray:
    """The numpy route to :func:`inverse_dynamics` (the reference the compiled one is tested
    against): blocks of poses, every body's quantities as contiguous component arrays."""
    ch = chain(design)
    n = dtheta.shape[0]
    out = np.empty((n, 6))
    a_root = np.array([0.0, 0.0, G if gravity else 0.0])
    for i in range(0, n, _BLOCK):
        j = min(i + _BLOCK, n)
        _block(ch, dtheta[i:j], velocity[i:j], acceleration[i:j], a_root, out[i:j])
    return out


def _checked(name: str, x, n: int | None) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 6 or (n is not None and arr.shape[0] != n):
        want = "(N, 6)" if n is None else f"({n}, 6) like dtheta"
        raise InputError(name, f"shape {arr.shape}", f"shape {want}")
    return arr


def inverse_dynamics(
    design: Design,
    dtheta: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    gravity: bool = False,
) -> np.ndarray:
    """Joint torques (N, 6) in N*m of R0..R5 at increments ``dtheta`` (rad), joint velocities
    (rad/s) and accelerations (rad/s^2), each (N, 6). Without gravity (the default) this is the
    inertial part M(q) a + C(q, v) v; with it, the whole torque (inertial + holding).

    Compiled (``app.model._rnea_jit``) when numba is installed and the batch is large, or numba
    is already loaded; else :func:`inverse_dynamics_numpy`. The two agree to rounding (tested).
    """
    dtheta = _checked("dtheta", dtheta, None)
    velocity = _checked("velocity", velocity, dtheta.shape[0])
    acceleration = _checked("acceleration", acceleration, dtheta.shape[0])
    fast = _compiled(design, dtheta, velocity, acceleration, gravity)
    if fast is not None:
        return fast
    return inverse_dynamics_numpy(design, dtheta, velocity, acceleration, gravity)


# ---- compiled route ----------------------------------------------------------------------------
_JIT_BLOCK = 64  # poses per structure-of-arrays block (scratch in L2; see app.model._rnea_jit)
# Large batches: chunks of poses handed to threads as they come free (the compiled loop releases
# the GIL). Not numba's parallel loop: that splits the range evenly between its threads, so on a
# shared machine the thread whose core is busy sets the time (on 2 loaded cores, slower than
# one thread).
_THREAD_CHUNK = 16_384
_PARALLEL_MIN_ROWS = 2 * _THREAD_CHUNK
_POOL: ThreadPoolExecutor | None = None
_STATE: dict[str, Any] = {}


def _args(ch: Chain, gravity: bool) -> tuple:
    a_root = np.array([0.0, 0.0, G if gravity else 0.0])
    return (ch.parent, ch.offset, ch.rotation, ch.plain, ch.source, ch.multiplier, ch.angle,
            ch.mass, ch.first_moment, ch.inertia, a_root)  # fmt: skip


def _jit():
    """The compiled module, or None (numba missing, refused by EXOPROTO_KERNEL=numpy, or failing
    its self-check against numpy)."""
    if "jit" not in _STATE:
        if kernel._mode() == "numpy":
            _STATE["jit"], _STATE["why"] = None, "numpy (EXOPROTO_KERNEL=numpy)"
        else:
            try:
                from app.model import _rnea_jit
            except ImportError as exc:
                _STATE["jit"], _STATE["why"] = None, f"numpy (numba unavailable: {exc})"
            else:
                try:
                    _self_check(_rnea_jit)
                except Exception as exc:  # a numba that cannot build it: numpy, said plainly
                    _STATE["jit"], _STATE["why"] = None, f"numpy (compiled RNEA failed: {exc!r})"
                else:
                    _STATE["jit"], _STATE["why"] = _rnea_jit, "numba"
    return _STATE["jit"]


def _self_check(jit) -> None:
    """Two poses of the paper's design, compiled against numpy (with gravity: every term)."""
    design = Design.paper()
    q = np.radians([[10.0, -15.0, -5.0, 15.0, -45.0, -100.0], [0.0, 5.0, 20.0, -30.0, 40.0, -10.0]])
    v, a = q[::-1] * 3.0, q * 7.0
    out = np.empty((2, 6))
    jit.rnea_serial(*_args(chain(design), True), q, v, a, out, _JIT_BLOCK)
    ref = inverse_dynamics_numpy(design, q, v, a, gravity=True)
    if not np.allclose(out, ref, rtol=1e-12, atol=1e-12):
        raise RuntimeError("compiled RNEA differs from the numpy reference")


def backend() -> str:
    """Which route large batches take, and why (loads numba if it can)."""
    _jit()
    return _STATE["why"]


def _compiled(design, dtheta, velocity, acceleration, gravity, any_size=False) -> np.ndarray | None:
    """The compiled route's answer, or None where numpy should run: numba missing or refused,
    or a batch smaller than app.model.kernel's LOAD_MIN_ROWS (the kernel's rule: loading numba
    costs about a second once a process; EXOPROTO_KERNEL=numba or ``any_size`` compiles any
    batch)."""
    n = dtheta.shape[0]
    small = kernel._mode() == "auto" and n < kernel.LOAD_MIN_ROWS and not any_size
    if not kernel.numba_allowed() or small:
        return None
    jit = _jit()
    if jit is None:
        return None
    args = _args(chain(design), gravity)
    q, v, a = (np.ascontiguousarray(x, dtype=float) for x in (dtheta, velocity, acceleration))
    out = np.empty((n, 6))

    def run(i: int) -> None:
        j = min(i + _THREAD_CHUNK, n)
        jit.rnea_serial(*args, q[i:j], v[i:j], a[i:j], out[i:j], _JIT_BLOCK)

    if n < _PARALLEL_MIN_ROWS or (os.cpu_count() or 1) == 1:
        jit.rnea_serial(*args, q, v, a, out, _JIT_BLOCK)
    else:
        list(_pool().map(run, range(0, n, _THREAD_CHUNK)))
    return out


def _pool() -> ThreadPoolExecutor:
    global _POOL
    if _POOL is None:
        _POOL = ThreadPoolExecutor(max_workers=min(4, os.cpu_count() or 1))
    return _POOL
