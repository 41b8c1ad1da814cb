"""The one-page report for a clinician or a design review: one HTML string with inline CSS and
an inline SVG (no external asset), A4 portrait, that prints to PDF from any browser.

It holds the design's name and the date; the pose (a picture from app.io.pose_svg, the
increments and the wearer's elbow flexion and humeral elevation); the torque table at the pose
(app.model.evaluate); the springs with their parts and span check words
(app.springs.parts.outcome_word); the motor verdict (the report dict's ``motors``); the wearer's
relief and cuff pressures over Mov 1-3 (its ``wearer``); and every field of the design file with
its unit (app.design.fields). Each technical table has plain words for a clinician beside it.

Every number is printed with its unit in the same cell (``<span class="u">``); the torque cells
carry ``data-testid="torque-R4-holding"`` and the like, the springs' check ``data-outcome``.
"""

from __future__ import annotations

import datetime as dt
import html
import json
from typing import Any

import numpy as np

from app.core.joints import JOINT_WORDS
from app.core.units import NMM_PER_NM
from app.design.design import JOINTS, SPRING_JOINTS, Design
from app.design.fields import DESCRIPTIONS, UNITS
from app.io.pose_svg import pose_svg
from app.io.report_wearer import reading_words
from app.model.evaluate import evaluate
from app.model.springs import spring_checks
from app.springs.parts import FAILED, PASSED, RULE_BROKEN, check_outcome, outcome_word
from app.studies.sizing import motor_word
from app.wearer.arm_angles import Angles

__all__ = ["JOINT_WORDS", "report_html"]

NMM = "N·mm"
DISCOMFORT = "discomfort"

CSS = """
@page { size: A4 portrait; margin: 8mm 10mm; }
* { box-sizing: border-box; }
body { font: 8.2pt/1.25 Helvetica, Arial, sans-serif; color: #111; margin: 0 auto;
       max-width: 190mm; }
@media screen { body { padding: 6mm 4mm; } }
@media print { body { max-width: none; } section { break-inside: avoid; }
               .plain { background: none; } }
header { display: flex; justify-content: space-between; align-items: baseline;
         border-bottom: 2px solid #1c7ed6; padding-bottom: 2px; }
h1 { font-size: 14pt; margin: 0; }
h2 { font-size: 9.6pt; margin: 4px 0 1px; color: #1c7ed6; }
p { margin: 2px 0; }
table { border-collapse: collapse; font-size: 8pt; }
th, td { padding: 0.5px 4px; text-align: right; white-space: nowrap; }
th { font-weight: 600; border-bottom: 1px solid #868e96; }
td.l, th.l { text-align: left; }
td.w { text-align: left; white-space: normal; }
tr + tr td { border-top: 1px solid #e9ecef; }
td.w.small { border-top: none; padding-bottom: 2px; }
.u { color: #555; font-size: 0.92em; }
.row { display: grid; grid-template-columns: fit-content(64%) minmax(0, 1fr); gap: 10px;
       align-items: start; }
.plain { background: #f1f3f5; border-left: 3px solid #1c7ed6; padding: 3px 6px; }
.plain b { color: #000; }
.ok { color: #2b8a3e; font-weight: 700; }
.bad { color: #c92a2a; font-weight: 700; }
.small { font-size: 7pt; color: #444; }
.tiny { font-size: 6.3pt; color: #444; }
.params { columns: 4; column-gap: 9px; font-size: 6.2pt; line-height: 1.16; }
.params div { break-inside: avoid; display: flex; justify-content: space-between; gap: 4px;
              border-bottom: 1px dotted #ced4da; }
.params .k { font-weight: 600; }
"""


def _fmt(value: float, digits: int) -> str:
    """``value`` to ``digits`` decimals, never "-0.0"."""
    v = round(float(value), digits)
    return f"{0.0 if v == 0 else v:.{digits}f}"


def num(value: float, unit: str, digits: int = 1, testid: str = "") -> str:
    """A number cell with its unit in the same cell."""
    tid = f' data-testid="{testid}"' if testid else ""
    return f'<td class="num"{tid}>{_fmt(value, digits)}<span class="u">&#8239;{unit}</span></td>'


def text(value: str, cls: str = "l", attrs: str = "") -> str:
    return f'<td class="{cls}"{attrs}>{html.escape(value)}</td>'


def _table(head: list[str], rows: list[str], first_left: int = 1) -> str:
    ths = "".join(
        f'<th class="{"l" if i < first_left else ""}">{html.escape(h)}</th>'
        for i, h in enumerate(head)
    )
    return f"<table><tr>{ths}</tr>" + "".join(f"<tr>{r}</tr>" for r in rows) + "</table>"


