"""The figures of merit a study picture can show: label, unit and values per design, read from
a StudyResult (torques N*m -> N*mm, uses and shares -> %). The figures themselves are the
study's (app.studies.study) and, for the springs' shares, app.studies.workspace's."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from app.studies.study import MOTOR_JOINTS, StudyResult
from app.studies.workspace import peak_spring_share
from app.ui.readouts.common import NMM_PER_NM


@dataclass(frozen=True)
class Figure:
    """A figure of merit of a study: label, unit, and its values (C,) from a result."""

    label: str
    unit: str
    values: Callable[[StudyResult], np.ndarray]


def _peak(col: int) -> Callable[[StudyResult], np.ndarray]:
    return lambda r: r.peak_balanced[:, col] * NMM_PER_NM


def _motor_use(i: int) -> Callable[[StudyResult], np.ndarray]:
    return lambda r: r.motor_use[:, i] * 100


def _spring_force(i: int) -> Callable[[StudyResult], np.ndarray]:
    return lambda r: r.spring_force_max[:, i]


def _spring_share(col: int) -> Callable[[StudyResult], np.ndarray]:
    return lambda r: peak_spring_share(r.peak_holding[:, col], r.peak_balanced[:, col]) * 100


FIGURES: dict[str, Figure] = {
    "worst_motor_use": Figure(
        "worst motor use (peak / continuous rating)", "%", lambda r: r.worst_motor_use * 100
    ),
    **{
        f"motor_use_{j}": Figure(
            f"{j} motor use (peak / continuous rating)",
            "%",
            _motor_use(i),
        )
        for i, j in enumerate(MOTOR_JOINTS)
    },
    **{
        f"peak_{j}": Figure(f"peak |{j} motor torque|" if j != "R1" else "peak |R1 residual|",
                            "N·mm", _peak(i))
        for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5")) if i
    },
    **{
        f"spring_force_{j}": Figure(f"largest {j} spring force", "N",
                                    _spring_force(i))
        for i, j in enumerate(("R1", "R4", "R5"))
    },
    **{
        f"spring_share_{j}": Figure(
            f"{j} share carried by the spring (1 - peak motor / peak holding)", "%",
            _spring_share(c))
        for j, c in (("R1", 1), ("R4", 4), ("R5", 5))
    },
}  # fmt: skip
