"""The one spring optimiser: what ``python -m app optimize-springs`` and the browser's Design
tools tab both call, with the same defaults. By default it chooses catalogue parts within the
design's installation rules (app.studies.optimize_parts, ranked by the tuned worst case over
the stock tolerances); idealised springs (app.studies.optimize: continuous b, c, d0, k, no part,
no installation rule) only when asked, and the result then says it is idealised."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.design.design import Design
from app.studies.optimize import OptimisationResult, optimise_springs
from app.studies.optimize_parts import PartBounds, PartsResult, optimise_spring_parts

# what the springs are chosen as: catalogue parts (the default) or idealised springs
KINDS = ("parts", "ideal")
KIND_WORDS = {
    "parts": "catalogue parts within the installation rules",
    "ideal": "idealised springs (no catalogue part, no installation rule)",
}
# the parts' ranking (app.studies.optimize_parts.MODES): tuned is the default
DEFAULT_MODE = "tuned"

Progress = Callable[[str, float], None]  # (what is being done, fraction done)


@dataclass(frozen=True)
class SpringOptimisation:
    """What the optimiser returns. ``design``: the full optimised design; ``kind``: "parts" or
    "ideal"; ``result``: the optimiser's own figures (PartsResult or OptimisationResult), which
    a caller judges by a fresh evaluation of ``design`` (app.io.optimiser), not by these."""

    design: Design
    objective: str
    kind: str
    result: PartsResult | OptimisationResult

    @property
    def idealised(self) -> bool:
        return self.kind == "ideal"


def optimise(
    design: Design,
    dtheta_rad: np.ndarray,
    objective: str = "max",
    *,
    ideal: bool = False,
    max_force_n: float | None = None,
    max_length_mm: float | None = None,
    mode: str | None = None,
    progress: Progress | None = None,
) -> SpringOptimisation:
    """Choose the three springs of ``design`` for the task poses ``dtheta_rad`` (T, 6), rad,
    minimising the ``objective`` ("max" or "rms") of the motor torque left at R1, R4, R5.

    Default: catalogue parts (part, adjuster setting, b, c) within the installation rules,
    ``mode`` (app.studies.optimize_parts.MODES, default "tuned") ranking them, ``max_force_n``
    and ``max_length_mm`` optional limits. ``ideal``: idealised springs (b, c, d0, k); the
    parts-only options are then refused, naming them."""
    if ideal:
        given = {
            "max_force_n": max_force_n,
            "max_length_mm": max_length_mm,
            "mode": mode,
        }
        extra = [k for k, v in given.items() if v is not None]
        if extra:
            raise InputError(
                ", ".join(extra),
                [given[k] for k in extra],
                "none with idealised springs: an idealised spring has no maximum load or "
                "length and no stock tolerance (they apply to catalogue parts)",
            )

        def step(fraction: float) -> None:
            if progress is not None:
                progress("optimising idealised springs", fraction)

        ideal_result = optimise_springs(design, dtheta_rad, objective=objective, progress=step)
        return SpringOptimisation(ideal_result.design, objective, "ideal", ideal_result)

    def part_step(joint: str, fraction: float) -> None:
        if progress is not None:
            progress(f"choosing parts: {joint}", fraction)

    bounds = PartBounds(max_force_n=max_force_n, max_length_mm=max_length_mm)
    parts = optimise_spring_parts(
        design,
        dtheta_rad,
        objective,
        bounds,
        progress=part_step,
        mode=DEFAULT_MODE if mode is None else mode,
    )
    return SpringOptimisation(parts.design, objective, "parts", parts)
