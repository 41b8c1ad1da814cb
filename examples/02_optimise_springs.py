"""Optimise the springs

Choose the three springs of a design for a task, and see what the motors gain.

The optimiser behind ``python -m app optimize-springs`` runs on the paper's design (or a design
file) over a task set, by default the paper's Mov 1-3 (Table 3, 1001 poses each):

* by default, catalogue parts (``app.studies.optimize_parts.optimise_spring_parts``): for each
  spring a part of the spring catalogue, its adjuster setting (the cable) and its attachment b, c,
  within the installation rules, ranked by the worst case over the stock tolerances;
* with ``--ideal``, idealised springs (``app.studies.optimize.optimise_springs``): continuous
  b, c, d0 and k.

Both minimise the worst-case motor torque at each spring's joint. The result is judged here by a
fresh evaluation of the chosen design over the same poses: the peak |motor torque| (the balanced
torque, holding - spring) per joint before and after, in N*mm. R0, R2 and R3 carry no spring;
they change only through the springs' own mass (catalogue parts). The chosen design is written
as a design file only when ``--out F.json`` is given.

    python examples/02_optimise_springs.py [--design F.json] [--ideal] [--tasks movements]
                                           [--out OPTIMISED.json]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

CHECKOUT = Path(__file__).resolve().parents[1]
if (CHECKOUT / "app").is_dir():  # run from a checkout: its app package, not an installed one
    sys.path.insert(0, str(CHECKOUT))

from app import Design, evaluate  # noqa: E402
from app.design.design import JOINTS, SPRING_JOINTS  # noqa: E402
from app.io.trajectory import task_poses  # noqa: E402
from app.studies.optimize import optimise_springs  # noqa: E402
from app.studies.optimize_parts import optimise_spring_parts  # noqa: E402


def peak_motor_nmm(design: Design, dtheta_rad: np.ndarray) -> np.ndarray:
    """max |balanced torque| over the poses, per joint R0..R5, N*mm, (6,)."""
    return np.abs(evaluate(design, dtheta_rad).balanced).max(axis=0) * 1e3


def main(
    design_file: Path | None = None,
    tasks: str = "movements",
    ideal: bool = False,
    out: Path | None = None,
) -> dict:
    """Optimise the springs of ``design_file`` (None: the paper's design) for ``tasks``
    ('movements', 'workspace' or a trajectory CSV), with catalogue parts or, ``ideal``,
    idealised springs; write the chosen design to ``out`` (a .json path) if given. Returns the
    chosen design, the peak |motor torque| per joint before and after (N*mm, (6,) each) and
    the path written (or None)."""
    design = Design.paper() if design_file is None else Design.load(design_file)
    poses = task_poses(design, tasks)  # (T, 6) rad
    if ideal:
        chosen = optimise_springs(design, poses, objective="max").design
    else:
        chosen = optimise_spring_parts(design, poses, "max").design
    before, after = peak_motor_nmm(design, poses), peak_motor_nmm(chosen, poses)

    kind = "idealised springs" if ideal else "catalogue springs"
    print(f"{kind} for the worst-case motor torque over {tasks} ({len(poses)} poses)")
    print(
        f"  {'spring':<7}{'part':<18}{'cable mm':>9}{'b mm':>8}{'c mm':>8}{'d0 mm':>8}{'k N/mm':>9}"
    )
    stiffness = evaluate(chosen, poses[:1]).stiffness * 1e-3  # N/m -> N/mm
    for j, k in zip(SPRING_JOINTS, stiffness, strict=True):
        b, c, d0, _ = chosen.spring(j)
        part, cable_mm = chosen.spring_part(j)
        name, cable = (part.part, f"{cable_mm:.1f}") if part else ("idealised", "-")
        print(f"  {j:<7}{name:<18}{cable:>9}{b:8.1f}{c:8.1f}{d0:8.1f}{k:9.3f}")
    print(f"  {'joint':<7}{'peak |motor torque| before, N*mm':>34}{'after, N*mm':>14}{'change':>9}")
    for j, v0, v1 in zip(JOINTS, before, after, strict=True):
        change = f"{v1 / v0 - 1:+8.0%}" if v0 > 1e-6 else "       -"
        print(f"  {j:<7}{v0:34.1f}{v1:14.1f} {change}")
    spring_cols = [int(j[1]) for j in SPRING_JOINTS]
    print(
        f"  largest at a spring's joint: {before[spring_cols].max():.1f} N*mm before, "
        f"{after[spring_cols].max():.1f} N*mm after"
    )
    if out is not None:
        chosen.save(out)
        print(f"wrote {out}")
    return {"design": chosen, "before_nmm": before, "after_nmm": after, "out": out}


def _parse_args(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--design", dest="design_file", type=Path, metavar="F")
    p.add_argument("--tasks", default="movements", help="movements, workspace or FILE.csv")
    p.add_argument("--ideal", action="store_true", help="idealised springs, not catalogue parts")
    p.add_argument("--out", type=Path, metavar="F.json", help="write the chosen design here")
    return vars(p.parse_args(argv))


if __name__ == "__main__":
    main(**_parse_args())
