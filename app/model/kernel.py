"""The fast kernel: holding and spring torques for many poses, and for many designs
sharing one pose set (a design study), SI units.

Two implementations of the same closed forms (``app.model.statics`` Eqs. 20-41,
``app.model.springs``
Eqs. 45-47):

- a compiled one (numba, ``app.model._kernel_jit``), used by default when numba is installed
  (``pip install .[fast]``): parallel over poses or over candidates, cached on disk so that
  only the very first run compiles;
- numpy: ``app.model.torques.torques_numpy`` for one design (the reference every test compares
  against) and :func:`peaks_numpy` here for a batch of designs.

Set the environment variable ``EXOPROTO_KERNEL=numpy`` to force the numpy path. Without
numba everything works, slower: :func:`backend` says which path runs and why.

Both carry every mass: the paper's two, m1 and m2, and the device's links, motors and payload
by the extra-mass packing (parameters 18-30, app.model.extra_masses), in the same pass. One
design (:func:`torques`): holding, spring and balanced written once with everything in them. A
batch (:func:`peaks`): its synthesised springs balance the device as well.
"""

from __future__ import annotations

import functools
import importlib.util
import os
import threading
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.core.joints import SPRING_JOINT_COLUMNS, SPRING_JOINTS, spring_key
from app.core.units import MM
from app.design.bodies import has_extra_masses
from app.design.design import Design
from app.model.extra_masses import N_EXTRA, design_extra_row, extra_params
from app.model.kernel_numpy import extra_torques, sincos_kernel_numpy, torques_kernel_numpy
from app.model.statics import weight_moments_nm
from app.springs import synthesis
from app.springs.geometry import SpringInstallation

N_TWO_MASS = 18  # parameters 0-17: the paper's two masses and the springs
N_PARAMS = N_TWO_MASS + N_EXTRA  # 18-30: the extra-mass packing (app.model.extra_masses)
# the scalar design keys the torques depend on (l5 only through a5 = a5_frac l5)
TORQUE_KEYS = (
    "l1", "m1", "m2", "a4_frac", "l4", "a5_frac", "l5",
    "b1", "c1", "d01", "k1", "b4", "c4", "d04", "k4", "b5", "c5", "d05", "k5",
)  # fmt: skip

_PARALLEL_MIN_ROWS = 50_000  # below this one thread is faster than waking numba's pool
# Loading numba and its cached kernel costs about 0.5-1.5 s once a process. A batch smaller
# than this, before anything has loaded it, goes through sincos_kernel_numpy instead: numpy
# with the kernel's own sine, cosine and operation order, so the same numbers bit for bit
# (tested), without the start-up (a `report` stays a fraction of a second).
LOAD_MIN_ROWS = 50_000
LOAD_MIN_WORK = 2_000_000  # candidate-poses of a study below which numpy beats loading numba
_PARALLEL_MIN_CANDIDATES = 8
_LOCK = threading.Lock()  # numba's workqueue layer must not run two parallel kernels at once
_STATE: dict[str, Any] = {}


def _mode() -> str:
    """EXOPROTO_KERNEL: 'numpy' (never compiled), 'numba' (always), else 'auto'."""
    mode = os.environ.get("EXOPROTO_KERNEL", "").strip().lower()
    return mode if mode in ("numpy", "numba") else "auto"


def _loaded() -> bool:
    return _STATE.get("jit") is not None


def _may_compile() -> bool:
    """numba is installed and not refused (without importing it: that costs ~0.5-1 s)."""
    if "jit" in _STATE:
        return _STATE["jit"] is not None
    if _mode() == "numpy":
        return False
    return _numba_installed()


@functools.cache
def _numba_installed() -> bool:
    """Looked up once a process: a look-up on every call was a third of a one-pose evaluate."""
    return importlib.util.find_spec("numba") is not None


