"""A design study

Many candidate designs at once: a grid of two design keys, judged over Mov 1-3.

``app.studies.study``, the library behind ``python -m app study``, evaluates candidates that
differ from a base design (here the paper's) in a few keys, in batches, without turning each into
a ``Design``. Here a small grid: the R4 spring's free length d04 and its anchor c4 (mm), 5 x 3
candidates, each over Mov 1-3 (Table 3, 3003 poses); a larger grid (``--vary d04=0:60:61``)
takes well under a second too. For each candidate the study keeps, per joint, the peak |motor
torque| (the balanced torque, holding - spring) and the peak |holding torque|, the motors' use
of the fitted motor's continuous rating, the stiffness in use (synthesised for each candidate),
the largest spring force, and whether a candidate is a design at all (a free length longer than
the spring's shortest length is not).

Printed: the study's summary, and the peak motor torque at one joint (``--joint``, default R4)
over the grid in N*mm.

    python examples/04_design_study.py [--vary d04=30:70:5 --vary c4=20:40:3] [--joint R4]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

CHECKOUT = Path(__file__).resolve().parents[1]
if (CHECKOUT / "app").is_dir():  # run from a checkout: its app package, not an installed one
    sys.path.insert(0, str(CHECKOUT))

from app import Design  # noqa: E402
from app.design.actuators import MOTOR_JOINTS, load_catalogue  # noqa: E402
from app.design.design import JOINTS  # noqa: E402
from app.design.fields import UNITS  # noqa: E402
from app.io.study_text import study_summary  # noqa: E402
from app.io.trajectory import task_segments  # noqa: E402
from app.studies import study  # noqa: E402

GRID = ("d04=30:70:5", "c4=20:40:3")  # the paper's d04 = 50 mm and c4 = 30 mm are on it


def main(
    vary: tuple[str, ...] = GRID,
    tasks: tuple[str, ...] = ("movements",),
    joint: str = "R4",
    design_file: Path | None = None,
) -> dict:
    """A grid study around ``design_file`` (None: the paper's design): each ``vary`` is
    'KEY=LO:HI:N' (file units, N values inclusive; one or more), over ``tasks`` ('movements',
    'workspace', trajectory CSVs). Returns the study result (app.studies.study.StudyResult), the
    peak |motor torque| at ``joint`` shaped like the grid (N*mm, NaN where a candidate is no
    design) and the best candidate's keys (lowest worst motor use)."""
    if joint not in JOINTS:
        raise SystemExit(f"--joint {joint} is invalid: expected one of {', '.join(JOINTS)}")
    design = Design.paper() if design_file is None else Design.load(design_file)
    task_set = study.Tasks.from_segments(task_segments(design, list(tasks)))
    axes = [study.Axis.parse(v) for v in vary]
    catalogue = load_catalogue()  # the motors the candidates are judged against
    ratings_nm = [catalogue.fitted_actuator(j).continuous_torque_nm for j in MOTOR_JOINTS]
    result = study.run(design, study.grid_values(design, axes), task_set, ratings_nm, axes=axes)

    print(study_summary(result))
    col = JOINTS.index(joint)
    peak = np.where(result.valid, result.peak_balanced[:, col] * 1e3, np.nan)  # N*m -> N*mm
    grid = peak.reshape(result.shape)
    print(f"peak |motor torque| at {joint} over {', '.join(task_set.names)}, N*mm:")
    rows, cols = axes[0], axes[1] if len(axes) > 1 else None
    cells = grid if cols is not None else grid[:, None]
    head = [f"{v:g}" for v in cols.values] if cols is not None else [joint]
    label = f"{rows.key} {UNITS[rows.key]}" + (f" \\ {cols.key} {UNITS[cols.key]}" if cols else "")
    print(f"  {label:>16}" + "".join(f"{h:>10}" for h in head))
    for value, row in zip(rows.values, cells.reshape(len(rows.values), -1), strict=True):
        print(
            f"  {value:16g}" + "".join("-".rjust(10) if np.isnan(v) else f"{v:10.1f}" for v in row)
        )
    best = result.best()
    best_keys = None if best is None else {k: float(result.values[k][best]) for k in result.varied}
    if np.isnan(grid).any():
        print("  (-: not a design; the summary above says why)")
    print(f"in {result.seconds:.3f} s ({len(result)} candidates x {len(task_set)} poses)")
    return {"result": result, "peak_nmm": grid, "best": best_keys}


def _parse_args(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vary", action="append", metavar="KEY=LO:HI:N", help="repeat for a grid")
    p.add_argument("--tasks", nargs="+", default=["movements"], help="movements, workspace, CSV")
    p.add_argument("--joint", default="R4", choices=JOINTS)
    p.add_argument("--design", dest="design_file", type=Path, metavar="F")
    args = vars(p.parse_args(argv))
    args["vary"] = tuple(args["vary"] or GRID)
    args["tasks"] = tuple(args["tasks"])
    return args


if __name__ == "__main__":
    main(**_parse_args())
