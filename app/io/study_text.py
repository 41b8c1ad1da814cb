"""The design study's and the population check's plain-text summaries (the terminal's view of
app.studies.study.StudyResult and app.studies.population.PopulationResult; their JSON is
``to_json``). N*mm, as the designer reads torques."""

from __future__ import annotations

import numpy as np

from app.core.joints import JOINTS, MOTOR_JOINTS
from app.core.units import NMM_PER_NM
from app.design.fields import UNITS
from app.studies.population import ANSUR_II, PopulationResult
from app.studies.study import StudyResult


def study_summary(result: StudyResult) -> str:
    """Plain-text summary: size, invalid candidates, the best one, the range of each peak."""
    kind = " x ".join(f"{a.key} ({len(a.values)})" for a in result.axes) if result.axes else (
        f"{len(result)} random candidates over {', '.join(result.varied) or 'nothing'}"
    )  # fmt: skip
    lines = [
        f"Design study: {kind}; tasks {', '.join(result.tasks.names)} "
        f"({len(result.tasks)} poses); {int(result.valid.sum())} of {len(result)} candidates valid"
    ]
    bad = np.flatnonzero(~result.valid)
    if bad.size:
        lines.append(f"  invalid: {bad.size}, e.g. {result.reason[bad[0]]}")
    if not np.any(result.valid):
        return "\n".join(lines)
    pb = result.peak_balanced[result.valid] * NMM_PER_NM
    lines.append("  peak |motor torque| over the tasks, N*mm (min .. max over valid candidates):")
    for i, j in enumerate(JOINTS[1:], start=1):
        lines.append(f"    {j}: {pb[:, i].min():9.1f} .. {pb[:, i].max():9.1f}")
    best = result.best()
    keys = ", ".join(f"{k} = {result.values[k][best]:g} {UNITS[k]}" for k in result.varied_keys())
    use = result.motor_use[best]
    lines.append(
        f"  best (lowest worst motor use, then lowest sum): {keys}: "
        + ", ".join(f"{j} {u:.0%}" for j, u in zip(MOTOR_JOINTS, use, strict=True))
    )
    return "\n".join(lines)


def population_summary(pop: PopulationResult) -> str:
    """Plain-text summary: the people, the peaks per motor (p5, p50, p95, max beside the
    rating), the R1 residual, and the share within the ratings."""
    js = pop.to_json()
    lines = [
        f"Population check: {js['people']} people ({pop.female_share:.0%} women; {js['source']}; "
        f"stature-mass correlation {pop.rho:g}); springs {js['springs']}; tasks "
        f"{', '.join(js['tasks'])}",
        "  peak |motor torque| over the tasks, N*mm:     p5      p50      p95      max   rating",
    ]
    for j, d in js["peak_motor_nmm"].items():
        if d["n"]:
            lines.append(
                f"    {j}{'':36}{d['p5']:8.0f} {d['p50']:8.0f} {d['p95']:8.0f} {d['max']:8.0f}"
                f" {js['motor_ratings_nmm'][j]:8.0f}"
            )
    d = js["residual_R1_nmm"]
    if d["n"]:
        lines.append(
            f"  residual torque at R1 (no motor: the wearer){'':2}{d['p5']:7.0f} {d['p50']:8.0f} "
            f"{d['p95']:8.0f} {d['max']:8.0f}"
        )
    lines.append(
        f"  every motor within its continuous rating: {js['within_rating_share']:.1%} of people "
        f"({js['within_rating_with_margin_share']:.1%} with the x{pop.margin:g} margin); "
        + ", ".join(
            f"{ANSUR_II[s].label} {v:.1%}"
            for s, v in js["within_rating_share_by_sex"].items()
            if v is not None
        )
    )
    if pop.retune_d0:
        short = js["retune_short_share"]
        lines.append(
            "  re-tuning d0 could not balance (spring too weak): "
            + ", ".join(f"{j} {v:.1%}" for j, v in short.items())
        )
    return "\n".join(lines)