def _jit():
    """The compiled module, or None (numba missing or EXOPROTO_KERNEL=numpy)."""
    if "jit" not in _STATE:
        if _mode() == "numpy":
            _STATE["jit"], _STATE["why"] = None, "numpy (EXOPROTO_KERNEL=numpy)"
        else:
            try:
                from app.model import _kernel_jit
            except ImportError as exc:  # numba not installed: the numpy path, said plainly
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
    """Run the compiled kernels on two poses of the paper's design against numpy."""
    from app.model.torques import torques_numpy

    design = Design.paper()
    theta0 = np.radians(np.asarray(design.theta0_deg))
    dtheta = np.radians([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, -15.0, -5.0, 15.0, -45.0, -100.0]])
    hold, spring, bal = np.empty((2, 6)), np.empty((2, 3)), np.empty((2, 6))
    jit.torques_serial(params(design), theta0, dtheta, hold, spring, bal)
    ref = torques_numpy(design, dtheta, theta0)
    ours = (hold, spring, bal)
    if not all(np.allclose(x, r, rtol=0, atol=1e-12) for x, r in zip(ours, ref, strict=True)):
        raise RuntimeError("compiled torques differ from the numpy reference")
    table = np.empty((jit.N_TABLE, 2))
    jit.pose_table(theta0, dtheta, table)
    out = _empty_peaks(1, 1)
    jit.peaks_serial(params(design)[None, :], table, np.array([0, 2]), out.holding_max,
                     out.balanced_max, out.force_max, out.stretch_min)  # fmt: skip


def warm_up(work: int | None = None) -> float:
    """Load the compiled kernel now (from numba's on-disk cache; compiles on the very first
    run only: ``python -m app warm-up`` does that at set-up) and return the seconds it took; 0
    on the numpy path. Every compiled function runs once: the serial and parallel torques and
    peaks, the pose table. With ``work`` (the candidate-poses about to be computed), only if
    that is worth it (LOAD_MIN_WORK)."""
    import time

    t0 = time.perf_counter()
    if work is not None and work < LOAD_MIN_WORK and not _loaded() and _mode() == "auto":
        return 0.0
    if (jit := _jit()) is None:
        return 0.0
    theta0, dtheta, design = np.zeros(6), np.zeros((2, 6)), Design.paper()
    torques(design, dtheta, theta0)
    with _LOCK:  # a first large evaluate's route
        jit.torques_parallel(params(design), theta0, dtheta, *_outputs(2))
    P = params(design)[None, :]
    for parallel in (False, True):
        peaks(np.repeat(P, _PARALLEL_MIN_CANDIDATES, 0), theta0, dtheta, np.array([0, 2]), parallel)
    return time.perf_counter() - t0


def backend() -> str:
    """Which kernel runs, in words: 'numba 0.61 (2 threads)' or 'numpy (why)'."""
    _jit()
    return _STATE["why"]


def in_use() -> str:
    """What has run so far, without loading anything: backend() once numba is loaded, else
    the numpy route (with the kernel's own numbers when numba is there but not needed yet)."""
    if "jit" in _STATE:
        return _STATE["why"]
    if _may_compile():
        return "numpy with the kernel's own operations (numba not needed yet: same numbers)"
    return "numpy (numba not installed; pip install .[fast])"


def fast_available() -> bool:
    return _jit() is not None


# ---- parameters --------------------------------------------------------------------------------
def design_values(design: Design) -> dict[str, float]:
    """The scalar keys of TORQUE_KEYS for ``design`` (k None -> NaN: synthesised); a catalogue
    part's rate and equivalent free length (``Design.spring``) stand for its k and d0."""
    out = {}
    for key in TORQUE_KEYS:
        v = getattr(design, key)
        out[key] = float("nan") if v is None else float(v)
    for joint in SPRING_JOINTS:
        if design.spring_part(joint)[0] is not None:
            _, _, d0, k = design.spring(joint)
            out[spring_key("d0", joint)], out[spring_key("k", joint)] = float(d0), float(k)
    return out


def synthesised_stiffness_n_per_mm(values: dict[str, np.ndarray], load_kgmm=None) -> np.ndarray:
    """Eqs. 42-44 (app.springs.synthesis) for a batch of designs, N/mm, (C, 3) in
    SPRING_JOINTS order. ``values`` maps each key of TORQUE_KEYS to an array (C,) (file units:
    mm, kg); ``load_kgmm`` (C, 3), the device's extra first moments the springs also balance
    (:func:`extra_params`; None: the two-mass model)."""
    v = _key_arrays(values)
    extra = (0.0, 0.0, 0.0) if load_kgmm is None else tuple(np.asarray(load_kgmm).T)
    moments = synthesis.balance_moments_nmm(
        v["l1"], v["l4"], v["a4_frac"] * v["l4"], v["a5_frac"] * v["l5"], v["m1"], v["m2"], extra
    )
    cols = [
        synthesis.stiffness_n_per_mm(
            moment, v[spring_key("b", j)], v[spring_key("c", j)], v[spring_key("d0", j)]
        )
        for j, moment in zip(SPRING_JOINTS, moments, strict=True)
    ]
    return np.stack(cols, axis=-1)


