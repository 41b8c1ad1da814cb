"""Demo mode (app/ui/panels/demo.py): the clinician's three questions in plain words, each with
one figure (the shoulder, the elbow, the cuffs' comfort), a line on the motors, and one line
saying what each movement does to the arm. Pure functions of the wearer's numbers (app.wearer,
computed by the panel): nothing is computed here but words and widths."""

from __future__ import annotations

import html
from dataclasses import dataclass

import numpy as np

from app.design.actuators import MOTOR_JOINTS, Catalogue, motor_use, use_level
from app.model.evaluate import Evaluation
from app.ui.readouts.common import LEVEL_COLOURS, MOTOR_WORDS
from app.ui.readouts.wearer import PRESSURE_LEVELS
from app.wearer.cuffs import THRESHOLDS, pressure_level

DISCOMFORT, PAIN = THRESHOLDS[0], THRESHOLDS[1]  # kPa (Kermavnar et al. 2020, at the knee)
CUFF_NAMES = {"upper_arm": "upper-arm cuff", "forearm": "forearm cuff"}  # the higher one
BAR_MAX_KPA = PAIN.lo_kpa  # the comfort bar runs from 0 to where pain starts


@dataclass(frozen=True)
class WearerFigures:
    """What demo mode says, at the pose shown or over the movement being played (``movement``
    its name, None for the pose). ``shoulder_pct``, ``elbow_pct``: the effort the springs alone
    (motors off) take off the shoulder and the elbow, % (None: no effort is needed; negative:
    they add); ``cuff_kpa``: the higher of the two cuffs' pressures with the motors on (the
    device holding the arm), kPa, and ``cuff`` which one ("upper_arm" or "forearm")."""

    shoulder_pct: float | None
    elbow_pct: float | None
    cuff_kpa: float
    cuff: str
    movement: str | None = None
    # how much less the shoulder muscles (deltoid, rotator cuff) work with the springs alone,
    # % (app.wearer.muscles, a published muscle model; None: not shown, for ``muscles_note``:
    # "" the model is not installed or needs no work, "working" the model is being loaded)
    muscles_pct: float | None = None
    muscles_note: str = ""


def movement_words(name: str) -> str:
    """A movement's button text: "Mov 3", "Your task: shelf"."""
    if name.startswith("Upload: "):
        return f"Your task: {name[len('Upload: ') :]}"
    return name


def _swing(plane_start_deg: float, plane_end_deg: float) -> str:
    """Where the raised arm turns, from its plane of elevation (ISB: 0 to the side, 90
    forward, more across the body)."""
    change = plane_end_deg - plane_start_deg
    if change >= 30:
        return ", across the body" if plane_end_deg >= 120 else ", inward"
    if change <= -30:
        return ", out to the side"
    return ", forward" if 60 <= plane_end_deg <= 120 else ""


def movement_line(elevation_deg: tuple[float, float], plane_deg: tuple[float, float],
                  elbow_deg: tuple[float, float]) -> str:  # fmt: skip
    """One short line on what a movement does to the arm, from the wearer's angles at its start
    and end (deg): the upper arm's elevation (0 hanging down, 90 level), its plane of elevation
    (ISB) and the elbow's flexion (0 straight)."""
    e0, e1 = elevation_deg
    f0, f1 = elbow_deg
    if abs(e1 - e0) < 10:
        arm = f"Arm held at {e1:.0f}°"
    else:
        arm = f"Arm {'up' if e1 > e0 else 'down'} to {e1:.0f}°{_swing(*plane_deg)}"
    if abs(f1 - f0) >= 20:
        elbow = f"elbow {'bends' if f1 > f0 else 'straightens'} to {f1:.0f}°"
    elif max(f0, f1) < 20:
        elbow = "elbow straight"
    else:
        elbow = f"elbow bent {0.5 * (f0 + f1):.0f}°"
    return f"{arm}; {elbow}"


def movements_title() -> str:
    return (
        '<div style="font-size:0.9em;margin:4px 0 0 0"><b>Try a movement</b> '
        '<span style="opacity:0.7;font-size:0.85em">(arm 0° down, 90° level)</span></div>'
    )


def movement_html(name: str, line: str) -> str:
    """The line under a movement's button."""
    return (
        f'<div data-testid="demo-move-{html.escape(name)}" style="font-size:0.75em;'
        f'line-height:1.1;margin:-6px 0 0 0;opacity:0.85;text-align:center">'
        f"{html.escape(line)}</div>"
    )


def _bar(fraction: float, colour: str, mark: float | None = None) -> str:
    """A thin bar filled to ``fraction`` (0..1), with a tick at ``mark`` (0..1) if given."""
    tick = (
        ""
        if mark is None
        else f'<span style="position:absolute;left:{mark * 100:.0f}%;top:-2px;bottom:-2px;'
        'width:2px;background:#495057"></span>'
    )
    return (
        '<div style="position:relative;height:7px;background:#8883;border-radius:4px;'
        f'margin:1px 0 5px 0"><span style="display:block;height:100%;border-radius:4px;'
        f'width:{min(max(fraction, 0.0), 1.0) * 100:.0f}%;background:{colour}"></span>{tick}</div>'
    )


BIG = "font-size:1.4em;font-weight:700"
LINE = "font-size:0.95em;line-height:1.15;margin:1px 0"


