"""The design workspace (Fig. 9): end-effector points over the permitted increments."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .design import Design
from .model import Evaluation, evaluate


@dataclass(frozen=True)
class Workspace:
    """N sampled poses. dtheta_rad: (N, 6); evaluation: their torques and Q (m)."""

    dtheta_rad: np.ndarray
    evaluation: Evaluation

    @property
    def Q(self) -> np.ndarray:  # noqa: N802 - the paper's symbol
        return self.evaluation.Q


def sample_increments(
    design: Design, n: int, all_joints: bool = False, seed: int = 0
) -> np.ndarray:
    """Uniform random increments within Table 2's ranges, rad, (n, 6), reproducible by ``seed``.

    As in Fig. 9, th5 stays at th5,0 unless ``all_joints``.
    """
    if n < 1:
        raise ValueError(f"n = {n} is invalid: expected at least 1 point")
    rng = np.random.default_rng(seed)
    lo = np.radians(design.dtheta_min_deg)
    hi = np.radians(design.dtheta_max_deg)
    u = rng.random((n, 6))
    dtheta = lo + u * (hi - lo)
    if not all_joints:
        dtheta[:, 5] = 0.0
    return dtheta


def sample(design: Design, n: int = 20_000, all_joints: bool = False, seed: int = 0) -> Workspace:
    dtheta = sample_increments(design, n, all_joints, seed)
    return Workspace(dtheta, evaluate(design, dtheta))
