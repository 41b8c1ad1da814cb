"""The block above the tabs (app/ui/panels/live.py): the ready signal, the summary sentence,
the torque and spring tables at the shown pose."""

from __future__ import annotations

import html

from app.design.actuators import MOTOR_JOINTS, Catalogue, motor_use, use_level
from app.design.design import JOINTS, SPRING_JOINTS
from app.model.evaluate import Evaluation
from app.model.springs import pose_statuses
from app.springs.parts import OK
from app.studies.workspace import motor_torque_needed_nmm, spring_share
from app.ui.readouts.common import (
    JOINT_WORDS,
    LEVEL_COLOURS,
    LEVEL_WORDS,
    MM_PER_M,
    NMM_PER_NM,
    STYLE,
    num,
)

CONVENTION = (
    "N·mm. <b>Holding</b>: torque needed to hold the arm still against gravity (+ about the "
    "joint axis). <b>Spring</b>: given by the spring. <b>Motor</b> = holding − spring."
)


def status_html(ready: bool, revision: int, note: str = "") -> str:
    """The ready signal tests wait for: data-ready="1" once the scene has been sent."""
    text = "Live: the readouts follow every change" if ready else "Loading…"
    return (
        f'<div data-testid="status" data-ready="{int(ready)}" data-revision="{revision}" '
        f'style="font-size:0.75em;opacity:0.75">{text}{(" · " + html.escape(note)) if note else ""}'
        "</div>"
    )


def summary_line(ev: Evaluation, row: int = 0) -> str:
    """One sentence for a demo audience: how much of the arm's weight the springs carry."""
    share = float(spring_share(ev)[row])
    motor = float(motor_torque_needed_nmm(ev)[row])
    return (
        f'<p data-testid="summary" style="font-size:0.85em;margin:2px 0">The springs carry '
        f"<b>{share * 100:.0f}%</b> of the gravity torque at the three sprung joints; the "
        f"hardest-working motor gives <b>{motor:.0f} N·mm</b>.</p>"
    )


def torque_table(ev: Evaluation, catalogue: Catalogue, row: int = 0) -> str:
    """Per joint: holding, spring, motor (balanced) torque in N*mm and motor use. When ``ev``
    has a speed (a movement being played), a column for the inertial part is added and the
    motor use counts it (the required torque, balanced + inertial)."""
    hold = ev.holding[row] * NMM_PER_NM
    bal = ev.balanced[row] * NMM_PER_NM
    moving = ev.velocity is not None or ev.acceleration is not None
    inertial = ev.inertial[row] * NMM_PER_NM if moving else None
    spring = {j: ev.spring[row, k] * NMM_PER_NM for k, j in enumerate(SPRING_JOINTS)}
    tau = ev.required if moving else ev.balanced
    use = motor_use(tau[row : row + 1], catalogue)[0]
    motion_head = "<th>Motion</th>" if moving else ""
    out = [
        STYLE,
        '<table class="exo-t" data-testid="torques"><tr><th class="l">Joint</th>'
        f"<th>Holding</th><th>Spring</th><th>Motor</th>{motion_head}<th>Motor use</th></tr>",
    ]
    for i, j in enumerate(JOINTS):
        s = spring.get(j)
        if j in MOTOR_JOINTS:
            k = MOTOR_JOINTS.index(j)
            level = use_level(float(use[k]))
            colour = LEVEL_COLOURS[level]
            use_cell = (
                f'<span style="color:{colour};font-weight:600" data-testid="use-{j}" '
                f'data-level="{level}">{use[k] * 100:.0f}% {LEVEL_WORDS[level]}</span>'
            )
        else:
            use_cell = '<span style="opacity:0.6">no motor</span>'
        motion_cell = (
            f'<td data-testid="inertial-{j}">{num(inertial[i])}</td>'
            if inertial is not None
            else ""
        )
        out.append(
            f'<tr><td class="l"><b>{j}</b> {html.escape(JOINT_WORDS[j])}</td>'
            f'<td data-testid="holding-{j}">{num(hold[i])}</td>'
            f'<td data-testid="spring-{j}">{num(s) if s is not None else "–"}</td>'
            f'<td data-testid="balanced-{j}">{num(bal[i])}</td>{motion_cell}<td>{use_cell}</td>'
            "</tr>"
        )
    out.append("</table>")
    stand_in = " (FLA ratings are stand-ins)" if catalogue.stand_in else ""
    motion_note = (
        " <b>Motion</b>: the extra torque to speed up or slow down the arm and the device "
        "(inertial) at this moment of the movement; motor use then counts motor + motion."
        if moving
        else ""
    )
    out.append(
        f'<p class="exo-note">{CONVENTION}{motion_note} Motor use: share of the fitted '
        f"actuator's continuous rating{stand_in}.</p>"
    )
    return "".join(out)


def spring_table(ev: Evaluation, row: int = 0) -> str:
    """Per spring: stiffness (N/mm), current and free length (mm), force (N)."""
    k = ev.stiffness / MM_PER_M  # N/m -> N/mm
    d = ev.spring_length[row] * MM_PER_M
    d0 = ev.free_length * MM_PER_M
    f = ev.spring_force[row]
    out = [
        STYLE,
        '<table class="exo-t" data-testid="springs"><tr><th class="l">Spring</th>'
        "<th>Stiffness</th><th>Length</th><th>Free length</th><th>Force</th></tr>",
    ]
    here = pose_statuses(ev.design, ev.spring_length[row : row + 1])[0]
    for n, j in enumerate(SPRING_JOINTS):
        state = "stretched" if f[n] >= 0 else "compressed"
        if here[n] != OK:  # the model's line F = k (d - d0); the spring itself is out of span
            state = f"⚠ {here[n]}"
        part = ev.design.spring_part(j)[0]
        source = "set by hand" if ev.design.spring(j)[3] is not None else "synthesised"
        tag = "" if source == "synthesised" else " (set)"
        if part is not None:
            source, tag = f"the rate of catalogue part {part.part}", ""
        # what the spring is, on every spring: a catalogue part, or an idealised spring
        kind, title = ("idealised", "no catalogue part") if part is None else ("part", part.part)
        out.append(
            f'<tr><td class="l"><b>{j}</b> <span data-testid="kind-{j}" '
            f'title="{html.escape(title)}" style="opacity:0.75">{kind}</span></td>'
            f'<td data-testid="k-{j}" title="{html.escape(source)}">{k[n]:.3f} N/mm{tag}</td>'
            f'<td data-testid="d-{j}">{d[n]:.1f} mm</td><td>{d0[n]:.1f} mm</td>'
            f'<td data-testid="force-{j}">{abs(f[n]):.1f} N {state}</td></tr>'
        )
    out.append("</table>")
    out.append(
        '<p class="exo-note">Idealised: the paper\'s spring law F = k (d − d0) at any length, no '
        "catalogue part (choose one on the Springs tab to check a real spring). "
        "In the scene each spring is a line from its anchor to the link: "
        '<span style="color:#e03131">red</span> = stretched (pulling), '
        '<span style="color:#228be6">blue</span> = compressed, grey = at rest.</p>'
    )
    return "".join(out)
