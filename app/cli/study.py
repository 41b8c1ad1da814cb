"""``python -m app study``: many designs at once, a grid (--vary) or a random sample (--sample)
of design keys, judged over the tasks; in-process or on a Dask cluster."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from app.cli.batch import add_cluster, chunk_runner, chunk_size, motor_ratings_nm, print_timing
from app.cli.common import CliError, add_design, add_tasks, design_from_args, read_json_file

NAME = "study"
HELP = "many designs at once: a grid or random sample of keys"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    g = sp.add_mutually_exclusive_group(required=True)
    g.add_argument(
        "--vary",
        action="append",
        metavar="KEY=LO:HI:N",
        help="vary KEY over N values from LO to HI inclusive (file units; repeat for a grid, "
        "the first --vary is the first index)",
    )
    g.add_argument("--sample", type=int, metavar="N", help="N random candidates within --bounds")
    sp.add_argument("--bounds", metavar="F.json", help='for --sample: {"KEY": [LO, HI], ...}')
    sp.add_argument("--seed", type=int, default=0, help="random seed for --sample (default 0)")
    add_tasks(sp)
    o = sp.add_mutually_exclusive_group()
    o.add_argument("--json", action="store_true", help="machine-readable output (grid-shaped)")
    sp.add_argument("--out", metavar="F.csv", help="write one candidate a row")
    add_cluster(sp)
    return sp


def run(args: argparse.Namespace) -> None:
    from app.io.batch import study_timing_line, write_rows_csv
    from app.io.study_text import study_summary
    from app.io.trajectory import task_segments
    from app.model import kernel
    from app.studies import study

    design = design_from_args(args)
    tasks = study.Tasks.from_segments(task_segments(design, args.tasks))
    if args.vary:
        if args.bounds is not None:
            raise CliError("--bounds is for --sample: a grid takes its ranges from --vary")
        axes = [study.Axis.parse(v) for v in args.vary]
        values, varied = study.grid_values(design, axes), None
    else:
        if args.bounds is None:
            raise CliError('--sample needs --bounds F.json ({"KEY": [LO, HI], ...})')
        bounds = study.parse_bounds(read_json_file("--bounds", args.bounds))
        axes, varied = None, tuple(bounds)
        values = study.sample_values(design, bounds, args.sample, seed=args.seed)
    chunk = chunk_size(args)
    # numba's start-up, once a process (not part of the study's time), if the study is worth it
    t_load = kernel.warm_up(len(next(iter(values.values()))) * len(tasks))
    with chunk_runner(args) as runner:
        result = study.run(
            design, values, tasks, motor_ratings_nm(), axes=axes, varied=varied or (),
            map_chunks=runner, chunk=chunk,
        )  # fmt: skip
    where = runner.where if runner else None
    n, seconds = len(result), result.seconds
    print_timing(args, study_timing_line(n, len(tasks), seconds, kernel.in_use(), t_load, where))
    if args.out is not None:
        header, rows = result.csv_rows()
        write_rows_csv(Path(args.out), header, rows)
        print(f"wrote {len(rows)} candidates to {args.out}", file=sys.stderr if args.json else None)
    if args.json:
        print(json.dumps(result.to_json()))
    elif args.out is None:
        print(study_summary(result))
