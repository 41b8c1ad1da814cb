"""``python -m app wearer``: the wearer's side at poses, along a trajectory or over a task set:
angles and range of motion, the shoulder's and elbow's moments without the device,
with springs only and with the motors on, the relief, the shoulder misalignment and the cuffs.
Degrees in; deg, N*mm, N, kPa, mm out."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from app.cli.common import add_design, add_dtheta, add_time_unit, check_dtheta, design_from_args

NAME = "wearer"
HELP = "the wearer's angles, load and relief, shoulder misalignment and cuff pressures"
TASKS = ("movements", "workspace")


def register(sub) -> argparse.ArgumentParser:
    from app.design.body import PRESETS
    from app.wearer.anatomy import ROM_TABLES

    sp = add_design(sub.add_parser(NAME, help=HELP, description=HELP))
    sp.add_argument(
        "--rom",
        metavar="TABLE",
        help="range-of-motion table: "
        + ", ".join(ROM_TABLES)
        + " (default: the --preset's ("
        + ", ".join(PRESETS)
        + "), else aaos)",
    )
    g = sp.add_mutually_exclusive_group()
    add_dtheta(g)
    g.add_argument("--trajectory", metavar="F.csv", help="CSV with dtheta0..dtheta5 (deg), t")
    g.add_argument(
        "--tasks",
        choices=TASKS,
        help="movements (Mov 1-3, the default) or workspace (a sample of wearable poses)",
    )
    g.add_argument(
        "--task",
        metavar="NAME|F.csv",
        help="a task written from the wearer's side, its postures weighted by their time shares: "
        + ", ".join(_task_names())
        + ", or a CSV with plane_of_elevation_deg, elevation_deg, axial_rotation_deg, "
        "elbow_flexion_deg, share",
    )
    g.add_argument("--list-tasks", action="store_true", help="list the task library and exit")
    add_time_unit(sp)
    sp.add_argument(
        "--cuff-support",
        choices=("device", "springs_only"),
        default="device",
        help="what the cuffs carry: the motors on (default) or the springs only",
    )
    sp.add_argument(
        "--coupling",
        choices=("elastic", "rigid"),
        default="elastic",
        help="elastic (default): the worn device as one system, its joints at rest against the "
        "arm through the elastic cuffs; rigid: the device and the arm as one rigid body, the "
        "device's torques mapped to the wearer's joints",
    )
    sp.add_argument(
        "--fitted",
        choices=("initial", "rest"),
        default="initial",
        help="where the device's S meets the wearer's shoulder centre: at the paper's initial "
        "pose (default) or with the girdle at rest",
    )
    sp.add_argument(
        "--muscles",
        action="store_true",
        help="also the wearer's muscles for the three cases: MyoArm's activations by static "
        "optimisation, per muscle and group, and the glenohumeral force (needs the muscles "
        "extra: pip install 'exoproto[muscles]')",
    )
    o = sp.add_mutually_exclusive_group()
    o.add_argument("--json", action="store_true", help="machine-readable output")
    o.add_argument("--out", metavar="F.csv", help="write one row per pose to a CSV")
    return sp


def _task_names() -> tuple[str, ...]:
    from app.io.tasks import task_names

    return task_names()


def _list_tasks(design) -> str:
    from app.io.tasks import library

    lines = []
    for name, task in library(design).items():
        lines.append(f"{name} ({len(task.postures)} postures): {task.source}")
    return "\n".join(lines)


def _run_task(args: argparse.Namespace, design, rom) -> None:
    """``--task NAME|F.csv``: the task's postures, the device at rest against the arm (or the
    --coupling asked for), the share-weighted summary first."""
    from app.io.tasks import load_task
    from app.wearer import Cuffs, wearer_report
    from app.wearer.tasks import posture_increments, task_summary

    task = load_task(design, args.task)
    dtheta = posture_increments(design, task.postures, rom, task.labels)
    support = getattr(args, "cuff_support", "device")
    fitted = getattr(args, "fitted", "initial")
    coupling = getattr(args, "coupling", "elastic")
    doc = wearer_report(design, dtheta, rom, Cuffs(), support, fitted, coupling)
    shares = [q.share for q in task.postures]
    doc["task"] = {
        "name": task.name,
        "source": task.source,
        "postures": [
            {
                f: getattr(q, f)
                for f in (
                    "plane_of_elevation_deg",
                    "elevation_deg",
                    "axial_rotation_deg",
                    "elbow_flexion_deg",
                    "share",
                )
            }
            for q in task.postures
        ],  # fmt: skip
        "summary": task_summary(doc, shares),
    }
    extra = _muscles(args, design, dtheta, doc, strict=True)
    _emit(
        args,
        dtheta,
        doc,
        lambda: _task_text(doc["task"]) + "\n" + _text(doc, [(task.name, dtheta)]) + extra(),
    )


def _task_text(task: dict) -> str:
    s = task["summary"]
    n = len(task["postures"])
    lines = [f"task {task['name']}: {n} posture{'s' if n > 1 else ''} ({task['source']})"]

    def pct(v) -> str:
        return "n/a: nothing to relieve" if v is None else f"{v}%"

    for part in ("shoulder", "elbow"):
        p = s[part]
        lines.append(
            f"{part}, share-weighted: {p['unassisted_nmm']:.0f} N*mm alone, "
            f"{p['springs_only_nmm']:.0f} with the springs only (relief "
            f"{pct(p['relief_springs_only_pct'])}), {p['device_nmm']:.0f} with the motors on "
            f"(relief {pct(p['relief_device_pct'])})"
        )
    c = s["cuffs"]
    lines.append(
        f"cuffs at peak: upper arm {c['upper_arm']['peak_kpa']:.1f} kPa, forearm "
        f"{c['forearm']['peak_kpa']:.1f} kPa; misalignment {s['misalignment_mm']['mean']:.1f} mm "
        f"share-weighted, {s['misalignment_mm']['max']:.1f} mm largest"
    )
    return "\n".join(lines)


def _segments(args: argparse.Namespace, design, rom) -> list[tuple[str, np.ndarray]]:
    """Named pose sets (name, increments (N, 6) rad) for the flags."""
    from app.wearer.anatomy import check_within_rom, within_rom

    if getattr(args, "dtheta", None) is not None:
        deg = np.asarray(args.dtheta, dtype=float)
        check_dtheta(design, deg)
        x = np.radians(deg)[None, :]
        if not within_rom(design, x, rom)[0]:
            print("note: the pose is outside the wearer's range of motion", file=sys.stderr)
        return [("pose", x)]
    if getattr(args, "trajectory", None) is not None:
        from app.io.trajectory import load_trajectory

        x = load_trajectory(args.trajectory, design, getattr(args, "time_unit", None)).dtheta_rad
        check_within_rom(design, x, rom, name=f"trajectory {Path(args.trajectory).name} pose")
        return [(Path(args.trajectory).stem, x)]
    if getattr(args, "tasks", None) == "workspace":
        from app.studies.tasks import task_poses

        x = task_poses(design, "workspace")
        return [("workspace", x[within_rom(design, x, rom)])]
    from app.studies.movements import paper_movements

    return [(name, m.dtheta_rad) for name, m in paper_movements().items()]


def run(args: argparse.Namespace) -> None:
    from app.wearer import Cuffs, Poses, task_relief_of, wearer_report
    from app.wearer.anatomy import rom_table

    design = design_from_args(args)
    rom = rom_table(getattr(args, "rom", None) or getattr(args, "preset", None))
    if getattr(args, "list_tasks", False):
        print(_list_tasks(design))
        return
    if getattr(args, "task", None) is not None:
        _run_task(args, design, rom)
        return
    segments = _segments(args, design, rom)
    dtheta = np.vstack([x for _, x in segments])
    support = getattr(args, "cuff_support", "device")
    fitted = getattr(args, "fitted", "initial")
    coupling = getattr(args, "coupling", "elastic")
    poses = Poses(design, dtheta)  # the equilibria once, sliced per task below
    doc = wearer_report(design, poses, rom, Cuffs(), support, fitted, coupling)
    if len(segments) > 1:
        bounds = np.cumsum([0] + [len(x) for _, x in segments])
        doc["tasks"] = {
            name: task_relief_of(doc, slice(int(a), int(b)))
            for (name, _), a, b in zip(segments, bounds[:-1], bounds[1:], strict=True)
        }
    user_poses = getattr(args, "dtheta", None) is not None or getattr(args, "trajectory", None)
    extra = _muscles(args, design, poses, doc, strict=bool(user_poses))
    _emit(args, dtheta, doc, lambda: _text(doc, segments) + extra())


def _muscles(args: argparse.Namespace, design, poses, doc: dict, strict: bool):
    """With ``--muscles``: the muscles' document under ``doc['muscles']`` (one object for one
    pose, a list for several: null for a pose outside the model's range, where ``strict`` is
    False (the built-in pose sets); a user's pose outside it is refused with one line), and a
    function giving the text lines to append."""
    if not getattr(args, "muscles", False):
        return lambda: ""
    from app.io.report_wearer import format_muscles
    from app.wearer.muscles import GROUPS, muscles, muscles_doc
    from app.wearer.muscles.model import ABSENT_GROUPS
    from app.wearer.muscles.readout import within_model
    from app.wearer.poses import Poses

    fitted = getattr(args, "fitted", "initial")
    x = poses.dtheta if isinstance(poses, Poses) else np.asarray(poses)
    keep = np.ones(len(x), dtype=bool) if strict else within_model(design, x)
    note = ""
    if keep.all():
        docs = muscles_doc(muscles(design, poses if isinstance(poses, Poses) else x, None, fitted))
        out: list = list(docs)
    else:
        part = (poses, None, fitted, None, keep) if isinstance(poses, Poses) else (x[keep],)
        docs = muscles_doc(muscles(design, *part)) if keep.any() else []
        it = iter(docs)
        out = [next(it) if k else None for k in keep]
        note = (
            f"  {int((~keep).sum())} of {len(x)} poses lie outside the model's coordinate "
            "ranges (MyoArm's plane of elevation reaches 130 deg, its elbow 130 deg): left out"
        )
        doc["muscles_note"] = note.strip()
    doc["muscles"] = out[0] if len(out) == 1 else out
    if not docs:
        return lambda: "\n" + note
    return lambda: (
        "\n"
        + "\n".join(format_muscles(docs, GROUPS, ABSENT_GROUPS))
        + ("\n" + note if note else "")
    )


def _emit(args: argparse.Namespace, dtheta: np.ndarray, doc: dict, text) -> None:
    """The document as --out's CSV (saying what it wrote), --json, or ``text()``."""
    if getattr(args, "out", None):
        _write_csv(Path(args.out), dtheta, doc)
        print(f"wrote {len(dtheta)} poses to {args.out}")
    elif getattr(args, "json", False):
        print(json.dumps(doc, indent=2))
    else:
        print(text())


