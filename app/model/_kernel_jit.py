"""The compiled kernel (numba). Imported lazily by ``app.model.kernel``; never import it
directly: ``app.model.kernel`` falls back to numpy when numba is missing.

Every function here repeats, operation for operation, the closed forms of ``app.model.statics``
(holding torques, Eqs. 20-41) and ``app.model.springs`` (spring torques, Eqs. 45-47 read with sin),
so that the only difference from the numpy path is the sine and cosine (a few ulp). The
numpy path stays the reference the tests compare against.

Why a sine of our own: numba calls the C library's scalar sin and cos, which LLVM cannot
vectorise (llvmlite's wheels ship without Intel SVML). ``_sincos`` below is the fdlibm
kernel (Cody-Waite reduction by pi/2 in two parts, then the degree-13/14 polynomials of
fdlibm's __kernel_sin/__kernel_cos, quadrant chosen by selects): branch-free, so the pose
loop vectorises. Accurate to about 1 ulp for the angles of a joint (|th| < 1e5 rad); tested
against np.sin/np.cos. Measured on the machine of the README: 1 M poses x 5 angles, the
C library's sin + cos take 40 ms on 2 threads, this kernel the whole evaluation in less.

Parameter vector ``p`` (SI), built by ``app.model.kernel.params``:
  0 -g l1 (m1 + m2)            tau1 = p0 cos th1                    (Eq. 20)
  1 g (m1 a4 + m2 l4)          weight moment of arm + forearm about S (Eq. 43 numerator)
  2 g m2 a5                    weight moment of the forearm about the elbow (Eq. 44)
  3-5   b^2 + c^2              R1, R4, R5 springs (SpringInstallation.b2_plus_c2_m2), m^2
  6-8   2 b c                  m^2 (SpringInstallation.two_bc_m2)
  9-11  k b c                  N*m (SpringInstallation.kbc_nm)
  12-14 d0                     m
  15-17 k                      N/m
  18-30 the extra-mass packing (app.model.extra_masses; zero for the paper): g times
        [p1_y - l1 (m_f1 + m2 + m3), p1_z, p2_y, p2_z, K_xyz, U_xyz, F_xyz], N*m, the first
        moments of the device's links, motors and payload (app.design.bodies.Moments); their
        holding torques (app.design.bodies.holding_from_moments, g folded in) are stated once,
        in ``_extra_torques``, which both the per-pose pass (``_rows``: holding, spring and
        balanced written once with every mass in them) and the batch (``_peaks``) inline

The spring lines restate, for speed, app.springs.geometry.SpringInstallation (length_from_arm,
torque_from_arm) with cos(arm angle) = -sin th1 for R1 and cos th for R4, R5 inlined;
tests/test_kernel.py ties them bit for bit. The slack rule of issue 19 (a catalogue part gives no
force below cable + L0) is not restated here: app.model.kernel refuses a design whose part can go
slack within its joint's range (``_slack_rule_applies``; tests/test_spring_slack.py).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba import prange

N_PARAMS = 31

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

_JIT = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}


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


@nb.njit(inline="always", **_JIT)
def _extra_packing(p) -> tuple:
    """Parameters 18-30 of ``p`` as 13 scalars (read once, before a pose loop)."""
    return (p[18], p[19], p[20], p[21], p[22], p[23], p[24], p[25], p[26], p[27], p[28], p[29],
            p[30])  # fmt: skip


@nb.njit(inline="always", **_JIT)
def _extra_torques(x, s1, c1, s2, c2, s4, c4, s5, c5, c2s3, c2c3, s2c3, s2s3) -> tuple:
    """tau1..tau5 (N*m) of the device's masses and payload at one pose: the extra-mass packing
    ``x`` (_extra_packing) through app.design.bodies.holding_from_moments, g folded in, from the
    pose's sines and cosines and the products c2 s3, c2 c3, s2 c3, s2 s3. Zero for the paper
    (x = 0). The one statement of this formula here (kernel_numpy.extra_torques its twin)."""
    xc1, xs1, xp2y, xp2z, kx, ky, kz, ux, uy, uz, fx, fy, fz = x
    wx = kx + c4 * ux + s4 * uz + c5 * fx + s5 * fz
    wy = ky + uy + fy
    wz = kz - s4 * ux + c4 * uz - s5 * fx + c5 * fz
    return (
        xc1 * c1 - xs1 * s1,
        c2 * xp2y + c2s3 * wx + c2c3 * wy - s2 * (xp2z + wz),
        s2c3 * wx - s2s3 * wy,
        s2s3 * (c4 * uz - s4 * ux) - c2 * (c4 * ux + s4 * uz),
        s2s3 * (c5 * fz - s5 * fx) - c2 * (c5 * fx + s5 * fz),
    )


def _rows(p, theta0, dtheta, hold, spring, bal, lo, hi):  # compiled below, inlined
    # Structure of arrays inside the block, so that each loop below vectorises: the sines and
    # cosines first (one joint at a time), then the torques, then the copy to (N, 6) rows.
    m = hi - lo
    # th = th0 + dth, transposed to one contiguous row per joint (a strided read in the
    # sine loop would keep it scalar: measured 12x slower)
    th = np.empty((6, m))
    t1, t2, t3, t4, t5 = theta0[1], theta0[2], theta0[3], theta0[4], theta0[5]
    for k in range(m):
        i = lo + k
        th[1, k] = t1 + dtheta[i, 1]
        th[2, k] = t2 + dtheta[i, 2]
        th[3, k] = t3 + dtheta[i, 3]
        th[4, k] = t4 + dtheta[i, 4]
        th[5, k] = t5 + dtheta[i, 5]
    s = np.empty((6, m))
    c = np.empty((6, m))
    for j in range(1, 6):
        tj = th[j]
        sj = s[j]
        cj = c[j]
        for k in range(m):
            sj[k], cj[k] = _sincos(tj[k])
    out = np.empty((8, m))
    # parameters as local scalars: loads from p inside the loop would have to be re-done after
    # every store (p could alias out), which stops LLVM from vectorising
    g1, w_arm, w_fore = p[0], p[1], p[2]
    e1, e4, e5 = p[3], p[4], p[5]
    f1, f4, f5 = p[6], p[7], p[8]
    q1, q4, q5 = -p[9], -p[10], -p[11]
    z1, z4, z5 = p[12], p[13], p[14]
    x = _extra_packing(p)
    for k in range(m):
        s1 = s[1, k]
        c1 = c[1, k]
        s2 = s[2, k]
        c2 = c[2, k]
        s3 = s[3, k]
        c3 = c[3, k]
        s4 = s[4, k]
        c4 = c[4, k]
        s5 = s[5, k]
        c5 = c[5, k]
        horiz = w_arm * s4 + w_fore * s5
        vert = w_arm * c4 + w_fore * c5
        s2s3 = s2 * s3
        c2s3 = c2 * s3
        s2c3 = s2 * c3
        # the paper's two masses (Eqs. 20-41), then the device's masses and payload
        a1, a2, a3, a4, a5 = _extra_torques(x, s1, c1, s2, c2, s4, c4, s5, c5, c2s3, c2 * c3,
                                            s2c3, s2s3)  # fmt: skip
        out[0, k] = g1 * c1 + a1
        out[1, k] = (c2s3 * horiz - s2 * vert) + a2
        out[2, k] = s2c3 * horiz + a3
        out[3, k] = w_arm * (c4 * s2s3 - s4 * c2) + a4
        out[4, k] = w_fore * (c5 * s2s3 - s5 * c2) + a5
        # restated for speed: SpringInstallation.torque_from_arm (app.springs.geometry)
        out[5, k] = q1 * (1.0 - z1 / math.sqrt(e1 + f1 * s1)) * c1
        out[6, k] = q4 * (1.0 - z4 / math.sqrt(e4 - f4 * c4)) * s4
        out[7, k] = q5 * (1.0 - z5 / math.sqrt(e5 - f5 * c5)) * s5
    for k in range(m):
        i = lo + k
        hold[i, 0] = 0.0
        hold[i, 1] = out[0, k]
        hold[i, 2] = out[1, k]
        hold[i, 3] = out[2, k]
        hold[i, 4] = out[3, k]
        hold[i, 5] = out[4, k]
        spring[i, 0] = out[5, k]
        spring[i, 1] = out[6, k]
        spring[i, 2] = out[7, k]
        # balanced = holding - spring at R1, R4, R5 (app.model.evaluate's definition), written
        # in the same pass: a second pass over (N, 6) rows costs as much as the torques
        bal[i, 0] = 0.0
        bal[i, 1] = out[0, k] - out[5, k]
        bal[i, 2] = out[1, k]
        bal[i, 3] = out[2, k]
        bal[i, 4] = out[3, k] - out[6, k]
        bal[i, 5] = out[4, k] - out[7, k]


_rows_jit = nb.njit(inline="always", **_JIT)(_rows)

_BLOCK = 1024  # rows per parallel task


@nb.njit(**_JIT)
def torques_serial(p, theta0, dtheta, hold, spring, bal):
    """Holding (N, 6), spring (N, 3) and balanced (N, 6) torques, N*m, at theta0 (6,) + dtheta
    (N, 6), rad, in one pass."""
    n = dtheta.shape[0]
    for lo in range(0, n, _BLOCK):
        _rows_jit(p, theta0, dtheta, hold, spring, bal, lo, min(lo + _BLOCK, n))


@nb.njit(parallel=True, **_JIT)
def torques_parallel(p, theta0, dtheta, hold, spring, bal):
    """As torques_serial, in blocks of _BLOCK rows over numba's threads."""
    n = dtheta.shape[0]
    nblocks = (n + _BLOCK - 1) // _BLOCK
    for b in prange(nblocks):
        lo = b * _BLOCK
        _rows_jit(p, theta0, dtheta, hold, spring, bal, lo, min(lo + _BLOCK, n))


