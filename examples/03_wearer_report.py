"""The wearer's side

What the device does for the person wearing it, at one pose.

``app.wearer.wearer_report(design, dtheta_rad)``, the call behind ``python -m app wearer``,
turns a pose of the device into the wearer's view of it:

* the wearer's arm angles (ISB convention: elbow flexion, humeral elevation, plane of
  elevation, humeral rotation) and whether the pose is within a normal active range of motion
  (AAOS by default; ``--rom male`` or ``female`` for the other tables);
* the moment the wearer's muscles supply about the shoulder centre and at the elbow, without the
  device, with the springs only (motors off) and with the motors on, and the relief: the share
  of the unassisted moment the device takes off;
* the shoulder misalignment: how far the wearer's moving shoulder centre is from the device's
  fixed one (the device fitted at its initial pose);
* the force and pressure on the upper-arm and forearm cuffs, against published pressure
  thresholds (measured at the knee: none has been published for the upper arm).

The pose defaults to the end of Mov 3 (Table 3: increments 0, -15, -5, 15, -45, -100 deg).

    python examples/03_wearer_report.py [--dtheta D0 .. D5] [--rom aaos|male|female]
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
from app.studies.movements import TABLE3_DEG  # noqa: E402
from app.wearer import wearer_report  # noqa: E402
from app.wearer.anatomy import ROM_TABLES  # noqa: E402

MOV3_END_DEG = TABLE3_DEG["mov3"]  # (0, -15, -5, 15, -45, -100)


def main(
    dtheta_deg: tuple[float, ...] = MOV3_END_DEG,
    rom: str = "aaos",
    design_file: Path | None = None,
    coupling: str = "elastic",
) -> dict:
    """The wearer's side of ``design_file`` (None: the paper's design) at the pose
    ``dtheta_deg`` (6 increments from the initial pose, deg), range of motion judged against
    the table ``rom``, read as ``coupling`` ('elastic': the device at rest against the arm
    through the elastic cuffs; 'rigid': arm and device as one rigid body). Returns the report's
    document (one entry per pose in each list: deg, N*mm, N, kPa, mm)."""
    design = Design.paper() if design_file is None else Design.load(design_file)
    doc = wearer_report(
        design, np.radians(np.asarray(dtheta_deg, dtype=float)), rom, coupling=coupling
    )

    print(f"pose: increments {', '.join(f'{v:g}' for v in dtheta_deg)} deg ({coupling} reading)")
    print("the wearer's arm (ISB):")
    for key in ("elbow_flexion", "humeral_elevation", "plane_of_elevation", "humeral_rotation"):
        print(f"  {key.replace('_', ' '):<20}{doc[key + '_deg'][0]:8.1f} deg")
    lo, hi = doc["rom"]["elbow_flexion_deg"]
    verdict = "within" if doc["within_rom"][0] else "OUTSIDE"
    print(
        f"  {verdict} the {doc['rom']['name']} range of motion (checked: elbow flexion from {lo:g} "
        f"to {hi:g} deg, humeral elevation against the table's limit in its plane)"
    )
    print(f"  {'moment the wearer supplies, N*mm':<34}{'alone':>9}{'springs':>9}{'motors':>9}")
    for part in ("shoulder", "elbow"):
        m = doc[f"{part}_moment_nmm"]
        relief = doc["relief"][f"{part}_springs_only"]["mean_pct"]
        relief_text = "-" if relief is None else f"{relief:.0f}%"
        print(
            f"  {part:<34}{m['unassisted'][0]:9.1f}{m['springs_only'][0]:9.1f}"
            f"{m['device'][0]:9.1f}   relief with springs only {relief_text}"
        )
    print(f"shoulder misalignment {doc['misalignment_mm'][0]:.1f} mm (fitted at the initial pose)")
    print("cuffs (the motors on, supporting the arm):")
    for cuff in ("upper_arm", "forearm"):
        c = doc["cuffs"][cuff]
        print(
            f"  {cuff.replace('_', '-'):<10}{c['force_n'][0]:7.1f} N on {c['area_mm2']:.0f} mm^2"
            f" = {c['pressure_kpa'][0]:5.1f} kPa ({c['level'][0]})"
        )
    return doc


def _parse_args(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dtheta", dest="dtheta_deg", type=float, nargs=6, default=MOV3_END_DEG)
    p.add_argument("--rom", choices=tuple(ROM_TABLES), default="aaos")
    p.add_argument("--design", dest="design_file", type=Path, metavar="F")
    return vars(p.parse_args(argv))


if __name__ == "__main__":
    main(**_parse_args())