def _section(key: str, title: str, body: str, words: str = "", below: bool = False) -> str:
    """A section: ``body`` with the plain ``words`` beside it (``below``: under it)."""
    side = f'<div class="plain" data-testid="plain-{key}">{words}</div>' if words else ""
    inner = (f'<div class="row"><div>{body}</div>{side}</div>' if words and not below
             else body + side)  # fmt: skip
    return f'<section id="{key}" data-testid="section-{key}"><h2>{title}</h2>{inner}</section>'


# ---- the sections ------------------------------------------------------------------------------
def pose_section(design: Design, dtheta_deg: np.ndarray) -> str:
    theta = np.radians(np.asarray(design.theta0_deg) + dtheta_deg)[None, :]
    angles = Angles(theta)
    flexion = float(angles.elbow_flexion_deg[0])
    elevation = float(angles.humeral_elevation_deg[0])
    head = "<tr><th class='l'>joint</th>" + "".join(f"<th>{j}</th>" for j in JOINTS) + "</tr>"
    inc = "".join(num(d, "deg", 1, f"pose-{j}") for j, d in zip(JOINTS, dtheta_deg, strict=True))
    ang = "".join(num(design.theta0_deg[i] + d, "deg", 1) for i, d in enumerate(dtheta_deg))
    table = (f"<table>{head}<tr>{text('increment')}{inc}</tr>"
             f"<tr>{text('joint angle')}{ang}</tr></table>")  # fmt: skip
    initial = "the device's starting pose" if not np.any(dtheta_deg) else "this pose"
    words = (
        f"The wearer's arm in {initial}: <b>elbow flexion "
        f'<span data-testid="elbow-flexion">{_fmt(flexion, 1)}&#8239;deg</span></b> '
        "(0 deg: the arm straight) and <b>humeral elevation "
        f'<span data-testid="humeral-elevation">{_fmt(elevation, 1)}&#8239;deg</span></b> '
        "(the upper arm's angle from hanging down at the side; 90 deg: level with the shoulder). "
        "The increments: how far each joint of the device has turned from its starting pose."
    )
    picture = f'<div data-testid="pose-picture">{pose_svg(design, dtheta_deg)}</div>'
    return _section("pose", "The pose", picture + f'<div class="row"><div>{table}</div>'
                    f'<div class="plain" data-testid="plain-pose">{words}</div></div>')  # fmt: skip


def torque_section(design: Design, dtheta_deg: np.ndarray) -> str:
    ev = evaluate(design, np.radians(dtheta_deg))
    hold = ev.holding[0] * NMM_PER_NM
    bal = ev.balanced[0] * NMM_PER_NM
    spring = dict(zip(SPRING_JOINTS, ev.spring[0] * NMM_PER_NM, strict=True))
    rows = []
    for i, j in enumerate(JOINTS):
        sp = (num(spring[j], NMM, 1, f"torque-{j}-spring") if j in spring
              else text("no spring", "", f' data-testid="torque-{j}-spring"'))  # fmt: skip
        rows.append(
            text(j) + text(JOINT_WORDS[j]) + num(hold[i], NMM, 1, f"torque-{j}-holding") + sp
            + num(bal[i], NMM, 1, f"torque-{j}-balanced")
        )  # fmt: skip
    big = int(np.argmax(np.abs(hold)))
    j = JOINTS[big]
    share = 1 - abs(bal[big]) / abs(hold[big]) if hold[big] else 0.0
    words = (
        "<b>Holding</b>: the torque a joint needs to hold the arm still against gravity with no "
        "springs. <b>Spring</b>: what the spring at R1, R4 or R5 supplies. <b>Balanced</b> = "
        "holding - spring: what is left for the motor (R2-R5) or, at R0 and R1, which have no "
        f"motor, for the wearer's shoulder girdle. Here the largest load is at {j} "
        f"({JOINT_WORDS[j]}), {_fmt(abs(hold[big]), 0)}&#8239;{NMM}"
        + (f"; the spring takes {100 * share:.0f}% of it." if j in spring else ".")
    )
    table = _table(["joint", "moves", "holding", "spring", "balanced"], rows, 2)
    return _section("torques", f"Torques at the pose ({NMM}; 1000 {NMM} = 1 N·m)", table, words)