# ---- many designs, one pose set -----------------------------------------------------------------
# Pose table rows (what the closed forms need of a pose, independent of the design), computed
# with the same operations as _rows so that the batch reproduces evaluate bit for bit:
#   0 s1  1 c1  2 s4  3 c4  4 s5  5 c5  6 c2 s3  7 s2  8 s2 c3  9 c4 s2s3 - s4 c2
#   10 c5 s2s3 - s5 c2  11 c2  12 c2 c3  13 s2 s3
N_TABLE = 14


@nb.njit(**_JIT)
def pose_table(theta0, dtheta, table):
    """The pose table (N_TABLE, N) of theta0 (6,) + dtheta (N, 6), rad."""
    for i in range(dtheta.shape[0]):
        s1, c1 = _sincos(theta0[1] + dtheta[i, 1])
        s2, c2 = _sincos(theta0[2] + dtheta[i, 2])
        s3, c3 = _sincos(theta0[3] + dtheta[i, 3])
        s4, c4 = _sincos(theta0[4] + dtheta[i, 4])
        s5, c5 = _sincos(theta0[5] + dtheta[i, 5])
        s2s3 = s2 * s3
        table[0, i] = s1
        table[1, i] = c1
        table[2, i] = s4
        table[3, i] = c4
        table[4, i] = s5
        table[5, i] = c5
        table[6, i] = c2 * s3
        table[7, i] = s2
        table[8, i] = s2 * c3
        table[9, i] = c4 * s2s3 - s4 * c2
        table[10, i] = c5 * s2s3 - s5 * c2
        table[11, i] = c2
        table[12, i] = c2 * c3
        table[13, i] = s2s3


