"""The compiled kernel's numpy twin: its own sine and cosine (fdlibm's reduction and
polynomials, the constants of app.model._kernel_jit) and its torques through numpy, operation for
operation, so the same bits: what a small batch runs before numba has loaded, and what the tests
hold the compiled kernel to. The device's masses and payload included (parameters 18-30,
app.model.extra_masses), as in the compiled pass."""

from __future__ import annotations

import numpy as np

from app.design.bodies import has_extra_masses
from app.design.design import Design
from app.model.extra_masses import design_extra_row
from app.model.torques import balanced_from

# fdlibm's reduction and polynomials, as in app.model._kernel_jit._sincos (the same constants)
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_1T = 6.07710050650619224932e-11
_S = (
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
)
_C = (
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
)


def sincos_kernel_numpy(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sin and cos of ``x`` by the compiled kernel's own routine, in numpy: each operation
    in the same order, so the same bits (no fused multiply-add on either side)."""
    s1, s2, s3, s4, s5, s6 = _S
    c1, c2, c3, c4, c5, c6 = _C
    kf = np.floor(x * _TWO_OVER_PI + 0.5)
    r = (x - kf * _PIO2_1) - kf * _PIO2_1T
    z = r * r
    sr = r + r * z * (s1 + z * (s2 + z * (s3 + z * (s4 + z * (s5 + z * s6)))))
    cr = 1.0 - (0.5 * z - z * z * (c1 + z * (c2 + z * (c3 + z * (c4 + z * (c5 + z * c6))))))
    q = kf.astype(np.int64) & 3
    odd = (q & 1).astype(bool)
    s = np.where(odd, cr, sr)
    c = np.where(odd, sr, cr)
    s = np.where((q & 2).astype(bool), -s, s)
    c = np.where(((q + 1) & 2).astype(bool), -c, c)
    return s, c


def extra_torques(x, s1, c1, s2, c2, s4, c4, s5, c5, c2s3, c2c3, s2c3, s2s3) -> tuple:
    """tau1..tau5 (N*m) of the device's masses and payload: app.model._kernel_jit._extra_torques
    in numpy, the same operations in the same order (so the same bits). ``x``: parameters 18-30
    along its first axis (13, ...); the rest broadcast against it."""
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


def torques_kernel_numpy(
    design: Design, dtheta: np.ndarray, theta0: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The compiled kernel's numbers through numpy (its sine and cosine, then app.model.statics and
    app.model.springs, whose operations it repeats, and :func:`extra_torques` for the device's
    masses and payload): for small batches before numba has loaded."""
    from app.model.springs import torques_from_sincos
    from app.model.statics import holding_from_sincos

    dtheta = np.asarray(dtheta, dtype=np.float64)
    theta = np.asarray(theta0, dtype=np.float64)[None, :] + dtheta
    s, c = sincos_kernel_numpy(theta)
    s[:, 0] = c[:, 0] = np.nan  # R0 never enters the statics
    holding, spring = holding_from_sincos(design, s, c), torques_from_sincos(design, s, c)
    if has_extra_masses(design):
        s1, s2, s3, s4, s5 = (s[:, i] for i in range(1, 6))
        c1, c2, c3, c4, c5 = (c[:, i] for i in range(1, 6))
        extra = extra_torques(
            design_extra_row(design), s1, c1, s2, c2, s4, c4, s5, c5, c2 * s3, c2 * c3, s2 * c3,
            s2 * s3,
        )  # fmt: skip
        for col, e in enumerate(extra, start=1):
            holding[:, col] += e
    return holding, spring, balanced_from(holding, spring)
