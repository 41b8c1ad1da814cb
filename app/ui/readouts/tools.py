"""The Design tools tab (app/ui/panels/tools.py): the spring optimiser's result, motor sizing."""

from __future__ import annotations

import html

from app.studies.sizing import motor_level, motor_word
from app.ui.readouts.common import LEVEL_COLOURS, NMM_PER_NM, STYLE


def optimiser_error_html(error: str) -> str:
    return f'<div data-testid="optimiser-result" style="color:#e03131">⚠ {html.escape(error)}</div>'


def optimiser_result_html(rows: list[dict], label: str, n_tasks: int) -> str:
    """Current -> optimised springs. Each row: joint, b, c, d0, k pairs (before, after) in mm
    and N/mm, and the motor figure before and after, N*mm.

    Two lines a spring (its current values, then the optimised ones with the motor figure's
    change), one number a cell: the table fits the panel's width (about 380 px at 1280x800)."""
    cells = []
    for r in rows:
        (b0, b1), (c0, c1), (d0, d1), (k0, k1) = r["b"], r["c"], r["d0"], r["k"]
        fb, fa = r["motor"]
        cells.append(
            f"<tr><td class='l'><b>{r['joint']}</b> current</td>"
            f"<td>{b0:.0f}</td><td>{c0:.0f}</td><td>{d0:.0f}</td><td>{k0:.2f}</td>"
            f"<td>{fb:.0f}</td></tr>"
            f"<tr style='border-bottom:1px solid #8882'><td class='l'>→ optimised</td>"
            f"<td>{b1:.0f}</td><td>{c1:.0f}</td><td>{d1:.0f}</td><td>{k1:.2f}</td>"
            f"<td data-testid='opt-{r['joint']}'><b>{fa:.0f}</b> ({(fa - fb) / fb:+.0%})</td></tr>"
        )
    return (
        f"{STYLE}<table class='exo-t' data-testid='optimiser-result'><tr><th class='l'>Spring"
        "</th><th>b mm</th><th>c mm</th><th>d0 mm</th><th>k N/mm</th>"
        f"<th>{label} motor<br>N·mm</th></tr>{''.join(cells)}</table>"
        f"<p class='exo-note'>Each spring's current values, then the optimised ones (the "
        f"motor figure's change in brackets), over {n_tasks} task poses. Apply to try them in "
        "the scene; Undo returns to the current springs.</p>"
    )


def sizing_html(verdict, stand_in: bool) -> str:
    """The one motor verdict (app.studies.sizing.MotorVerdict) as a table: per motor the hold,
    peak and RMS needs (N*mm), the smallest fit (or none fits) and the binding use."""
    rows = "".join(
        f"<tr><td class='l'><b>{j}</b></td><td>{v.hold_nm * NMM_PER_NM:.0f}</td>"
        f"<td>{v.peak_torque_nm * NMM_PER_NM:.0f}</td><td>{v.rms_torque_nm * NMM_PER_NM:.0f}</td>"
        f"<td data-testid='size-{j}' data-fits='{str(v.fits).lower()}' style='color:"
        f"{LEVEL_COLOURS[motor_level(v.fits, 0.0)]}'>"
        f"{html.escape(v.actuator.model) if v.fits else motor_word(False, v.margin)}</td>"
        f"<td>{v.uses()[v.binding]:.0%} {v.binding}</td></tr>"
        for j, v in verdict.joints.items()
    )
    note = "stand-in figures (FHA-C mini), " if stand_in else ""
    timing = f"{verdict.duration_s:g} s each, {verdict.profile}" if verdict.duration_s else ""
    return (
        f"{STYLE}<table class='exo-t'><tr><th class='l'>Motor</th><th>hold<br>N·mm</th>"
        "<th>peak<br>N·mm</th><th>RMS<br>N·mm</th><th>smallest<br>fit</th><th>use</th></tr>"
        f"{rows}</table><p class='exo-note'>Over {verdict.task} ({timing}) after the springs, "
        f"with motion. Fits = hold, peak and RMS × {verdict.margin:g} margin within the "
        f"continuous, peak and continuous ratings, speed within the top speed ({note}one model "
        "per pair R2-R3 and R4-R5 where one fits both, as in the paper; paper: FLA-14A-100FB "
        "at R2-R3, FLA-11A-50FB at R4-R5). The same motors as the report, the duty table and "
        "the exports.</p>"
    )
