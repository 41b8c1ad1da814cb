"""Wearer tasks read at the edge: a name of the library (app.wearer.tasks.TASKS and the paper's
Mov 1-3) or a CSV of postures, turned once into app.wearer.tasks.Posture values.

CSV columns (a header row, comma, semicolon or tab separated, any order, each once):
``plane_of_elevation_deg, elevation_deg, axial_rotation_deg, elbow_flexion_deg, share``. Each
row a posture; the shares (> 0) sum to 1. Errors name the file, the row (the header is row 1),
the column, the value and what is expected.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

from app.core.errors import InputError
from app.design.design import Design
from app.io.tables import SEPARATORS, decode
from app.studies.movements import paper_movements
from app.wearer.tasks import (
    FIELDS,
    MOVEMENT_SAMPLES,
    MOVEMENT_SOURCE,
    TASKS,
    Posture,
    Task,
    postures_of,
)

MAX_TASK_BYTES = 4 * 2**20  # a task is a few postures; a file this large is not one


@dataclass(frozen=True)
class LoadedTask:
    """A task ready to run: its name, postures, source, and a label per posture for errors."""

    name: str
    postures: tuple[Posture, ...]
    source: str
    labels: tuple[str, ...]


def movement_tasks(design: Design, samples: int = MOVEMENT_SAMPLES) -> dict[str, Task]:
    """The paper's Mov 1-3 as tasks: ``samples`` poses of each, equal shares."""
    return {
        name: Task(postures_of(design, m.dtheta_rad), MOVEMENT_SOURCE.format(name=name, n=samples))
        for name, m in paper_movements(samples).items()
    }


def task_names() -> tuple[str, ...]:
    """Every name the library answers to."""
    return (*TASKS, "mov1", "mov2", "mov3")


def library(design: Design) -> dict[str, Task]:
    """The whole library for ``design``: the wearer's tasks and the paper's movements."""
    return {**TASKS, **movement_tasks(design)}


def parse_task_csv(data: str | bytes, what: str = "the task file") -> LoadedTask:
    """The postures of a task CSV (see the module); ``what`` names the file in errors."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    if len(raw) > MAX_TASK_BYTES:
        raise InputError(what, f"{len(raw)} bytes", f"at most {MAX_TASK_BYTES} bytes")
    text = decode(raw, what)
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise InputError(f"{what} header", "", f"the columns {', '.join(FIELDS)}")
    counts = {sep: lines[0].count(sep) for sep in SEPARATORS}
    sep = max(counts, key=counts.__getitem__)
    rows = list(csv.reader(io.StringIO(text), delimiter=sep))
    header = [h.strip().lower() for h in rows[0]]
    missing = [f for f in FIELDS if f not in header]
    extra = [h for h in header if h not in FIELDS]
    repeated = sorted({h for h in header if header.count(h) > 1})
    if missing or extra or repeated:
        got = ", ".join(rows[0])
        raise InputError(f"{what} header", got, f"the columns {', '.join(FIELDS)}, each once")
    index = [header.index(f) for f in FIELDS]
    postures, labels = [], []
    for r, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue  # a blank line
        if len(row) != len(header):
            raise InputError(f"{what} row {r}", sep.join(row), f"{len(header)} cells")
        values = []
        for f, j in zip(FIELDS, index, strict=True):
            cell = row[j].strip()
            try:
                values.append(float(cell))
            except ValueError:
                unit = "a time share" if f == "share" else "deg"
                raise InputError(
                    f"{what} row {r}, column {f}", cell, f"a number ({unit})"
                ) from None
        postures.append(Posture(*values))
        labels.append(f"{what} row {r}, column {{field}}")
    if not postures:
        raise InputError(what, "a header only", "at least one posture row")
    return LoadedTask(Path(what).stem, tuple(postures), f"postures read from {what}", tuple(labels))


def load_task(design: Design, spec: str) -> LoadedTask:
    """A library task by name, or the task CSV at path ``spec``."""
    if spec in task_names():
        t = library(design)[spec]
        labels = tuple(f"{spec}[{i}].{{field}}" for i in range(len(t.postures)))
        return LoadedTask(spec, t.postures, t.source, labels)
    p = Path(spec)
    if not p.is_file():
        names = ", ".join(task_names())
        raise InputError("task", spec, f"one of {names}, or a task CSV that exists")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputError("task", spec, f"a readable file ({exc.strerror})") from None
    loaded = parse_task_csv(data, what=f"task {p}")
    return LoadedTask(p.stem, loaded.postures, loaded.source, loaded.labels)


WORKSPACE = "workspace"  # the wearable workspace sample as a task (optimize-springs --for wearer)


def wearer_task(design: Design, spec: str, poses: int = 200):
    """(name, increments (N, 6) rad, shares (N,)) of a library task, a task CSV, or
    ``workspace`` (``poses`` wearable poses, seed 0, equal shares); refusals name the field."""
    import numpy as np

    if spec == WORKSPACE:
        from app.studies.workspace import sample_wearable_increments

        if isinstance(poses, bool) or not isinstance(poses, int) or not 1 <= poses <= 20_000:
            raise InputError("poses", poses, "1 <= value <= 20000 poses")
        dth = sample_wearable_increments(design, poses, seed=0)
        return WORKSPACE, dth, np.full(poses, 1.0 / poses)
    from app.wearer.tasks import posture_increments

    task = load_task(design, spec)  # an unknown name or a bad file: refused here
    dth = posture_increments(design, task.postures, None, task.labels)  # the shares too
    return task.name, dth, np.array([q.share for q in task.postures])
