"""``python -m app torques``: torques at poses or along a trajectory (degrees in, N*mm out)."""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np

from app.cli.common import (
    CliError,
    add_design,
    add_dtheta,
    add_time_unit,
    check_dtheta,
    design_from_args,
)

NAME = "torques"
HELP = "torques at poses (degrees in, N*mm out)"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    g = sp.add_mutually_exclusive_group(required=True)
    add_dtheta(g)
    g.add_argument("--trajectory", metavar="FILE.csv", help="CSV with dtheta0..dtheta5 (deg), t")
    sp.add_argument(
        "--lowpass",
        type=float,
        metavar="HZ",
        help="smooth a measured trajectory (zero-phase 4th-order Butterworth) before "
        "differentiating it for velocity and acceleration",
    )
    add_time_unit(sp)
    o = sp.add_mutually_exclusive_group()
    o.add_argument("--json", action="store_true", help="machine-readable output")
    o.add_argument("--out", metavar="FILE.csv", help="write a CSV instead")
    sp.add_argument(
        "--print-all",
        action="store_true",
        help="print every row to a terminal even when they fill more than a screen",
    )
    return sp


def check_screenful(rows: int, args: argparse.Namespace, stream=None) -> None:
    """Refuse to print more rows than a terminal shows (a 1,000,000-row trajectory is about
    200 MB of text) unless ``--print-all``; a pipe or a file takes any number."""
    stream = sys.stdout if stream is None else stream
    if args.print_all or not stream.isatty():
        return
    screen = shutil.get_terminal_size().lines
    if rows > screen:
        raise CliError(
            f"{rows} rows would fill more than this terminal's {screen} lines: write them with "
            "--out FILE.csv, or say --print-all (or pipe the output)"
        )


def run(args: argparse.Namespace) -> None:
    from app.cli.common import progress_bar
    from app.io.torques import pose_status_notes, torques_json, torques_text, write_torque_table
    from app.io.trajectory import load_trajectory
    from app.model.evaluate import evaluate
    from app.studies.movements import with_derivatives
    from app.wearer.anatomy import rom_note

    design = design_from_args(args)
    velocity = acceleration = None  # deg/s, deg/s^2: known along a trajectory only
    # the same in rad/s, rad/s^2
    motion: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
    if args.trajectory is not None:
        trajectory = load_trajectory(args.trajectory, design, args.time_unit)
        mov = with_derivatives(trajectory, args.lowpass)
        dtheta_deg, t = mov.dtheta_deg, mov.t_s if mov.timed else None
        if not mov.timed:
            print(
                "note: the trajectory has no time column (t, s): torques are static, "
                "without the inertial part",
                file=sys.stderr,
            )
        velocity, acceleration = mov.velocity_deg_s, mov.acceleration_deg_s2
        motion = (mov.velocity_rad_s, mov.acceleration_rad_s2)
    else:
        if args.lowpass is not None:
            raise CliError("--lowpass filters a --trajectory: give one, or leave --lowpass out")
        dtheta_deg = np.asarray([args.dtheta], dtype=float)
        t = None
        check_dtheta(design, dtheta_deg[0])
    if args.out is not None:  # streamed block by block: any length in bounded memory
        with progress_bar(len(dtheta_deg), "torques", "rows") as bar:
            lengths = write_torque_table(
                Path(args.out), design, dtheta_deg, t, *motion, progress=bar.update
            )
        print(f"wrote {len(dtheta_deg)} samples to {args.out}")
        for note in pose_status_notes(design, lengths):
            print(f"warning: {note}", file=sys.stderr)
        _note_rom(rom_note(design, np.radians(dtheta_deg)))
        return
    check_screenful(len(dtheta_deg), args)
    ev = evaluate(design, np.radians(dtheta_deg), *motion)
    if args.json:
        doc = torques_json(design, dtheta_deg, ev, t, velocity, acceleration)
        print(json.dumps(doc, indent=2))
    else:
        print(torques_text(design, ev, motion=velocity is not None))
        _note_rom(rom_note(design, np.radians(dtheta_deg)))


def _note_rom(note: str | None) -> None:
    """The wearer's range of motion, said on stderr (the table on stdout stays as it was)."""
    if note is not None:
        print(f"note: {note}", file=sys.stderr)
