"""The Movements tab (app/ui/panels/movements.py): a movement's torque maxima against the
paper's figures, the motors' duty over it, an upload's error."""

from __future__ import annotations

import html

import numpy as np

from app.model.evaluate import Evaluation
from app.studies.sizing import motor_level
from app.ui.colours import A_HEX
from app.ui.readouts.common import (
    LEVEL_COLOURS,
    LEVEL_WORDS,
    MOTOR_WORDS,
    NMM_PER_NM,
    STYLE,
    num,
)
from app.ui.readouts.compare import MINUS, shown, size_change


def movement_error_html(error: str | None) -> str:
    if not error:
        return '<div data-testid="movement-error"></div>'
    return (
        f'<div class="exo-err" data-testid="movement-error" style="color:#e03131;'
        f'font-size:0.8em">⚠ {html.escape(error)}. Nothing was changed.</div>'
    )


def movement_maxima_html(
    ev: Evaluation,
    figures: dict[str, float],
    paper: dict[str, float],
    name: str,
    figures_a: dict[str, float] | None = None,
) -> str:
    """Max |torque| of one movement per joint, and the five figures of Sect. 4.3 over Mov 1-3:
    against the paper's, or with ``figures_a`` (design A kept) against A's, as |B| − |A| of the
    displayed numbers and in words (:func:`app.ui.readouts.compare.size_change_words`)."""
    joints = ("R1", "R2", "R3", "R4", "R5")
    hold = np.abs(ev.holding).max(axis=0) * NMM_PER_NM
    bal = np.abs(ev.balanced).max(axis=0) * NMM_PER_NM
    head = "".join(f"<th>{j}</th>" for j in joints)
    row_h = "".join(f"<td>{hold[int(j[1])]:.0f}</td>" for j in joints)
    row_b = "".join(f"<td data-testid='mov-max-{j}'>{bal[int(j[1])]:.0f}</td>" for j in joints)
    moving = ev.velocity is not None or ev.acceleration is not None
    motion_rows = ""
    if moving:
        ine = np.abs(ev.inertial).max(axis=0) * NMM_PER_NM
        req = np.abs(ev.required).max(axis=0) * NMM_PER_NM
        row_i = "".join(
            f"<td data-testid='mov-inertial-{j}'>{ine[int(j[1])]:.0f}</td>" for j in joints
        )
        row_r = "".join(
            f"<td data-testid='mov-required-{j}'>{req[int(j[1])]:.0f}</td>" for j in joints
        )
        motion_rows = (
            f"<tr><td class='l'>motion (inertial)</td>{row_i}</tr>"
            f"<tr><td class='l'>the motor must give</td>{row_r}</tr>"
        )
    return (
        f"{STYLE}<table class='exo-t'><tr><th class='l'>{html.escape(name)}: max |torque|, "
        f"N·mm</th>{head}</tr>"
        f"<tr><td class='l'>holding</td>{row_h}</tr>"
        f"<tr><td class='l'>motor (after springs)</td>{row_b}</tr>{motion_rows}</table>"
        + (_against_paper(figures, paper) if figures_a is None else _against_a(figures, figures_a))
    )


def _against_paper(figures: dict[str, float], paper: dict[str, float]) -> str:
    rows = "".join(
        f"<tr><td class='l'>{k}</td><td data-testid='paper-max-{k}'>{v:.0f}</td>"
        f"<td>{paper[k]:.0f}</td>"
        f"<td>{(shown(v) - paper[k]) / paper[k]:+.1%}</td></tr>"
        for k, v in figures.items()
    )
    return (
        "<table class='exo-t' style='margin-top:4px' data-testid='over-movs'><tr>"
        "<th class='l'>Over Mov 1-3</th><th>model</th><th>paper (Sect. 4.3)</th><th>diff</th>"
        f"</tr>{rows}</table>"
    )