def spring_section(design: Design) -> str:
    rows = []
    failed: list[str] = []
    broken: list[str] = []
    checks = spring_checks(design)
    idealised = any(c.part is None for c in checks)
    for chk in checks:
        n = chk.joint[1]
        outcome = check_outcome(chk)
        word = outcome_word(chk)
        if outcome == FAILED:
            failed.append(chk.joint)
        kind = "idealised (no part)" if chk.part is None else f"part {chk.part}"
        cls = "ok" if outcome == PASSED else "bad"
        rows.append(
            text(chk.joint) + text(kind) + num(getattr(design, f"b{n}"), "mm")
            + num(getattr(design, f"c{n}"), "mm") + num(chk.free_length_mm, "mm")
            + num(chk.rate_n_per_mm, "N/mm", 3)
            + f'<td class="l {cls}" data-testid="check-{chk.joint}" data-outcome="{outcome}">'
            f"{html.escape(word)}</td>"
        )  # fmt: skip
        if outcome == RULE_BROKEN:
            broken.append(chk.joint)
        said = "; ".join([chk.words, *(f"rule not met: {r}" for r in chk.broken_rules)])
        if outcome != PASSED or chk.part is not None:  # an idealised spring's words: beside
            rows.append(f'<td></td><td class="w small" colspan="6">{html.escape(said)}</td>')
    words = (
        "Each spring pulls from an anchor c above its joint to a point b along the link and "
        "stretches from its free length d0 at k newtons per mm. The check runs over "
        "the joint's whole permitted range, not only this pose: "
        + ("idealised: the paper's spring law, no catalogue part chosen; " if idealised else "")
        + (
            f"<b>{', '.join(failed)} cannot be built as drawn</b> (the spring would go slack or "
            "be pushed)."
            if failed
            else "every spring stays in tension over it (never compressed)."
        )
        + (
            f" <b>{', '.join(broken)}: an installation rule is not met</b> (named in the table)."
            if broken
            else ""
        )
    )
    head = ["spring", "what", "b", "c", "d0", "k", "check"]
    return _section("springs", "The springs", _table(head, rows, 2), words)


def motor_section(motors: dict[str, Any]) -> str:
    margin = motors["margin"]
    rows = []
    unfit = []
    for j, m in motors["joints"].items():
        fits = m["actuator"] is not None
        if not fits:
            unfit.append(f"{j}: {m['shortfall']}")
        rows.append(
            text(j) + num(m["peak_nmm"], NMM, 0)
            + num(m["peak_required_nmm"], NMM, 0) + num(m["rms_nmm"], NMM, 0)
            + text(m["actuator"] or "none fits") + text(m["paper_actuator"])
            + f'<td class="l {"ok" if fits else "bad"}" data-testid="motor-{j}">'
            f"{html.escape(motor_word(fits, margin))}</td>"
        )  # fmt: skip
    timing = (f"{motors['duration_s']:g}&#8239;s each, {motors['profile']} profile"
              if motors["duration_s"] is not None else "at their own time")  # fmt: skip
    words = (
        f"Over {motors['task']} ({timing}) "
        + (
            f"<b>every motor has a catalogue model strong enough</b>, with a margin of "
            f"x{margin:g} on each need."
            if motors["all_fit"]
            else "<b>no catalogue motor is strong enough at "
            + html.escape("; ".join(unfit)) + "</b>."
        )
        + " <b>hold</b>: the largest torque held still; <b>peak</b> and <b>RMS</b>: the largest "
        "and the average torque while moving."
    )  # fmt: skip
    head = ["motor", "hold", "peak", "RMS", "smallest fit", "paper's", "verdict"]
    body = _table(head, rows, 1) + f'<p class="tiny">Rule: {html.escape(motors["rule"])}.</p>'
    return _section("motors", "The motor verdict", body, words)


def _pct(v: float | None) -> str:
    if v is None:
        return text("-", "")
    return num(v, "%", 0)


