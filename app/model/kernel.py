"""The two routes to the torques, and the one rule that picks between them.

- numpy (app.model.torques): the terms of app.model.terms called on arrays;
- compiled (numba, app.model._kernel_jit): the same terms compiled and inlined into pose
  loops, parallel over poses or over candidates, cached on disk so that only the very first
  run compiles (``python -m app warm-up`` does that at set-up).

Both read the same parameter vectors (app.model.params) and agree to 1e-12 of the torque
scale (they differ only in their sine and cosine; tests/test_routes.py holds every route to
the virtual-work derivative). :func:`compiled_route` decides, from the install, the
environment variable ``EXOPROTO_KERNEL`` and the size of the work alone: loading numba costs
about a second once a process, so small batches stay on numpy. ``EXOPROTO_KERNEL=numpy``
forces numpy, ``EXOPROTO_KERNEL=numba`` the compiled route for any size.
"""

from __future__ import annotations

import functools
import importlib.util
import os
import threading
import time
from typing import Any

import numpy as np

from app.design.design import Design
from app.model.params import params
from app.model.torques import PEAK_FIELDS, Peaks, peaks_numpy, thread_pool, torques_numpy

__all__ = [
    "LOAD_MIN_ROWS",
    "LOAD_MIN_WORK",
    "Peaks",
    "backend",
    "compiled_route",
    "fast_available",
    "in_use",
    "numba_allowed",
    "peaks",
    "segment_bounds",
    "torques",
    "torques_into",
    "warm_up",
]

LOAD_MIN_ROWS = 50_000  # poses of one design from which the compiled route runs
LOAD_MIN_WORK = 2_000_000  # candidate-poses of a study from which the compiled route runs
_PARALLEL_MIN_ROWS = 50_000  # below this one thread is faster than waking numba's pool
_PARALLEL_MIN_CANDIDATES = 8
_THREAD_CHUNK = 65_536  # rows per thread task of a large evaluation


_LOCK = threading.Lock()  # numba's workqueue layer must not run two parallel kernels at once
_STATE: dict[str, Any] = {}


def _mode() -> str:
    """EXOPROTO_KERNEL: 'numpy' (never compiled), 'numba' (always), else 'auto'."""
    mode = os.environ.get("EXOPROTO_KERNEL", "").strip().lower()
    return mode if mode in ("numpy", "numba") else "auto"


@functools.cache
def _numba_installed() -> bool:
    """Looked up once a process, without importing numba (that costs ~0.5-1 s)."""
    return importlib.util.find_spec("numba") is not None


def numba_allowed() -> bool:
    """numba is installed and EXOPROTO_KERNEL does not refuse it."""
    return _mode() != "numpy" and _numba_installed()


def compiled_route(work: int, min_work: int = LOAD_MIN_ROWS) -> bool:
    """True when ``work`` (poses, or candidate-poses) runs compiled: numba allowed and
    usable, and the work at least ``min_work`` (any size with EXOPROTO_KERNEL=numba)."""
    if not numba_allowed() or (_mode() == "auto" and work < min_work):
        return False
    return _jit() is not None


def _jit():
    """The compiled module, or None (numba missing, refused, or failing its self-check)."""
    if "jit" not in _STATE:
        if _mode() == "numpy":
            _STATE["jit"], _STATE["why"] = None, "numpy (EXOPROTO_KERNEL=numpy)"
        else:
            try:
                from app.model import _kernel_jit
            except ImportError as exc:  # numba not installed: the numpy route, said plainly
                _STATE["jit"] = None
                _STATE["why"] = f"numpy (numba unavailable: {exc}; pip install .[fast])"
            else:
                import numba

                try:  # load (or, the first time, compile) the serial kernels once, here
                    _self_check(_kernel_jit)
                except Exception as exc:  # a numba that cannot build them: numpy, said plainly
                    _STATE["jit"] = None
                    _STATE["why"] = f"numpy (numba {numba.__version__} failed: {exc!r})"
                else:
                    _STATE["jit"] = _kernel_jit
                    threads = numba.get_num_threads()
                    _STATE["why"] = f"numba {numba.__version__} ({threads} threads)"
    return _STATE["jit"]


def _self_check(jit) -> None:
    """The compiled torques and peaks on two poses of the paper's design against numpy."""
    design = Design.paper()
    theta0 = np.radians(np.asarray(design.theta0_deg))
    dtheta = np.radians([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, -15.0, -5.0, 15.0, -45.0, -100.0]])
    ours = _outputs(2)
    jit.torques_serial(params(design), theta0, dtheta, *ours)
    ref = torques_numpy(design, dtheta, theta0)
    if not all(np.allclose(x, r, rtol=1e-12, atol=1e-12) for x, r in zip(ours, ref, strict=True)):
        raise RuntimeError("compiled torques differ from the numpy route")
    bounds = np.array([0, 2])
    got = _compiled_peaks(jit, params(design)[None, :], theta0, dtheta, bounds, False)
    want = peaks_numpy(params(design)[None, :], theta0, dtheta, bounds)
    for f in PEAK_FIELDS:
        if not np.allclose(getattr(got, f), getattr(want, f), rtol=1e-12, atol=1e-12):
            raise RuntimeError(f"compiled peaks ({f}) differ from the numpy route")


