"""The Design tools tab (app/ui/panels/tools.py): the spring optimiser's result, motor sizing."""

from __future__ import annotations

import html
from collections.abc import Sequence

from app.studies.sizing import motor_level, motor_word
from app.ui.readouts.common import LEVEL_COLOURS, NMM_PER_NM, STYLE
from app.ui.readouts.spans import RANGE_WARNING_HEX
from app.ui.readouts.springs import VERDICT_COLOURS


def optimiser_error_html(error: str) -> str:
    return f'<div data-testid="optimiser-result" style="color:#e03131">⚠ {html.escape(error)}</div>'


def optimiser_kind_html(idealised: bool) -> str:
    """What the optimiser chose the springs as, said above its result (and before it runs)."""
    if idealised:
        return (
            f'<div data-testid="optimiser-kind" data-kind="ideal" style="font-size:0.85em;'
            f'color:{RANGE_WARNING_HEX}">⚠ <b>Idealised springs</b>: no catalogue part and no '
            "installation rule (the CLI's <code>optimize-springs --ideal</code>). The paper's "
            "law F = k (d − d0) at any length and force: choose parts to build them.</div>"
        )
    return (
        '<div data-testid="optimiser-kind" data-kind="parts" style="font-size:0.85em">'
        "<b>Catalogue parts</b> within the installation rules (the CLI's "
        "<code>optimize-springs</code>, its defaults).</div>"
    )


def optimiser_result_html(
    rows: list[dict], label: str, n_tasks: int, idealised: bool, notes: Sequence[str] = ()
) -> str:
    """Current -> optimised springs. Each row: joint; b, c, d0, k pairs (before, after) in mm
    and N/mm; the motor figure before and after, N*mm; ``part`` the chosen part number (None:
    idealised) and ``cable`` its adjuster setting, mm; ``verdict`` (the outcome word, "OK" only
    on a passed check: app.springs.parts.outcome_word), ``outcome`` and ``words`` of the
    chosen spring's check over its joint's whole range. ``idealised``: the run's kind, said
    in the heading and on every optimised row; ``notes``: lines said under the table.

    Three lines a spring (its current values; the optimised ones with the motor figure's
    change; what the optimised spring is and how its check came out), one number a cell: the
    table fits the panel's width (about 380 px at 1280x800)."""
    cells = []
    arrow = "→ idealised" if idealised else "→ optimised"
    for r in rows:
        j = r["joint"]
        (b0, b1), (c0, c1), (d0, d1), (k0, k1) = r["b"], r["c"], r["d0"], r["k"]
        fb, fa = r["motor"]
        change = f" ({(fa - fb) / fb:+.0%})" if fb else ""
        what = (
            "idealised spring"
            if r["part"] is None
            else f"part {html.escape(r['part'])}, adjuster {r['cable']:.1f} mm"
        )
        colour = VERDICT_COLOURS[r["outcome"]]
        cells.append(
            f"<tr><td class='l'><b>{j}</b> current</td>"
            f"<td>{b0:.0f}</td><td>{c0:.0f}</td><td>{d0:.0f}</td><td>{k0:.2f}</td>"
            f"<td>{fb:.0f}</td></tr>"
            f"<tr><td class='l'>{arrow}</td>"
            f"<td>{b1:.0f}</td><td>{c1:.0f}</td><td>{d1:.0f}</td><td>{k1:.2f}</td>"
            f"<td data-testid='opt-{j}'><b>{fa:.0f}</b>{change}</td></tr>"
            f"<tr style='border-bottom:1px solid #8882'><td class='l' colspan='6' "
            f"style='font-size:0.9em;white-space:normal' data-testid='opt-what-{j}' "
            f"data-part='{html.escape(r['part'] or '')}'>{what} · <span style='color:{colour}'>"
            f"{html.escape(r['verdict'])}: {html.escape(r['words'])}</span></td></tr>"
        )
    said = "".join(
        f"<p class='exo-note' data-testid='optimiser-note'>{html.escape(n)}</p>" for n in notes
    )
    return (
        f"{STYLE}{optimiser_kind_html(idealised)}<table class='exo-t' "
        f"data-testid='optimiser-result' data-kind='{'ideal' if idealised else 'parts'}'>"
        "<tr><th class='l'>Spring</th><th>b mm</th><th>c mm</th><th>d0 mm</th><th>k N/mm</th>"
        f"<th>{label} motor<br>N·mm</th></tr>{''.join(cells)}</table>{said}"
        f"<p class='exo-note'>Each spring's current values, then the optimised ones (the "
        f"motor figure's change in brackets) over {n_tasks} task poses, judged by a fresh "
        "evaluation of the optimised design, as the CLI prints. Apply to try them in the "
        "scene; Undo returns to the current springs.</p>"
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


def wearer_result_html(result, task: str, n_poses: int) -> str:
    """A wearer run (app.studies.wearer_design.WearerDesign) on ``task``: the bounds, the
    chosen design's share of the bound and its figures at equilibrium, the Pareto front."""
    d = result.to_dict()
    c, b = d["chosen"], d["bounds_pct"]
    front = "".join(
        f"<tr><td class='l'>{html.escape(x['label'])}</td><td>{x['motor_peak_nmm']:.0f}</td>"
        f"<td>{x['mean_relief_pct']:.1f}</td></tr>"
        for x in d["candidates"]
        if x["label"] in d["pareto_front"]
    )
    return (
        f"{STYLE}<div data-testid='optimiser-wearer-result'>"
        f"<p><b>For the wearer: {html.escape(task)}</b> ({n_poses} poses, springs only)</p>"
        f"<p data-testid='wearer-bound'>Bound (any torque at the sprung joints, rigid reading): "
        f"{b['R4']:.1f}%; with a spring at R2 {b['R4+R2']:.1f}%, at R3 {b['R4+R3']:.1f}%</p>"
        f"<p data-testid='wearer-share-of-bound'>Chosen ({html.escape(c['label'])}): "
        f"{c['rigid_relief_pct']:.1f}% = {100 * d['share_of_bound']:.0f}% of the bound; at "
        f"equilibrium {c['mean_relief_pct']:.1f}% mean relief, worse than no device "
        f"{100 * c['share_worse']:.0f}% of the time, cuffs below 13.7 kPa "
        f"{100 * c['share_below_discomfort']:.0f}% of the time</p>"
        f"<p data-testid='wearer-verdict'><b>{html.escape(d['verdict'])}</b></p>"
        "<table><tr><th class='l'>Pareto front</th><th>motor peak, N·mm</th>"
        f"<th>relief, %</th></tr>{front}</table>"
        "<p>Apply sets the springs; the cuffs' places (JSON of optimize-springs --for wearer) "
        "are not design keys.</p></div>"
    )
