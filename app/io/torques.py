"""The torque table and the ``torques`` command's views: CSV columns (written block by block for
any length), JSON and text, and plain sentences for springs that leave their working span
(degrees, s, N*mm)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from app.core.units import NMM_PER_NM
from app.design.design import JOINTS, SPRING_JOINTS, Design
from app.io.spring_table import stiffness_dict
from app.io.tables import CHUNK_ROWS, Column, csv_text, write_csv
from app.model.evaluate import Evaluation, evaluate
from app.model.springs import pose_statuses
from app.springs.parts import OK, STATUS_WORDS
from app.wearer.anatomy import rom_note, within_rom_blocks


def torque_columns(dtheta_deg: np.ndarray, t: np.ndarray | None, ev: Evaluation) -> list[Column]:
    """The torque table's columns (s, degrees, N*mm): the CLI's --out and the browser download.
    Times and angles with 6 decimals, torques with 3 (a micro-newton-metre).

    Read back by ``torques --trajectory`` (t_s and dtheta*_deg are trajectory columns; the
    torque columns end in _nmm and are ignored there).
    """
    cols = [Column("t_s", t, 6)] if t is not None else []
    cols += [Column(f"dtheta{i}_deg", dtheta_deg[:, i], 6) for i in range(6)]
    for kind, arr, joints in (
        ("holding", ev.holding, JOINTS),
        ("spring", ev.spring, SPRING_JOINTS),
        ("balanced", ev.balanced, JOINTS),
        ("inertial", ev.inertial, JOINTS),  # the part due to motion
        ("required", ev.required, JOINTS),  # balanced + inertial
    ):
        cols += [Column(f"{kind}_{j}_nmm", arr[:, k] * NMM_PER_NM, 3) for k, j in enumerate(joints)]
    return cols


def torques_csv(dtheta_deg: np.ndarray, t: np.ndarray | None, ev: Evaluation) -> str:
    """The torque CSV as text."""
    return csv_text(torque_columns(dtheta_deg, t, ev))


def pose_status_notes(design: Design, spring_length_m: np.ndarray) -> list[str]:
    """Plain sentences for every spring that leaves its working span at some of the evaluated
    poses (empty when none does): which spring, how, at how many samples, the first one.
    ``spring_length_m``: (N, 3) anchor-to-attachment lengths (Evaluation.spring_length)."""
    status = pose_statuses(design, spring_length_m)
    n_poses = len(spring_length_m)
    notes = []
    for n, joint in enumerate(SPRING_JOINTS):
        part = design.spring_part(joint)[0]
        name = f"{joint} spring" + (f" ({part.part})" if part is not None else "")
        for code in dict.fromkeys(status[:, n]):
            if code == OK:
                continue
            rows = np.flatnonzero(status[:, n] == code)
            where = "at the requested pose" if n_poses == 1 else (
                f"at {rows.size} of {n_poses} samples, first at sample {rows[0]}"
            )  # fmt: skip
            notes.append(
                f"{name} is {code} {where} (d = {spring_length_m[rows[0], n] * 1e3:.1f} mm): "
                f"{STATUS_WORDS[code]}; its torque there is not what the spring gives"
            )
    return notes


def write_torque_table(
    out: Path,
    design: Design,
    dtheta_deg: np.ndarray,
    t: np.ndarray | None,
    velocity_rad_s: np.ndarray | None = None,
    acceleration_rad_s2: np.ndarray | None = None,
    progress: Callable[[int], None] | None = None,
) -> np.ndarray:
    """Evaluate and write the torque table (:func:`torque_columns`) block by block, so that a
    trajectory of millions of rows needs the memory of one block only. Returns the spring
    lengths (N, 3), m, for the span checks; ``progress(rows)`` after each block."""
    n = len(dtheta_deg)
    lengths = np.empty((n, 3))
    with out.open("wb") as fh:
        for i in range(0, max(n, 1), CHUNK_ROWS):
            j = min(i + CHUNK_ROWS, n)
            motion = [None if m is None else m[i:j] for m in (velocity_rad_s, acceleration_rad_s2)]
            ev = evaluate(design, np.radians(dtheta_deg[i:j]), *motion)
            cols = torque_columns(dtheta_deg[i:j], None if t is None else t[i:j], ev)
            write_csv(fh, cols, header=i == 0)
            lengths[i:j] = ev.spring_length
            if progress is not None:
                progress(j - i)
    return lengths


TORQUE_UNITS = {
    "dtheta": "deg",
    "torque": "N*mm",
    "stiffness": "N/mm",
    "t": "s",
    "velocity": "deg/s",
    "acceleration": "deg/s^2",
    "convention": "holding torque: what the actuator supplies, positive about "
    "the joint axis; spring: torque the spring applies about R1, R4, R5; "
    "balanced = holding - spring; inertial: the part due to motion (velocity and "
    "acceleration from t); required = balanced + inertial",
}


def torques_json(
    design: Design,
    dtheta_deg: np.ndarray,
    ev: Evaluation,
    t: np.ndarray | None = None,
    velocity_deg_s: np.ndarray | None = None,
    acceleration_deg_s2: np.ndarray | None = None,
) -> dict[str, Any]:
    """The ``torques --json`` document: per sample the pose (deg), the torques (N*mm), each
    spring's status and ``within_rom`` (a wearer can take the pose: app.wearer.anatomy, AAOS;
    the torques are computed either way); ``t_s`` and the velocity and acceleration (deg/s,
    deg/s^2) where known. ``rom_warnings``: a sentence when some poses are outside the range."""
    status = pose_statuses(design, ev.spring_length)
    dtheta_rad = np.radians(dtheta_deg)
    inside = within_rom_blocks(design, dtheta_rad)
    note = rom_note(design, dtheta_rad, inside=inside)
    samples = [
        {
            "dtheta_deg": dtheta_deg[i].tolist(),
            "holding_nmm": (ev.holding[i] * NMM_PER_NM).tolist(),
            "spring_nmm": (ev.spring[i] * NMM_PER_NM).tolist(),
            "balanced_nmm": (ev.balanced[i] * NMM_PER_NM).tolist(),
            "inertial_nmm": (ev.inertial[i] * NMM_PER_NM).tolist(),
            "required_nmm": (ev.required[i] * NMM_PER_NM).tolist(),
            "spring_status": list(status[i]),
            "within_rom": bool(inside[i]),
            **({"t_s": float(t[i])} if t is not None else {}),
            **(
                {
                    "velocity_deg_s": velocity_deg_s[i].tolist(),
                    "acceleration_deg_s2": acceleration_deg_s2[i].tolist(),
                }
                if velocity_deg_s is not None and acceleration_deg_s2 is not None
                else {}
            ),
        }
        for i in range(len(ev))
    ]
    return {
        "units": dict(TORQUE_UNITS),
        "joints": list(JOINTS),
        "spring_joints": list(SPRING_JOINTS),
        "stiffness_n_per_mm": stiffness_dict(design),
        "spring_warnings": pose_status_notes(design, ev.spring_length),
        "rom_warnings": [] if note is None else [note],
        "samples": samples,
    }


def torques_text(design: Design, ev: Evaluation, motion: bool = False) -> str:
    """The ``torques`` table, N*mm: holding and balanced per sample, with ``motion`` (along a
    trajectory) the required torque too; then a warning line for each spring out of its span."""
    lines = ["holding torque (what the actuator supplies), N*mm; balanced = holding - spring"]
    rows = [("holding", ev.holding), ("balanced", ev.balanced)]
    if motion:  # along a trajectory: the motion's share and the total
        lines.append("required = balanced + inertial (the part due to motion, from t)")
        rows.append(("required", ev.required))
    lines.append(f"{'':10}" + "".join(f"{j:>10}" for j in JOINTS))
    for i in range(len(ev)):
        for label, arr in rows:
            lines.append(f"{label:10}" + "".join(f"{v * NMM_PER_NM:10.1f}" for v in arr[i]))
    lines += [f"warning: {note}" for note in pose_status_notes(design, ev.spring_length)]
    return "\n".join(lines)
