"""Export and cross-check

Write the design's model files for other tools, and check that each tool computes the torques
ExoProto does.

The design (the paper's, or a design file) is exported to a folder: the URDF with its meshes
and a mannequin (``app.export.urdf.write_urdf_folder``), and, when the engine is installed, the
MuJoCo MJCF (``app.export.write_mjcf_folder``: the springs as tendons, the parallelograms as
closed loops) and the OpenSim model (``app.export.write_osim_folder``). Then
``app.export.crosscheck.crosscheck``, the call behind ``python -m app crosscheck``, reads each
written file with its engine (Pinocchio for the URDF, MuJoCo, OpenSim) and compares the engine's
balanced torque (holding - spring: what the motors supply) with ExoProto's model at Mov 1-3 and
random poses a wearer can take, and checks the file's masses, inertias, ranges, motor limits and
springs against the design. An engine that is not installed is reported as skipped, never as
passed.

Printed: per engine the largest |engine - ExoProto| per joint in N*mm against the stated
tolerance (1e-3 N*mm; the torques themselves reach several thousand N*mm), the loop residual in
m, and the verdict. Files are written only with ``--out DIR``; without it they go to a temporary
folder that is removed afterwards.

    python examples/05_export_and_crosscheck.py [--out DIR] [--design F.json] [--n 200]
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import tempfile
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parents[1]
if (CHECKOUT / "app").is_dir():  # run from a checkout: its app package, not an installed one
    sys.path.insert(0, str(CHECKOUT))

from app import Design  # noqa: E402
from app.export import write_mjcf_folder, write_osim_folder  # noqa: E402
from app.export.crosscheck import crosscheck, format_crosscheck, poses  # noqa: E402
from app.export.urdf import write_urdf_folder  # noqa: E402


def installed(package: str) -> bool:
    return importlib.util.find_spec(package) is not None


def export(design: Design, folder: Path) -> dict[str, Path]:
    """Write the model files into ``folder``/urdf, /mjcf, /osim (the last two when MuJoCo,
    OpenSim are installed); returns the file each engine reads, by engine."""
    files = {"pinocchio": write_urdf_folder(design, folder / "urdf")}
    if installed("mujoco"):
        files["mujoco"] = write_mjcf_folder(design, folder / "mjcf")
    if installed("opensim"):
        files["opensim"] = write_osim_folder(design, folder / "osim")
    return files


def main(
    out: Path | None = None,
    design_file: Path | None = None,
    n_random: int = 200,
    seed: int = 0,
) -> dict:
    """Export ``design_file`` (None: the paper's design) into ``out`` (None: a temporary
    folder, removed afterwards) and cross-check the written files at Mov 1-3 (21 poses each)
    plus ``n_random`` random wearable poses. Returns the crosscheck's report (N*mm, m: per
    engine ``status``, ``worst_nmm``, ``loop_residual_m``, ``within_tolerance``; the report's
    ``tolerance_nmm``, ``loop_tolerance_m``) with ``files``: the files checked, by engine
    (paths inside ``out``; None without it)."""
    design = Design.paper() if design_file is None else Design.load(design_file)
    dq = poses(design, n_random=n_random, seed=seed)  # (63 + n_random, 6) rad
    with tempfile.TemporaryDirectory(prefix="exoproto-example-") as tmp:
        folder = Path(out) if out is not None else Path(tmp)
        files = export(design, folder)
        paths = {"urdf": files["pinocchio"], "mjcf": files.get("mujoco")}
        rep = crosscheck(design, dq, **paths, osim=files.get("opensim"), seed=seed)
    if out is not None:
        for engine, path in files.items():
            print(f"wrote {path} ({engine})")
    print(format_crosscheck(rep))
    ok = [e for e in rep["engines"] if e["status"] == "ok"]
    print(
        "agreement, largest |engine - ExoProto|: "
        + ", ".join(f"{e['engine']} {e['worst_nmm']:.1e} N*mm" for e in ok)
        + f" (tolerance {rep['tolerance_nmm']:g} N*mm; the torques reach "
        f"{rep['max_abs_balanced_nmm']:.0f} N*mm)"
    )
    rep["files"] = {k: str(v) for k, v in files.items()} if out is not None else None
    return rep


def _parse_args(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, metavar="DIR", help="write the model files here")
    p.add_argument("--design", dest="design_file", type=Path, metavar="F")
    p.add_argument("--n", dest="n_random", type=int, default=200, help="random poses (200)")
    p.add_argument("--seed", type=int, default=0)
    return vars(p.parse_args(argv))


if __name__ == "__main__":
    main(**_parse_args())
