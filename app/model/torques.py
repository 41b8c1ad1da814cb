"""The numpy route to the torques: the terms of app.model.terms called on arrays, for one
design and many poses (:func:`torques_numpy`) and for many designs sharing one pose set
(:func:`peaks_numpy`). The compiled kernel (app.model._kernel_jit) compiles the same terms;
app.model.kernel chooses between the two routes."""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from app.design.design import Design
from app.model import terms
from app.model.params import params

_CHUNK = 32768  # rows per block: each column temporary (256 kB) stays in L2, and long numpy
# calls let the threads overlap
_PARALLEL_MIN = 200_000  # below this, threads cost more than they save
_POOL: ThreadPoolExecutor | None = None


def thread_pool() -> ThreadPoolExecutor:
    """The model's worker threads (numpy and the compiled kernel release the GIL), made once."""
    global _POOL
    if _POOL is None:
        _POOL = ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1)))
    return _POOL


def _sincos(theta0: np.ndarray, dtheta: np.ndarray) -> list[np.ndarray]:
    """[s1, c1, ..., s5, c5] of th = theta0 + dtheta, one contiguous array per joint."""
    out = []
    for j in range(1, 6):
        th = theta0[j] + dtheta[:, j]
        out += [np.sin(th), np.cos(th)]
    return out


def store(r: tuple, holding: np.ndarray, spring: np.ndarray, balanced: np.ndarray) -> None:
    """The tuple of :func:`app.model.terms.pose` into holding (N, 6), spring (N, 3) and
    balanced (N, 6) arrays (R0's columns 0: it turns about the vertical)."""
    holding[:, 0] = balanced[:, 0] = 0.0
    for col in range(1, 6):
        holding[:, col] = r[col - 1]
    spring[:, 0], spring[:, 1], spring[:, 2] = r[5], r[6], r[7]
    balanced[:, 1], balanced[:, 2], balanced[:, 3] = r[8], r[1], r[2]
    balanced[:, 4], balanced[:, 5] = r[9], r[10]


def torques_numpy(
    design: Design, dtheta: np.ndarray, theta0: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Holding (N, 6), spring (N, 3) and balanced (N, 6) torques, N*m, at theta0 (6,) + dtheta
    (N, 6), rad, through numpy: cache-sized blocks, on several threads for large batches (numpy
    releases the GIL inside its loops)."""
    q = params(design)
    dtheta = np.asarray(dtheta, dtype=np.float64)
    theta0 = np.asarray(theta0, dtype=np.float64)
    n = dtheta.shape[0]
    holding, spring, balanced = np.empty((n, 6)), np.empty((n, 3)), np.empty((n, 6))

    def run(i: int) -> None:
        j = min(i + _CHUNK, n)
        r = terms.pose(q, *_sincos(theta0, dtheta[i:j]))
        store(r, holding[i:j], spring[i:j], balanced[i:j])

    starts = range(0, n, _CHUNK)
    if n >= _PARALLEL_MIN:
        list(thread_pool().map(run, starts))
    else:
        for i in starts:
            run(i)
    return holding, spring, balanced


@dataclass(frozen=True)
class Peaks:
    """Per candidate c and task segment s (SI): max |holding| and max |balanced| per joint
    (C, S, 6) N*m; max spring force k (d - d0) (C, S, 3) N; min stretch d - d0 (C, S, 3) m
    (negative: the spring would be shorter than its free length, i.e. slack)."""

    holding_max: np.ndarray
    balanced_max: np.ndarray
    force_max: np.ndarray
    stretch_min: np.ndarray

    @staticmethod
    def empty(n_c: int, n_s: int) -> Peaks:
        return Peaks(*(np.empty((n_c, n_s, w)) for w in (6, 6, 3, 3)))

    @staticmethod
    def concatenate(parts: list[Peaks]) -> Peaks:
        return Peaks(*(np.concatenate([getattr(p, f) for p in parts]) for f in PEAK_FIELDS))


PEAK_FIELDS = ("holding_max", "balanced_max", "force_max", "stretch_min")


def peaks_numpy(P: np.ndarray, theta0: np.ndarray, dtheta: np.ndarray, bounds: np.ndarray) -> Peaks:
    """Peaks of the candidates ``P`` (C, N_PARAMS) over the poses theta0 (6,) + dtheta (N, 6),
    rad, split into segments [bounds[s], bounds[s+1]): the terms on (chunk, N) arrays,
    candidates in chunks so that the temporaries stay small."""
    sc = _sincos(np.asarray(theta0, dtype=np.float64), np.asarray(dtheta, dtype=np.float64))
    n_c, n_s, n = P.shape[0], len(bounds) - 1, sc[0].shape[0]
    out = Peaks.empty(n_c, n_s)
    chunk = max(1, 2_000_000 // max(1, n))
    for lo in range(0, n_c, chunk):
        q = P[lo : lo + chunk].T[:, :, None]  # (N_PARAMS, c, 1): q[i] broadcasts over poses
        r = np.broadcast_arrays(*terms.pose(q, *sc))
        hold = np.stack(r[0:5])  # (5, c, N): R1..R5
        bal = np.stack([r[8], r[1], r[2], r[9], r[10]])
        d = np.stack(r[11:14])  # (3, c, N)
        blocks = terms.SPRING_BLOCKS
        d0 = np.stack([q[b + terms.D0] for b in blocks])
        k = np.stack([q[b + terms.K] for b in blocks])
        slack = np.stack([q[b + terms.SLACK] for b in blocks])
        stretch = d - d0
        force = k * stretch * (d >= slack)
        hi = lo + q.shape[1]
        for seg in range(n_s):
            a, b = bounds[seg], bounds[seg + 1]
            out.holding_max[lo:hi, seg, 0] = out.balanced_max[lo:hi, seg, 0] = 0.0
            out.holding_max[lo:hi, seg, 1:] = np.abs(hold[..., a:b]).max(axis=-1).T
            out.balanced_max[lo:hi, seg, 1:] = np.abs(bal[..., a:b]).max(axis=-1).T
            out.force_max[lo:hi, seg] = force[..., a:b].max(axis=-1).T
            out.stretch_min[lo:hi, seg] = stretch[..., a:b].min(axis=-1).T
    return out
