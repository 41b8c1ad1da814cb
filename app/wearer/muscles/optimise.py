"""Static optimisation, as OpenSim's StaticOptimization states it: at each pose, minimise the sum
of squared activations subject to moment equality at every coordinate,

    min sum_j a_j^2   s.t.   sum_j r_ij (F_j a_j + P_j) = tau_i,   0 <= a_j <= 1,

with F_j the muscle's force at full activation at its length (force-length, zero velocity: statics)
and P_j its passive force. Solved exactly through its dual: a(lam) = clip(A^T lam, 0, 1) with
A = r F, and lam found by Newton's method on the concave dual (a few steps, all poses at once,
every step a 4 x 4 system); a pose whose dual grows without bound has no feasible a: the muscles
cannot hold it, said so (``feasible`` False) with the activations that come closest
(bounded least squares) instead. tests check the solution against scipy's SLSQP.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TOL_NM = 1e-8  # moment equality reached: every coordinate's residual below this, N*m
MAX_ITER = 60
_LAM_MAX = 1e6  # a dual this large: no feasible activation


@dataclass(frozen=True)
class Solution:
    """N poses: activation (N, m) in [0, 1]; feasible (N,) bool; residual_nm (N, k): the
    moment left unbalanced (0 to TOL_NM where feasible); iterations."""

    activation: np.ndarray
    feasible: np.ndarray
    residual_nm: np.ndarray
    iterations: int


def _dual(lam, a_mat, b):
    """The dual's value, the activations and the gradient at lam (N, k)."""
    s = np.einsum("nk,nkm->nm", lam, a_mat)
    a = np.clip(s, 0.0, 1.0)
    h = np.where(s <= 0.0, 0.0, np.where(s <= 1.0, 0.5 * s * s, s - 0.5))
    value = np.einsum("nk,nk->n", b, lam) - h.sum(axis=1)
    grad = b - np.einsum("nkm,nm->nk", a_mat, a)
    return value, a, grad, s


def solve(moment_arm: np.ndarray, force: np.ndarray, passive: np.ndarray, tau: np.ndarray):
    """Activations for N poses: ``moment_arm`` (N, k, m) m, ``force`` and ``passive`` (N, m) N,
    ``tau`` (N, k) N*m the moments the muscles supply. Returns a :class:`Solution`."""
    a_mat = moment_arm * force[:, None, :]
    b = tau - np.einsum("nkm,nm->nk", moment_arm, passive)
    n, k, _ = a_mat.shape
    # start: the unconstrained minimum-norm activations' multipliers, (A A^T)^-1 b
    gram = np.einsum("nkm,nlm->nkl", a_mat, a_mat)
    gscale = np.maximum(np.abs(gram).max(axis=(1, 2)), 1.0)
    lam = np.linalg.solve(gram + (1e-12 * gscale)[:, None, None] * np.eye(k), b[..., None])[..., 0]
    todo = np.ones(n, dtype=bool)
    it = 0
    value, a, grad, s = _dual(lam, a_mat, b)
    for it in range(1, MAX_ITER + 1):  # noqa: B007 (the count is reported)
        todo &= (np.abs(grad).max(axis=1) >= TOL_NM) & (np.abs(lam).max(axis=1) < _LAM_MAX)
        idx = np.flatnonzero(todo)
        if not len(idx):
            break
        am = a_mat[idx]
        free = ((s[idx] >= 0.0) & (s[idx] < 1.0)).astype(float)
        hess = np.einsum("nkm,nm,nlm->nkl", am, free, am)
        scale = np.maximum(np.abs(hess).max(axis=(1, 2)), 1.0)
        hess += (1e-10 * scale)[:, None, None] * np.eye(k)
        step = np.linalg.solve(hess, grad[idx][..., None])[..., 0]
        t = np.ones(len(idx))
        lam_i, v_i, g_i = lam[idx], value[idx], grad[idx]
        accepted = np.zeros(len(idx), dtype=bool)
        new = (lam_i, v_i, a[idx], g_i, s[idx])
        for _ in range(40):  # backtracking: enough ascent of the concave dual
            trial = lam_i + t[:, None] * step
            tv, ta, tg, ts = _dual(trial, am, b[idx])
            ok = ~accepted & (tv >= v_i + 1e-4 * t * np.einsum("nk,nk->n", g_i, step))
            for old, nw in zip(new, (trial, tv, ta, tg, ts), strict=True):
                old[ok] = nw[ok]
            accepted |= ok
            if accepted.all():
                break
            t = np.where(accepted, t, 0.5 * t)
        lam[idx], value[idx], a[idx], grad[idx], s[idx] = new
        stuck = ~accepted
        if stuck.any():  # no ascent left along Newton's step: steepest ascent instead
            j = idx[stuck]
            lam[j] += grad[j] / scale[stuck][:, None]
            value[j], a[j], grad[j], s[j] = _dual(lam[j], a_mat[j], b[j])
    residual = -grad  # A a - b
    feasible = np.abs(residual).max(axis=1) < 1e-6
    bad = np.flatnonzero(~feasible)
    if len(bad):
        from scipy.optimize import lsq_linear

        for i in bad:  # the activations that come closest: a pose the muscles cannot hold
            res = lsq_linear(a_mat[i], b[i], bounds=(0.0, 1.0), method="bvls", tol=1e-12)
            if np.abs(a_mat[i] @ res.x - b[i]).max() < 1e-6:  # feasible after all: the
                feasible[i] = True  # least-squares point is one; keep Newton's if it balanced
                a[i] = _polish(a_mat[i], b[i], res.x)
            else:
                a[i] = res.x
            residual[i] = a_mat[i] @ a[i] - b[i]
    return Solution(a, feasible, residual, it)


def _polish(a_mat: np.ndarray, b: np.ndarray, start: np.ndarray) -> np.ndarray:
    """The minimum-norm activations from a feasible ``start`` (rare: Newton's dual stalled)."""
    from scipy.optimize import minimize

    res = minimize(
        lambda x: 0.5 * x @ x,
        start,
        jac=lambda x: x,
        method="SLSQP",
        bounds=[(0.0, 1.0)] * len(start),
        constraints=[{"type": "eq", "fun": lambda x: a_mat @ x - b, "jac": lambda x: a_mat}],
        options={"ftol": 1e-14, "maxiter": 500},
    )
    return np.clip(res.x, 0.0, 1.0)
