"""The compiled kernel (numba). Imported lazily by ``app.model.kernel``; never import it
directly: ``app.model.kernel`` chooses between it and the numpy route.

It states no formula of its own: the pose loops below call the model's terms
(app.model.terms.pose, with the spring law of app.springs.law), compiled by numba and inlined,
on the parameter vectors of app.model.params. What it adds is the loop structure and a sine.

Why a sine of its own: numba calls the C library's scalar sin and cos, which LLVM cannot
vectorise (llvmlite's wheels ship without Intel SVML). ``_sincos`` below is the fdlibm
kernel (Cody-Waite reduction by pi/2 in two parts, then the degree-13/14 polynomials of
fdlibm's __kernel_sin/__kernel_cos, quadrant chosen by selects): branch-free, so the pose
loop vectorises. Accurate to about 1 ulp for the angles of a joint (|th| < 1e5 rad); tested
against np.sin/np.cos.

numba's on-disk cache is keyed on this file and on the closure variables of each cached
function, not on the modules whose functions it inlines. The kernels are therefore built by
``_build(stamp)``, ``stamp`` a hash of app/model/terms.py and app/springs/law.py: an edit
there recompiles them instead of loading a stale kernel.
"""

from __future__ import annotations

import hashlib
import inspect
import math
from typing import Any

import numba as nb
import numpy as np
from numba import prange
from numba.extending import register_jitable
from numba.np.unsafe.ndarray import to_fixed_tuple

from app.model import terms
from app.springs import law

N_PARAMS = terms.N_PARAMS
# fdlibm s_sin.c / k_sin.c / k_cos.c (Sun Microsystems, freely redistributable)
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2
_PIO2_1T = 6.07710050650619224932e-11  # pi/2 - _PIO2_1
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11

_JIT: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}


@nb.njit(inline="always", **_JIT)
def _sincos(x: float) -> tuple[float, float]:
    kf = math.floor(x * _TWO_OVER_PI + 0.5)
    r = (x - kf * _PIO2_1) - kf * _PIO2_1T
    z = r * r
    sr = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    cr = 1.0 - (0.5 * z - z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6))))))
    q = np.int64(kf) & 3
    s = cr if (q & 1) else sr
    c = sr if (q & 1) else cr
    s = -s if (q & 2) else s
    c = -c if ((q + 1) & 2) else c
    return s, c


@nb.njit(**_JIT)
def sincos_array(x: np.ndarray, s: np.ndarray, c: np.ndarray) -> None:
    """sin and cos of a 1-D array through the kernel's own routine (for the tests)."""
    for i in range(x.shape[0]):
        s[i], c[i] = _sincos(x[i])


# The terms and the spring law become callable from compiled code, inlined, under their own
# names (numba's register_jitable: the functions stay the plain ones numpy calls).
_TERMS = (law.arm_r1, law.arm_hinge, law.length, law.taut, law.tension, law.torque,
          terms.arm_holding, terms.device_holding, terms.spring, terms.holding, terms.balanced,
          terms.pose)  # fmt: skip
for _f in _TERMS:
    register_jitable(inline="always", **_JIT)(_f)
_pose, _tension = terms.pose, law.tension
_SOURCES = "".join(inspect.getsource(m) for m in (terms, law))
STAMP = int(hashlib.sha256(_SOURCES.encode()).hexdigest()[:15], 16)

_BLOCK = 1024  # rows per block of the pose loop (its temporaries stay in the caches)
# Pose table rows: the sines and cosines of th1..th5, in the argument order of terms.pose
N_TABLE = 10
R1, R4, R5 = terms.SPRING_BLOCKS


@nb.njit(inline="always", **_JIT)
def _rows(p, theta0, dtheta, hold, spring, bal, lo, hi):
    # Structure of arrays inside the block, so that each loop below vectorises: the sines
    # and cosines first (one joint at a time, contiguous: a strided read keeps the sine loop
    # scalar), then the terms, then the copy to (N, 6) rows.
    m = hi - lo
    th = np.empty((5, m))  # th = th0 + dth, one contiguous row per joint
    for k in range(m):
        for j in range(5):
            th[j, k] = theta0[j + 1] + dtheta[lo + k, j + 1]
    sc = np.empty((N_TABLE, m))
    for j in range(5):
        tj, sj, cj = th[j], sc[2 * j], sc[2 * j + 1]
        for k in range(m):
            sj[k], cj[k] = _sincos(tj[k])
    # the parameters as a tuple of local scalars: loads from p inside the loop would have to
    # be re-done after every store (p could alias out), which stops LLVM from vectorising
    # an intrinsic: numba passes the typing context, which its stubs count as an argument
    q: tuple[float, ...] = to_fixed_tuple(p, N_PARAMS)  # type: ignore[call-arg]
    out = np.empty((8, m))  # 8 rows: more store streams and LLVM stops vectorising
    for k in range(m):
        r = _pose(q, sc[0, k], sc[1, k], sc[2, k], sc[3, k], sc[4, k], sc[5, k], sc[6, k],
                  sc[7, k], sc[8, k], sc[9, k])  # fmt: skip
        out[0, k], out[1, k], out[2, k], out[3, k], out[4, k] = r[0], r[1], r[2], r[3], r[4]
        out[5, k], out[6, k], out[7, k] = r[5], r[6], r[7]
    for k in range(m):
        i = lo + k
        hold[i, 0] = 0.0
        bal[i, 0] = 0.0
        hold[i, 1], hold[i, 2], hold[i, 3] = out[0, k], out[1, k], out[2, k]
        hold[i, 4], hold[i, 5] = out[3, k], out[4, k]
        spring[i, 0], spring[i, 1], spring[i, 2] = out[5, k], out[6, k], out[7, k]
        bal[i, 1] = terms.balanced(out[0, k], out[5, k])
        bal[i, 2] = out[1, k]
        bal[i, 3] = out[2, k]
        bal[i, 4] = terms.balanced(out[3, k], out[6, k])
        bal[i, 5] = terms.balanced(out[4, k], out[7, k])