def stiffness_n_per_mm(values: dict[str, np.ndarray], load_kgmm=None) -> np.ndarray:
    """The stiffness in use, N/mm, (C, 3): the k keys where finite, else Eqs. 42-44 (with the
    device's ``load_kgmm``, see :func:`synthesised_stiffness_n_per_mm`)."""
    v = _key_arrays(values)
    synth = synthesised_stiffness_n_per_mm(v, load_kgmm)
    given = np.stack([v["k" + j[1]] for j in SPRING_JOINTS], axis=-1)
    return np.where(np.isfinite(given), given, synth)


def _key_arrays(values: dict[str, Any]) -> dict[str, np.ndarray]:
    """TORQUE_KEYS -> float64 arrays broadcast to one shape (C,)."""
    arrays = np.broadcast_arrays(*[np.atleast_1d(np.asarray(values[k], np.float64)) for k in
                                   TORQUE_KEYS])  # fmt: skip
    return dict(zip(TORQUE_KEYS, arrays, strict=True))


def params_batch(values: dict[str, Any], design: Design | None = None) -> np.ndarray:
    """Kernel parameters (C, N_PARAMS), SI (see app.model._kernel_jit), from key arrays (C,) in
    file units: the springs as :class:`SpringInstallation` objects of the candidates' arrays, so
    that a candidate gives bit for bit the torques of its Design. ``design``: the base design
    (its device masses and payload; app.model.extra_masses); None: extra-mass parameters 0."""
    v = _key_arrays(values)
    extra, load = extra_params(design, values, v["l1"].shape[0])
    k = stiffness_n_per_mm(v, load)
    springs = tuple(
        SpringInstallation.from_mm(
            j, v[spring_key("b", j)], v[spring_key("c", j)], v[spring_key("d0", j)], k[:, col]
        )
        for col, j in enumerate(SPRING_JOINTS)
    )
    l4 = v["l4"]
    a4, a5 = v["a4_frac"] * l4, v["a5_frac"] * v["l5"]
    return _pack(v["l1"] * MM, l4 * MM, a4 * MM, a5 * MM, v["m1"], v["m2"], springs, extra)


def _pack(l1_m, l4_m, a4_m, a5_m, m1_kg, m2_kg, springs, extra=None) -> np.ndarray:
    """The parameter rows (C, N_PARAMS) from the arm (m, kg; floats or arrays (C,)), the three
    installed springs (weight_moments_nm, SpringInstallation) and the extra-mass packing."""
    size = np.broadcast(l1_m, m1_kg, *(sp.b_m for sp in springs)).size
    P = np.empty((size, N_PARAMS))
    P[:, N_TWO_MASS:] = 0.0 if extra is None else extra
    P[:, 0], P[:, 1], P[:, 2] = weight_moments_nm(l1_m, l4_m, a4_m, a5_m, m1_kg, m2_kg)
    for col, spring in enumerate(springs):
        P[:, 3 + col] = spring.b2_plus_c2_m2
        P[:, 6 + col] = spring.two_bc_m2
        P[:, 9 + col] = spring.kbc_nm
        P[:, 12 + col] = spring.d0_m
        P[:, 15 + col] = spring.k_n_per_m
    return P