def _write_csv(path: Path, dtheta: np.ndarray, doc: dict) -> None:
    from app.io.tables import Column, write_csv

    cols = [Column(f"dtheta{i}_deg", np.degrees(dtheta[:, i]), 6) for i in range(6)]
    for key in (
        "elbow_flexion_deg",
        "humeral_elevation_deg",
        "plane_of_elevation_deg",
        "humeral_rotation_deg",
    ):
        cols.append(Column(key, np.asarray(doc[key]), 4))
    cols.append(Column("within_rom", np.asarray(doc["within_rom"], dtype=float), 0))
    for part in ("shoulder", "elbow"):
        for case, values in doc[f"{part}_moment_nmm"].items():
            cols.append(Column(f"{part}_{case}_nmm", np.asarray(values), 3))
    cols.append(Column("misalignment_mm", np.asarray(doc["misalignment_mm"]), 3))
    for cuff in ("upper_arm", "forearm"):
        for key in ("force_n", "pressure_kpa"):
            cols.append(Column(f"{cuff}_{key}", np.asarray(doc["cuffs"][cuff][key]), 3))
    if "muscles" in doc:
        cols += _muscle_columns(doc["muscles"], len(dtheta))
    write_csv(path, cols)


def _muscle_columns(muscles, n: int) -> list:
    """--muscles in the CSV: per group and case the share of the group's force at full
    activation it uses (0-1; empty for a pose outside the model's range) and the glenohumeral
    force's magnitude, N."""
    from app.io.report_wearer import MUSCLE_CASES, muscle_groups
    from app.io.tables import Column

    per = [muscles] if isinstance(muscles, dict) else list(muscles)
    groups = next((muscle_groups(d) for d in per if d is not None), None)
    if groups is None or len(per) != n:
        return []
    cols = []
    for case, _ in MUSCLE_CASES:
        for g in groups[case]:
            v = [muscle_groups(d)[case][g] if d is not None else np.nan for d in per]
            cols.append(
                Column(f"muscles_{g.replace(' ', '_').replace(',', '')}_{case}", np.array(v), 5)
            )
        jrf = [
            np.linalg.norm(d["joint_reaction_n"][case]) if d is not None else np.nan for d in per
        ]
        cols.append(Column(f"glenohumeral_force_{case}_n", np.array(jrf), 3))
    return cols


