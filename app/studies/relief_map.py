"""Where the worn device helps the wearer's shoulder and where it gets in the way: the
springs-only shoulder relief at the coupled equilibrium (app.wearer.coupled, motors off, every
joint passive) against no device, pose by pose, over a sample of wearable poses.

Per pose: relief = 100 (1 - |M_springs| / |M_alone|), % (app.wearer.moments.relief_pct), M the
moment the wearer's muscles supply about the glenohumeral centre, N*mm. A pose is classed as
"helps" at relief >= HELPS_PCT, "hinders" at relief <= HINDERS_PCT, "same" in between (and where
the arm needs no effort alone). The poses are the first ``n`` of the wearable sampler's stream
(app.studies.workspace.sample_wearable_increments, ``seed``): the same poses every run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.core.units import NMM_PER_NM
from app.design.design import Design
from app.design.kinematics import forward, theta_rad
from app.studies.workspace import sample_wearable_increments
from app.wearer import coupled
from app.wearer.cuffs import Cuffs
from app.wearer.moments import relief_pct

POSES = 1000  # the browser's map: 2.2 s here when idle, batches of CHUNK (1.4-2 ms a pose)
CHUNK = 250  # poses per equilibrium call (one progress step each)
HELPS_PCT = 10.0  # relief at or above this: the device helps here
HINDERS_PCT = -10.0  # at or below this: it gets in the way here
CLASSES = ("helps", "same", "hinders")


@dataclass(frozen=True)
class ReliefMap:
    """N wearable poses of one design. dtheta_rad (N, 6): the wearer's postures (increments);
    Q_m (N, 3): the hand's point (end effector Q, base frame, m); alone_nmm, springs_nmm (N,):
    |shoulder moment| the wearer supplies with no device and with the device worn, springs only
    (motors off), N*mm; relief_pct (N,): per pose, % (NaN: no effort needed alone)."""

    design: Design
    dtheta_rad: np.ndarray
    Q_m: np.ndarray  # noqa: N815 - the paper's symbol
    alone_nmm: np.ndarray
    springs_nmm: np.ndarray
    relief_pct: np.ndarray

    def __len__(self) -> int:
        return len(self.relief_pct)

    @property
    def classes(self) -> np.ndarray:
        """(N,) one of CLASSES per pose (:func:`classify`)."""
        return classify(self.relief_pct)

    def counts(self) -> dict[str, int]:
        """How many poses in each class."""
        c = self.classes
        return {k: int((c == k).sum()) for k in CLASSES}


def classify(relief: np.ndarray) -> np.ndarray:
    """(N,) 'helps' where relief >= HELPS_PCT, 'hinders' where <= HINDERS_PCT, else 'same'
    (NaN, no effort needed alone, included)."""
    r = np.asarray(relief, dtype=float)
    with np.errstate(invalid="ignore"):
        out = np.where(r >= HELPS_PCT, "helps", np.where(r <= HINDERS_PCT, "hinders", "same"))
    return out.astype(object).astype(str)


def relief_map(
    design: Design,
    n: int = POSES,
    seed: int = 0,
    cuffs: Cuffs | None = None,
    progress: Callable[[float], None] | None = None,
) -> ReliefMap:
    """The map over ``n`` wearable poses (see the module), computed in chunks of CHUNK poses;
    ``progress(fraction)`` after each."""
    if not (isinstance(n, int) and n >= 1):
        raise InputError("n", n, "a whole number of poses >= 1")
    dtheta = sample_wearable_increments(design, n, seed=seed)
    alone, springs = np.empty(n), np.empty(n)
    for start in range(0, n, CHUNK):
        rows = slice(start, min(start + CHUNK, n))
        eq = coupled.equilibrium(design, dtheta[rows], "off", cuffs)
        m_alone, _ = coupled.unassisted(design, dtheta[rows])
        alone[rows] = np.linalg.norm(m_alone, axis=1) * NMM_PER_NM
        springs[rows] = np.linalg.norm(eq.shoulder_nm, axis=1) * NMM_PER_NM
        if progress is not None:
            progress(rows.stop / n)
    q = forward(design, theta_rad(design, dtheta)).Q
    return ReliefMap(design, dtheta, q, alone, springs, relief_pct(alone, springs))
