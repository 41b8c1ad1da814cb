"""Design studies: many candidate designs over one task set, in batches (app.model.kernel).

A study starts from a base design and varies some of its scalar keys, on a grid
(``Axis``: LO:HI:N, inclusive) or at random within bounds (app.studies.candidates). Candidates
never become ``Design`` objects: their keys are columns of arrays, checked by
:func:`check_candidates` with the same rules as ``Design`` (tested against it), then turned into
kernel parameters in one go.

Units: keys in the design file's units (mm, kg, N/mm); results in SI inside
(:class:`StudyResult`), N*mm and N in :meth:`StudyResult.to_json`.

No files, no printing: the CLI (app/__main__.py) reads tasks and writes results.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from app.core.errors import InputError
from app.core.joints import JOINTS, MOTOR_COLUMNS, MOTOR_JOINTS, SPRING_JOINTS
from app.core.units import MM_PER_M, NMM_PER_NM
from app.design.design import Design
from app.design.fields import UNITS
from app.model import extra_masses, kernel
from app.model import params as model_params
from app.springs.geometry import SpringInstallation

# re-exported: a study's candidates are made and checked in app.studies.candidates
from app.studies.candidates import (
    MAX_CANDIDATES,
    VARIABLE_KEYS,
    Axis,
    base_values,
    check_candidates,
    check_parts_fixed,
    grid_values,
    parse_bounds,
    sample_values,
)

__all__ = [
    "MAX_CANDIDATES",
    "MOTOR_JOINTS",
    "VARIABLE_KEYS",
    "Axis",
    "ChunkMap",
    "StudyResult",
    "Tasks",
    "base_values",
    "check_candidates",
    "check_parts_fixed",
    "evaluate_chunk",
    "grid_values",
    "parse_bounds",
    "run",
    "sample_values",
]


# ---- tasks --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Tasks:
    """The task set: poses (N, 6) rad, split into named segments (e.g. Mov 1-3)."""

    dtheta_rad: np.ndarray
    names: tuple[str, ...]
    bounds: np.ndarray  # (S + 1,) row offsets of the segments

    @classmethod
    def from_segments(cls, segments: Sequence[tuple[str, np.ndarray]]) -> Tasks:
        if not segments:
            raise InputError("--tasks", "none", "at least one task")
        names = tuple(n for n, _ in segments)
        arrays = [np.asarray(a, dtype=np.float64).reshape(-1, 6) for _, a in segments]
        return cls(np.vstack(arrays), names, kernel.segment_bounds([len(a) for a in arrays]))

    def __len__(self) -> int:
        return self.dtheta_rad.shape[0]


# ---- evaluation ---------------------------------------------------------------------------------
ChunkMap = Callable[[Callable[..., kernel.Peaks], list[np.ndarray], dict[str, Any]], list]


def evaluate_chunk(
    P: np.ndarray, theta0: np.ndarray, dtheta: np.ndarray, bounds: np.ndarray, parallel: bool
) -> kernel.Peaks:
    """One chunk of candidates (the unit of work sent to a Dask worker)."""
    return kernel.peaks(P, theta0, dtheta, bounds, parallel=parallel)


def local_map(fn, chunks: list[np.ndarray], shared: dict[str, Any]) -> list[kernel.Peaks]:
    """The single-process runner: the chunks one after the other, each in parallel."""
    return [fn(chunk, parallel=True, **shared) for chunk in chunks]


@dataclass
class StudyResult:
    """Per candidate c (rows of the flat arrays) and task segment s, SI units.

    values: the candidate keys (file units); valid (C,); reason: why an invalid one is not a
    design; stiffness (C, 3) N/mm in use; holding_max / balanced_max (C, S, 6) N*m;
    force_max (C, S, 3) N; stretch_min (C, S, 3) m. Invalid candidates hold NaN.
    """

    base: Design
    values: dict[str, np.ndarray]
    valid: np.ndarray
    reason: list
    tasks: Tasks
    stiffness: np.ndarray
    holding_max: np.ndarray
    balanced_max: np.ndarray
    force_max: np.ndarray
    stretch_min: np.ndarray
    ratings_nm: np.ndarray  # continuous rating of the motor fitted at R2..R5, N*m
    seconds: float = 0.0
    axes: tuple[Axis, ...] | None = None  # a grid study; None for a random one
    varied: tuple[str, ...] = ()  # the keys that vary (the axes' keys for a grid)
    extra: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return self.valid.shape[0]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes) if self.axes else (len(self),)

    @property
    def peak_balanced(self) -> np.ndarray:
        """max |balanced| over all the tasks, N*m, (C, 6)."""
        return self.balanced_max.max(axis=1)

    @property
    def peak_holding(self) -> np.ndarray:
        return self.holding_max.max(axis=1)

    @property
    def motor_use(self) -> np.ndarray:
        """peak |motor torque| / continuous rating of the fitted motor, (C, 4) for R2..R5."""
        return self.peak_balanced[:, MOTOR_COLUMNS] / self.ratings_nm

    @property
    def worst_motor_use(self) -> np.ndarray:
        return self.motor_use.max(axis=1)

    @property
    def spring_force_max(self) -> np.ndarray:
        """Largest spring force over the tasks, N, (C, 3)."""
        return self.force_max.max(axis=1)

    @property
    def slack(self) -> np.ndarray:
        """True where a spring would be shorter than its free length somewhere: an extension
        spring cannot push, so the model's torque is not what the device gives there."""
        with np.errstate(invalid="ignore"):
            return np.any(self.stretch_min.min(axis=1) < 0, axis=1)

    @property
    def range_stretch_min_mm(self) -> np.ndarray:
        """Shortest spring length minus its free length over the WHOLE permitted range of its
        joint (not only the task poses), mm, (C, 3): negative where the idealised spring would
        be compressed somewhere, the check app.model.springs.spring_check makes for one design."""
        cols = []
        for joint in SPRING_JOINTS:
            n = joint[1]
            b, c, d0 = (self.values[k + n] for k in ("b", "c", "d0"))
            spring = SpringInstallation.from_mm(joint, b, c)
            with np.errstate(invalid="ignore"):
                d_min_m = spring.length_span_m(*self.base.joint_range_rad(joint))[0]
                cols.append(np.where(self.valid, d_min_m * MM_PER_M - d0, np.nan))
        return np.stack(cols, axis=-1)

    @property
    def realisable(self) -> np.ndarray:
        """True where every spring stays in tension over its joint's whole range, (C,)."""
        with np.errstate(invalid="ignore"):
            return np.all(self.range_stretch_min_mm >= 0, axis=1)

    def best(self) -> int | None:
        """Index of the valid candidate with the smallest worst motor use, ties (a motor the
        varied keys do not reach) broken by the sum of the motor uses; None if none is valid."""
        if not np.any(self.valid):
            return None
        worst = np.where(self.valid, self.worst_motor_use, np.inf)
        total = np.where(self.valid, self.motor_use.sum(axis=1), np.inf)
        return int(np.lexsort((total, worst))[0])

    def design_at(self, index: int) -> Design:
        """The candidate ``index`` as a Design (validated)."""
        changes: dict[str, float | None] = {}  # None: the field unset (a NaN in the study)
        for key, arr in self.values.items():
            v = float(arr[index])
            base = getattr(self.base, key)
            if math.isnan(v):
                if base is not None:
                    changes[key] = None
            elif base is None or v != base:
                changes[key] = v
        return self.base.replace(**changes)

    def varied_keys(self) -> list[str]:
        return [a.key for a in self.axes] if self.axes else list(self.varied)

    # ---- plain-data views (N*mm, N, mm) ---------------------------------------------------------
    def to_json(self) -> dict[str, Any]:
        def shaped(arr: np.ndarray, scale: float = 1.0) -> Any:
            a = np.where(self.valid, arr * scale, np.nan).reshape(self.shape)
            return _nan_to_none(a.tolist())

        pb, ph = self.peak_balanced, self.peak_holding
        out: dict[str, Any] = {
            "units": {
                "torque": "N*mm",
                "force": "N",
                "stiffness": "N/mm",
                "motor_use": "peak |motor torque| / continuous rating of the fitted motor",
                "keys": {k: UNITS[k] for k in self.varied_keys()},
            },
            "kernel": kernel.in_use(),
            "tasks": {
                "segments": list(self.tasks.names),
                "poses": len(self.tasks),
            },
            "candidates": len(self),
            "valid": int(self.valid.sum()),
            "shape": list(self.shape),
            "seconds": self.seconds,
        }
        if self.axes:
            out["axes"] = {a.key: a.values.tolist() for a in self.axes}
        else:
            out["samples"] = {k: self.values[k].tolist() for k in self.varied_keys()}
        out["peak_balanced_nmm"] = {j: shaped(pb[:, i], NMM_PER_NM) for i, j in enumerate(JOINTS)}
        out["peak_holding_nmm"] = {j: shaped(ph[:, i], NMM_PER_NM) for i, j in enumerate(JOINTS)}
        use = self.motor_use
        out["peak_motor_use"] = {j: shaped(use[:, i]) for i, j in enumerate(MOTOR_JOINTS)}
        out["peak_motor_use"]["worst"] = shaped(self.worst_motor_use)
        out["stiffness_n_per_mm"] = {
            "k" + j[1]: shaped(self.stiffness[:, i]) for i, j in enumerate(SPRING_JOINTS)
        }
        out["spring_force_max_n"] = {
            j: shaped(self.spring_force_max[:, i]) for i, j in enumerate(SPRING_JOINTS)
        }
        out["spring_slack"] = _nan_to_none(
            np.where(self.valid, self.slack, np.nan).reshape(self.shape).tolist(), as_bool=True
        )
        out["springs_realisable_over_range"] = _nan_to_none(
            np.where(self.valid, self.realisable, np.nan).reshape(self.shape).tolist(),
            as_bool=True,
        )
        out["invalid"] = [
            {"index": list(np.unravel_index(i, self.shape)) if self.axes else [int(i)],
             "values": {k: float(self.values[k][i]) for k in self.varied_keys()},
             "reason": self.reason[i]}
            for i in np.flatnonzero(~self.valid)
        ]  # fmt: skip
        for item in out["invalid"]:
            item["index"] = [int(x) for x in item["index"]]
        best = self.best()
        if best is not None:
            out["best"] = {
                "index": [int(x) for x in np.unravel_index(best, self.shape)],
                "values": {k: float(self.values[k][best]) for k in self.varied_keys()},
                "worst_motor_use": float(self.worst_motor_use[best]),
            }
        out.update(self.extra)
        return out

    def csv_rows(self) -> tuple[list[str], list[list[str]]]:
        """Header and one row per candidate (file units, N*mm, N, mm), floats in full."""
        keys = self.varied_keys()
        header = list(keys) + ["valid", "reason"]
        header += [f"peak_balanced_{j}_nmm" for j in JOINTS]
        header += [f"peak_holding_{j}_nmm" for j in JOINTS]
        header += [f"motor_use_{j}" for j in MOTOR_JOINTS] + ["worst_motor_use"]
        header += ["k1_n_per_mm", "k4_n_per_mm", "k5_n_per_mm"]
        header += [f"spring_force_max_{j}_n" for j in SPRING_JOINTS]
        header += [f"stretch_min_{j}_mm" for j in SPRING_JOINTS] + ["spring_slack"]
        header += [f"range_stretch_min_{j}_mm" for j in SPRING_JOINTS]
        header += ["springs_realisable_over_range"]
        pb, ph = self.peak_balanced * NMM_PER_NM, self.peak_holding * NMM_PER_NM
        use = self.motor_use
        worst, force = self.worst_motor_use, self.spring_force_max
        stretch = self.stretch_min.min(axis=1) * MM_PER_M
        slack = self.slack
        range_stretch, realisable = self.range_stretch_min_mm, self.realisable
        rows = []
        for i in range(len(self)):
            row = [repr(float(self.values[k][i])) for k in keys]
            if not self.valid[i]:
                rows.append(row + ["0", self.reason[i]] + [""] * (len(header) - len(row) - 2))
                continue
            row += ["1", ""]
            row += _fmt(pb[i]) + _fmt(ph[i])
            row += _fmt(use[i]) + _fmt([worst[i]])
            row += _fmt(self.stiffness[i]) + _fmt(force[i])
            row += _fmt(stretch[i]) + ["1" if slack[i] else "0"]
            row += _fmt(range_stretch[i]) + ["1" if realisable[i] else "0"]
            rows.append(row)
        return header, rows


