"""The wearer's objectives of a design over a task mix, at the worn device's equilibrium.

A task mix is poses (N, 6) rad (the device's increments that put the arm in each posture,
app.wearer.tasks.posture_increments) with time shares (N,) summing to 1. At each pose the
device settles on the wearer with its motors off (springs only, app.wearer.coupled); the
wearer's shoulder moment |M| there is set against the unassisted one. Out come:

- ``mean_relief_pct``: the relief of the share-weighted mean |M|, 100 (1 - sum w |M| /
  sum w |M_alone|) % (as app.wearer.tasks.task_summary's);
- ``worst_relief_pct``: the least per-pose relief, % (negative: the device adds load);
- ``share_worse``: the time share of poses where |M| > |M_alone| (made worse than with no
  device), 0..1;
- ``peak_kpa`` and ``share_below_discomfort``: the cuffs' largest pressure and the time share
  of poses with both cuffs below the discomfort threshold (13.7 kPa, app.wearer.cuffs);
- ``misalignment_mean_mm`` (share-weighted) and ``misalignment_max_mm``.

The device objectives stay beside them: ``motor_peak_nmm``, the largest |balanced torque| at
R4 and R5 over the poses (the motors the springs relieve; app.model.evaluate).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from app.core.errors import InputError
from app.core.units import NMM_PER_NM
from app.design.design import Design
from app.design.kinematics import as_batch
from app.model.evaluate import evaluate
from app.wearer import coupled, cuffs
from app.wearer.cuffs import Cuffs
from app.wearer.moments import relief_pct

DISCOMFORT_KPA = cuffs.THRESHOLDS[0].lo_kpa  # 13.7 kPa, Kermavnar et al. 2020 (knee cuff)
SHARE_TOL = 1e-6


@dataclass(frozen=True)
class WearerObjectives:
    """One design over one task mix; units in the names (see the module)."""

    mean_relief_pct: float
    worst_relief_pct: float
    share_worse: float
    peak_kpa: float
    share_below_discomfort: float
    misalignment_mean_mm: float
    misalignment_max_mm: float
    motor_peak_nmm: float

    def to_dict(self) -> dict[str, float]:
        return {k: round(float(v), 4) for k, v in asdict(self).items()}


@dataclass(frozen=True)
class PoseFigures:
    """Per pose (N,): |M| alone and springs only (N*mm), the larger cuff pressure (kPa), the
    misalignment (mm)."""

    alone_nmm: np.ndarray
    springs_nmm: np.ndarray
    kpa: np.ndarray
    misalignment_mm: np.ndarray


def checked_shares(shares, n: int) -> np.ndarray:
    """(n,) shares > 0 summing to 1 (None: equal), else InputError naming ``shares``."""
    if shares is None:
        return np.full(n, 1.0 / n)
    w = np.asarray(shares, dtype=float)
    if w.shape != (n,):
        raise InputError("shares", list(w.shape), f"one share per pose: ({n},)")
    if not (np.all(np.isfinite(w)) and np.all(w > 0)):
        raise InputError("shares", float(w.min()), "time shares > 0")
    if abs(float(w.sum()) - 1.0) > SHARE_TOL:
        raise InputError("shares", round(float(w.sum()), 9), "shares summing to 1")
    return w


def pose_figures(
    design: Design, dtheta_rad, cuff_set: Cuffs | None = None, fitted: str = "initial"
) -> PoseFigures:
    """The per-pose figures at springs-only equilibrium (see the module)."""
    cuff_set = Cuffs() if cuff_set is None else cuff_set
    dth = as_batch(dtheta_rad)
    eq = coupled.equilibrium(design, dth, "off", cuff_set, fitted)
    alone = np.linalg.norm(coupled.unassisted(design, dth, fitted)[0], axis=1) * NMM_PER_NM
    return PoseFigures(
        alone,
        np.linalg.norm(eq.shoulder_nm, axis=1) * NMM_PER_NM,
        eq.pressure_kpa(cuff_set).max(axis=1),
        eq.misalignment_mm,
    )


def objectives_of(design: Design, dtheta_rad, shares, figures: PoseFigures) -> WearerObjectives:
    """The objectives from per-pose ``figures`` (:func:`pose_figures`) and ``shares``."""
    dth = as_batch(dtheta_rad)
    w = checked_shares(shares, len(dth))
    f = figures
    per_pose = relief_pct(f.alone_nmm, f.springs_nmm)
    bal = evaluate(design, dth).balanced[:, 4:6]
    return WearerObjectives(
        mean_relief_pct=float(relief_pct(w @ f.alone_nmm, w @ f.springs_nmm)),
        worst_relief_pct=float(np.nanmin(per_pose)) if np.isfinite(per_pose).any() else np.nan,
        share_worse=float(w @ (f.springs_nmm > f.alone_nmm)),
        peak_kpa=float(f.kpa.max()),
        share_below_discomfort=float(w @ (f.kpa < DISCOMFORT_KPA)),
        misalignment_mean_mm=float(w @ f.misalignment_mm),
        misalignment_max_mm=float(f.misalignment_mm.max()),
        motor_peak_nmm=float(np.abs(bal).max() * NMM_PER_NM),
    )


def wearer_objectives(
    design: Design,
    dtheta_rad,
    shares=None,
    cuff_set: Cuffs | None = None,
    fitted: str = "initial",
) -> WearerObjectives:
    """The wearer's objectives of ``design`` over the poses ``dtheta_rad`` ((N, 6) rad) with
    time ``shares`` ((N,), > 0, summing to 1; None: equal), the cuffs ``cuff_set``."""
    dth = as_batch(dtheta_rad)
    checked_shares(shares, len(dth))
    return objectives_of(design, dth, shares, pose_figures(design, dth, cuff_set, fitted))
