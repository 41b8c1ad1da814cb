"""``python -m app urdf``: the URDF + meshes folder (with a mannequin)."""

from __future__ import annotations

import argparse
from pathlib import Path

from app.cli.common import add_design, design_from_args, say_wrote_model, warn_unfit_motors

NAME = "urdf"
HELP = "write the URDF + meshes folder"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    sp.add_argument("--out", required=True, metavar="DIR", help="output folder")
    sp.add_argument(
        "--height",
        type=float,
        help="mannequin height, m (default: the body the design's arm stands for, "
        "1.8 m x l4 / 307 mm)",
    )
    return sp


def run(args: argparse.Namespace) -> None:
    from app.export.urdf import write_urdf_folder  # trimesh: only when exporting

    design = design_from_args(args)
    path = write_urdf_folder(design, Path(args.out), height_m=args.height)
    say_wrote_model(path)
    warn_unfit_motors(design)
