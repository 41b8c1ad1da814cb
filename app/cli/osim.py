"""``python -m app osim``: the OpenSim .osim model (PathSprings, point constraints) + meshes."""

from __future__ import annotations

import argparse
from pathlib import Path

from app.cli.common import (
    add_design,
    add_model_folder,
    design_from_args,
    say_wrote_model,
    warn_unfit_motors,
)

NAME = "osim"
HELP = "write the OpenSim .osim model (springs, closed loops) + meshes"


def register(sub) -> argparse.ArgumentParser:
    return add_model_folder(add_design(sub.add_parser(NAME, help=HELP)))


def run(args: argparse.Namespace) -> None:
    from app.export import write_osim_folder  # trimesh: only when exporting

    design = design_from_args(args)
    path = write_osim_folder(
        design, Path(args.out), height_m=args.height, meshes=not args.no_meshes
    )
    say_wrote_model(path, meshes=not args.no_meshes)
    warn_unfit_motors(design)
