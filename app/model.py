"""``evaluate``: one design and a batch of joint increments in, every model quantity out (SI)."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from functools import cached_property

import numpy as np

from . import kinematics, springs, statics
from .design import Design

_CHUNK = 8192  # rows per block: keeps every temporary in the CPU cache
_PARALLEL_MIN = 200_000  # below this, threads cost more than they save
_POOL: ThreadPoolExecutor | None = None


def _pool() -> ThreadPoolExecutor:
    global _POOL
    if _POOL is None:
        _POOL = ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1)))
    return _POOL


def _torques_block(
    design: Design, theta: np.ndarray, holding: np.ndarray, spring: np.ndarray
) -> None:
    s, c = statics.sincos(theta)
    holding[:] = statics.holding_from_sincos(design, s, c)
    spring[:] = springs.torques_from_sincos(design, s, c)


def torques(design: Design, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Holding (N, 6) and spring (N, 3) torques in N*m for absolute angles ``theta`` (N, 6), rad.

    Works through cache-sized blocks, on several threads for large batches (numpy releases the
    GIL inside its loops).
    """
    n = theta.shape[0]
    holding = np.empty((n, 6))
    spring = np.empty((n, 3))
    starts = range(0, n, _CHUNK)

    def run(i: int) -> None:
        j = min(i + _CHUNK, n)
        _torques_block(design, theta[i:j], holding[i:j], spring[i:j])

    if n >= _PARALLEL_MIN:
        list(_pool().map(run, starts))
    else:
        for i in starts:
            run(i)
    return holding, spring


class Evaluation:
    """The model's answer for one design and N poses. SI units throughout.

    dtheta: (N, 6) joint increments, rad.   theta: (N, 6) absolute angles, rad.
    holding: (N, 6) holding torque tau = dV/dth, N*m (what an actuator supplies to hold).
    spring: (N, 3) torque each spring (R1, R4, R5) applies about its joint, N*m.
    balanced: (N, 6) holding - spring (R0, R2, R3 unchanged), N*m.
    stiffness: (3,) stiffness in use for R1, R4, R5, N/m.
    Q, kinematics, spring_length: computed on first access.
    """

    def __init__(self, design: Design, dtheta: np.ndarray):
        self.design = design
        self.dtheta = dtheta
        self.theta = kinematics.theta_rad(design, dtheta)
        self.holding, self.spring = torques(design, self.theta)
        self.stiffness = np.array(springs.stiffness_n_per_mm(design)) * 1e3

    def __len__(self) -> int:
        return self.dtheta.shape[0]

    @cached_property
    def balanced(self) -> np.ndarray:
        out = self.holding.copy()
        out[:, springs.SPRING_COLUMNS] -= self.spring
        return out

    @cached_property
    def Q(self) -> np.ndarray:  # noqa: N802 - the paper's symbol
        """End effector (Eq. 18), m, (N, 3), base frame."""
        return kinematics.end_effector(self.design, self.theta)

    @cached_property
    def kinematics(self) -> kinematics.Kinematics:
        return kinematics.forward(self.design, self.theta)

    @cached_property
    def spring_length(self) -> np.ndarray:
        """d1, d4, d5 in m, (N, 3)."""
        s, c = statics.sincos(self.theta)
        return springs.lengths_from_sincos(self.design, s, c)

    @cached_property
    def spring_force(self) -> np.ndarray:
        """Spring force k (d - d0) in N, (N, 3): positive in tension."""
        return self.stiffness * (self.spring_length - self.free_length)

    @property
    def free_length(self) -> np.ndarray:
        return np.array([self.design.spring(j)[2] for j in springs.SPRING_JOINTS]) * 1e-3


def evaluate(design: Design, dtheta_rad: np.ndarray | list | tuple) -> Evaluation:
    """Evaluate ``design`` at joint increments ``dtheta_rad``, (6,) or (N, 6), radians.

    Zero increments are the initial pose of Table 2. Returns an :class:`Evaluation` whose
    arrays always have a leading batch axis.
    """
    return Evaluation(design, kinematics.as_batch(dtheta_rad))
