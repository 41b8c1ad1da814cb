"""The springs as plain dicts and text lines (mm, N, N/mm, N*mm): stiffness, each spring over the
whole permitted range of its joint (Table 2), and the stock-tolerance worst case. Shared by the
report, the torques command and the optimiser's summary."""

from __future__ import annotations

from typing import Any

import numpy as np

from app.design.design import SPRING_JOINTS, Design
from app.model.springs import spring_checks, stiffness_n_per_mm
from app.springs.parts import (
    INITIAL_TENSION_TOLERANCE,
    RATE_TOLERANCE,
    RULE_BROKEN,
    SpanCheck,
    outcome_word,
)
from app.studies.optimize_tuning import tolerance_sensitivity


def stiffness_dict(design: Design) -> dict[str, float]:
    return {"k" + j[1]: k for j, k in zip(SPRING_JOINTS, stiffness_n_per_mm(design), strict=True)}


def spring_check_dict(chk: SpanCheck) -> dict[str, Any]:
    """One spring over the whole range of its joint, plain numbers (mm, N, N/mm) and words."""
    return {
        "joint": chk.joint,
        "part": chk.part,
        "cable_mm": chk.cable_mm,
        "rate_n_per_mm": chk.rate_n_per_mm,
        "free_length_mm": chk.free_length_mm,
        "length_min_mm": chk.length_min_mm,
        "length_max_mm": chk.length_max_mm,
        "force_min_n": chk.force_min_n,
        "force_max_n": chk.force_max_n,
        "margin_short_mm": chk.margin_short_mm,
        "margin_long_mm": chk.margin_long_mm,
        "margin_load_n": chk.margin_load_n,
        "stretch_ratio": None if not np.isfinite(chk.stretch_ratio) else chk.stretch_ratio,
        "status": chk.status,
        "ok": chk.ok,
        "outcome": chk.outcome,
        "verdict": outcome_word(chk),
        "words": chk.words,
        "accepted": chk.accepted,
        "broken_rules": list(chk.broken_rules),
        "binding_rules": list(chk.binding_rules),
    }


def spring_table_dict(design: Design) -> list[dict[str, Any]]:
    """Every spring over the whole permitted range of its joint (Table 2), see springs."""
    return [spring_check_dict(c) for c in spring_checks(design)]


def tolerance_dict(design: Design, dtheta_rad: np.ndarray) -> dict[str, Any]:
    """Peak |balanced| over the tasks, nominal and with k, F0 at their tolerance ends."""
    return {
        "rate_tolerance": RATE_TOLERANCE,
        "initial_tension_tolerance": INITIAL_TENSION_TOLERANCE,
        "joints": {
            s.joint: {
                "nominal_nmm": s.nominal_nmm,
                "worst_nmm": s.worst_nmm,
                "worst_rate_factor": s.worst_rate_factor,
                "worst_tension_factor": s.worst_tension_factor,
                "untuned_nmm": s.untuned_nmm,
                "tuned_nmm": s.tuned_nmm,
                "tuned_setting_mm": s.tuned_setting_mm,
                "free_length_tolerance_mm": s.free_length_tolerance_mm,
            }
            for s in tolerance_sensitivity(design, dtheta_rad)
        },
    }


def verdict_words(row: dict[str, Any]) -> str:
    """What a check of :func:`spring_check_dict` found, said after its outcome word."""
    if row["outcome"] == RULE_BROKEN:
        return row["words"] + ", but not every installation rule is met"
    return row["words"]


def format_spring_table(rows: list[dict[str, Any]]) -> list[str]:
    """Text lines of :func:`spring_table_dict`."""
    lines = [
        "Springs over the whole permitted range of their joints (Table 2); d = anchor to "
        "attachment, d0 = (equivalent) free length:",
        f"  {'spring':<7}{'part':<17}{'cable mm':>9}{'k N/mm':>8}{'d0 mm':>7}"
        f"{'d mm':>14}{'force N':>14}  margins",
    ]
    for r in rows:
        margins = [f"short {r['margin_short_mm']:.1f} mm"]
        if r["margin_long_mm"] is not None:
            margins.append(f"long {r['margin_long_mm']:.1f} mm")
            margins.append(f"load {r['margin_load_n']:.0f} N")
        part = r["part"] or "idealised"
        cable = f"{r['cable_mm']:.1f}" if r["part"] else "-"
        lines.append(
            f"  {r['joint']:<7}{part:<17}{cable:>9}{r['rate_n_per_mm']:8.3f}"
            f"{r['free_length_mm']:7.1f}{r['length_min_mm']:7.1f}-{r['length_max_mm']:<6.1f}"
            f"{r['force_min_n']:7.1f}-{r['force_max_n']:<6.1f}  {', '.join(margins)}"
        )
        lines.append(f"  {'':<7}{r['verdict']}: {verdict_words(r)}")
        for rule in r.get("broken_rules", []):
            lines.append(f"  {'':<7}RULE NOT MET: {rule}")
        for rule in r.get("binding_rules", []):
            lines.append(f"  {'':<7}binds: {rule}")
    return lines


def format_tolerance(tol: dict[str, Any], label: str = "Mov 1-3") -> list[str]:
    """Text lines of :func:`tolerance_dict`."""
    lines = [
        f"Stock tolerances (rate +-{tol['rate_tolerance']:.0%}, initial tension "
        f"+-{tol['initial_tension_tolerance']:.0%}): peak |motor torque| over {label}, N*mm",
        f"  {'spring':<7}{'nominal':>9}{'worst':>9}  at",
    ]
    for joint, t in tol["joints"].items():
        at = f"rate x{t['worst_rate_factor']:.2f}"
        if t["worst_tension_factor"] != 1.0:
            at += f", initial tension x{t['worst_tension_factor']:.2f}"
        lines.append(f"  {joint:<7}{t['nominal_nmm']:9.1f}{t['worst_nmm']:9.1f}  {at}")
    tuned = {j: t for j, t in tol["joints"].items() if t.get("tuned_nmm") is not None}
    if tuned:
        lines.append(
            "  with the free length at +- its tolerance too, worst corner before and after "
            "tuning the adjuster at fitting (within its travel), N*mm:"
        )
        lines.append(f"  {'spring':<7}{'before':>9}{'tuned':>9}  setting at the worst corner")
        for joint, t in tuned.items():
            lines.append(
                f"  {joint:<7}{t['untuned_nmm']:9.1f}{t['tuned_nmm']:9.1f}  "
                f"{t['tuned_setting_mm']:.1f} mm (free length "
                f"+-{t['free_length_tolerance_mm']:.1f} mm)"
            )
    return lines
