"""The compiled recursive Newton-Euler loop (numba). Imported lazily by ``app.model.rnea``; never
import it directly: ``app.model.rnea`` falls back to numpy when numba is missing.

The same recursion as ``app.model.rnea._block`` (see that module for the formulas and the chain's
arrays), over blocks of poses laid out as structures of arrays: for each body in turn, one loop
over the block's poses per step (its sines and cosines, its parent's motion carried to the
joint, the turn, the body's force and moment; then backwards, the force and moment carried to
the parent), every quantity a contiguous row of the block, so that the loops vectorise. The
sine and cosine are ``app.model._kernel_jit._sincos`` (fdlibm's, branch-free, ~1 ulp). Blocks
of 64 poses keep the scratch rows (17 per body) in a core's L2 cache, where the blocked loop runs
about twice as fast as one pose at a time; much larger blocks spill out of it and lose that.
Serial and nogil: app.model.rnea hands chunks of poses to threads. The numpy route stays the
reference the tests compare against.
"""

from __future__ import annotations

from typing import Any

import numba as nb
import numpy as np

from app.model._kernel_jit import _sincos

_JIT: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}
# scratch rows per body: c, s, w (3), dw (3), a (3), f (3), n (3); in T: the parent's w, dw, a
# carried to the joint (forward), the body's f, n carried to the parent (backward); in X: q, qd,
# qdd of the block transposed to one row per joint, and the torques accumulated
_C, _S, _W, _DW, _A, _F, _N, _WIDTH = 0, 1, 2, 5, 8, 11, 14, 17


