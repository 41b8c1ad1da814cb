"""The optimisers' objectives (the one definition of "max" and "rms") and their
one-dimensional problems, solved for many rows at once (numpy only).

Every spring optimiser in app.studies ends in the same question: with everything else fixed, the
residual torque is affine in one unknown x (a stiffness, or a cable length),
r(x) = a - x b over the task poses (and over stock-tolerance corners), and x is wanted within
[lo, hi] so that the objective of r is least: ``max`` (the worst pose, and the worst corner) or
``rms`` (the worst corner's RMS). Both are convex in x, so one bracket and the two tangent lines
at its ends bound the minimum from below; the tangents' crossing is the next point tried
(Kelley's cutting planes in one dimension). For ``max`` the objective is piecewise linear and
the crossing lands on the minimum itself once the two active poses are found, in a handful of
evaluations rather than golden section's forty; a bisection step is taken whenever the bracket
fails to halve, so a smooth objective converges too. Each row stops when the best value found
is within ``rel_tol`` of the lower bound: the answer is certified, not merely iterated.
"""

from __future__ import annotations

import numpy as np

from app.core.errors import choice_error

OBJECTIVES = ("max", "rms")
REL_TOL = 1e-10  # of the objective: the certified gap at which a row stops
MAX_ITER = 80
INV_PHI = (np.sqrt(5.0) - 1.0) / 2.0


def objective_value(residual: np.ndarray, objective: str, axis: int | None = None):
    """The one definition of the optimiser's objectives over a task set: 'max' = the worst case
    max |residual|, 'rms' = sqrt(mean(residual^2)); same unit as ``residual``. A float, or an
    array along ``axis`` (many candidates at once)."""
    residual = np.asarray(residual, dtype=float)
    if objective == "max":
        out = np.max(np.abs(residual), axis=axis)
    elif objective == "rms":
        out = np.sqrt(np.mean(residual * residual, axis=axis))
    else:
        raise choice_error("objective", objective, OBJECTIVES)
    return float(out) if axis is None else out


def minimise_rows(value_slope, lo, hi, rel_tol: float = REL_TOL, max_iter: int = MAX_ITER):
    """Per row, the x in [lo, hi] minimising a convex f: ``value_slope(x, rows)`` gives f and a
    subgradient at ``x`` for the rows ``rows`` (an index array). Returns (x, f(x)), (R,) each;
    where hi < lo the interval is taken as the point lo."""
    lo = np.array(lo, dtype=float)
    hi = np.maximum(np.array(hi, dtype=float), lo)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("minimise_rows: every interval [lo, hi] must be finite")
    every = np.arange(lo.size)
    f_lo, g_lo = value_slope(lo, every)
    f_hi, g_hi = value_slope(hi, every)
    take_lo = f_lo <= f_hi
    x, f = np.where(take_lo, lo, hi), np.where(take_lo, f_lo, f_hi)
    # the minimum is at an end when f does not fall into the interval from there
    done = (g_lo >= 0) | (g_hi <= 0) | (hi <= lo)
    width = np.full(lo.size, np.inf)  # the bracket's width before the last step
    for _ in range(max_iter):
        rows = np.flatnonzero(~done)
        if rows.size == 0:
            break
        l, h = lo[rows], hi[rows]
        fl, gl, fh, gh = f_lo[rows], g_lo[rows], f_hi[rows], g_hi[rows]
        cross = (fh - fl + gl * l - gh * h) / (gl - gh)  # gl < 0 < gh here
        bound = fl + gl * (cross - l)  # f >= bound over the whole bracket
        # bisect where the last step did not halve the bracket (a curved objective)
        slow = (h - l) > 0.5 * width[rows]
        width[rows] = h - l
        t = np.where(slow, 0.5 * (l + h), np.clip(cross, l, h))
        ft, gt = value_slope(t, rows)
        x[rows] = np.where(ft < f[rows], t, x[rows])
        f[rows] = np.minimum(ft, f[rows])
        right = gt > 0  # the minimum lies left of t: t is the new upper end
        hi[rows] = np.where(right, t, h)
        f_hi[rows], g_hi[rows] = np.where(right, ft, fh), np.where(right, gt, gh)
        lo[rows] = np.where(right, l, t)
        f_lo[rows], g_lo[rows] = np.where(right, fl, ft), np.where(right, gl, gt)
        gap = f[rows] - bound
        narrow = hi[rows] - lo[rows] <= 1e-15 * np.maximum(np.abs(hi[rows]), 1.0)
        done[rows] = (gap <= rel_tol * np.abs(f[rows])) | (gt == 0) | narrow
    return x, f


