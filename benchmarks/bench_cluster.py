"""Sizing a Dask run of a design study (issue 12, item 5). A script, not a timed test.

Prints, for a grid study over Mov 1-3 (3003 poses):
1. the single-process time (the compiled kernel on numba's threads) and its rate;
2. one kernel thread alone (what one single-threaded Dask worker does), candidate-poses/s;
3. the same study on a LocalCluster of N single-threaded worker processes: start-up time,
   study time, and the time per task (scheduling overhead), for two chunk sizes;
so that the size of study at which a cluster pays off can be read off: when the study's
single-process time exceeds the cluster's start-up plus its per-task overhead.

Run: .venv/bin/python benchmarks/bench_cluster.py [--candidates 20000] [--workers 2]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench_model import machine  # noqa: E402

from app import Design  # noqa: E402
from app.model import kernel  # noqa: E402
from app.model import params as model_params  # noqa: E402
from app.studies import study  # noqa: E402
from app.studies.tasks import task_segments  # noqa: E402

RATINGS = [6.8, 6.8, 2.9, 2.9]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--candidates", type=int, default=20_000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    print(f"machine: {machine()}")
    print(f"kernel: {kernel.backend()}; loaded in {kernel.warm_up():.2f} s")
    d = Design.paper()
    tasks = study.Tasks.from_segments(task_segments(d, ["movements"]))
    side = int(math.sqrt(args.candidates))
    axes = [study.Axis.parse(f"b4=60:240:{side}"), study.Axis.parse(f"c4=10:70:{side}")]
    values = study.grid_values(d, axes)
    n = len(values["b4"])
    work = n * len(tasks)

    best = min(study.run(d, values, tasks, RATINGS, axes=axes).seconds for _ in range(3))
    print(
        f"single process: {n} candidates x {len(tasks)} poses in {best:.3f} s -> "
        f"{work / best / 1e6:.0f} M candidate-poses/s"
    )
    P = model_params.params_batch(
        {k: v for k, v in values.items() if k in model_params.TORQUE_KEYS}
    )
    th0 = np.radians(d.theta0_deg)
    t0 = time.perf_counter()
    kernel.peaks(P, th0, tasks.dtheta_rad, tasks.bounds, parallel=False)
    one = time.perf_counter() - t0
    print(f"one kernel thread (a Dask worker): {work / one / 1e6:.0f} M candidate-poses/s")

    try:
        from app.studies.cluster import DaskRunner
    except ImportError:
        print("Dask not installed: pip install .[cluster]")
        return
    t0 = time.perf_counter()
    with DaskRunner(local_workers=args.workers) as runner:
        start = time.perf_counter() - t0
        print(f"LocalCluster of {args.workers} worker processes: started in {start:.2f} s")
        study.run(d, values, tasks, RATINGS, axes=axes, map_chunks=runner, chunk=n)  # warm-up
        for chunk in (study.chunk_size(len(tasks)), 200):
            res = study.run(d, values, tasks, RATINGS, axes=axes, map_chunks=runner, chunk=chunk)
            n_tasks = math.ceil(n / chunk)
            print(
                f"  chunks of {chunk} candidates ({n_tasks} tasks): {res.seconds:.3f} s -> "
                f"{work / res.seconds / 1e6:.0f} M candidate-poses/s, "
                f"{res.seconds / n_tasks * 1e3:.1f} ms a task"
            )


if __name__ == "__main__":
    main()
