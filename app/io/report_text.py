"""Plain-text rendering of :func:`app.io.report.report`'s dict: stiffness, maxima, the paper's
and a baseline's figures side by side, motor sizing and duty, the springs' table (N*mm, N/mm),
the wearer's side."""

from __future__ import annotations

from typing import Any

from app.design.design import JOINTS
from app.io.report_wearer import format_wearer
from app.io.spring_table import format_spring_table, format_tolerance
from app.studies.sizing import motor_word


def spring_kind_words(part: str | None) -> str:
    """What a spring is, in the report's words: "part ES-2.50-22.5-9" or "idealised"."""
    return "idealised: no catalogue part" if part is None else f"part {part}"


def format_report(rep: dict[str, Any]) -> str:
    """Plain-text rendering of :func:`report`."""
    lines = ["Spring stiffness (N/mm):"]
    # each spring says what it is: a catalogue part, or an idealised spring (the paper's law)
    what = {"k" + r["joint"][1]: spring_kind_words(r["part"]) for r in rep["springs"]}
    lines += [f"  {k} = {v:.4f}  ({what[k]})" for k, v in rep["stiffness_n_per_mm"].items()]
    lines.append("")
    lines.append("Maxima over each movement, N*mm (holding = no springs; balanced = after springs)")
    lines.append("  movement  torque     " + "".join(f"{j:>9}" for j in JOINTS))
    for name, summ in rep["movements"].items():
        for kind in ("holding", "balanced"):
            vals = summ[f"{kind}_max_abs_nmm"]
            lines.append(f"  {name:<9} {kind:<10} " + "".join(f"{vals[j]:9.1f}" for j in JOINTS))
    lines.append("")
    if "paper_max_abs_nmm" in rep:
        lines.append("Paper's figures (Sect. 4.3), over all three movements, N*mm:")
        rows = [
            (k, v, rep["paper_max_abs_nmm"][k], rep["relative_difference"][k])
            for k, v in rep["max_abs_nmm"].items()
        ]
        lines += comparison_lines(rows, ("model", "paper", "diff"))
    else:
        lines.append("Figures of Sect. 4.3 over all three movements, N*mm (not the paper's design:")
        lines.append("  compared with the paper only when asked, report --paper):")
        lines += [f"  {k:<7}{v:>10.1f}" for k, v in rep["max_abs_nmm"].items()]
    if "baseline" in rep:
        for key, title, first in (
            ("figures", "Against the baseline: the figures of Sect. 4.3, N*mm", "figure"),
            ("peak_balanced", "Against the baseline: peak |motor torque| per joint, N*mm", "joint"),
        ):
            part = rep["baseline"][key]
            rows = [
                (k, v, part["baseline_nmm"][k], part["relative_difference"][k])
                for k, v in part["design_nmm"].items()
            ]
            names = ("design", "baseline", "diff")
            lines += ["", title + ":", *comparison_lines(rows, names, first)]
    lines += format_motor_sizing(rep["motors"])
    lines += format_duty(rep["duty"])
    lines.append("")
    lines += format_spring_table(rep["springs"])
    lines.append("")
    lines += format_tolerance(rep["tolerance"])
    if "wearer" in rep:
        lines += format_wearer(rep["wearer"])
    return "\n".join(lines)


def format_motor_sizing(motors: dict[str, Any]) -> list[str]:
    """Plain-text lines of :func:`app.io.report.motor_sizing_dict` (the one verdict)."""
    timing = (
        f"at {motors['duration_s']:g} s each, {motors['profile']} profile"
        if motors["duration_s"] is not None
        else "at their own time"
    )
    lines = [
        "",
        f"Motor sizing over {motors['task']} {timing} (margin x{motors['margin']:g}):",
        f"  ({motors['rule']})",
        f"  {'motor':<6}{'hold N*mm':>10}{'peak N*mm':>10}{'RMS N*mm':>10}  "
        f"{'smallest fit':<15}{'paper':<15}",
    ]
    for j, m in motors["joints"].items():
        lines.append(
            f"  {j:<6}{m['peak_nmm']:10.1f}{m['peak_required_nmm']:10.1f}{m['rms_nmm']:10.1f}  "
            f"{m['actuator'] or 'none fits':<15}{m['paper_actuator']:<15}"
        )
    lines += [
        f"  {motor_word(False, motors['margin'])}: {m['shortfall']}"
        for m in motors["joints"].values()
        if m["actuator"] is None
    ]
    return lines


def format_duty(duty: dict[str, Any]) -> list[str]:
    """Plain-text lines of :func:`duty_dict`."""
    load = f"payload {duty['payload_kg']:g} kg, device {duty['device_mass_kg']:.2f} kg"
    lines = [
        "",
        f"Motor duty over Mov 1-3 at {duty['duration_s']:g} s each, {duty['profile']} profile "
        f"({load}; peak inertial torque {duty['peak_inertial_nmm']:.1f} N*mm):",
        f"  ({duty['rule']})",
        f"  {'motor':<6}{'actuator':<15}{'hold N*mm':>16}{'peak N*mm':>16}{'RMS N*mm':>16}"
        f"{'speed rad/s':>14}{'power W':>9}  binds",
    ]
    for j, m in duty["joints"].items():
        u = m["uses"]
        verdict = motor_word(m["fits"], duty["margin"]) + ("" if m["fits"] else ": strongest shown")
        lines.append(
            f"  {j:<6}{m['actuator']:<15}{m['hold_nmm']:9.0f} {u['hold']:5.0%} "
            f"{m['peak_nmm']:9.0f} {u['peak torque']:5.0%} "
            f"{m['rms_nmm']:9.0f} {u['RMS torque']:5.0%} {m['peak_speed_rad_s']:7.2f} "
            f"{u['speed']:5.0%}{m['peak_power_w']:9.2f}  {m['binding']} ({verdict})"
        )
    return lines


def comparison_lines(
    rows: list[tuple[str, float, float, float | None]],
    names: tuple[str, str, str],
    first: str = "figure",
) -> list[str]:
    """A table of (label, value, reference, relative difference) rows, N*mm: every column as
    wide as its widest cell and two spaces between columns, so that none runs into the next."""
    cells = [(label, f"{a:.1f}", f"{b:.1f}", "-" if rel is None else f"{rel:+.2%}")
             for label, a, b, rel in rows]  # fmt: skip
    header = (first, *names)
    widths = [max(len(r[i]) for r in [header, *cells]) for i in range(4)]
    out = []
    for r in [header, *cells]:
        right = (c.rjust(w) for c, w in zip(r[1:], widths[1:], strict=True))
        out.append("  " + "  ".join([r[0].ljust(widths[0]), *right]))
    return out
