"""Evaluate a design

The holding, spring and balanced torques of a design at two poses, and its springs' stiffness.

The paper's design (Bilancia & Berselli 2021) is evaluated at its initial pose and at the end
of Mov 3 (Table 3: increments 0, -15, -5, 15, -45, -100 deg), through the one call the whole
package is built on, ``app.evaluate(design, dtheta_rad)``. The torques come out in N*m, one row
per pose; here they are printed in N*mm, as the paper gives them:

* holding: what an actuator at each joint supplies to hold the pose (positive about the axis);
* spring: what the three springs (at R1, R4, R5) supply about their joints;
* balanced: holding - spring, what the motors still supply.

Then the same for a design read from a file (``Design.load``; default ``examples/realistic.json``:
the paper's design with masses for the device's links and motors), which shows how much the
device's own weight adds. The spring stiffness printed is the one in use: the paper synthesises
it from the design (Eqs. 42-44) when the file gives none.

    python examples/01_evaluate_design.py [--design F.json] [--dtheta D0 .. D5]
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
from app.core.paths import example  # noqa: E402
from app.design.design import JOINTS, SPRING_JOINTS  # noqa: E402
from app.studies.movements import TABLE3_DEG  # noqa: E402

REALISTIC = example("realistic.json")  # beside this file, in a checkout or a wheel
MOV3_END_DEG = TABLE3_DEG["mov3"]  # (0, -15, -5, 15, -45, -100)


def torque_table(design: Design, poses_deg: dict[str, tuple[float, ...]]) -> dict[str, dict]:
    """Per named pose: holding (6,), spring (6,: NaN where no spring) and balanced (6,), N*mm."""
    names = list(poses_deg)
    ev = evaluate(design, np.radians([poses_deg[n] for n in names]))  # (N, 6) rad in, N*m out
    spring6 = np.full((len(names), 6), np.nan)
    spring6[:, [int(j[1]) for j in SPRING_JOINTS]] = ev.spring
    return {
        name: {
            "dtheta_deg": tuple(poses_deg[name]),
            "holding_nmm": ev.holding[i] * 1e3,
            "spring_nmm": spring6[i] * 1e3,
            "balanced_nmm": ev.balanced[i] * 1e3,
        }
        for i, name in enumerate(names)
    }


def print_table(title: str, design: Design, table: dict[str, dict]) -> np.ndarray:
    """Print the table and the stiffness in use; returns the stiffness (3,), N/mm."""
    print(title)
    print(f"  {'pose':<14}{'torque, N*mm':<14}" + "".join(f"{j:>10}" for j in JOINTS))
    for name, row in table.items():
        for n, key in enumerate(("holding_nmm", "spring_nmm", "balanced_nmm")):
            cells = "".join(
                "-".rjust(10) if np.isnan(v) else f"{round(v, 2) + 0.0:10.2f}" for v in row[key]
            )
            print(f"  {name if n == 0 else '':<14}{key.split('_')[0]:<14}{cells}")
    k_n_per_mm = evaluate(design, np.zeros(6)).stiffness * 1e-3  # N/m -> N/mm
    print("  spring stiffness in use:")
    for j, k in zip(SPRING_JOINTS, k_n_per_mm, strict=True):
        part, _ = design.spring_part(j)
        given = getattr(design, "k" + j[1]) is not None
        source = f"part {part.part}" if part else "given" if given else "synthesised"
        print(f"    k{j[1]} = {k:.3f} N/mm at {j} ({source})")
    return k_n_per_mm


def main(
    design_file: Path | None = REALISTIC,
    dtheta_deg: tuple[float, ...] = MOV3_END_DEG,
) -> dict[str, dict]:
    """Evaluate the paper's design, then ``design_file`` (None: skip it), at the initial pose
    and at ``dtheta_deg`` (6 increments, deg; default Mov 3's end). Returns, per design
    ('paper', 'loaded'), the torque rows of each pose ('initial', 'end') in N*mm and the
    stiffness in use, N/mm."""
    poses = {"initial": (0.0,) * 6, "end": tuple(float(v) for v in dtheta_deg)}
    print(f"poses: initial = 0 x 6 deg; end = {', '.join(f'{v:g}' for v in poses['end'])} deg")
    out: dict[str, dict] = {}
    designs = {"paper": ("The paper's design", Design.paper())}
    if design_file is not None:
        designs["loaded"] = (f"The design in {Path(design_file).name}", Design.load(design_file))
    for key, (title, design) in designs.items():
        table = torque_table(design, poses)
        k = print_table(title, design, table)
        out[key] = {"poses": table, "stiffness_n_per_mm": k}
    if "loaded" in out:
        extra = (
            out["loaded"]["poses"]["end"]["holding_nmm"]
            - out["paper"]["poses"]["end"]["holding_nmm"]
        )
        worst = int(np.argmax(np.abs(extra)))
        print(
            f"at the end pose the loaded design's holding torque differs from the paper's by up "
            f"to {extra[worst]:+.1f} N*mm (at {JOINTS[worst]})"
        )
    return out


def _parse_args(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--design", dest="design_file", type=Path, default=REALISTIC, metavar="F")
    p.add_argument("--dtheta", dest="dtheta_deg", type=float, nargs=6, default=MOV3_END_DEG)
    return vars(p.parse_args(argv))


if __name__ == "__main__":
    main(**_parse_args())
