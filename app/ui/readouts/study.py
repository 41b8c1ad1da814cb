"""The Design study tab (app/ui/panels/study.py): the map's caption, the chosen cell's figures,
the population check in plain words. The SVG pictures themselves: app/ui/figures/."""

from __future__ import annotations

import html

import numpy as np

from app.design.actuators import MOTOR_JOINTS
from app.design.design import UNITS
from app.studies import population, study
from app.ui.figures.merit import FIGURES
from app.ui.readouts.common import NMM_PER_NM, error_html

SVG_STYLE = "style='width:100%;height:auto;display:block'"


def fit(svg: str) -> str:
    """The picture scaled to the panel's width (its viewBox keeps the proportions)."""
    return svg.replace("<svg ", f"<svg {SVG_STYLE} ", 1)


def value_text(key: str, v: float) -> str:
    """A key's value with its unit, as the cell dropdowns show it: "120 mm"."""
    return f"{float(v):.6g} {UNITS[key]}"


def map_html(r: study.StudyResult, figure: str, svg: str, stale: list[str]) -> str:
    """The heat map ``svg`` of ``figure`` with its caption, and a note when the design has
    changed since (``stale``: the fields, besides the map's keys, that differ). No run time:
    the same study draws the same picture (the CLI's ``study`` command prints the time)."""
    note = error_html(
        f"The design has changed since this map was made ({', '.join(stale)}): run the "
        "study again to see the map of the current design."
        if stale
        else None,
        "study-stale",
    )
    return (
        f"<div data-testid='study-map' "
        f"data-figure='{figure}' data-cells='{len(r)}'>{fit(svg)}"
        f"<p style='font-size:0.8em;margin:2px 0'>{len(r)} designs × {len(r.tasks)} poses of "
        f"{', '.join(r.tasks.names)}; grey: not a design (hover a cell for why). Ring: the "
        f"current design; red outline: the chosen cell.</p>{note}</div>"
    )


def cell_html(r: study.StudyResult, idx: int, figure: str) -> str:
    """The chosen cell: its keys and, for a design, the figure shown, the motor uses and the
    wearer's share at R1."""
    keys = ", ".join(f"{k} = {value_text(k, r.values[k][idx])}" for k in r.varied_keys())
    if not r.valid[idx]:
        return (
            f"<div data-testid='study-cell' data-valid='0' style='font-size:0.85em'>{keys}: "
            f"<b>not a design</b> ({html.escape(str(r.reason[idx]))})</div>"
        )
    fig = FIGURES[figure]
    value = float(fig.values(r)[idx])
    use = ", ".join(f"{j} {u:.0%}" for j, u in zip(MOTOR_JOINTS, r.motor_use[idx], strict=True))
    r1 = r.peak_balanced[idx, 1] * NMM_PER_NM
    return (
        f"<div data-testid='study-cell' data-valid='1' data-value='{value!r}' "
        f"style='font-size:0.85em'>{keys}: <b>{value:.4g} {fig.unit}</b> ({fig.label}). "
        f"Motor use (peak / continuous rating): {use}; the wearer carries up to "
        f"{r1:.0f} N·mm at R1.</div>"
    )


def pareto_html(svg: str, x: str, y: str) -> str:
    return (
        f"<div data-testid='pareto' data-x='{x}' data-y='{y}'>{fit(svg)}"
        "<p style='font-size:0.8em;margin:2px 0'>Hover an orange point for its design.</p>"
        "</div>"
    )


def population_words(pop: population.PopulationResult, joint: str) -> str:
    """The population check in plain words: the share of people for whom every motor stays
    within its continuous rating, by sex, and the chosen joint's spread."""
    js = pop.to_json()
    share = js["within_rating_share"]
    by_sex = ", ".join(
        f"{population.ANSUR_II[s].label} {v:.0%}"
        for s, v in js["within_rating_share_by_sex"].items()
        if v is not None
    )
    if joint == "R1":
        d, what = js["residual_R1_nmm"], "the torque the wearer carries at R1 (no motor there)"
        rating = ""
    else:
        d, what = js["peak_motor_nmm"][joint], f"the peak {joint} motor torque"
        r = js["motor_ratings_nmm"][joint]
        over = float(np.mean(pop.result.motor_use[pop.result.valid, MOTOR_JOINTS.index(joint)] > 1))
        rating = f" Its motor is rated {r:.0f} N·mm continuous: {over:.0%} of people exceed it."
    spread = (
        f"For half of the people {what} is below {d['p50']:.0f} N·mm, for 95% below "
        f"{d['p95']:.0f} N·mm (largest {d['max']:.0f} N·mm).{rating}"
        if d["n"]
        else ""
    )
    source = js["source"].split(",")[0]  # the data's name, not the code's
    return (
        f"<div data-testid='population-summary' data-share='{share!r}' "
        f"style='font-size:0.9em'><p style='margin:2px 0'><b>{share:.0%} of people: every "
        f"motor within its rating</b> ({by_sex}; {js['within_rating_with_margin_share']:.0%} "
        f"with the ×{pop.margin:g} sizing margin). Springs {js['springs']}; tasks "
        f"{', '.join(js['tasks'])}; {js['people']} people sampled from {source}.</p>"
        f"<p style='margin:2px 0'>{spread}</p></div>"
    )