def fit_rows(a, b, lo, hi, objective: str):
    """Per row r: the x in [lo_r, hi_r] minimising the worst over corners of the objective over
    poses of a - x b (a, b: (R, T) or (R, C, T); objective "max" or "rms"). Returns (x, value),
    (R,) each, in the units of x and of a."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.ndim == 2:
        a, b = a[:, None, :], b[:, None, :]
    r, c, t = a.shape
    if objective == "max":
        a2, b2 = a.reshape(r, c * t), b.reshape(r, c * t)

        def value_slope(x, rows):
            ar, br = (a2, b2) if rows.size == r else (a2[rows], b2[rows])
            res = ar - x[:, None] * br
            at = np.arange(res.shape[0]), np.argmax(np.abs(res), axis=1)
            ri = res[at]
            return np.abs(ri), -np.sign(ri) * br[at]

    elif objective == "rms":
        # the mean square of each corner is a quadratic in x: its three moments suffice
        aa, ab, bb = (a * a).mean(-1), (a * b).mean(-1), (b * b).mean(-1)
        if c == 1:  # least squares, clipped: exact
            lo = np.array(lo, dtype=float)
            hi = np.maximum(np.array(hi, dtype=float), lo)
            has = bb[:, 0] > 0
            x = np.clip(np.where(has, ab[:, 0] / np.where(has, bb[:, 0], 1.0), lo), lo, hi)
            return x, _rms_worst(a, b, x)

        def value_slope(x, rows):
            xs = x[:, None]
            q = np.maximum(aa[rows] - 2 * ab[rows] * xs + bb[rows] * xs * xs, 0.0)
            i = np.argmax(q, axis=1)[:, None]
            v = np.sqrt(np.take_along_axis(q, i, 1)[:, 0])
            dq = np.take_along_axis(bb[rows] * xs - ab[rows], i, 1)[:, 0]
            return v, np.where(v > 0, dq / np.where(v > 0, v, 1.0), 0.0)

    else:
        raise choice_error("objective", objective, OBJECTIVES)
    x, value = minimise_rows(value_slope, lo, hi)
    # rms: the value from the residual itself (the moments lose digits to cancellation)
    return x, (value if objective == "max" else _rms_worst(a, b, x))


def _rms_worst(a, b, x):
    """max over corners of the RMS over poses of a - x b ((R, C, T), x: (R,))."""
    return objective_value(a - x[:, None, None] * b, "rms", axis=-1).max(axis=-1)


def golden_rows(f, lo: np.ndarray, hi: np.ndarray, steps: int = 40):
    """Per row, the x in [lo, hi] minimising a convex ``f(x)`` (x and f(x): (R,)) known by its
    values only (no slope): golden section. Returns (x, f(x))."""
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    x1, x2 = hi - INV_PHI * (hi - lo), lo + INV_PHI * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(steps):
        left = f1 < f2
        hi, lo = np.where(left, x2, hi), np.where(left, lo, x1)
        new = np.where(left, hi - INV_PHI * (hi - lo), lo + INV_PHI * (hi - lo))
        fn = f(new)
        x1, x2 = np.where(left, new, x2), np.where(left, x1, new)
        f1, f2 = np.where(left, fn, f2), np.where(left, f1, fn)
    x = 0.5 * (lo + hi)
    return x, f(x)
