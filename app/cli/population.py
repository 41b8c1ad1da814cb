"""``python -m app population``: one design worn by a sampled population of bodies (ANSUR II),
with fixed springs or each spring's free length re-tuned per person; with ``--wearer``, the
relief the springs give each wearer's shoulder instead."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from app.cli.batch import add_cluster, chunk_runner, chunk_size, motor_ratings_nm, print_timing
from app.cli.common import CliError, add_design, add_tasks, design_from_args

if TYPE_CHECKING:  # the CLI starts without numpy
    import numpy as np

NAME = "population"
HELP = "one design worn by a sampled population of bodies"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    sp.add_argument(
        "--n", type=int, default=None, help="people (default 10000; 1000 with --wearer)"
    )
    sp.add_argument(
        "--female-share", type=float, default=0.5, help="share of women, 0..1 (default 0.5)"
    )
    sp.add_argument(
        "--rho", type=float, default=0.0, help="stature-mass correlation (default 0: independent)"
    )
    sp.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    sp.add_argument(
        "--retune-d0",
        action="store_true",
        help="re-set each spring's free length per person to balance them (else fixed springs)",
    )
    sp.add_argument(
        "--wearer",
        action="store_true",
        help="the wearer's side: the share of the shoulder moment the springs alone (motors "
        "off) take off each person, each wearing the design refitted to their body; a "
        "distribution per task and overall",
    )
    sp.add_argument(
        "--keep-stiffness",
        action="store_true",
        help="with --wearer: everyone wears the design's springs at the stiffness in use for "
        "its own body (else each person's idealised springs are re-synthesised, app.design.body)",
    )
    add_tasks(sp)
    sp.add_argument("--json", action="store_true", help="machine-readable output")
    sp.add_argument("--out", metavar="F.csv", help="write one person a row")
    add_cluster(sp)
    return sp


def run(args: argparse.Namespace) -> None:
    from app.io.batch import population_csv_rows, population_timing_line, write_rows_csv
    from app.io.study_text import population_summary
    from app.io.trajectory import task_segments
    from app.model import kernel
    from app.studies import population, study

    if getattr(args, "wearer", False):
        _run_wearer(args)
        return
    if args.keep_stiffness:
        raise CliError("--keep-stiffness is for --wearer (the motor check keeps the springs)")
    if args.n is None:
        args.n = 10000
    design = design_from_args(args)
    tasks = study.Tasks.from_segments(task_segments(design, args.tasks))
    bodies = population.sample_bodies(
        args.n, female_share=args.female_share, rho=args.rho, seed=args.seed
    )
    chunk = chunk_size(args)
    t_load = kernel.warm_up(len(bodies) * len(tasks))
    with chunk_runner(args) as runner:
        pop = population.run(
            design, bodies, tasks, motor_ratings_nm(), retune_d0=args.retune_d0,
            map_chunks=runner, rho=args.rho, female_share=args.female_share, chunk=chunk,
        )  # fmt: skip
    where = runner.where if runner else None
    seconds = pop.result.seconds
    line = population_timing_line(len(bodies), len(tasks), seconds, kernel.in_use(), t_load, where)
    print_timing(args, line)
    if args.out is not None:
        header, rows = population_csv_rows(bodies, pop.result)
        write_rows_csv(Path(args.out), header, rows)
        print(f"wrote {len(rows)} people to {args.out}", file=sys.stderr if args.json else None)
    print(json.dumps(pop.to_json()) if args.json else population_summary(pop))


def _wearer_segments(design, specs: list[str]) -> list[tuple[str, np.ndarray]]:
    """Named task segments for the wearer's relief: Mov 1-3 at WEARER_SAMPLES samples each,
    a workspace sample as the study's, a trajectory read and checked against the range of
    motion (a wearer follows it)."""
    from app.io.trajectory import task_segments
    from app.studies.movements import paper_movements
    from app.studies.population import WEARER_SAMPLES
    from app.wearer.anatomy import check_within_rom

    out = []
    for spec in specs:
        if spec == "movements":
            out += [(n, m.dtheta_rad) for n, m in paper_movements(WEARER_SAMPLES).items()]
            continue
        for name, x in task_segments(design, [spec]):
            if spec != "workspace":
                check_within_rom(design, x, name=f"trajectory {Path(spec).name} pose")
            out.append((name, x))
    return out


def _run_wearer(args: argparse.Namespace) -> None:
    from app.io.batch import write_rows_csv
    from app.studies import population

    if args.retune_d0:
        raise CliError("--wearer keeps each person's springs as fitted: leave out --retune-d0")
    for flag in ("scheduler", "local_cluster", "chunk"):
        if getattr(args, flag, None) is not None:
            raise CliError(f"--wearer runs in this process: leave out --{flag.replace('_', '-')}")
    design = design_from_args(args)
    n = 1000 if args.n is None else args.n
    bodies = population.sample_bodies(
        n, female_share=args.female_share, rho=args.rho, seed=args.seed
    )
    segments = _wearer_segments(design, args.tasks)
    springs = "kept" if args.keep_stiffness else "refitted"
    rel = population.wearer_relief(
        design, bodies, segments, female_share=args.female_share, rho=args.rho, springs=springs
    )
    if args.out is not None:
        header, rows = rel.csv_rows()
        write_rows_csv(Path(args.out), header, rows)
        print(f"wrote {len(rows)} people to {args.out}", file=sys.stderr if args.json else None)
    print(json.dumps(rel.to_json()) if args.json else population.format_wearer_summary(rel))