def relief_figure(part: str, relief_pct: float | None, where: str) -> str:
    """One of the first two questions: how much less effort the wearer's ``part``
    ("shoulder", "elbow") makes with the springs (``data-testid="demo-PART"``)."""
    head = f"<b>Your {part}</b>: "
    if relief_pct is None:
        shown, body = "", f"needs no effort{where}"
    else:
        more = relief_pct < 0
        colour = LEVEL_COLOURS["over" if more else "ok"]
        if relief_pct < -100.0:  # over twice the effort: say how many times, not "924% more"
            shown = f"{1.0 - relief_pct / 100.0:.0f}×"
            words = f"the effort{where}"
        else:
            shown = f"{abs(relief_pct):.0f}%"
            words = f"{'more' if more else 'less'} effort{where}"
        body = (
            f'<span style="{BIG};color:{colour}" data-testid="demo-{part}-pct">{shown}</span> '
            f"{words}"
        )
    return (
        f'<div data-testid="demo-{part}" data-pct="{"" if relief_pct is None else shown}" '
        f'data-more="{int(relief_pct is not None and relief_pct < 0)}" style="{LINE}">'
        f"{head}{body}</div>"
    )


def muscles_figure(figures: WearerFigures) -> str:
    """The shoulder question's second figure, in the effort note (a line of its own would
    push the movements off a 1024x600 screen): the shoulder muscles' work with the springs
    against without, from a muscle model (``data-testid="demo-muscles"``, ``data-pct``)."""
    if figures.muscles_pct is None:
        if figures.muscles_note != "working":
            return ""
        body = "the shoulder muscles' share: working out…"
        shown = ""
    else:
        pct = figures.muscles_pct
        shown = f"{abs(pct):.0f}%"
        body = (
            f"a muscle model (not a measurement) has the shoulder muscles work <b>{shown}</b> "
            f"{'more' if pct < 0 else 'less'}"
        )
    return f'; <span data-testid="demo-muscles" data-pct="{shown}">{body}</span>'


def comfort_figure(cuff_kpa: float, cuff: str, where: str) -> str:
    """The third question: the cuffs' pressure on the skin against the discomfort threshold
    and its source, with a bar (its tick: where discomfort starts) (``data-testid=
    "demo-comfort"``, ``data-level`` app.wearer.cuffs.pressure_level's word)."""
    level = str(pressure_level(np.array([cuff_kpa]))[0])
    colour, feel = PRESSURE_LEVELS[level]
    return (
        f'<div data-testid="demo-comfort" data-level="{html.escape(level)}" '
        f'data-cuff="{cuff}"><div style="{LINE}"><b>Comfort</b>: the {CUFF_NAMES[cuff]} presses '
        f'<span style="{BIG};color:{colour}" data-testid="demo-cuff-kpa">{cuff_kpa:.0f} kPa'
        f'</span>{where}, <b style="color:{colour}">{feel}</b> (discomfort from '
        f"{DISCOMFORT.lo_kpa:g} kPa)</div>"
        f"{_bar(cuff_kpa / BAR_MAX_KPA, colour, DISCOMFORT.lo_kpa / BAR_MAX_KPA)}"
        f'<div data-testid="demo-threshold-source" style="font-size:0.68em;opacity:0.75;'
        f'line-height:1.15;margin:-3px 0 2px 0">Discomfort threshold: '
        f"{html.escape(DISCOMFORT.source)} ({html.escape(DISCOMFORT.site)}; none is published "
        "for the arm).</div></div>"
    )


def motors_line(ev: Evaluation, catalogue: Catalogue, row: int = 0) -> tuple[str, str]:
    """(level, words) of the motors at pose ``row`` of ``ev``: the worst use level of the four
    and a sentence naming the motors at it."""
    use = motor_use(ev.balanced[row : row + 1], catalogue)[0]
    levels = [use_level(float(u)) for u in use]
    worst = "over" if "over" in levels else "high" if "high" in levels else "ok"
    if worst == "ok":
        return worst, "Motors on: all four well within their ratings."
    names = [MOTOR_WORDS[j] for j, lv in zip(MOTOR_JOINTS, levels, strict=True) if lv == worst]
    verb = "is" if len(names) == 1 else "are"
    state = "over its rating" if worst == "over" else "close to its rating"
    return worst, f"⚠ Motors on: the {' and the '.join(names)} motor {verb} {state}."


def demo_figures(ev: Evaluation, catalogue: Catalogue, figures: WearerFigures, row: int = 0) -> str:
    """The clinician's three questions, in order, each in words with one figure: the shoulder
    and the elbow (the effort the springs alone take off, motors off) and comfort (the cuffs'
    pressure with the motors on against the discomfort threshold, with its source); then one
    line on the motors (``ev`` at ``row``, ``catalogue``) and what "effort" means."""
    where = (
        " here"
        if figures.movement is None
        else f" over {html.escape(movement_words(figures.movement))}"
    )
    level, words = motors_line(ev, catalogue, row)
    return (
        f'<div data-testid="demo-figures">'
        f"{relief_figure('shoulder', figures.shoulder_pct, where)}"
        f"{relief_figure('elbow', figures.elbow_pct, where)}"
        f"{comfort_figure(figures.cuff_kpa, figures.cuff, where)}"
        f'<div data-testid="demo-verdict" data-level="{level}" style="font-size:0.8em;'
        f'line-height:1.15;margin:2px 0;color:{LEVEL_COLOURS[level]}">{html.escape(words)}</div>'
        '<div class="exo-note" style="font-size:0.68em;opacity:0.75;line-height:1.15;'
        'margin-top:1px">Effort: what your muscles do to hold the arm still, with the springs '
        f"alone (motors off){muscles_figure(figures)}. Cuffs: with the motors on, holding the "
        "whole arm.</div></div>"
    )
