"""The Wearer tab's muscle chart (app/ui/panels/wearer.py): per muscle group, a bar of the
group's activation alone, with the springs only and with the motors on, and one plain figure
("the shoulder muscles work X% less with the springs"). A pure function of one pose's
``muscles`` object (app.wearer.muscles.muscles_doc): nothing is computed here but sums, the
share, and words. Model activation, not EMG: the chart says so."""

from __future__ import annotations

import html

from app.io.report_wearer import muscle_groups

CASES = (("unassisted", "alone", "#868e96"), ("springs_only", "springs", "#1c7ed6"),
         ("motors_on", "motors", "#2f9e44"))  # fmt: skip
SHOULDER = ("deltoid anterior", "deltoid middle", "deltoid posterior", "rotator cuff")


def slug(group: str) -> str:
    return group.replace(", ", "-").replace(" ", "-")


def shoulder_share(doc: dict, case: str) -> float:
    """The shoulder muscles' (deltoid and rotator cuff) activation, sum a F / sum F."""
    ms = [e for e in doc["muscles"] if e["group"] in SHOULDER]
    force = sum(e["force_n"] for e in ms)
    return sum(e["activation"][case] * e["force_n"] for e in ms) / force if force else 0.0


def less_pct(doc: dict) -> float | None:
    """How much less the shoulder muscles work with the springs only than alone, %; None when
    they do next to nothing alone (under 0.5%)."""
    alone = shoulder_share(doc, "unassisted")
    if alone < 0.005:
        return None
    return 100.0 * (1.0 - shoulder_share(doc, "springs_only") / alone)


def muscles_html(doc: dict | None, groups: tuple[str, ...], absent: dict[str, str],
                 message: str | None = None) -> str:  # fmt: skip
    """The chart for one pose's muscles object ``doc`` (None: ``message`` instead: the extra
    not installed, a pose outside the model's range)."""
    if doc is None:
        return (
            '<div data-testid="wearer-muscles"><b>Muscles</b><br>'
            f'<span data-testid="wearer-muscles-message" style="font-size:0.85em">'
            f"{html.escape(message or '')}</span></div>"
        )
    per = muscle_groups(doc)
    less = less_pct(doc)
    if less is None:
        words = "the shoulder muscles do next to nothing here"
    elif less >= 0:
        words = f"the shoulder muscles work {less:.0f}% less with the springs"
    else:
        words = f"the shoulder muscles work {-less:.0f}% more with the springs"
    rows = []
    for g in groups:
        if g in absent:
            rows.append(
                f'<tr><td style="padding-right:6px">{html.escape(g)}</td>'
                f'<td style="font-size:0.8em;color:#868e96">{html.escape(absent[g])}</td></tr>'
            )
            continue
        bars = []
        for case, label, colour in CASES:
            pct = 100.0 * per[case].get(g, 0.0)
            bars.append(
                f'<div title="{label}" style="display:flex;align-items:center;gap:4px">'
                f'<div style="width:{1.5 * min(pct, 100.0):.1f}px;height:6px;background:{colour}">'
                f"</div>"
                f'<span data-testid="muscle-{slug(g)}-{case}" style="font-size:0.75em">'
                f"{pct:.1f}%</span></div>"
            )
        rows.append(
            f'<tr><td style="padding-right:6px;vertical-align:top">{html.escape(g)}</td>'
            f"<td>{''.join(bars)}</td></tr>"
        )
    model = doc["model"]
    legend = " ".join(f'<span style="color:{c}">■</span> {label}' for _, label, c in CASES)
    feasible = [label for case, label, _ in CASES if not doc["feasible"][case]]
    held = (
        f'<div style="color:#e03131">⚠ the muscles cannot hold this pose: {", ".join(feasible)}'
        "</div>"
        if feasible
        else ""
    )
    return (
        '<div data-testid="wearer-muscles"><b>Muscles</b> '
        f'<span style="font-size:0.75em">({html.escape(model["name"])}, static optimisation; '
        "model activation, not EMG; % of the group's force at full activation)</span><br>"
        f'<span data-testid="wearer-muscles-less">{html.escape(words)}</span>{held}'
        f'<div style="font-size:0.75em">{legend}</div>'
        f'<table style="font-size:0.8em">{"".join(rows)}</table></div>'
    )