@functools.lru_cache(maxsize=64)
def params(design: Design) -> np.ndarray:
    """Kernel parameters (N_PARAMS,) of one design: the SI numbers of statics/springs. Cached per
    design (a frozen, hashable value), so that a single pose costs microseconds; read-only.
    The springs are the design's own installations (app.model.springs.installations: catalogue
    parts, overrides and the synthesis that also balances device masses)."""
    from app.model.springs import installations

    if _slack_rule_applies(design):
        raise ValueError(
            "the compiled kernel has no slack rule: a catalogue part of this design goes slack "
            "(no force) within its joint's range; evaluate it with app.model.evaluate (numpy)"
        )
    d = design
    extra = design_extra_row(d) if has_extra_masses(d) else None
    out = _pack(d.l1 * MM, d.l4 * MM, d.a4 * MM, d.a5 * MM, d.m1, d.m2, installations(d), extra)[0]
    out.flags.writeable = False
    return out


def _slack_rule_applies(design: Design) -> bool:
    """Issue 19's slack rule, by name: the compiled kernel restates F = k (d - d0) without it,
    so a design whose catalogue part goes slack within its joint's range is left to numpy
    (app.model.springs), and :func:`params` refuses it."""
    from app.model.springs import can_slack

    return can_slack(design)


# ---- one design, many poses --------------------------------------------------------------------
def _outputs(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Holding (n, 6), spring (n, 3) and balanced (n, 6) arrays, allocated once."""
    return np.empty((n, 6)), np.empty((n, 3)), np.empty((n, 6))


def torques(
    design: Design, dtheta: np.ndarray, theta0: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Holding (N, 6), spring (N, 3) and balanced (N, 6) torques, N*m, at theta0 + dtheta
    (rad), compiled, in one pass; None when the compiled kernel is not available (the caller
    uses numpy)."""
    if not _may_compile() or _slack_rule_applies(design):
        return None
    n = np.shape(dtheta)[0]
    if not _loaded() and n < LOAD_MIN_ROWS and _mode() == "auto":
        return torques_kernel_numpy(design, dtheta, theta0)
    if _jit() is None:  # numba present but unusable: said by backend()
        return None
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
    """:func:`torques` into given C-ordered float64 arrays (N, 6), (N, 3), (N, 6): for a caller
    that re-evaluates the same number of poses (on this machine, writing 1 M fresh rows costs
    about as much as computing them: the pages are new)."""
    jit = _jit()
    if jit is None:
        raise RuntimeError(f"the compiled kernel is not available: {backend()}")
    dtheta = np.ascontiguousarray(dtheta, dtype=np.float64)
    theta0 = np.ascontiguousarray(theta0, dtype=np.float64)
    p = params(design)
    if dtheta.shape[0] >= _PARALLEL_MIN_ROWS and _LOCK.acquire(blocking=False):
        try:
            jit.torques_parallel(p, theta0, dtheta, holding, spring, balanced)
        finally:
            _LOCK.release()
    else:
        jit.torques_serial(p, theta0, dtheta, holding, spring, balanced)


# ---- many designs, one pose set ------------------------------------------------------------------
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
    def concatenate(parts: list[Peaks]) -> Peaks:
        return Peaks(*(np.concatenate([getattr(p, f) for p in parts]) for f in _PEAK_FIELDS))


_PEAK_FIELDS = ("holding_max", "balanced_max", "force_max", "stretch_min")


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
    """Peaks of the candidates ``P`` (C, N_PARAMS) over the poses theta0 (6,) + dtheta (N, 6), rad,
    split into segments [bounds[s], bounds[s+1]). Compiled when available (and the study is
    worth loading numba for, or it is loaded), else numpy: the same numbers either way.

    ``parallel=False`` keeps to the calling thread (for a Dask worker thread)."""
    small = P.shape[0] * np.shape(dtheta)[0] < LOAD_MIN_WORK
    if force_numpy or not _may_compile() or (not _loaded() and small and _mode() == "auto"):
        return peaks_numpy(P, theta0, dtheta, bounds)
    jit = _jit()
    if jit is None:
        return peaks_numpy(P, theta0, dtheta, bounds)
    P = np.ascontiguousarray(P, dtype=np.float64)
    dtheta = np.ascontiguousarray(dtheta, dtype=np.float64)
    theta0 = np.ascontiguousarray(theta0, dtype=np.float64)
    bounds = np.ascontiguousarray(bounds, dtype=np.int64)
    n_c, n_s = P.shape[0], bounds.shape[0] - 1
    table = np.empty((jit.N_TABLE, dtheta.shape[0]))
    jit.pose_table(theta0, dtheta, table)
    out = _empty_peaks(n_c, n_s)
    args = (P, table, bounds, *(getattr(out, f) for f in _PEAK_FIELDS))
    if parallel and n_c >= _PARALLEL_MIN_CANDIDATES and _LOCK.acquire(blocking=False):
        try:
            jit.peaks_parallel(*args)
        finally:
            _LOCK.release()
    else:
        jit.peaks_serial(*args)
    return out


def _empty_peaks(n_c: int, n_s: int) -> Peaks:
    return Peaks(*(np.empty((n_c, n_s, w)) for w in (6, 6, 3, 3)))


def peaks_numpy(P: np.ndarray, theta0: np.ndarray, dtheta: np.ndarray, bounds: np.ndarray) -> Peaks:
    """The numpy route to :func:`peaks`: the compiled kernel's sine, cosine and operations
    (so the same numbers bit for bit, tested), candidates in chunks so that the (chunk, N)
    temporaries stay small."""
    theta = np.asarray(theta0)[None, :] + np.asarray(dtheta)
    s, c = sincos_kernel_numpy(theta)
    s1, c1, s2, c2, s3, c3 = s[:, 1], c[:, 1], s[:, 2], c[:, 2], s[:, 3], c[:, 3]
    s4, c4, s5, c5 = s[:, 4], c[:, 4], s[:, 5], c[:, 5]
    s2s3 = s2 * s3
    c2s3, s2c3 = c2 * s3, s2 * c3
    a4_, a5_ = c4 * s2s3 - s4 * c2, c5 * s2s3 - s5 * c2
    n_c, n_s = P.shape[0], len(bounds) - 1
    out = _empty_peaks(n_c, n_s)
    chunk = max(1, 2_000_000 // max(1, theta.shape[0]))
    for lo in range(0, n_c, chunk):
        p = P[lo : lo + chunk, :, None]  # (c, N_PARAMS, 1)
        w_arm, w_fore = p[:, 1], p[:, 2]
        horiz = w_arm * s4 + w_fore * s5
        vert = w_arm * c4 + w_fore * c5
        t = np.zeros((6,) + horiz.shape)
        t[1] = p[:, 0] * c1
        t[2] = c2s3 * horiz - s2 * vert
        t[3] = s2c3 * horiz
        t[4] = w_arm * a4_
        t[5] = w_fore * a5_
        # the extra-mass packing (app.model._kernel_jit._peaks, the same operations)
        x = np.moveaxis(p[:, N_TWO_MASS:], 1, 0)  # (13, c, 1)
        extra = extra_torques(x, s1, c1, s2, c2, s4, c4, s5, c5, c2s3, c2 * c3, s2c3, s2s3)
        for col, e in enumerate(extra, start=1):
            t[col] = t[col] + e
        # the compiled kernel's twin: SpringInstallation.length_from_arm, torque_from_arm restated
        d = np.stack(
            [np.sqrt(p[:, 3] + p[:, 6] * s1), np.sqrt(p[:, 4] - p[:, 7] * c4),
             np.sqrt(p[:, 5] - p[:, 8] * c5)]
        )  # fmt: skip
        spring = np.stack(
            [-p[:, 9] * (1.0 - p[:, 12] / d[0]) * c1, -p[:, 10] * (1.0 - p[:, 13] / d[1]) * s4,
             -p[:, 11] * (1.0 - p[:, 14] / d[2]) * s5]
        )  # fmt: skip
        bal = t.copy()
        bal[list(SPRING_JOINT_COLUMNS)] -= spring
        stretch = d - np.stack([p[:, 12], p[:, 13], p[:, 14]])
        force = np.stack([p[:, 15], p[:, 16], p[:, 17]]) * stretch
        hi = lo + p.shape[0]
        for seg in range(n_s):
            a, b = bounds[seg], bounds[seg + 1]
            out.holding_max[lo:hi, seg] = np.abs(t[..., a:b]).max(axis=-1).T
            out.balanced_max[lo:hi, seg] = np.abs(bal[..., a:b]).max(axis=-1).T
            out.force_max[lo:hi, seg] = force[..., a:b].max(axis=-1).T
            out.stretch_min[lo:hi, seg] = stretch[..., a:b].min(axis=-1).T
    return out
