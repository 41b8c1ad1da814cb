"""``python -m app optimize-springs``: choose catalogue springs (part, cable, b, c) for the tasks,
or with --ideal idealised ones (b, c, d0, k); writes the full design file."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from app.cli.common import CliError, add_design, design_from_args
from app.design.design import Design

NAME = "optimize-springs"
HELP = "choose catalogue springs (part, adjuster, b, c) for the tasks; --ideal: b, c, d0, k"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    sp.add_argument(
        "--tasks",
        default="movements",
        help="movements (Mov 1-3), workspace, or a trajectory FILE.csv",
    )
    sp.add_argument(
        "--objective",
        choices=("max", "rms"),
        default="max",
        help="minimise the worst-case (max) or RMS motor torque",
    )
    sp.add_argument(
        "--for",
        dest="for_",
        choices=("device", "wearer"),
        default="device",
        help="device (the default): least motor torque over --tasks; wearer: the wearer's "
        "shoulder relief at the worn device's equilibrium over --task (app.studies.wearer_design)",
    )
    sp.add_argument(
        "--task",
        metavar="NAME|F.csv",
        help="with --for wearer: a library task (python -m app wearer --list-tasks), a task "
        "CSV of postures, or workspace (a sample of wearable poses, --poses of them)",
    )
    sp.add_argument(
        "--poses", type=int, default=200, help="with --task workspace: how many poses (200)"
    )
    sp.add_argument("--out", required=True, metavar="OPTIMISED.json", help="full design file")
    sp.add_argument("--json", action="store_true", help="machine-readable output")
    sp.add_argument(
        "--ideal",
        action="store_true",
        help="idealised springs (continuous b, c, d0, k; never compressed over the joint's "
        "range) instead of catalogue parts",
    )
    sp.add_argument(
        "--max-force", type=float, metavar="N", help="largest pull of each spring over its range"
    )
    rank = sp.add_mutually_exclusive_group()
    rank.add_argument(
        "--nominal",
        action="store_true",
        help="rank parts as listed in the catalogue instead of by the "
        "worst case over the stock tolerances after tuning the adjuster at fitting",
    )
    rank.add_argument(
        "--robust",
        action="store_true",
        help="rank parts by the worst case over the stock tolerances (rate +-10%%, initial "
        "tension +-20%%) with the adjuster left at the design's setting (no tuning)",
    )
    sp.add_argument(
        "--max-length",
        type=float,
        metavar="MM",
        help="longest each spring may get (hooks included, cable excluded)",
    )
    return sp


def run(args: argparse.Namespace) -> None:
    from app.io.optimiser import format_optimiser_summary, optimiser_summary
    from app.io.trajectory import task_poses
    from app.studies.spring_optimiser import optimise

    design = design_from_args(args)
    out = Path(args.out)
    if out.suffix.lower() != ".json":
        raise CliError(f"--out {out} is invalid: expected a .json design file")
    if args.for_ == "wearer":
        from app.cli.optimize_wearer import run_wearer

        run_wearer(args, design, out)
        return
    if args.task is not None:
        raise CliError(f"--task {args.task} is invalid: expected it with --for wearer")
    tasks = task_poses(design, args.tasks)
    if args.ideal and (
        args.max_force is not None or args.max_length is not None or args.robust or args.nominal
    ):
        raise CliError(
            "--max-force/--max-length/--robust/--nominal with --ideal is invalid: expected "
            "them with catalogue parts (without --ideal); an idealised spring has no maximum "
            "load or length and no stock tolerance"
        )

    def progress(what: str, fraction: float) -> None:
        print(f"  {what} ... {fraction:.0%}", file=sys.stderr, flush=True)

    # the one optimiser, the browser's too (app.studies.spring_optimiser): parts by default
    mode = "nominal" if args.nominal else "untuned" if args.robust else None
    result = optimise(
        design,
        tasks,
        args.objective,
        ideal=args.ideal,
        max_force_n=args.max_force,
        max_length_mm=args.max_length,
        mode=mode,
        progress=progress,
    )
    result.design.save(out)
    # the proof is a fresh evaluation of the written file, not the optimiser's own figures
    written = Design.load(out, design.catalogue)
    summary = optimiser_summary(design, written, tasks, args.objective)
    if args.json:  # stdout stays one JSON document: the line on stderr
        print(json.dumps({"tasks": args.tasks, "out": str(out), **summary}, indent=2))
        print(f"wrote {out}", file=sys.stderr)
        return
    print(format_optimiser_summary(summary, args.tasks, len(tasks)))
    print(f"wrote {out}")
