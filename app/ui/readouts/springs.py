"""The Springs tab (app/ui/panels/springs.py): a spring's catalogue part over its joint's whole
range, and which catalogue the part numbers come from."""

from __future__ import annotations

import html

from app.design.design import Design
from app.model.springs import spring_check
from app.springs.parts import (
    COMPRESSED,
    FAILED,
    PASSED,
    RULE_BROKEN,
    SLACK,
    WARNED,
    SpanCheck,
    SpringPart,
    outcome_word,
)
from app.ui.readouts.common import LEVEL_COLOURS, STYLE
from app.ui.readouts.spans import OUT_OF_SPAN_HEX, RANGE_WARNING_HEX


def _margin(value: float | None, unit: str) -> str:
    if value is None:
        return "–"
    if value < 0:
        return f'<b style="color:{OUT_OF_SPAN_HEX}">{value:+.1f} {unit} (out)</b>'
    return f"{value:.1f} {unit}"


def spring_part_html(design: Design, joint: str) -> str:
    """What a designer needs of ``joint``'s spring: the catalogue part (number, wire, cable,
    rate, initial tension, maximum load, working span) and over the joint's whole range its
    length and force range and the margins to the span's ends; for an idealised spring one line
    (``data-testid="part-R4"``, ``data-part`` the part number or ""). See :func:`check_html`."""
    part, cable = design.spring_part(joint)
    return check_html(spring_check(design, joint), part, cable)


# The verdict line under a spring's table: its colour and sentence by the check's outcome (the
# word itself is parts.outcome_word's, the same as the report's)
VERDICT_COLOURS = {PASSED: LEVEL_COLOURS["ok"], WARNED: RANGE_WARNING_HEX,
                    RULE_BROKEN: OUT_OF_SPAN_HEX, FAILED: OUT_OF_SPAN_HEX}  # fmt: skip


def verdict_html(chk: SpanCheck) -> str:
    """One line saying how ``chk`` came out, led by its outcome word ("OK" only when it passed;
    ``data-testid="verdict-R4"``, ``data-outcome`` the outcome code)."""
    outcome = chk.outcome
    if outcome == PASSED:
        what = (
            f"stays in its working span over the whole {chk.joint} range"
            if chk.part is not None
            else chk.words
        )
    elif outcome == RULE_BROKEN:
        what = f"stays in its working span over the whole {chk.joint} range, but an " + (
            "installation rule is not met (below)"
        )
    else:
        what = chk.words
    mark = "" if outcome == PASSED else "⚠ "
    return (
        f'<div data-testid="verdict-{chk.joint}" data-outcome="{outcome}" '
        f'style="color:{VERDICT_COLOURS[outcome]}">{mark}{outcome_word(chk)}: '
        f"{html.escape(what)}.</div>"
    )


def check_html(chk: SpanCheck, part: SpringPart | None, cable: float) -> str:
    """:func:`spring_part_html` of a check already made (pure: typed-in checks in the tests)."""
    joint = chk.joint
    n = joint[1]
    over = (
        f"Over the whole {joint} range: length {chk.length_min_mm:.1f}–{chk.length_max_mm:.1f} mm"
        f", force {chk.force_min_n:.1f}–{chk.force_max_n:.1f} N."
    )
    if part is None:
        body = (
            f"Idealised spring (no catalogue part): k{n} and d0{n} as set below. {over} Type a "
            "part number to fit a real extension spring."
        )
        said = "" if chk.outcome == PASSED else verdict_html(chk)  # compressed, stretched far
        return (
            f'<div data-testid="part-{joint}" data-part="" data-ok="{int(chk.ok)}" '
            f'style="font-size:0.78em">{body}{said}</div>'
        )
    lo, hi = part.span_mm(cable)
    # below its span the part gives no pull (slack cable or closed coils): not the line's F < F0
    f_lo = (
        f"{chk.force_min_n:.1f}"
        if chk.margin_short_mm >= 0
        else f"0 ({chk.status if chk.status in (SLACK, COMPRESSED) else 'slack'} below {lo:.1f} mm)"
    )
    rows = (
        ("Part", f"<b>{html.escape(part.part)}</b> ({html.escape(part.material)})"),
        ("Wire / outer Ø", f"{part.wire_d_mm:g} / {part.outer_d_mm:g} mm, "
         f"{part.active_coils:g} coils"),
        ("Adjuster in line", f"{cable:.1f} mm (threaded, tuned at fitting)"),
        ("Mass (wire)", f"{part.mass_kg * 1e3:.0f} g, carried in the load"),
        ("Rate, initial tension", f"{part.rate_n_per_mm:.3f} N/mm, {part.initial_tension_n:.1f} N"),
        ("Max load", f"{part.max_load_n:.1f} N"),
        ("Working span", f"{lo:.1f}–{hi:.1f} mm (anchor to attachment)"),
        ("Equivalent free length", f"d0{n} = {chk.free_length_mm:.1f} mm"),
        (f"Length over {joint} range", f"{chk.length_min_mm:.1f}–{chk.length_max_mm:.1f} mm"),
        (f"Force over {joint} range", f"{f_lo} – {chk.force_max_n:.1f} N"),
        ("Margin: shorter / longer", f"{_margin(chk.margin_short_mm, 'mm')} / "
         f"{_margin(chk.margin_long_mm, 'mm')}"),
        ("Margin: load", _margin(chk.margin_load_n, "N")),
    )  # fmt: skip
    cells = "".join(f'<tr><td class="l">{k}</td><td class="l">{v}</td></tr>' for k, v in rows)
    # the installation rules (app.springs.rules) broken (in red) and those that bind
    rules = "".join(
        f'<div data-testid="rule-{joint}" style="color:{OUT_OF_SPAN_HEX}">Rule not met: '
        f"{html.escape(r)}</div>" for r in chk.broken_rules
    ) + "".join(
        f'<div data-testid="binds-{joint}">Binds: {html.escape(r)}</div>' for r in chk.binding_rules
    )  # fmt: skip
    return (
        f'{STYLE}<div data-testid="part-{joint}" data-part="{html.escape(part.part)}" '
        f'data-ok="{int(chk.ok)}" data-accepted="{int(chk.accepted)}" style="font-size:0.78em">'
        f'<table class="exo-t">{cells}</table>{verdict_html(chk)}{rules}</div>'
    )


def catalogue_html(source: str, n_parts: int, shipped: bool) -> str:
    """Which spring catalogue the part numbers come from, and what it is."""
    if shipped:
        what = (
            "generated by scripts/make_spring_catalogue.py from textbook spring relations and "
            "standard wire sizes: stock-like parts, <b>not a vendor's table</b>. Load a vendor's "
            "CSV with the same columns to fit parts you can order"
        )
    else:
        what = "uploaded here; part numbers are looked up in it"
    return (
        f'<div data-testid="catalogue-info" data-source="{html.escape(source)}" '
        f'style="font-size:0.78em">Spring catalogue: <b>{html.escape(source)}</b>, {n_parts} '
        f"extension springs, {what}.</div>"
    )