@nb.njit(**_JIT)
def _block(
    parent,
    offset,
    rot,
    plain,
    source,
    mult,
    angle,
    mass,
    h,
    inertia,
    a_root,
    q,
    qd,
    qdd,
    out,
    lo,
    hi,
    S,
    T,
    X,
):
    m = hi - lo
    nbod = parent.shape[0]
    for k in range(m):
        for j in range(6):
            X[0, j, k] = q[lo + k, j]
            X[1, j, k] = qd[lo + k, j]
            X[2, j, k] = qdd[lo + k, j]
            X[3, j, k] = 0.0
    for i in range(nbod):
        j = source[i]
        mu = mult[i]
        ang = angle[i]
        p = parent[i]
        for k in range(m):
            s, c = _sincos(mu * X[0, j, k] + ang)
            S[i, _C, k] = c
            S[i, _S, k] = s
        if p < 0:
            for k in range(m):
                for r in range(6):
                    T[r, k] = 0.0
                T[6, k] = a_root[0]
                T[7, k] = a_root[1]
                T[8, k] = a_root[2]
        else:
            rx, ry, rz = offset[i, 0], offset[i, 1], offset[i, 2]
            for k in range(m):
                wpx, wpy, wpz = S[p, _W, k], S[p, _W + 1, k], S[p, _W + 2, k]
                dpx, dpy, dpz = S[p, _DW, k], S[p, _DW + 1, k], S[p, _DW + 2, k]
                t1 = wpy * rz - wpz * ry
                t2 = wpz * rx - wpx * rz
                t3 = wpx * ry - wpy * rx
                T[0, k] = wpx
                T[1, k] = wpy
                T[2, k] = wpz
                T[3, k] = dpx
                T[4, k] = dpy
                T[5, k] = dpz
                T[6, k] = S[p, _A, k] + (dpy * rz - dpz * ry) + (wpy * t3 - wpz * t2)
                T[7, k] = S[p, _A + 1, k] + (dpz * rx - dpx * rz) + (wpz * t1 - wpx * t3)
                T[8, k] = S[p, _A + 2, k] + (dpx * ry - dpy * rx) + (wpx * t2 - wpy * t1)
        if not plain[i]:
            K = rot[i]
            k00, k01, k02, k10, k11, k12, k20, k21, k22 = (
                K[0, 0],
                K[0, 1],
                K[0, 2],
                K[1, 0],
                K[1, 1],
                K[1, 2],
                K[2, 0],
                K[2, 1],
                K[2, 2],
            )
            for r in range(3):
                for k in range(m):
                    x, y, z = T[3 * r, k], T[3 * r + 1, k], T[3 * r + 2, k]
                    T[3 * r, k] = k00 * x + k10 * y + k20 * z
                    T[3 * r + 1, k] = k01 * x + k11 * y + k21 * z
                    T[3 * r + 2, k] = k02 * x + k12 * y + k22 * z
        hx, hy, hz = h[i, 0], h[i, 1], h[i, 2]
        M = mass[i]
        I00, I01, I02, I11, I12, I22 = (
            inertia[i, 0, 0],
            inertia[i, 0, 1],
            inertia[i, 0, 2],
            inertia[i, 1, 1],
            inertia[i, 1, 2],
            inertia[i, 2, 2],
        )
        for k in range(m):
            c = S[i, _C, k]
            s = S[i, _S, k]
            v = mu * X[1, j, k]
            dv = mu * X[2, j, k]
            wpx, wpy, wpz = T[0, k], T[1, k], T[2, k]
            dpx, dpy, dpz = T[3, k], T[4, k], T[5, k]
            ax, ay, az = T[6, k], T[7, k], T[8, k]
            wx = c * wpx + s * wpy
            wy = c * wpy - s * wpx
            wz = wpz + v
            dwx = c * dpx + s * dpy + wy * v
            dwy = c * dpy - s * dpx - wx * v
            dwz = dpz + dv
            aax = c * ax + s * ay
            aay = c * ay - s * ax
            aaz = az
            S[i, _W, k] = wx
            S[i, _W + 1, k] = wy
            S[i, _W + 2, k] = wz
            S[i, _DW, k] = dwx
            S[i, _DW + 1, k] = dwy
            S[i, _DW + 2, k] = dwz
            S[i, _A, k] = aax
            S[i, _A + 1, k] = aay
            S[i, _A + 2, k] = aaz
            u1 = wy * hz - wz * hy
            u2 = wz * hx - wx * hz
            u3 = wx * hy - wy * hx
            S[i, _F, k] = M * aax + (dwy * hz - dwz * hy) + (wy * u3 - wz * u2)
            S[i, _F + 1, k] = M * aay + (dwz * hx - dwx * hz) + (wz * u1 - wx * u3)
            S[i, _F + 2, k] = M * aaz + (dwx * hy - dwy * hx) + (wx * u2 - wy * u1)
            iwx = I00 * wx + I01 * wy + I02 * wz
            iwy = I01 * wx + I11 * wy + I12 * wz
            iwz = I02 * wx + I12 * wy + I22 * wz
            idx = I00 * dwx + I01 * dwy + I02 * dwz
            idy = I01 * dwx + I11 * dwy + I12 * dwz
            idz = I02 * dwx + I12 * dwy + I22 * dwz
            S[i, _N, k] = idx + (wy * iwz - wz * iwy) + (hy * aaz - hz * aay)
            S[i, _N + 1, k] = idy + (wz * iwx - wx * iwz) + (hz * aax - hx * aaz)
            S[i, _N + 2, k] = idz + (wx * iwy - wy * iwx) + (hx * aay - hy * aax)
    for i in range(nbod - 1, -1, -1):
        j = source[i]
        mu = mult[i]
        p = parent[i]
        for k in range(m):
            X[3, j, k] += mu * S[i, _N + 2, k]
        if p < 0:
            continue
        rx, ry, rz = offset[i, 0], offset[i, 1], offset[i, 2]
        for k in range(m):
            c, s = S[i, _C, k], S[i, _S, k]
            fx, fy = S[i, _F, k], S[i, _F + 1, k]
            nx, ny = S[i, _N, k], S[i, _N + 1, k]
            T[0, k] = c * fx - s * fy
            T[1, k] = s * fx + c * fy
            T[2, k] = S[i, _F + 2, k]
            T[3, k] = c * nx - s * ny
            T[4, k] = s * nx + c * ny
            T[5, k] = S[i, _N + 2, k]
        if not plain[i]:
            K = rot[i]
            k00, k01, k02, k10, k11, k12, k20, k21, k22 = (
                K[0, 0],
                K[0, 1],
                K[0, 2],
                K[1, 0],
                K[1, 1],
                K[1, 2],
                K[2, 0],
                K[2, 1],
                K[2, 2],
            )
            for r in range(2):
                for k in range(m):
                    x, y, z = T[3 * r, k], T[3 * r + 1, k], T[3 * r + 2, k]
                    T[3 * r, k] = k00 * x + k01 * y + k02 * z
                    T[3 * r + 1, k] = k10 * x + k11 * y + k12 * z
                    T[3 * r + 2, k] = k20 * x + k21 * y + k22 * z
        for k in range(m):
            fx, fy, fz = T[0, k], T[1, k], T[2, k]
            S[p, _F, k] += fx
            S[p, _F + 1, k] += fy
            S[p, _F + 2, k] += fz
            S[p, _N, k] += T[3, k] + (ry * fz - rz * fy)
            S[p, _N + 1, k] += T[4, k] + (rz * fx - rx * fz)
            S[p, _N + 2, k] += T[5, k] + (rx * fy - ry * fx)
    for k in range(m):
        for j in range(6):
            out[lo + k, j] = X[3, j, k]


@nb.njit(**_JIT)
def rnea_serial(
    parent,
    offset,
    rot,
    plain,
    source,
    mult,
    angle,
    mass,
    h,
    inertia,
    a_root,
    q,
    qd,
    qdd,
    out,
    block,
):
    n = q.shape[0]
    nbod = parent.shape[0]
    S = np.empty((nbod, _WIDTH, block))
    T = np.empty((9, block))
    X = np.empty((4, 6, block))
    for lo in range(0, n, block):
        _block(
            parent,
            offset,
            rot,
            plain,
            source,
            mult,
            angle,
            mass,
            h,
            inertia,
            a_root,
            q,
            qd,
            qdd,
            out,
            lo,
            min(n, lo + block),
            S,
            T,
            X,
        )