def warm_up(work: int | None = None) -> float:
    """Load the compiled kernel now (from numba's on-disk cache; compiles on the very first
    run only) and run each of its functions once; returns the seconds it took, 0 on the numpy
    route. With ``work`` (the candidate-poses about to be computed), only if that work will
    run compiled (:func:`compiled_route`)."""
    t0 = time.perf_counter()
    if work is not None and not (numba_allowed() and (_mode() == "numba" or work >= LOAD_MIN_WORK)):
        return 0.0
    if (jit := _jit()) is None:
        return 0.0
    theta0, dtheta, design = np.zeros(6), np.zeros((2, 6)), Design.paper()
    jit.torques_serial(params(design), theta0, dtheta, *_outputs(2))
    P = np.repeat(params(design)[None, :], _PARALLEL_MIN_CANDIDATES, 0)
    for parallel in (False, True):
        _compiled_peaks(jit, P, theta0, dtheta, np.array([0, 2]), parallel)
    return time.perf_counter() - t0


def backend() -> str:
    """Which route large batches take, in words: 'numba 0.61 (2 threads)' or 'numpy (why)'."""
    _jit()
    return _STATE["why"]


def in_use() -> str:
    """What has run so far, without loading anything."""
    if "jit" in _STATE:
        return _STATE["why"]
    if numba_allowed():
        return "numpy (numba not needed yet: small batches run on numpy)"
    return "numpy (numba not installed or refused; pip install .[fast])"


def fast_available() -> bool:
    """The compiled route can run here (loads numba)."""
    return _jit() is not None


# ---- one design, many poses ---------------------------------------------------------------
def _outputs(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Holding (n, 6), spring (n, 3) and balanced (n, 6) arrays."""
    return np.empty((n, 6)), np.empty((n, 3)), np.empty((n, 6))


def torques(
    design: Design, dtheta: np.ndarray, theta0: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Holding (N, 6), spring (N, 3) and balanced (N, 6) torques, N*m, at theta0 (6,) + dtheta
    (N, 6), rad, every mass in them (the arm's two, the device's links and motors, a payload),
    by the route :func:`compiled_route` picks for N poses."""
    n = np.shape(dtheta)[0]
    if not compiled_route(n):
        return torques_numpy(design, dtheta, theta0)
    out = _outputs(n)
    torques_into(design, dtheta, theta0, *out)
    return out


def torques_into(
    design: Design,
    dtheta: np.ndarray,
    theta0: np.ndarray,
    holding: np.ndarray,
    spring: np.ndarray,
    balanced: np.ndarray,
) -> None:
    """The compiled route into given C-ordered float64 arrays (N, 6), (N, 3), (N, 6): for a
    caller that re-evaluates the same number of poses (fresh pages cost as much as the
    arithmetic at this speed)."""
    jit = _jit()
    if jit is None:
        raise RuntimeError(f"the compiled kernel is not available: {backend()}")
    dtheta = np.ascontiguousarray(dtheta, dtype=np.float64)
    theta0 = np.ascontiguousarray(theta0, dtype=np.float64)
    p = params(design)
    n = dtheta.shape[0]
    if n < _PARALLEL_MIN_ROWS or (os.cpu_count() or 1) == 1:
        jit.torques_serial(p, theta0, dtheta, holding, spring, balanced)
        return

    # the serial kernel releases the GIL: row chunks on a few threads (numba's own parallel
    # loop around the same pose loop ran slower than one thread here: it stops vectorising)
    def run(i: int) -> None:
        j = min(i + _THREAD_CHUNK, n)
        jit.torques_serial(p, theta0, dtheta[i:j], holding[i:j], spring[i:j], balanced[i:j])

    list(thread_pool().map(run, range(0, n, _THREAD_CHUNK)))


# ---- many designs, one pose set -------------------------------------------------------------
def segment_bounds(lengths: list[int] | tuple[int, ...]) -> np.ndarray:
    """[0, n1, n1 + n2, ...] for task segments of the given lengths."""
    return np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)


def peaks(
    P: np.ndarray,
    theta0: np.ndarray,
    dtheta: np.ndarray,
    bounds: np.ndarray,
    parallel: bool = True,
    force_numpy: bool = False,
) -> Peaks:
    """Peaks of the candidates ``P`` (C, N_PARAMS) over the poses theta0 (6,) + dtheta (N, 6),
    rad, split into segments [bounds[s], bounds[s+1]), by the route :func:`compiled_route`
    picks for C x N candidate-poses (``force_numpy``: numpy). ``parallel=False`` keeps to the
    calling thread (for a Dask worker thread)."""
    work = P.shape[0] * np.shape(dtheta)[0]
    if force_numpy or not compiled_route(work, LOAD_MIN_WORK):
        return peaks_numpy(P, theta0, dtheta, bounds)
    return _compiled_peaks(_jit(), P, theta0, dtheta, bounds, parallel)


def _compiled_peaks(jit, P, theta0, dtheta, bounds, parallel: bool) -> Peaks:
    P = np.ascontiguousarray(P, dtype=np.float64)
    dtheta = np.ascontiguousarray(dtheta, dtype=np.float64)
    theta0 = np.ascontiguousarray(theta0, dtype=np.float64)
    bounds = np.ascontiguousarray(bounds, dtype=np.int64)
    table = np.empty((jit.N_TABLE, dtheta.shape[0]))
    jit.pose_table(theta0, dtheta, table)
    out = Peaks.empty(P.shape[0], bounds.shape[0] - 1)
    args = (P, table, bounds, *(getattr(out, f) for f in PEAK_FIELDS))
    if parallel and P.shape[0] >= _PARALLEL_MIN_CANDIDATES and _LOCK.acquire(blocking=False):
        try:
            jit.peaks_parallel(*args)
        finally:
            _LOCK.release()
    else:
        jit.peaks_serial(*args)
    return out