@nb.njit(inline="always", **_JIT)
def _candidate(P, table, bounds, hold_max, bal_max, force_max, stretch_min, ci):
    q: tuple[float, ...] = to_fixed_tuple(P[ci], N_PARAMS)  # type: ignore[call-arg]
    k1, k4, k5 = q[R1 + terms.K], q[R4 + terms.K], q[R5 + terms.K]
    z1, z4, z5 = q[R1 + terms.D0], q[R4 + terms.D0], q[R5 + terms.D0]
    x1, x4, x5 = q[R1 + terms.SLACK], q[R4 + terms.SLACK], q[R5 + terms.SLACK]
    for seg in range(bounds.shape[0] - 1):
        h1 = h2 = h3 = h4 = h5 = b1 = b4 = b5 = 0.0
        f1 = f4 = f5 = -np.inf
        e1 = e4 = e5 = np.inf
        for i in range(bounds[seg], bounds[seg + 1]):
            r = _pose(q, table[0, i], table[1, i], table[2, i], table[3, i], table[4, i],
                      table[5, i], table[6, i], table[7, i], table[8, i],
                      table[9, i])  # fmt: skip
            h1, h2, h3 = max(h1, abs(r[0])), max(h2, abs(r[1])), max(h3, abs(r[2]))
            h4, h5 = max(h4, abs(r[3])), max(h5, abs(r[4]))
            b1, b4, b5 = max(b1, abs(r[8])), max(b4, abs(r[9])), max(b5, abs(r[10]))
            d1, d4, d5 = r[11], r[12], r[13]
            f1 = max(f1, _tension(k1, z1, x1, d1))
            f4 = max(f4, _tension(k4, z4, x4, d4))
            f5 = max(f5, _tension(k5, z5, x5, d5))
            e1, e4, e5 = min(e1, d1 - z1), min(e4, d4 - z4), min(e5, d5 - z5)
        hold_max[ci, seg, 0] = bal_max[ci, seg, 0] = 0.0
        hold_max[ci, seg, 1], hold_max[ci, seg, 2], hold_max[ci, seg, 3] = h1, h2, h3
        hold_max[ci, seg, 4], hold_max[ci, seg, 5] = h4, h5
        bal_max[ci, seg, 1], bal_max[ci, seg, 2], bal_max[ci, seg, 3] = b1, h2, h3
        bal_max[ci, seg, 4], bal_max[ci, seg, 5] = b4, b5
        force_max[ci, seg, 0], force_max[ci, seg, 1], force_max[ci, seg, 2] = f1, f4, f5
        stretch_min[ci, seg, 0], stretch_min[ci, seg, 1], stretch_min[ci, seg, 2] = e1, e4, e5


def _build(stamp: int):
    """The cached kernels, closures over ``stamp`` alone (see the module docstring: a closure
    over a compiled function would make the cache's key differ in every process)."""

    @nb.njit(**_JIT)
    def torques_serial(p, theta0, dtheta, hold, spring, bal):
        """Holding (N, 6), spring (N, 3) and balanced (N, 6) torques, N*m, at theta0 (6,) +
        dtheta (N, 6), rad, in one pass."""
        if stamp < 0:  # never: ties the cache to the terms' sources
            return
        n = dtheta.shape[0]
        for lo in range(0, n, _BLOCK):
            _rows(p, theta0, dtheta, hold, spring, bal, lo, min(lo + _BLOCK, n))

    @nb.njit(**_JIT)
    def pose_table(theta0, dtheta, table):
        """The pose table (N_TABLE, N) of theta0 (6,) + dtheta (N, 6), rad."""
        if stamp < 0:
            return
        for i in range(dtheta.shape[0]):
            for j in range(5):
                table[2 * j, i], table[2 * j + 1, i] = _sincos(theta0[j + 1] + dtheta[i, j + 1])

    @nb.njit(**_JIT)
    def peaks_serial(P, table, bounds, hold_max, bal_max, force_max, stretch_min):
        """Per candidate (rows of P) and task segment: max |holding|, max |balanced| (N*m),
        max spring force (N) and min stretch d - d0 (m), over the poses of the pose table."""
        if stamp < 0:
            return
        for ci in range(P.shape[0]):
            _candidate(P, table, bounds, hold_max, bal_max, force_max, stretch_min, ci)

    @nb.njit(parallel=True, **_JIT)
    def peaks_parallel(P, table, bounds, hold_max, bal_max, force_max, stretch_min):
        """As peaks_serial, candidates spread over numba's threads."""
        if stamp < 0:
            return
        for ci in prange(P.shape[0]):
            _candidate(P, table, bounds, hold_max, bal_max, force_max, stretch_min, ci)

    return torques_serial, pose_table, peaks_serial, peaks_parallel


torques_serial, pose_table, peaks_serial, peaks_parallel = _build(STAMP)
