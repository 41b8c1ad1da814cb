"""Benchmark of the inverse dynamics (issue 21, item 1). A script, not a timed test.

Prints, in one run, with the machine (CPU, cores, load, numba's threads) first, for N = 1e5 and
1e6 poses of the whole-load chain (examples/realistic.json + a 1.2 kg payload; velocities
~ 2 rad/s, accelerations ~ 10 rad/s^2, increments within Table 2), fresh random inputs on every
repetition:

1. poses/s of ``app.model.rnea.inverse_dynamics`` (what ``evaluate(...).inertial`` runs: the
   compiled loop when numba is installed) and of its numpy route;
2. poses/s of Pinocchio's own parallel RNEA (``pin.rneaInParallel`` over a ``pin.ModelPool``
   on every core), the fallback issue 21 proposed for an install without numba: beside the
   numpy route it shows whether that fallback would pay;
3. poses/s of the per-pose Pinocchio loop (``app.export.dynamics.inverse_dynamics``: one
   ``pin.rnea`` call per pose on the design's URDF, as evaluate ran it before) in the same run,
   and the ratio (target: >= 8x on a 2-core machine);
4. the largest difference between the two (N*m) and the memory each call allocates beyond its
   inputs (tracemalloc peak: numpy's and Pinocchio's arrays; the compiled loop's per-thread
   scratch rows, a few hundred bytes, are not traced), and the process's peak RSS;
5. ``evaluate(design, dq, v, a).required`` end to end (statics + springs + inertial).

The machine is shared: the best of ``--repeats`` runs is reported, the routes taking turns
within each round, with the load average.

Run: .venv/bin/python benchmarks/bench_dynamics.py [--sizes 100000 1000000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import sys
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app import Design, evaluate  # noqa: E402
from app.export import dynamics  # noqa: E402
from app.model import rnea  # noqa: E402


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def states(design: Design, n: int, rng: np.random.Generator):
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    dq = rng.uniform(lo, hi, (n, 6))
    return dq, rng.normal(0.0, 2.0, (n, 6)), rng.normal(0.0, 10.0, (n, 6))


def interleaved_best(fns: dict[str, Callable], reps: dict[str, int], design: Design, n: int,
                     rng) -> dict[str, float]:  # fmt: skip
    """Best wall time of each fn(dq, v, a), the functions taking turns (one repetition of each
    per round, so that a change of the machine's load hits them alike); fresh inputs for every
    call, drawn outside the timing."""
    times: dict[str, list[float]] = {label: [] for label in fns}
    for r in range(max(reps.values())):
        for label, fn in fns.items():
            if r >= reps[label]:
                continue
            dq, v, a = states(design, n, rng)
            t = time.perf_counter()
            fn(dq, v, a)
            times[label].append(time.perf_counter() - t)
    return {label: min(t) for label, t in times.items()}


def traced_peak_mb(fn: Callable, design: Design, n: int, rng) -> float:
    dq, v, a = states(design, n, rng)
    tracemalloc.start()
    fn(dq, v, a)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--pinocchio-repeats", type=int, default=2)
    parser.add_argument("--payload", type=float, default=1.2, help="kg")
    args = parser.parse_args()

    design = Design.load(ROOT / "examples" / "realistic.json").replace(payload_kg=args.payload)
    rng = np.random.default_rng()
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}, load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    print(f"rnea backend: {rnea.backend()}", end="")
    try:
        import numba

        print(f", {numba.get_num_threads()} threads")
    except ImportError:
        print()
    print(f"chain: {len(rnea.chain(design))} moving bodies ({', '.join(rnea.chain(design).names)})")

    def fast(dq, v, a):
        return rnea.inverse_dynamics(design, dq, v, a)

    def numpy_route(dq, v, a):
        return rnea.inverse_dynamics_numpy(design, dq, v, a)

    def pinocchio_loop(dq, v, a):
        return dynamics.inverse_dynamics(design, dq, v, a)

    rb = dynamics.rigid_body_model(design)
    threads = os.cpu_count() or 1
    pool = pin.ModelPool(rb.model, threads)

    def pinocchio_parallel(dq, v, a):
        n = len(dq)
        q, qd, qdd, tau = (np.zeros((6, n)) for _ in range(4))  # Pinocchio's column layout
        q[rb.iq], qd[rb.iv], qdd[rb.iv] = dq.T, v.T, a.T
        pin.rneaInParallel(threads, pool, q, qd, qdd, tau)
        return tau[rb.iv].T

    def required(dq, v, a):
        return evaluate(design, dq, v, a).required

    warm = states(design, 64, rng)
    for fn in (
        fast,
        numpy_route,
        pinocchio_parallel,
        pinocchio_loop,
        required,
    ):  # compile / build the models once
        fn(*warm)

    for n in args.sizes:
        print(f"\nN = {n:,} poses")
        fns = {
            "rnea (evaluate's route)": fast,
            "rnea, numpy route": numpy_route,
            f"Pinocchio rneaInParallel, {threads} th": pinocchio_parallel,
            "Pinocchio, pin.rnea per pose": pinocchio_loop,
            "evaluate(...).required": required,
        }
        reps = dict.fromkeys(fns, args.repeats)
        reps["rnea, numpy route"] = max(1, args.repeats - 1)
        reps["Pinocchio, pin.rnea per pose"] = args.pinocchio_repeats
        best = interleaved_best(fns, reps, design, n, rng)
        t_pin = best["Pinocchio, pin.rnea per pose"]
        for label, fn in fns.items():
            t, mb = best[label], traced_peak_mb(fn, design, n, rng)
            print(f"  {label:32s} {n / t / 1e6:7.3f} M poses/s  {t * 1e3:9.1f} ms  "
                  f"x{t_pin / t:5.1f} the Pinocchio loop  allocates {mb:7.1f} MB")  # fmt: skip
        dq, v, a = states(design, min(n, 100_000), rng)
        diff = np.abs(fast(dq, v, a) - pinocchio_loop(dq, v, a)).max()
        scale = np.abs(pinocchio_loop(dq, v, a)).max()
        print(f"  max |rnea - Pinocchio| = {diff:.2e} N*m (largest torque {scale:.1f} N*m)")
        par = np.abs(pinocchio_parallel(dq, v, a) - pinocchio_loop(dq, v, a)).max()
        print(f"  max |rneaInParallel - pin.rnea loop| = {par:.2e} N*m")
        ratio = t_pin / best["rnea (evaluate's route)"]
        print(f"  target >= 8x the per-pose loop: {'met' if ratio >= 8 else 'NOT met'} "
              f"(x{ratio:.1f})")  # fmt: skip
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
    print(f"\nprocess peak RSS {rss:.0f} MB; load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
