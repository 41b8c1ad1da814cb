"""Springs out of their working span: per spring, how it stands at the shown pose and
over its joint's whole range (the model's spring_check and out_of_span_increments_deg), the
colours the scene draws it in, and the lines under the live spring table."""

from __future__ import annotations

import html
from dataclasses import dataclass

import numpy as np

from app.design.design import Design
from app.model.evaluate import Evaluation
from app.model.springs import out_of_span_increments_deg, pose_statuses, spring_checks
from app.springs.parts import OK, STATUS_WORDS
from app.ui.readouts.common import MM_PER_M

OUT_OF_SPAN_RGB = (224, 49, 49)
OUT_OF_SPAN_HEX = "#e03131"
RANGE_WARNING_HEX = "#e8a200"


@dataclass(frozen=True)
class SpanMark:
    """How one spring stands at the shown pose and over its joint's whole range.

    ``here``: status code at this pose (spring_parts.OK, SLACK, COMPRESSED, OVER_EXTENDED,
    OVER_LOAD). ``rgb``: the colour the scene should draw the spring in, None to keep the usual
    tension colour (set only when it is out of span here). ``reason``: plain words, "" if fine.
    ``range_ok``: stays in span over the whole permitted range of its joint.
    """

    joint: str
    here: str
    range_ok: bool
    reason: str
    rgb: tuple[int, int, int] | None


# The range checks depend on the design only: kept for the last design object seen (the state
# keeps one object until the design changes), so a joint event does not redo them (2 x 0.3 ms).
_last_range: tuple = (None, (), {})  # (design, its spring_checks, joint -> where-words)


def _range_entry(design: Design) -> tuple:
    global _last_range
    entry = _last_range  # one read: another app's thread may replace it meanwhile
    if entry[0] is not design:
        entry = (design, spring_checks(design), {})
        _last_range = entry
    return entry


def _range_checks(design: Design) -> tuple:
    return _range_entry(design)[1]


def _range_words(design: Design, joint: str) -> str:
    words = _range_entry(design)[2]
    if joint not in words:
        words[joint] = out_of_span_words(design, joint)
    return words[joint]


def spring_span_marks(ev: Evaluation, row: int = 0) -> tuple[SpanMark, ...]:
    """:class:`SpanMark` of R1, R4, R5 at pose ``row`` of ``ev`` (pure: no viser)."""
    here = pose_statuses(ev.design, ev.spring_length[row : row + 1])[0]
    out = []
    for n, chk in enumerate(_range_checks(ev.design)):
        part = ev.design.spring_part(chk.joint)[0]
        name = f"{chk.joint} spring" + (f" {part.part}" if part is not None else "")
        d_mm = ev.spring_length[row, n] * MM_PER_M
        if here[n] != OK:
            reason = f"{name} is {here[n]} here (d = {d_mm:.1f} mm): {STATUS_WORDS[here[n]]}"
            rgb = OUT_OF_SPAN_RGB
        elif not chk.ok:
            where = _range_words(ev.design, chk.joint)
            reason = (
                f"{name} leaves its span elsewhere in the {chk.joint} range{where}: {chk.words}"
            )
            rgb = None
        else:
            reason, rgb = ("; ".join(chk.warnings), None)
        out.append(SpanMark(chk.joint, str(here[n]), chk.ok, reason, rgb))
    return tuple(out)


def out_of_span_words(design: Design, joint: str) -> str:
    """Where in its joint's permitted range a spring is out of its span, in plain words:
    " (at Δθ4 from -75° to -32°)" (increments from the initial pose, whole degrees, from the
    model's exact stretches: out_of_span_increments_deg), "" when nowhere."""
    runs = out_of_span_increments_deg(design, joint)
    if not runs:
        return ""
    parts = [
        f"{a:+.0f}°" if f"{a:+.0f}" == f"{z:+.0f}" else f"from {a:+.0f}° to {z:+.0f}°"
        for a, z in runs
    ]
    return f" (at Δθ{joint[1]} {' and '.join(parts)})"


def spring_span_colors(base_rgb: np.ndarray, marks: tuple[SpanMark, ...]) -> np.ndarray:
    """The scene's spring colours (3, 3) uint8 with out-of-span springs painted OUT_OF_SPAN_RGB."""
    out = np.array(base_rgb, dtype=np.uint8, copy=True)
    for n, mark in enumerate(marks):
        if mark.rgb is not None:
            out[n] = mark.rgb
    return out


def spring_span_html(ev: Evaluation, row: int = 0) -> str:
    """One line per spring that is out of span here or somewhere in its range (empty div when
    all are fine); ``data-testid="span-R4"`` etc., ``data-status`` the code at this pose (the
    list is "span-list": not "spring-...", the prefix of the spring table's number cells)."""
    items = []
    for m in spring_span_marks(ev, row):
        if not m.reason:
            continue
        colour = OUT_OF_SPAN_HEX if m.rgb is not None or not m.range_ok else RANGE_WARNING_HEX
        items.append(
            f'<div data-testid="span-{m.joint}" data-status="{m.here}" '
            f'style="color:{colour};font-size:0.78em">⚠ {html.escape(m.reason)}</div>'
        )
    return f'<div data-testid="span-list">{"".join(items)}</div>'
