"""What springs could do for the wearer's shoulder: a bound, pose by pose. N*m inside.

The reading (one, used wherever a bound is shown): the rigid mapping of app.wearer.moments,
the device and the arm moving as one body, on poses where it is trusted (the R2-R4 axes'
matrix A well conditioned, cond(A) < WELL_CONDITIONED; near its singular arrangement the
mapping is an artefact, app.wearer.coupled gives the physics). With the motors off the wearer
supplies M = A^-T (tau2, tau3, tau4 + tau5) about the shoulder centre, tau the balanced
torques (holding less the design's springs). An ideal torque x_j at joint j (constant at the
pose: what an ideal spring gives there) lowers tau_j by x_j; per pose x is chosen to make |M|
least, a linear least-squares problem in closed form:

- ``R4``: the sprung joints' bound. The springs at R4 and R5 reach the shoulder as one
  component (tau4 + tau5, the parallelogram), so one unknown about R4 covers both; R1's torque
  does not reach the shoulder in this reading (it goes into the harness and girdle).
- ``R4+R2`` and ``R4+R3``: a spring added at a joint that has none, so that a designer sees
  which axis would earn one. (R2, R3 and R4 together cancel any moment: 100%.)

A task's bound is the relief of the share-weighted mean |M| at the per-pose optimum,
100 (1 - sum w |M*| / sum w |M_alone|) %: minimising each pose's |M| minimises the weighted
sum, so no torque law at those joints does better in this reading. The design's springs at
the free joints do not matter to it (spring + x is any torque). Tests check the closed form
against a general minimiser (scipy) pose by pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.design.design import Design
from app.design.kinematics import as_batch, theta_rad
from app.model.evaluate import evaluate
from app.wearer import moments

WELL_CONDITIONED = 3.0  # cond(A) below this: the rigid reading is trusted (the notes)
# the free joints of each bound: the column of (tau2, tau3, tau4 + tau5) each one lowers
BOUNDS = {"R4": (2,), "R4+R2": (0, 2), "R4+R3": (1, 2)}
_JOINT_OF_COLUMN = {0: 2, 1: 3, 2: 4}


@dataclass(frozen=True)
class PoseBound:
    """N poses. name: which joints are free (BOUNDS); torque_nm (N, 6): the ideal x per pose
    (0 at the joints not free); alone_nmm, best_nmm, design_nmm (N,): |M| the wearer supplies
    with no device, at the optimum and with the design's springs (x = 0), N*mm; condition (N,):
    cond(A); trusted (N,) bool: cond(A) < WELL_CONDITIONED."""

    name: str
    torque_nm: np.ndarray
    alone_nmm: np.ndarray
    best_nmm: np.ndarray
    design_nmm: np.ndarray
    condition: np.ndarray

    @property
    def trusted(self) -> np.ndarray:
        return self.condition < WELL_CONDITIONED

    def relief_pct(self, shares=None, rows=None) -> float:
        """The bound: relief of the share-weighted mean |M| at the optimum, %, over ``rows``
        (default all poses)."""
        return relief_of_means(self.alone_nmm, self.best_nmm, shares, rows)

    def design_relief_pct(self, shares=None, rows=None) -> float:
        """The design's own springs-only relief in the same reading, %."""
        return relief_of_means(self.alone_nmm, self.design_nmm, shares, rows)


def relief_of_means(alone, assisted, shares=None, rows=None) -> float:
    """100 (1 - sum w a / sum w u) % over ``rows``, ``shares`` w (default equal)."""
    u, a = np.asarray(alone, float), np.asarray(assisted, float)
    w = np.ones(len(u)) if shares is None else np.asarray(shares, float)
    if rows is not None:
        u, a, w = u[rows], a[rows], w[rows]
    if not len(u):
        return float("nan")
    return float(moments.relief_pct(w @ u, w @ a))


