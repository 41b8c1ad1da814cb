"""Design for the wearer: catalogue springs (part, adjuster setting, b, c, within the
installation rules) and the cuffs' placement chosen for a task mix's shoulder relief at the
worn device's equilibrium, with the motor peak beside it (a Pareto front).

The equilibrium costs a few ms per pose in a batch, the part search thousands of spring
evaluations, so the search runs on a cheap surrogate and the few candidates it gives are
ranked at the full equilibrium:

1. Surrogate (app.studies.wearer_bound's rigid reading): per pose, the total torque about R4
   and R5 that makes the shoulder moment least. The part optimiser (app.studies.optimize_parts,
   the installation rules and the catalogue) fits R4's spring to a blend of the device's target
   (the holding torque, alpha = 0: today's device optimum) and that torque (alpha = 1), for each
   alpha of ALPHAS; R5 and R1 keep the device's targets (R5 balances the elbow).
2. Rank: each candidate's objectives at equilibrium (app.studies.wearer_objectives); those that
   keep at most MAX_SHARE_WORSE of the time worse than no device and at least MIN_BELOW of it
   below the discomfort pressure come first, then the mean relief; reliefs within TIE_PCT are
   a tie, decided by the relief in the bound's reading.
3. The cuffs of the best: each placement of CUFF_PLACES (fractions of l4 from S and of l5 from
   the elbow), ranked the same way. Cuff placement moves where the cuffs press, not the moment's
   total in the rigid reading; at equilibrium it changes how the device settles.

The Pareto front: the candidates no other beats on both the motor peak (R4, R5, N*mm, less is
better) and the mean relief (more is better).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from app.design.design import Design
from app.design.kinematics import as_batch
from app.model.evaluate import evaluate
from app.studies import wearer_bound
from app.studies.optimize_parts import optimise_spring_parts
from app.studies.wearer_objectives import (
    WearerObjectives,
    checked_shares,
    objectives_of,
    pose_figures,
)
from app.wearer.cuffs import Cuffs

ALPHAS = (0.0, 0.25, 0.5, 0.75, 1.0)
CUFF_PLACES = ((0.5, 0.6), (0.35, 0.6), (0.65, 0.6), (0.5, 0.4), (0.5, 0.8), (0.35, 0.4))
MAX_SHARE_WORSE = 0.15
MIN_BELOW = 0.95
TIE_PCT = 1.0  # mean reliefs at equilibrium this close are a tie: the bound's reading decides

Progress = Callable[[str, float], None]


@dataclass(frozen=True)
class Candidate:
    """One design tried: ``label``, the blend ``alpha`` (None: the design as given), the
    cuffs, its objectives at equilibrium and its relief in the surrogate's reading (%)."""

    label: str
    alpha: float | None
    design: Design
    cuffs: Cuffs
    objectives: WearerObjectives
    rigid_relief_pct: float

    def feasible(self) -> bool:
        o = self.objectives
        return o.share_worse <= MAX_SHARE_WORSE and o.share_below_discomfort >= MIN_BELOW

    def to_dict(self) -> dict:
        return {
            "label": self.label,
            "alpha": self.alpha,
            "cuffs_mm": {"upper_arm": self.cuffs.upper_arm_mm, "forearm": self.cuffs.forearm_mm},
            "rigid_relief_pct": round(self.rigid_relief_pct, 3),
            **self.objectives.to_dict(),
        }


@dataclass(frozen=True)
class WearerDesign:
    """The result: ``chosen`` (its design and cuffs), every candidate, the Pareto front, and
    per bound name (app.studies.wearer_bound.BOUNDS) the task's bound (%, over the trusted
    poses) with the chosen design's relief in that reading and its share of the bound."""

    chosen: Candidate
    candidates: tuple[Candidate, ...]
    front: tuple[Candidate, ...]
    bounds_pct: dict[str, float]
    trusted_share: float

    @property
    def design(self) -> Design:
        return self.chosen.design

    def share_of_bound(self) -> float:
        """The chosen design's rigid-reading relief over the sprung joints' bound (R4), 0..1."""
        return self.chosen.rigid_relief_pct / self.bounds_pct["R4"]

    def to_dict(self) -> dict:
        d = {
            "chosen": self.chosen.to_dict(),
            "bounds_pct": {k: round(v, 3) for k, v in self.bounds_pct.items()},
            "share_of_bound": round(self.share_of_bound(), 4),
            "trusted_share": round(self.trusted_share, 4),
            "candidates": [c.to_dict() for c in self.candidates],
            "pareto_front": [c.label for c in self.front],
        }
        d["verdict"] = verdict(d)
        return d


def verdict(doc: dict) -> str:
    """One plain sentence: does the chosen design help the wearer at equilibrium? (The bound's
    share is in the rigid reading and can read high where the worn device hinders.)"""
    c = doc["chosen"]
    rel, worse = c["mean_relief_pct"], 100 * c["share_worse"]
    if rel < 0:
        best = max(x["mean_relief_pct"] for x in doc["candidates"])
        return (
            f"With springs only, this device makes the wearer's shoulder work harder at this task "
            f"({rel:.0f}% at equilibrium; the best spring tried {best:.0f}%): the share of the "
            "bound is the rigid reading, which does not hold for the worn device. Use the motors "
            "here, or a spring at a joint that has none (the R2/R3 bounds above)."
        )
    if worse > 15:
        return (
            f"It relieves the wearer's shoulder by {rel:.0f}% on average at equilibrium, but makes "
            f"it work harder {worse:.0f}% of the time."
        )
    return f"It relieves the wearer's shoulder by {rel:.0f}% on average at equilibrium."