def _fmt(values) -> list[str]:
    """Shortest text that reads back as the same float."""
    return [repr(float(v)) for v in values]


def _nan_to_none(x: Any, as_bool: bool = False) -> Any:
    if isinstance(x, list):
        return [_nan_to_none(v, as_bool) for v in x]
    if isinstance(x, float) and math.isnan(x):
        return None
    return bool(x) if as_bool else x


def chunk_size(n_poses: int) -> int:
    """Candidates a chunk: about 10 M candidate-poses (0.1-0.3 s of one core), at least 64."""
    return max(64, 10_000_000 // max(1, n_poses))


def run(
    design: Design,
    values: dict[str, np.ndarray],
    tasks: Tasks,
    ratings_nm: Sequence[float],
    axes: Sequence[Axis] | None = None,
    varied: Sequence[str] = (),
    map_chunks: ChunkMap | None = None,
    chunk: int | None = None,
) -> StudyResult:
    """Evaluate every candidate of ``values`` over ``tasks``.

    Any valid ``design``: its device masses and payload enter every candidate through the
    kernel's extra-mass packing (app.model.extra_masses), its catalogue parts through
    their rate and equivalent free length (app.studies.candidates.base_values).

    ``map_chunks`` runs the chunks (app.studies.cluster gives a Dask one); by default they run here.
    The result does not depend on how the candidates are chunked or where they run."""
    t_start = time.perf_counter()
    check_parts_fixed(design, values)
    valid, reason = check_candidates(design, values)
    size = valid.shape[0]
    idx = np.flatnonzero(valid)
    stiffness = np.full((size, 3), np.nan)
    n_seg = len(tasks.names)
    peaks = kernel.Peaks(*(np.full((size, n_seg, w), np.nan) for w in (6, 6, 3, 3)))
    if idx.size:
        keys = (*model_params.TORQUE_KEYS, *extra_masses.LENGTH_KEYS)
        sub = {k: v[idx] for k, v in values.items() if k in keys}
        P = model_params.params_batch(sub, design)
        _, load = extra_masses.extra_params(design, sub, idx.size)
        stiffness[idx] = model_params.stiffness_n_per_mm(sub, load)
        step = chunk or chunk_size(len(tasks))
        chunks = [P[i : i + step] for i in range(0, P.shape[0], step)]
        shared = {
            "theta0": np.radians(np.asarray(design.theta0_deg)),
            "dtheta": np.ascontiguousarray(tasks.dtheta_rad),
            "bounds": tasks.bounds,
        }
        parts = (map_chunks or local_map)(evaluate_chunk, chunks, shared)
        done = kernel.Peaks.concatenate(parts)
        for name in ("holding_max", "balanced_max", "force_max", "stretch_min"):
            getattr(peaks, name)[idx] = getattr(done, name)
    return StudyResult(
        base=design,
        values=values,
        valid=valid,
        reason=reason,
        tasks=tasks,
        stiffness=stiffness,
        holding_max=peaks.holding_max,
        balanced_max=peaks.balanced_max,
        force_max=peaks.force_max,
        stretch_min=peaks.stretch_min,
        ratings_nm=np.asarray(ratings_nm, dtype=np.float64),
        seconds=time.perf_counter() - t_start,
        axes=tuple(axes) if axes else None,
        varied=tuple(a.key for a in axes) if axes else tuple(varied),
    )
