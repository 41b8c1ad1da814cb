"""Spring optimiser: choose b, c, d0 and k of the R1, R4 and R5 springs for a task set.

The paper (Sect. 4.3) notes that the NZFL springs "may be further refined through an
optimization process". Each spring acts on its own joint only, so the three springs are
optimised one at a time. For fixed (b, c, d0) the balanced torque is affine in k,
bal(t) = hold(t) - k g(t), so the best k is found exactly by a 1-D convex search (worst case)
or by least squares (RMS); (b, c, d0) are searched by a coarse grid refined with Nelder-Mead.

Constraints a designer can set (defaults): b at most 90% of its link (l1, l4, l5), c from 10 to
60 mm, d0 at least the paper's value so that a real spring body fits, and the spring is never
compressed (d >= d0) over the whole permitted range of its joint (Table 2), not only at the
task poses. This is the idealised (continuous) mode; app.studies.optimize_parts chooses real parts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from app.core.errors import ExoProtoError, InputError, choice_error
from app.core.joints import JOINT_COLUMN, SPRING_JOINTS, SPRING_LINK
from app.core.units import MM, NMM_PER_NM
from app.design.design import Design
from app.design.kinematics import theta_rad
from app.model.springs import installation, torques_from_sincos
from app.model.statics import holding_torques
from app.springs.geometry import SpringInstallation
from app.springs.synthesis import free_length_limit_mm  # Eq. 8, homogeneous: here in m
from app.studies.objectives import OBJECTIVES, fit_rows, objective_value


@dataclass(frozen=True)
class Bounds:
    """Search bounds in mm. ``b_max_frac`` is the largest b as a fraction of its link length."""

    b_min_mm: float = 10.0
    b_max_frac: float = 0.9
    c_min_mm: float = 10.0
    c_max_mm: float = 60.0
    d0_min_mm: dict[str, float] = field(
        default_factory=lambda: {"R1": 20.0, "R4": 50.0, "R5": 35.0}
    )
    d0_max_mm: float = 200.0

    def box(self, design: Design, joint: str) -> np.ndarray:
        """[[lo, hi] for b, c, d0] in mm for ``joint``'s spring."""
        b_hi = self.b_max_frac * getattr(design, SPRING_LINK[joint])
        box = np.array(
            [
                [self.b_min_mm, b_hi],
                [self.c_min_mm, self.c_max_mm],
                [self.d0_min_mm[joint], self.d0_max_mm],
            ]
        )
        for (lo, hi), name in zip(box, ("b", "c", "d0"), strict=True):
            if not lo <= hi:
                raise InputError(f"{joint} {name} bounds", [float(lo), float(hi)], "lo <= hi (mm)")
        return box


@dataclass(frozen=True)
class SpringResult:
    joint: str
    b_mm: float
    c_mm: float
    d0_mm: float
    k_n_per_mm: float
    before_nmm: float  # objective with the starting spring, N*mm
    after_nmm: float  # objective with the optimised spring, N*mm


@dataclass(frozen=True)
class OptimisationResult:
    design: Design  # the full optimised design (k given explicitly)
    objective: str
    springs: tuple[SpringResult, ...]


def _best_k(hold: np.ndarray, g: np.ndarray, objective: str) -> tuple[float, float]:
    """k >= 0 (N/m) minimising the objective of hold - k g, and that objective (N*m): the
    1-D fit of app.studies.objectives (worst case: k within 4 max|hold| / max|g|)."""
    gmax = float(np.max(np.abs(g)))
    if gmax == 0:
        return 0.0, objective_value(hold, objective)
    hi = np.inf if objective == "rms" else 4.0 * float(np.max(np.abs(hold))) / gmax
    k, value = fit_rows(hold[None], g[None], np.zeros(1), np.array([hi]), objective)
    return float(k[0]), float(value[0])


def _score(
    params_mm: np.ndarray,
    joint: str,
    hold: np.ndarray,
    cosang: np.ndarray,
    dcos: np.ndarray,
    objective: str,
    joint_range: tuple[float, float] | None = None,
) -> tuple[float, float]:
    """(objective in N*m, best k in N/m) for ``joint``'s spring parameters (b, c, d0) in mm; inf
    if the spring would be compressed (d < d0) at a task pose or, with ``joint_range`` (the
    joint's whole range, rad), anywhere in the range; or if the geometry is invalid."""
    b, c, d0 = params_mm * MM
    unit = SpringInstallation(joint, b, c, d0, 1.0)  # k = 1 N/m
    d = np.sqrt(np.maximum(unit.length_sq_from_arm(cosang), 0.0))
    if d0 >= free_length_limit_mm(b, c) or float(np.min(d)) < d0 or float(np.min(d)) <= 0:
        return np.inf, 0.0
    if joint_range is not None and unit.length_span_m(*joint_range)[0] < d0:
        return np.inf, 0.0
    g = unit.torque_from_arm(cosang, dcos)  # spring torque per unit stiffness, -dU/dth / k
    k, value = _best_k(hold, g, objective)
    return value, float(k)