def task_bounds(design: Design, dtheta_rad, shares=None) -> tuple[dict[str, float], np.ndarray]:
    """({bound name: relief %}, trusted (N,) bool): each bound of app.studies.wearer_bound over
    the poses it trusts (all poses if it trusts none), weighted by ``shares``."""
    dth = as_batch(dtheta_rad)
    w = checked_shares(shares, len(dth))
    out, rows = {}, np.ones(len(dth), bool)
    for name in wearer_bound.BOUNDS:
        b = wearer_bound.shoulder_bound(design, dth, name)
        rows = b.trusted if b.trusted.any() else np.ones(len(dth), bool)
        out[name] = b.relief_pct(w, rows)
    return out, rows


def _rigid_relief(design: Design, dth, w, rows) -> float:
    return wearer_bound.shoulder_bound(design, dth, "R4").design_relief_pct(w, rows)


def _candidate(label, alpha, design, cuff_set, dth, w, rows) -> Candidate:
    obj = objectives_of(design, dth, w, pose_figures(design, dth, cuff_set))
    return Candidate(label, alpha, design, cuff_set, obj, _rigid_relief(design, dth, w, rows))


def ranked_best(candidates) -> Candidate:
    """The best candidate: the feasible ones (Candidate.feasible) if any; among them those
    within TIE_PCT of the best mean relief at equilibrium; of those the best relief in the
    bound's reading, then (the same springs, other cuffs) the best at equilibrium."""
    pool = [c for c in candidates if c.feasible()] or list(candidates)
    top = max(c.objectives.mean_relief_pct for c in pool)
    near = [c for c in pool if c.objectives.mean_relief_pct >= top - TIE_PCT]
    return max(near, key=lambda c: (round(c.rigid_relief_pct, 6), c.objectives.mean_relief_pct))


def pareto_front(candidates) -> tuple[Candidate, ...]:
    """The candidates no other is at least as good as on both motor peak (less) and mean
    relief (more) and better on one; by motor peak."""
    out = []
    for c in candidates:
        a = c.objectives
        beaten = any(
            o.objectives.motor_peak_nmm <= a.motor_peak_nmm
            and o.objectives.mean_relief_pct >= a.mean_relief_pct
            and (
                o.objectives.motor_peak_nmm < a.motor_peak_nmm
                or o.objectives.mean_relief_pct > a.mean_relief_pct
            )
            for o in candidates
        )
        if not beaten:
            out.append(c)
    return tuple(sorted(out, key=lambda c: c.objectives.motor_peak_nmm))


def optimise_for_wearer(
    design: Design,
    dtheta_rad,
    shares=None,
    cuff_set: Cuffs | None = None,
    objective: str = "rms",
    alphas=ALPHAS,
    place_cuffs: bool = True,
    progress: Progress | None = None,
) -> WearerDesign:
    """Choose the springs (and the cuffs' placement, ``place_cuffs``) of ``design`` for the
    wearer over the poses ``dtheta_rad`` ((N, 6) rad) with time ``shares`` (None: equal); see
    the module. ``objective`` ('rms' or 'max') is the surrogate fit's; ``cuff_set`` the cuffs
    (default Cuffs(): their stiffness, widths and sizes stay, only positions are tried)."""
    dth = as_batch(dtheta_rad)
    w = checked_shares(shares, len(dth))
    cuff_set = Cuffs() if cuff_set is None else cuff_set

    def say(what: str, fraction: float) -> None:
        if progress is not None:
            progress(what, fraction)

    rows = task_bounds(design, dth, w)[1]
    cands = [_candidate("as given", None, design, cuff_set, dth, w, rows)]
    say("device optimum (alpha 0)", 0.05)
    device = optimise_spring_parts(design, dth, objective).design
    ev = evaluate(device, dth)
    ideal = wearer_bound.ideal_r4_torque_nm(device, dth) - ev.spring[:, 2]
    hold4 = ev.holding[:, 4]
    for i, alpha in enumerate(alphas):
        say(f"springs for alpha {alpha:g}", 0.1 + 0.7 * i / max(len(alphas), 1))
        if alpha == 0.0:
            d = device
        else:
            target = (1.0 - alpha) * hold4 + alpha * ideal
            d = optimise_spring_parts(design, dth, objective, targets_nm={"R4": target}).design
        cands.append(_candidate(f"alpha {alpha:g}", alpha, d, cuff_set, dth, w, rows))
    best = ranked_best(cands)
    placed = [best]
    if place_cuffs:
        say("cuff placement", 0.85)
        for fu, ff in CUFF_PLACES:
            c = _placed(cuff_set, best.design, fu, ff)
            if c is None or c == best.cuffs:
                continue
            label = f"{best.label}, cuffs {c.upper_arm_mm:g}/{c.forearm_mm:g} mm"
            placed.append(_candidate(label, best.alpha, best.design, c, dth, w, rows))
    chosen = ranked_best(placed)
    bounds = task_bounds(chosen.design, dth, w)[0]  # its own masses: the bound it is held to
    say("done", 1.0)
    return WearerDesign(chosen, tuple(cands + placed[1:]), pareto_front(cands), bounds,
                        float(np.mean(rows)))  # fmt: skip


def _placed(cuff_set: Cuffs, design: Design, fu: float, ff: float) -> Cuffs | None:
    """``cuff_set`` with its cuffs at fractions ``fu`` of l4 and ``ff`` of l5, or None where a
    cuff would not sit on its link."""
    from dataclasses import replace

    from app.core.errors import InputError

    up, fore = round(fu * design.l4, 1), round(ff * design.l5, 1)
    c = replace(cuff_set, upper_arm_mm=up, forearm_mm=fore)
    try:
        c.positions_mm(design)
    except InputError:
        return None
    return c
