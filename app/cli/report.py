"""``python -m app report``: stiffness, maxima against the paper's, motors, springs; with
``--html F`` the one-page report (app.io.report_html) written to F, at ``--pose D0..D5``."""

from __future__ import annotations

import argparse
import datetime as dt
import json
from pathlib import Path

import numpy as np

from app.cli.common import CliError, add_design, add_dtheta, check_dtheta, design_from_args
from app.design.design import Design
from app.studies.movements import PROFILES

NAME = "report"
HELP = "stiffness, maxima, motors, springs"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    out = sp.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="machine-readable output")
    out.add_argument(
        "--html",
        metavar="F",
        help="write the one-page report (HTML that prints to PDF: the pose, torques, springs, "
        "motors, the wearer, the design) to F",
    )
    add_dtheta(
        sp,
        "--pose",
        "the pose of the --html report: joint increments in degrees from the initial pose "
        "(default: the initial pose)",
    )
    sp.add_argument(
        "--baseline", metavar="F", help="compare with this design file (figures and motor torques)"
    )
    sp.add_argument(
        "--paper",
        action="store_true",
        help="compare with the paper's figures also when the design is not the paper's",
    )
    sp.add_argument(
        "--duration",
        type=float,
        default=5.0,
        metavar="S",
        help="time of each movement for the motor duty, s (default 5, the paper's)",
    )
    sp.add_argument(
        "--profile",
        choices=PROFILES,
        default="linear",
        help="time profile of the movements (default linear, the paper's ramps)",
    )
    sp.add_argument("--payload", type=float, metavar="KG", help="tool in the hand, kg")
    return sp


def run(args: argparse.Namespace) -> None:
    from app.io.report import report
    from app.io.report_text import format_report

    html_path = None if args.html is None else html_target(args.html)
    if args.pose is not None and html_path is None:
        raise CliError("--pose is only for the --html report: give --html F too")
    design = design_from_args(args)
    pose = np.zeros(6) if args.pose is None else np.asarray(args.pose, dtype=float)
    check_dtheta(design, pose, flag="--pose")
    if args.payload is not None:
        design = design.replace(payload_kg=args.payload)
    baseline = None if args.baseline is None else Design.load(args.baseline, design.catalogue)
    rep = report(
        design,
        duration_s=args.duration,
        profile_kind=args.profile,
        baseline=baseline,
        against_paper=True if args.paper else None,
    )
    if html_path is not None:
        from app.io.report_html import report_html

        name = "the paper's design" if args.design is None else Path(args.design).name
        if args.preset is not None:
            name += f", fitted to {args.preset}"
        page = report_html(rep, design, pose, name=name, date=dt.date.today())
        html_path.write_text(page, encoding="utf-8")
        print(f"wrote {html_path}")
        return
    print(json.dumps(rep, indent=2) if args.json else format_report(rep))


def html_target(text: str) -> Path:
    """The ``--html`` file, refused as one line before any work when its folder does not exist
    or it names a folder."""
    path = Path(text)
    if path.is_dir():
        raise CliError(f"--html {text} is invalid: expected a file name, got a folder")
    if not path.parent.is_dir():
        raise CliError(
            f"--html {text} is invalid: expected a file in an existing folder "
            f"({path.parent} does not exist)"
        )
    return path