def _nelder_mead(f, x0: np.ndarray, box: np.ndarray, iters: int = 150) -> tuple[np.ndarray, float]:
    """Minimal bounded Nelder-Mead (points clipped to the box)."""
    n = x0.size
    span = box[:, 1] - box[:, 0]
    pts = [np.clip(x0, box[:, 0], box[:, 1])]
    for i in range(n):
        p = pts[0].copy()
        p[i] += 0.1 * span[i] if p[i] + 0.1 * span[i] <= box[i, 1] else -0.1 * span[i]
        pts.append(p)
    vals = [f(p) for p in pts]
    for _ in range(iters):
        order = np.argsort(vals)
        pts = [pts[i] for i in order]
        vals = [vals[i] for i in order]
        centroid = np.mean(pts[:-1], axis=0)

        def at(t: float, centroid=centroid, worst=pts[-1]) -> np.ndarray:
            return np.clip(centroid + t * (worst - centroid), box[:, 0], box[:, 1])

        xr = at(-1.0)
        fr = f(xr)
        if fr < vals[0]:
            xe = at(-2.0)
            fe = f(xe)
            pts[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < vals[-2]:
            pts[-1], vals[-1] = xr, fr
        else:
            xc = at(0.5)
            fc = f(xc)
            if fc < vals[-1]:
                pts[-1], vals[-1] = xc, fc
            else:
                for i in range(1, len(pts)):
                    pts[i] = pts[0] + 0.5 * (pts[i] - pts[0])
                    vals[i] = f(pts[i])
        if np.max(np.abs(np.array(pts) - pts[0]) / span[None, :]) < 1e-6:
            break
    best = int(np.argmin(vals))
    return pts[best], vals[best]


def optimise_springs(
    design: Design,
    dtheta_rad: np.ndarray,
    objective: str = "max",
    bounds: Bounds | None = None,
    progress: Callable[[float], None] | None = None,
    grid: int = 10,
) -> OptimisationResult:
    """Optimise the three springs of ``design`` over the task poses ``dtheta_rad`` (T, 6)."""
    dtheta_rad = checked_tasks(dtheta_rad, objective)
    bounds = Bounds() if bounds is None else bounds
    theta = theta_rad(design, dtheta_rad)
    hold_all = holding_torques(design, theta)
    s, c = np.sin(theta), np.cos(theta)
    spring_all = torques_from_sincos(design, s, c)
    changes: dict[str, float | None] = {}  # None: no catalogue part
    results = []
    for n, joint in enumerate(SPRING_JOINTS):
        col = JOINT_COLUMN[joint]
        hold = hold_all[:, col]
        cosang, dcos = installation(design, joint).arm_from_sincos(s[:, col], c[:, col])
        box = bounds.box(design, joint)
        rng = design.joint_range_rad(joint)

        def f(p: np.ndarray, j=joint, hold=hold, cosang=cosang, dcos=dcos, r=rng) -> float:
            return _score(p, j, hold, cosang, dcos, objective, r)[0]

        b0, c0, d00, k_override = design.spring(joint)
        start = np.array([b0, c0, d00])
        before = objective_value(hold - spring_all[:, n], objective)
        axes = [np.linspace(lo, hi, grid) for lo, hi in box]
        cands = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        scores = np.array([f(p) for p in cands])
        seeds = [cands[i] for i in np.argsort(scores)[:3] if np.isfinite(scores[i])]
        if np.isfinite(f(np.clip(start, box[:, 0], box[:, 1]))):
            seeds.append(np.clip(start, box[:, 0], box[:, 1]))
        best_x, best_f = None, np.inf
        for seed in seeds:
            x, v = _nelder_mead(f, seed, box)
            if v < best_f:
                best_x, best_f = x, v
        if best_x is None or not np.isfinite(best_f):
            raise ExoProtoError(
                f"no {joint} spring within the bounds stays in tension over the joint's range: "
                f"b in {box[0].tolist()} mm, c in {box[1].tolist()} mm, d0 in {box[2].tolist()}"
            )
        value, k = _score(best_x, joint, hold, cosang, dcos, objective, rng)
        nn = joint[1]
        changes.update(
            {
                f"b{nn}": float(best_x[0]),
                f"c{nn}": float(best_x[1]),
                f"d0{nn}": float(best_x[2]),
                f"k{nn}": k * MM,  # N/m -> N/mm
                f"part{nn}": None,  # an idealised spring replaces any catalogue part
                f"cable{nn}": 0.0,
            }
        )
        results.append(
            SpringResult(
                joint,
                float(best_x[0]),
                float(best_x[1]),
                float(best_x[2]),
                k * MM,
                before * NMM_PER_NM,
                value * NMM_PER_NM,
            )
        )
        if progress is not None:
            progress((n + 1) / len(SPRING_JOINTS))
    return OptimisationResult(design.replace(**changes), objective, tuple(results))


def checked_tasks(dtheta_rad: np.ndarray, objective: str) -> np.ndarray:
    """The optimisers' inputs checked: task poses (T >= 1, 6) as float, and a known objective."""
    if objective not in OBJECTIVES:
        raise choice_error("objective", objective, OBJECTIVES)
    dtheta_rad = np.asarray(dtheta_rad, dtype=float)
    if dtheta_rad.ndim != 2 or dtheta_rad.shape[1] != 6 or len(dtheta_rad) == 0:
        raise InputError("task poses shape", dtheta_rad.shape, "(T, 6) with T >= 1")
    return dtheta_rad