def wearer_section(wearer: dict[str, Any]) -> str:
    o = wearer["overall"]
    rows = []
    for part in ("shoulder", "elbow"):
        m, r = o[f"{part}_moment_nmm"], o[f"{part}_relief_pct"]
        rows.append(
            text(part) + num(m["unassisted"]["mean"], NMM, 0)
            + num(m["springs_only"]["mean"], NMM, 0) + _pct(r["springs_only"]["mean"])
            + num(m["device"]["mean"], NMM, 0) + _pct(r["device"]["mean"])
        )  # fmt: skip
    relief = _table(["moment", "no device", "springs only", "relief", "motors on", "relief"], rows)
    th = {t["name"]: t for t in wearer["cuffs"]["thresholds_kpa"]}
    d = th[DISCOMFORT]
    limit = d["range"][0]
    cuffs = wearer["cuffs"]["support"]
    crow = []
    for cuff in ("upper_arm", "forearm"):
        crow.append(text(cuff.replace("_", " ")) + "".join(
            num(cuffs[mode][cuff]["peak_pressure_kpa"], "kPa", 1, f"cuff-{mode}-{cuff}")
            + text(cuffs[mode][cuff]["level"])
            for mode in ("springs_only", "device")
        ))  # fmt: skip
    cuff_table = _table(["cuff (peak)", "springs only", "", "motors on", ""], crow)
    peak = max(cuffs[m][c]["peak_pressure_kpa"] for m in cuffs for c in cuffs[m])
    so = o["shoulder_relief_pct"]["springs_only"]["mean"]
    dev = o["shoulder_relief_pct"]["device"]["mean"]
    mis = wearer["misalignment_mm"]
    reading = wearer.get("coupling", "rigid")
    words = (
        f"Read with {html.escape(reading_words(reading))} (the <i>{html.escape(reading)}</i> "
        "reading). <b>Relief</b>: the share of the effort of the wearer's own muscles that the "
        "device takes away, on average over the movements (negative: more effort). "
        + (f"The springs alone relieve the shoulder by {so:.0f}%"
           if so is not None else "The springs alone change nothing measurable at the shoulder")
        + (f", with the motors on {dev:.0f}%. " if dev is not None else ". ")
        + f"<b>Cuffs</b>: the highest pressure, {peak:.1f}&#8239;kPa, is "
        + ("below" if peak < limit else "<b>at or above</b>")
        + f" the {limit:g}&#8239;kPa where people begin to report discomfort. "
        f"Shoulder misalignment: mean {mis['mean']:.1f}&#8239;mm, largest "
        f"{mis['max']:.1f}&#8239;mm."
    )  # fmt: skip
    names = list(wearer["movements"])
    over = "Mov 1-3" if names == ["mov1", "mov2", "mov3"] else ", ".join(names)
    body = (
        f'<div data-testid="wearer-coupling" data-coupling="{html.escape(reading)}">'
        f"{relief}</div><div style='height:3px'></div>{cuff_table}"
        f'<p class="small" data-testid="threshold">Discomfort threshold {limit:g}&#8239;kPa: '
        f"{html.escape(d['source'])}, {html.escape(d['site'])} (none is published for the upper "
        "arm). Moments: means over the movements' poses; motors on: each gives the model's "
        "balanced torque.</p>"
    )
    return _section("wearer", f"The wearer over {over}: relief and cuff pressures", body, words)


def _value(key: str, v: Any) -> str:
    unit = UNITS[key]
    shown = "fraction" if unit == "-" else unit
    if v is None:
        return '<span class="v">not set</span>'
    if isinstance(v, bool):
        return f'<span class="v">{"yes" if v else "no"}</span>'
    if isinstance(v, str):
        return f'<span class="v">{html.escape(v)}</span>'
    v_text = ", ".join(f"{x:g}" for x in v) if isinstance(v, list) else f"{v:g}"
    return f'<span class="v num">{v_text}<span class="u">&#8239;{shown}</span></span>'


def design_section(design: Design) -> str:
    fields = json.loads(design.to_json())
    items = "".join(
        f'<div data-field="{k}" title="{html.escape(DESCRIPTIONS[k])}"><span class="k">{k}</span>'
        f"{_value(k, v)}</div>"
        for k, v in fields.items()
    )
    note = (
        '<p class="tiny">Every field of the design file (docs/files.md) with its unit; '
        '"fraction": a share of a length; "not set": the model\'s own value.</p>'
    )
    return _section("design", "The design's parameters", f'<div class="params">{items}</div>'
                    + note)  # fmt: skip


def report_html(
    rep: dict[str, Any],
    design: Design,
    dtheta_deg: np.ndarray | list[float] | tuple[float, ...] | None = None,
    name: str = "the paper's design",
    date: dt.date | str | None = None,
) -> str:
    """The one-page report as one HTML string: ``rep`` the dict of app.io.report.report for
    ``design``, the pose ``dtheta_deg`` (6,) increments in degrees (default: the initial pose),
    ``name`` the design's name, ``date`` the report's date (default today)."""
    pose = np.zeros(6) if dtheta_deg is None else np.asarray(dtheta_deg, dtype=float)
    if pose.shape != (6,):
        from app.core.errors import InputError

        raise InputError("dtheta_deg shape", pose.shape, "(6,) increments in degrees")
    day = (date or dt.date.today()).__str__()
    title = f"ExoProto report: {name}"
    return (
        "<!DOCTYPE html>\n"
        f'<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
        f"<style>{CSS}</style></head><body>"
        f'<header data-testid="section-title"><h1>ExoProto report: '
        f'<span data-testid="design-name">{html.escape(name)}</span></h1>'
        f"<span>upper-limb exoskeleton (Bilancia &amp; Berselli 2021) · "
        f'<span data-testid="report-date">{html.escape(day)}</span></span></header>'
        + pose_section(design, pose)
        + torque_section(design, pose)
        + spring_section(design)
        + motor_section(rep["motors"])
        + wearer_section(rep["wearer"])
        + design_section(design)
        + "</body></html>\n"
    )