def _peaks(
    P, table, bounds, hold_max, bal_max, force_max, stretch_min, ci
):  # compiled below, inlined
    p = P[ci]
    w_arm = p[1]
    w_fore = p[2]
    x = _extra_packing(p)  # the device's masses and payload (_extra_torques)
    for seg in range(bounds.shape[0] - 1):
        h1 = h2 = h3 = h4 = h5 = 0.0
        b1 = b4 = b5 = 0.0
        f1 = f4 = f5 = -np.inf
        e1 = e4 = e5 = np.inf
        for i in range(bounds[seg], bounds[seg + 1]):
            s1 = table[0, i]
            c1 = table[1, i]
            s4 = table[2, i]
            c4 = table[3, i]
            s5 = table[4, i]
            c5 = table[5, i]
            horiz = w_arm * s4 + w_fore * s5
            vert = w_arm * c4 + w_fore * c5
            t1 = p[0] * c1
            t2 = table[6, i] * horiz - table[7, i] * vert
            t3 = table[8, i] * horiz
            t4 = w_arm * table[9, i]
            t5 = w_fore * table[10, i]
            a1, a2, a3, a4, a5 = _extra_torques(
                x, s1, c1, table[7, i], table[11, i], s4, c4, s5, c5, table[6, i], table[12, i],
                table[8, i], table[13, i],
            )  # fmt: skip
            t1 = t1 + a1
            t2 = t2 + a2
            t3 = t3 + a3
            t4 = t4 + a4
            t5 = t5 + a5
            # restated for speed: SpringInstallation.length_from_arm, torque_from_arm
            d1 = math.sqrt(p[3] + p[6] * s1)
            d4 = math.sqrt(p[4] - p[7] * c4)
            d5 = math.sqrt(p[5] - p[8] * c5)
            r1 = t1 - (-p[9] * (1.0 - p[12] / d1) * c1)
            r4 = t4 - (-p[10] * (1.0 - p[13] / d4) * s4)
            r5 = t5 - (-p[11] * (1.0 - p[14] / d5) * s5)
            h1 = max(h1, abs(t1))
            h2 = max(h2, abs(t2))
            h3 = max(h3, abs(t3))
            h4 = max(h4, abs(t4))
            h5 = max(h5, abs(t5))
            b1 = max(b1, abs(r1))
            b4 = max(b4, abs(r4))
            b5 = max(b5, abs(r5))
            x1 = d1 - p[12]
            x4 = d4 - p[13]
            x5 = d5 - p[14]
            f1 = max(f1, p[15] * x1)
            f4 = max(f4, p[16] * x4)
            f5 = max(f5, p[17] * x5)
            e1 = min(e1, x1)
            e4 = min(e4, x4)
            e5 = min(e5, x5)
        hold_max[ci, seg, 0] = 0.0
        hold_max[ci, seg, 1] = h1
        hold_max[ci, seg, 2] = h2
        hold_max[ci, seg, 3] = h3
        hold_max[ci, seg, 4] = h4
        hold_max[ci, seg, 5] = h5
        bal_max[ci, seg, 0] = 0.0
        bal_max[ci, seg, 1] = b1
        bal_max[ci, seg, 2] = h2
        bal_max[ci, seg, 3] = h3
        bal_max[ci, seg, 4] = b4
        bal_max[ci, seg, 5] = b5
        force_max[ci, seg, 0] = f1
        force_max[ci, seg, 1] = f4
        force_max[ci, seg, 2] = f5
        stretch_min[ci, seg, 0] = e1
        stretch_min[ci, seg, 1] = e4
        stretch_min[ci, seg, 2] = e5


_peaks_jit = nb.njit(inline="always", **_JIT)(_peaks)


@nb.njit(**_JIT)
def peaks_serial(P, table, bounds, hold_max, bal_max, force_max, stretch_min):
    """Per candidate (rows of P) and task segment: max |holding|, max |balanced| (N*m),
    max spring force (N) and min stretch d - d0 (m), over the poses of the pose table."""
    for ci in range(P.shape[0]):
        _peaks_jit(P, table, bounds, hold_max, bal_max, force_max, stretch_min, ci)


@nb.njit(parallel=True, **_JIT)
def peaks_parallel(P, table, bounds, hold_max, bal_max, force_max, stretch_min):
    """As peaks_serial, candidates spread over numba's threads."""
    for ci in prange(P.shape[0]):
        _peaks_jit(P, table, bounds, hold_max, bal_max, force_max, stretch_min, ci)