def shoulder_bound(design: Design, dtheta_rad, name: str = "R4") -> PoseBound:
    """The per-pose bound (see the module) at poses ``dtheta_rad`` ((6,) or (N, 6) rad,
    within Table 2), the joints of ``name`` (BOUNDS) free."""
    if name not in BOUNDS:
        raise InputError("bound", name, f"one of {', '.join(BOUNDS)}")
    dth = as_batch(dtheta_rad)
    theta = theta_rad(design, dth)
    axes = moments.shoulder_axes(design, theta)
    b = np.linalg.inv(np.swapaxes(axes, 1, 2))  # A^-T: M = b g
    tau = evaluate(design, dth).balanced
    g = np.stack([tau[:, 2], tau[:, 3], tau[:, 4] + tau[:, 5]], axis=-1)
    m0 = np.einsum("nij,nj->ni", b, g)
    cols = list(BOUNDS[name])
    basis = b[:, :, cols]  # (N, 3, k): M(x) = m0 - basis x
    x = np.linalg.solve(
        np.einsum("nik,nil->nkl", basis, basis), np.einsum("nik,ni->nk", basis, m0)[..., None]
    )[..., 0]
    best = m0 - np.einsum("nik,nk->ni", basis, x)
    torque = np.zeros((len(dth), 6))
    for c, col in enumerate(cols):
        torque[:, _JOINT_OF_COLUMN[col]] = x[:, c]
    return PoseBound(
        name,
        torque,
        moments.unassisted(design, dth).shoulder_magnitude_nmm,
        np.linalg.norm(best, axis=1) * 1e3,
        np.linalg.norm(m0, axis=1) * 1e3,
        np.linalg.cond(axes),
    )


def shoulder_moment_nmm(design: Design, dtheta_rad, extra_nm: np.ndarray) -> np.ndarray:
    """|M| (N,) N*mm in the same reading with ideal torques ``extra_nm`` (N, 6) added to the
    design's springs (what the tests minimise by an independent route)."""
    dth = as_batch(dtheta_rad)
    theta = theta_rad(design, dth)
    tau = evaluate(design, dth).balanced - np.asarray(extra_nm, float)
    return moments.from_joint_torques(design, theta, tau).shoulder_magnitude_nmm


def ideal_r4_torque_nm(design: Design, dtheta_rad) -> np.ndarray:
    """(N,) the total spring torque about R4 and R5 (N*m, delivered) that makes the wearer's
    shoulder moment least at each pose in this reading: the design's s4 + s5 plus the R4
    bound's x. What app.studies.wearer_design fits a spring at R4 to."""
    dth = as_batch(dtheta_rad)
    ev = evaluate(design, dth)
    return ev.spring[:, 1] + ev.spring[:, 2] + shoulder_bound(design, dth, "R4").torque_nm[:, 4]


def law_bound(design: Design, dtheta_rad, rows=None, bins: int = 24) -> float:
    """The relief (%) of the best torque law about R4 in th4 alone, in this reading, over the
    poses ``rows`` (default all): th4's range over the poses cut into ``bins`` equal bins, one
    total torque (R4 + R5) per bin, the one that makes the bin's sum of |M| least (convex in
    it: golden section). What a spring at R4 (its torque a function of th4) can at best do
    where th5 is held; below the per-pose bound by what the other joints change."""
    dth = as_batch(dtheta_rad)
    if rows is not None:
        dth = dth[rows]
    theta = theta_rad(design, dth)
    axes = moments.shoulder_axes(design, theta)
    b = np.linalg.inv(np.swapaxes(axes, 1, 2))
    ev = evaluate(design, dth)
    tau = ev.balanced
    g = np.stack([tau[:, 2], tau[:, 3], tau[:, 4] + tau[:, 5]], axis=-1)
    m0, col = np.einsum("nij,nj->ni", b, g), b[:, :, 2]
    s = ev.spring[:, 1] + ev.spring[:, 2]  # M(T) = m0 - (T - s) col, T the total torque

    def total(t):  # (n,) |M| at total torques t (n,)
        return np.linalg.norm(m0 - (t - s)[:, None] * col, axis=1)

    edges = np.linspace(theta[:, 4].min(), theta[:, 4].max() + 1e-12, bins + 1)
    which = np.clip(np.searchsorted(edges, theta[:, 4], side="right") - 1, 0, bins - 1)
    ideal = s + np.einsum("ni,ni->n", m0, col) / np.einsum("ni,ni->n", col, col)
    best = np.empty(len(dth))
    for k in range(bins):
        idx = np.flatnonzero(which == k)
        if not len(idx):
            continue
        lo, hi = float(ideal[idx].min()), float(ideal[idx].max())
        for _ in range(60):  # golden section: the bracket shrinks by 0.618 each step
            a, c = hi - 0.618034 * (hi - lo), lo + 0.618034 * (hi - lo)
            fa = total_at(total, idx, a, len(dth))
            fc = total_at(total, idx, c, len(dth))
            lo, hi = (lo, c) if fa < fc else (a, hi)
        best[idx] = total(np.full(len(dth), 0.5 * (lo + hi)))[idx]
    alone = moments.unassisted(design, dth).shoulder_magnitude_nmm
    return relief_of_means(alone, best * 1e3)


def total_at(total, idx: np.ndarray, t: float, n: int) -> float:
    """Sum over the poses ``idx`` of |M| at one total torque ``t``."""
    return float(total(np.full(n, t))[idx].sum())
