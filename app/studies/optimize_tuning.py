"""Stock tolerances and tuning at fitting, numpy only.

A delivered spring's rate, initial tension and free length differ from the catalogue's (rate
+-RATE_TOLERANCE, initial tension +-INITIAL_TENSION_TOLERANCE, free length +- the part's
free-length tolerance, app.springs.parts). A real arm support is tuned at fitting: the threaded
adjuster in line with each part (cable*, the design's setting, with +-adjuster_travel_mm of
thread) is set for the wearer (the design's arm masses and tasks) and for the spring actually
delivered. Here, per spring and per tolerance corner, that setting is chosen within the travel
(and never so short that the part is over-extended) for the least objective over the tasks, and
the worst over the corners is reported before tuning (the design's setting) and after it.

With the setting x and the delivered part (rate fk k, initial tension ft F0, free length
L0 + delta) the tension is ft F0 + fk k (d - x - L0 - delta) where taut (0 where slack: the one
rule of app.springs.geometry), so for a fixed corner the balanced torque is affine in x where
taut and its peak is convex: app.studies.objectives finds the tuned setting.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.joints import JOINT_COLUMN, SPRING_JOINTS
from app.core.units import MM, MM_PER_M, NMM_PER_NM
from app.design.design import Design
from app.model import springs
from app.model.evaluate import evaluate
from app.springs.parts import INITIAL_TENSION_TOLERANCE, RATE_TOLERANCE, SpringPart
from app.studies.objectives import fit_rows, golden_rows, objective_value


def tuned_worst(a, bb, s_lo, s_hi, tol, travel, adjuster, n_lo, n_hi, objective, setting=None):
    """The optimiser's tuned worst case of parts at one (b, c): ``a``, ``bb`` (P, C, T) give
    the residual a - y bb (N*mm) at corner c (c = 0: the part as listed; then the rate and
    tension corners) for the effective cable y = x + delta (mm; the setting x plus the
    free-length deviation delta = +-tol, (P,)), which must stay in the span interval
    [s_lo, s_hi] (P,). The design's setting N (``setting`` if given, else the listed part's
    best in [n_lo, n_hi]); at fitting x moves +-travel within the adjuster's length range
    ``adjuster`` (lo, hi). Per part: (N, the worst over corners and deltas of the least
    objective the adjuster reaches, the listed part's objective at N)."""
    p, c, t = a.shape
    a2, b2 = a.reshape(p * c, t), bb.reshape(p * c, t)

    y_best, _ = fit_rows(a2, b2, np.repeat(s_lo, c), np.repeat(s_hi, c), objective)
    y_best = y_best.reshape(p, c)
    if setting is None:
        setting = np.clip(y_best[:, 0], n_lo, n_hi)
    setting = np.broadcast_to(np.asarray(setting, dtype=float), (p,))
    nominal = objective_value(a[:, 0] - setting[:, None] * bb[:, 0], objective, axis=-1)
    worst = np.full(p, -np.inf)
    x_lo = np.maximum(adjuster[0], setting - travel)
    x_hi = np.minimum(adjuster[1], setting + travel)
    for delta in (-tol, tol):
        lo = np.maximum(s_lo, x_lo + delta)[:, None]
        hi = np.minimum(s_hi, x_hi + delta)[:, None]
        y = np.clip(y_best[:, 1:], lo, np.maximum(lo, hi))
        value = objective_value(a[:, 1:] - y[..., None] * bb[:, 1:], objective, axis=-1)
        worst = np.maximum(worst, value.max(axis=1))
    return setting, worst, nominal


# ---- a design's springs at the tolerance corners, before and after tuning ----------------------
@dataclass(frozen=True)
class Sensitivity:
    """Peak |balanced| torque (N*mm) over the tasks at one sprung joint: nominal; worst with the
    rate at +-RATE_TOLERANCE and (parts) the initial tension at +-INITIAL_TENSION_TOLERANCE (the
    free length as catalogued); and (parts) over the corners that also move the free length by
    +- its tolerance, before tuning (the design's adjuster setting) and after it (the adjuster
    re-set within its travel for each corner), with the worst corner's setting."""

    joint: str
    nominal_nmm: float
    worst_nmm: float
    worst_rate_factor: float
    worst_tension_factor: float  # 1.0 for an idealised spring
    untuned_nmm: float | None = None  # parts: every corner (free length too), design's setting
    tuned_nmm: float | None = None  # parts: every corner, the adjuster re-set at fitting
    tuned_setting_mm: float | None = None  # the adjuster's setting at the worst tuned corner
    free_length_tolerance_mm: float | None = None


# (hold N*m, lever m, spring length mm, the part): _peak_at's fixed arguments at one joint
_PeakArgs = tuple[np.ndarray, np.ndarray, np.ndarray, SpringPart]


def _peak_at(hold, lever, d_mm, part, x, fk, ft, delta):
    """Peak |hold - F lever| (N*mm) of the delivered part (fk k, ft F0, L0 + delta) set to x."""
    s0 = x + part.free_length_mm + delta
    force = ft * part.initial_tension_n + fk * part.rate_n_per_mm * (d_mm - s0)
    force = np.where(d_mm < s0, 0.0, force)  # slack: no force (app.springs.geometry's rule)
    return float(np.max(np.abs(hold - force * lever))) * NMM_PER_NM


def tolerance_sensitivity(design: Design, dtheta_rad: np.ndarray) -> tuple[Sensitivity, ...]:
    """Worst peak |balanced| over the tasks with k, F0 (and, for parts, L0) at their tolerance
    ends, before and after tuning the adjuster at fitting.

    The balanced torque at each pose is affine in (k, F0) for a taut spring: hold - (F0 + k (d -
    L_c - L0)) x lever arm; its peak over the poses is convex in (k, F0), so the worst over the
    tolerance box is at one of its corners, which are all evaluated. An idealised spring varies
    k only (d0 kept) and has no adjuster."""
    ev = evaluate(design, dtheta_rad)
    s, c = np.sin(ev.theta), np.cos(ev.theta)
    lever = springs.lever_arms_from_sincos(design, s, c)  # m
    d_mm = ev.spring_length * MM_PER_M
    rules = design.install_rules()
    out = []
    for n, joint in enumerate(SPRING_JOINTS):
        hold = ev.holding[:, JOINT_COLUMN[joint]]
        part, cable = design.spring_part(joint)
        nominal = float(np.max(np.abs(ev.balanced[:, JOINT_COLUMN[joint]]))) * NMM_PER_NM
        rates = (1 - RATE_TOLERANCE, 1 + RATE_TOLERANCE)
        if part is None:
            k, d0 = ev.stiffness[n] * MM, design.spring(joint)[2]  # N/mm, mm
            corners = [
                (float(np.max(np.abs(hold - fk * k * (d_mm[:, n] - d0) * lever[:, n])))
                 * NMM_PER_NM, fk, 1.0) for fk in rates
            ]  # fmt: skip
            worst = max(corners)
            out.append(Sensitivity(joint, nominal, *worst))
            continue
        tensions = (1 - INITIAL_TENSION_TOLERANCE, 1 + INITIAL_TENSION_TOLERANCE)
        args = (hold, lever[:, n], d_mm[:, n], part)
        worst = max(
            (_peak_at(*args, cable, fk, ft, 0.0), fk, ft) for fk in rates for ft in tensions
        )
        tol = part.free_length_tolerance_mm
        d_max = springs.length_range_mm(design, joint)[1]
        untuned, tuned = 0.0, (0.0, cable)
        for fk in rates:
            for ft in tensions:
                for delta in (-tol, tol):
                    untuned = max(untuned, _peak_at(*args, cable, fk, ft, delta))
                    # the setting at fitting: within the travel and the adjuster's range,
                    # never over-extending the delivered part
                    lo, hi = rules.fitting_range_mm(cable)
                    lo = max(lo, d_max - part.max_extended_length_mm - delta)
                    hi = max(lo, hi)

                    def f(x, fk=fk, ft=ft, delta=delta, args: _PeakArgs = args):
                        return np.array([_peak_at(*args, xi, fk, ft, delta) for xi in x])

                    x, value = golden_rows(f, np.array([lo]), np.array([hi]))
                    tuned = max(tuned, (float(value[0]), float(x[0])))
        out.append(
            Sensitivity(joint, nominal, *worst, untuned, tuned[0], tuned[1], tol)
        )  # fmt: skip
    return tuple(out)
