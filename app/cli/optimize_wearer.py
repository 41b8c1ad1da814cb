"""``optimize-springs --for wearer --task NAME|F.csv``: catalogue springs and cuff placement
chosen for the wearer's shoulder relief at the worn device's equilibrium (app.studies
.wearer_design); prints each bound, how close the design comes, and the Pareto front of motor
peak against relief; writes the full design file."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from app.cli.common import CliError
from app.design.design import Design


def run_wearer(args: argparse.Namespace, design: Design, out: Path) -> None:
    from app.io.tasks import wearer_task
    from app.studies.wearer_design import optimise_for_wearer

    if args.task is None:
        raise CliError("--for wearer without --task is invalid: expected --task NAME|F.csv")
    if args.ideal or args.max_force is not None or args.max_length is not None:
        raise CliError(
            "--ideal/--max-force/--max-length with --for wearer is invalid: expected the "
            "wearer's design on catalogue parts within the design's installation rules"
        )
    name, dth, shares = wearer_task(design, args.task, args.poses)  # refused here if bad

    def progress(what: str, fraction: float) -> None:
        print(f"  {what} ... {fraction:.0%}", file=sys.stderr, flush=True)

    result = optimise_for_wearer(design, dth, shares, objective=args.objective, progress=progress)
    result.design.save(out)
    doc = {"task": name, "poses": len(dth), "out": str(out), **result.to_dict()}
    doc["design_file_note"] = (
        "the cuffs' placement is not a design-file key: pass it as the wearer's cuffs "
        "(chosen.cuffs_mm)"
    )
    if args.json:
        print(json.dumps(doc, indent=2))
        print(f"wrote {out}", file=sys.stderr)
        return
    print(format_wearer(doc))
    print(f"wrote {out}")


def _cuffs(mm: dict) -> str:
    if mm["upper_arm"] is None and mm["forearm"] is None:
        return "cuffs at their default places, 0.5 l4 and 0.6 l5"
    return f"cuffs {mm['upper_arm']} mm from S, {mm['forearm']} mm from the elbow"


def format_wearer(doc: dict) -> str:
    """The text of a :func:`run_wearer` document."""
    c = doc["chosen"]
    b = doc["bounds_pct"]
    lines = [
        f"Design for the wearer: task {doc['task']} ({doc['poses']} poses), springs only",
        f"  bound (any torque at the sprung joints, rigid reading on {doc['trusted_share']:.0%} "
        f"well-conditioned poses): {b['R4']:.1f}%",
        f"  with a spring added at R2: {b['R4+R2']:.1f}%; at R3: {b['R4+R3']:.1f}%",
        f"  chosen: {c['label']} ({_cuffs(c['cuffs_mm'])})",
        f"    relief in the bound's reading {c['rigid_relief_pct']:.1f}% = "
        f"{100 * doc['share_of_bound']:.0f}% of the bound",
        f"    at equilibrium: mean relief {c['mean_relief_pct']:.1f}%, worst pose "
        f"{c['worst_relief_pct']:.1f}%, worse than no device {100 * c['share_worse']:.0f}% "
        "of the time",
        f"    cuffs: peak {c['peak_kpa']:.1f} kPa, below 13.7 kPa "
        f"{100 * c['share_below_discomfort']:.0f}% of the time; misalignment mean "
        f"{c['misalignment_mean_mm']:.1f} mm, max {c['misalignment_max_mm']:.1f} mm",
        f"    motor peak (R4, R5) {c['motor_peak_nmm']:.1f} N*mm",
        f"  verdict: {doc['verdict']}",
        "  Pareto front of the springs tried, cuffs at their default places (motor peak at "
        "R4/R5, mean relief at equilibrium):",
    ]
    by_label = {x["label"]: x for x in doc["candidates"]}
    for label in doc["pareto_front"]:
        x = by_label[label]
        lines.append(
            f"    {label:<12} {x['motor_peak_nmm']:9.1f} N*mm  {x['mean_relief_pct']:7.1f}%"
        )
    return "\n".join(lines)
