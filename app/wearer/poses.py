"""Poses of one design and what the wearer's modules compute from them, each once.

A wearer's report at one pose asks for the chain's kinematics (the shoulder's axes, S, the
elbow, the cuffs' places), the model's torques (springs only, motors on, and again for the
cuffs' support) and the unassisted load several times over: computed afresh by every function
that needs them, that was a dozen forward kinematics per pose. :class:`Poses` computes each on
first use and keeps it. ``wearer_report``, the moments, the misalignment, the cuffs and the
angles and ROM checks (``anatomy.angles``, ``within_rom``, ``rom_violations``) take a Poses of
the same design in place of increments ``dtheta_rad``, with the same results; the block-wise
trajectory helpers (``within_rom_blocks``, ``rom_note``) and ``shoulder.follow`` take plain
increments.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property
from typing import Any

import numpy as np

from app.core.errors import InputError
from app.design.design import Design
from app.design.kinematics import Kinematics, as_batch, forward, theta_rad
from app.model.evaluate import Evaluation, within_limits
from app.wearer.arm_angles import Angles


class Poses:
    """Increments ``dtheta`` (N, 6) rad of ``design`` (not yet checked against Table 2: see
    :attr:`checked`) and, on first use, the absolute angles, the kinematics, the evaluation,
    the wearer's angles and any result kept with :meth:`once`."""

    def __init__(self, design: Design, dtheta_rad: np.ndarray | list | tuple):
        self.design = design
        self.dtheta = as_batch(dtheta_rad)
        self._kept: dict[str, Any] = {}

    @classmethod
    def of(cls, design: Design, dtheta_rad) -> Poses:
        """``dtheta_rad`` itself if it is a Poses of ``design``, else new Poses of it."""
        if not isinstance(dtheta_rad, Poses):
            return cls(design, dtheta_rad)
        if dtheta_rad.design is not design and dtheta_rad.design != design:
            raise InputError("dtheta", "poses of another design", "poses of this design")
        return dtheta_rad

    def __len__(self) -> int:
        return len(self.dtheta)

    @cached_property
    def checked(self) -> np.ndarray:
        """The increments checked against the design's Table 2 limits (InputError outside)."""
        return within_limits(self.design, self.dtheta)

    @cached_property
    def theta(self) -> np.ndarray:
        """Absolute angles th0 + dth, rad, (N, 6)."""
        return theta_rad(self.design, self.dtheta)

    @cached_property
    def checked_theta(self) -> np.ndarray:
        """:attr:`theta` once the increments passed the Table 2 check (InputError if not)."""
        within = self.checked
        return self.theta if within is self.dtheta else theta_rad(self.design, within)

    @cached_property
    def kinematics(self) -> Kinematics:
        return forward(self.design, self.theta)

    @cached_property
    def evaluation(self) -> Evaluation:
        """The model at the checked increments (app.model.evaluate, static)."""
        return Evaluation(self.design, self.checked)

    @cached_property
    def angles(self) -> Angles:
        return Angles(self.theta)

    def once(self, key: str, compute: Callable[[], Any]) -> Any:
        """``compute()`` the first time ``key`` is asked for, the kept value after."""
        if key not in self._kept:
            self._kept[key] = compute()
        return self._kept[key]
