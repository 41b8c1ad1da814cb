"""Design studies and population checks on a Dask cluster (optional: ``pip install .[cluster]``).

The candidates are cut into chunks; each chunk is one Dask task running the compiled kernel on
one worker thread (``app.studies.study.evaluate_chunk`` with ``parallel=False``); the task set
is sent to every worker once. Each candidate's numbers are computed by the same code whatever the
chunking, so a cluster run equals the single-process run exactly (tested).

Sizing (benchmarks/bench_cluster.py, see the README): one worker thread does
about 50 M candidate-poses a second (a candidate over Mov 1-3 is 3003 poses: about 17,000
candidates a second); a LocalCluster of worker processes starts in about 5 s, and a task costs
some 10-30 ms to schedule and return. A cluster pays off when the study would take a single
machine much longer than that: from about 10^6 candidates over Mov 1-3 (a minute of one core),
or fewer over long trajectories or workspace samples, with chunks of 10^3-10^4 candidates.
"""

from __future__ import annotations

from typing import Any

from app.core.errors import InputError


class DaskRunner:
    """A context manager that maps chunk functions over a Dask cluster.

    ``scheduler``: the address of a running scheduler (``tcp://host:8786``); or
    ``local_workers``: start a LocalCluster of that many single-threaded workers here
    (``processes=False`` keeps them as threads of this process: quick to start, for tests).
    """

    def __init__(
        self,
        scheduler: str | None = None,
        local_workers: int | None = None,
        processes: bool = True,
    ):
        if (scheduler is None) == (local_workers is None):
            raise InputError("--scheduler/--local-cluster", None, "exactly one of the two")
        if local_workers is not None and local_workers < 1:
            raise InputError("--local-cluster", local_workers, "at least 1 worker")
        self.scheduler = scheduler
        self.local_workers = local_workers
        self.processes = processes
        self.client: Any = None
        self.cluster: Any = None
        self.where = ""

    def __enter__(self) -> DaskRunner:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise InputError(
                "--scheduler/--local-cluster",
                "dask.distributed",
                "Dask installed: pip install .[cluster]",
            ) from None
        if self.scheduler is not None:
            try:
                self.client = Client(self.scheduler, timeout="10s")
            except OSError as exc:
                raise InputError(
                    "--scheduler", self.scheduler, f"the address of a running scheduler ({exc})"
                ) from None
        else:
            self.cluster = LocalCluster(
                n_workers=self.local_workers,
                threads_per_worker=1,
                processes=self.processes,
                dashboard_address=None,
            )
            self.client = Client(self.cluster)
        workers = self.client.scheduler_info().get("workers", {})
        threads = sum(w.get("nthreads", 1) for w in workers.values())
        self.where = (
            f"Dask at {self.client.scheduler.address}, {len(workers)} workers, {threads} threads"
        )
        return self

    def __call__(self, fn, chunks: list, shared: dict[str, Any]) -> list:
        """``fn(chunk, parallel=False, **shared)`` for every chunk, results in chunk order."""
        shared_futures = self.client.scatter(shared, broadcast=True)
        futures = self.client.map(fn, chunks, parallel=False, **shared_futures)
        return self.client.gather(futures)

    def __exit__(self, *exc: object) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