def _text(doc: dict, segments) -> str:
    def span(key: str) -> str:
        v = np.asarray(doc[key])
        return f"{v.min():.1f} to {v.max():.1f} deg"

    inside = int(sum(doc["within_rom"]))
    reading = {
        "elastic": "the device at rest against the arm through the elastic cuffs",
        "rigid": "the device and the arm as one rigid body",
    }[doc["coupling"]]
    lines = [
        f"{doc['poses']} poses ({', '.join(name for name, _ in segments)}); {reading}",
        f"elbow flexion {span('elbow_flexion_deg')}, humeral elevation "
        f"{span('humeral_elevation_deg')}",
        f"within the range of motion ({doc['rom']['name']}): {inside} of {doc['poses']}",
    ]
    for part in ("shoulder", "elbow"):
        m = {k: np.asarray(v) for k, v in doc[f"{part}_moment_nmm"].items()}
        r = doc["relief"][f"{part}_springs_only"]
        lines.append(
            f"{part} moment the wearer supplies, mean: {m['unassisted'].mean():.0f} N*mm alone, "
            f"{m['springs_only'].mean():.0f} with the springs only "
            f"(relief {r['mean_pct']}%), {m['device'].mean():.0f} with the motors on"
        )
    for name, relief in doc.get("tasks", {}).items():
        pct = relief["shoulder_springs_only"]["mean_pct"]
        lines.append(f"  {name}: shoulder relief with springs only {pct}%")
    for case, eq in (("springs only", doc.get("equilibrium", {}).get("springs_only")),
                     ("motors on", doc.get("equilibrium", {}).get("motors_on"))):  # fmt: skip
        for stop in eq["stops"] if eq else ():
            lines.append(f"  {case}: {stop}")
    mis = np.asarray(doc["misalignment_mm"])
    lines.append(
        f"shoulder misalignment {mis.mean():.1f} mm mean, {mis.max():.1f} mm largest "
        f"(fitted {doc['shoulder_fitted']})"
    )
    for cuff in ("upper_arm", "forearm"):
        c = doc["cuffs"][cuff]
        kpa = np.asarray(c["pressure_kpa"])
        worst = c["level"][int(np.argmax(kpa))]
        lines.append(
            f"{cuff.replace('_', '-')} cuff: up to {max(c['force_n']):.1f} N, "
            f"{kpa.max():.1f} kPa on {c['area_mm2']:.0f} mm^2 ({worst}; thresholds from the "
            "knee, Kermavnar et al. 2020)"
        )
    return "\n".join(lines)
