"""The spring optimiser's result as a dict and as text (mm, N/mm, N*mm), judged by fresh
evaluations of the written design (``optimize-springs``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from app.core.units import NMM_PER_NM
from app.design.design import SPRING_JOINTS, Design
from app.io.spring_table import (
    format_spring_table,
    format_tolerance,
    spring_table_dict,
    tolerance_dict,
)
from app.model.evaluate import evaluate
from app.studies.objectives import objective_value


def optimiser_summary(
    before: Design, after: Design, tasks: np.ndarray, objective: str
) -> dict[str, Any]:
    """The optimiser's result judged by fresh evaluations of ``after`` (the design read back
    from the written file), not by the optimiser's own figures: per spring the chosen part or
    idealised figures, b, c, the objective before and after (N*mm), the whole-range check and
    the stock-tolerance worst case; ``idealised``: the springs without a catalogue part."""
    ev0, ev1 = evaluate(before, tasks), evaluate(after, tasks)
    checks = spring_table_dict(after)
    tol = tolerance_dict(after, tasks)
    rows = []
    for n, joint in enumerate(SPRING_JOINTS):
        col = int(joint[1])
        b, c, d0, _ = after.spring(joint)
        before_v = objective_value(ev0.balanced[:, col], objective) * NMM_PER_NM
        after_v = objective_value(ev1.balanced[:, col], objective) * NMM_PER_NM
        rows.append(
            {
                "joint": joint,
                "part": checks[n]["part"],
                "cable_mm": checks[n]["cable_mm"],
                "b_mm": b,
                "c_mm": c,
                "d0_mm": d0,
                "k_n_per_mm": float(ev1.stiffness[n] * 1e-3),
                "before_nmm": before_v,
                "after_nmm": after_v,
                "reduction": 1.0 - after_v / before_v if before_v else 0.0,
                "check": checks[n],
                "tolerance_worst_peak_nmm": tol["joints"][joint]["worst_nmm"],
            }
        )
    idealised = [r["joint"] for r in rows if r["part"] is None]
    return {"objective": objective, "springs": rows, "idealised": idealised, "tolerance": tol}


def format_optimiser_summary(summary: dict[str, Any], tasks_label: str, n_poses: int) -> str:
    label = "worst-case" if summary["objective"] == "max" else "RMS"
    lines = [
        f"Springs optimised for the {label} motor torque over {tasks_label} ({n_poses} poses)",
        f"  {'spring':<7}{'part':<17}{'cable mm':>9}{'b mm':>8}{'c mm':>7}{'d0 mm':>8}"
        f"{'k N/mm':>8}{'before N*mm':>12}{'after N*mm':>11}{'change':>8}",
    ]
    if summary["idealised"]:
        lines.append(
            f"  IDEALISED: {', '.join(summary['idealised'])} (no catalogue part: the paper's law "
            "F = k (d - d0), no installation rule applied; choose parts to build them)"
        )
    for r in summary["springs"]:
        cable = f"{r['cable_mm']:.1f}" if r["part"] else "-"
        lines.append(
            f"  {r['joint']:<7}{r['part'] or 'idealised':<17}{cable:>9}{r['b_mm']:8.1f}"
            f"{r['c_mm']:7.1f}{r['d0_mm']:8.1f}{r['k_n_per_mm']:8.3f}{r['before_nmm']:12.1f}"
            f"{r['after_nmm']:11.1f}{-r['reduction']:+8.0%}"
        )
    for r in summary["springs"]:
        if r["after_nmm"] > r["before_nmm"]:
            lines.append(
                f"  note: no {r['joint']} spring within the limits does better than the "
                f"starting one ({r['after_nmm']:.0f} against {r['before_nmm']:.0f} N*mm): the "
                "written design is the best buildable one found, not an improvement"
            )
    lines.append("")
    lines += format_spring_table([r["check"] for r in summary["springs"]])
    lines.append("")
    lines += format_tolerance(summary["tolerance"], tasks_label)
    return "\n".join(lines)