def _against_a(figures: dict[str, float], figures_a: dict[str, float]) -> str:
    """B's figures over Mov 1-3 against A's (they are maxima of |torque|: sizes)."""
    rows = []
    for k, v in figures.items():
        a = figures_a[k]
        change, pct, _ = size_change(a, v)
        rel = "" if pct is None else f" ({pct:+.0f}%)".replace("-", MINUS)
        rows.append(
            f"<tr><td class='l'>{k}</td><td data-testid='a-max-{k}'>{a:.0f}</td>"
            f"<td data-testid='paper-max-{k}'>{v:.0f}</td>"
            f"<td data-testid='ab-size-{k}'>{num(change)}{rel}</td></tr>"
        )
    return (
        "<table class='exo-t' style='margin-top:4px' data-testid='over-movs' data-against='A'>"
        f"<tr><th class='l'>Over Mov 1-3</th><th style='color:{A_HEX}'>A</th><th>B (live)</th>"
        f"<th>|B| − |A|</th></tr>{''.join(rows)}</table>"
        "<p class='exo-note'>Against design A, kept in the Compare A/B tab (forget A there to "
        "compare with the paper's figures again); differences of the numbers shown.</p>"
    )


DUTY_LIMIT_WORDS = {
    "peak torque": "of its peak torque rating",
    "RMS torque": "of its continuous rating (RMS)",
    "speed": "of its top speed",
}


def duty_html(
    duty: dict | None, name: str, timing: str, verdict=None, stand_in: bool = False
) -> str:
    """The motors of the one verdict (``verdict``: app.studies.sizing.MotorVerdict) over one
    movement at its speed: for each, its name, whether it fits the design's task (the verdict,
    with its margin) and the limit that binds over this movement (peak torque, RMS torque
    against the continuous rating, or speed), in plain words. ``duty``: joint ->
    ``sizing.MotorDuty``; None for a movement without a time column."""
    head = f"<b>Motor use over {html.escape(name)}</b> ({html.escape(timing)})"
    fits = _verdict_lines(verdict)
    if duty is None:
        return (
            f'<div data-testid="duty" class="exo-note" style="font-size:0.8em">{head}.{fits}</div>'
        )
    lines = []
    for j, d in duty.items():
        use = d.uses[d.binding]
        v = None if verdict is None else verdict.joints[j]
        level = motor_level(v is None or v.fits, use)  # none fits the task: never shown as fine
        words = LEVEL_WORDS[level]
        if v is not None and not v.fits:
            words = f"but none fits {html.escape(verdict.task)} (⚠ below)"
        others = ", ".join(
            f"{d.uses[k] * 100:.0f}% of {k}" for k in DUTY_LIMIT_WORDS if k != d.binding
        )
        lines.append(
            f'<div data-testid="duty-{j}" data-binding="{d.binding}" data-use="{use:.4f}" '
            f'data-level="{level}" data-motor="{html.escape(d.actuator.model)}" '
            f'data-fits="{"" if v is None else str(v.fits).lower()}" '
            f'style="color:{LEVEL_COLOURS[level]};font-size:0.8em">'
            f"<b>{j} motor</b> ({html.escape(MOTOR_WORDS[j])}, {html.escape(d.actuator.model)}"
            f"{'' if v is None or v.fits else ': none fits, the strongest shown'}): "
            f"{use * 100:.0f}% {DUTY_LIMIT_WORDS[d.binding]} — {words}"
            f'<span style="color:inherit;opacity:0.7"> (also {others})</span></div>'
        )
    note = " FLA figures are stand-ins (FHA-C mini)." if stand_in else ""
    return (
        f'{STYLE}<div data-testid="duty"><div style="font-size:0.85em;margin-top:4px">{head}: '
        "the limit each motor is closest to</div>"
        f"{''.join(lines)}{fits}<p class='exo-note'>Torque = after the springs + motion, over the "
        "movement's time; the RMS counts for heat against the continuous rating, the peak "
        f"against the peak rating, the speed against the top speed.{note}</p></div>"
    )


def _verdict_lines(verdict) -> str:
    """Which motors the design carries and why (the one verdict), and where none fits."""
    if verdict is None:
        return ""
    timing = f"{verdict.duration_s:g} s, {verdict.profile}" if verdict.duration_s else "own time"
    chosen = ", ".join(f"{j} {a.model}" for j, a in verdict.actuators().items())
    unfit = "".join(
        f'<div data-testid="duty-unfit-{j}" style="color:{LEVEL_COLOURS["over"]};'
        f'font-size:0.8em">⚠ {html.escape(v.shortfall(typeset=True))}</div>'
        for j, v in verdict.joints.items()
        if not v.fits
    )
    return (
        f'<p class="exo-note" data-testid="duty-motors">Motors: the smallest catalogue motor '
        f"that fits {html.escape(verdict.task)} at {html.escape(timing)} with the "
        f"×{verdict.margin:g} margin (holding, peak, RMS, speed): {html.escape(chosen)}.</p>"
        f"{unfit}"
    )
