"""What the readouts of several panels share: the table style, torque numbers in N·mm, the
joints' and motors' names in plain words, the motor-use levels' colours, an error line."""

from __future__ import annotations

import html
import math
from collections.abc import Iterable

from app.core.joints import JOINT_WORDS  # noqa: F401 - the readouts say the joints so
from app.core.units import MM_PER_M, NMM_PER_NM  # noqa: F401 - the readouts' unit factors

MOTOR_WORDS = {
    "R2": "shoulder, sideways",
    "R3": "shoulder, swing",
    "R4": "shoulder, forward",
    "R5": "elbow",
}
LEVEL_COLOURS = {"ok": "#2f9e44", "high": "#e8a200", "over": "#e03131"}
LEVEL_WORDS = {"ok": "fine", "high": "high", "over": "too high"}

# viser's panel scrollbar is drawn over the panel's right edge (11 px wide in Chromium, 1.1.1):
# the tables keep clear of it, so that their last column never sits under it
SCROLLBAR_PX = 12
# the tables' and notes' look, sent with each readout that uses the classes
STYLE = (
    f"<style>.exo-t{{width:calc(100% - {SCROLLBAR_PX}px);border-collapse:collapse;"
    "font-size:0.78em}"
    ".exo-t td,.exo-t th{padding:1px 3px;text-align:right;white-space:nowrap}"
    ".exo-t th{font-weight:600;border-bottom:1px solid #8884}"
    ".exo-t td.l,.exo-t th.l{text-align:left;white-space:normal}"
    ".exo-note{font-size:0.72em;opacity:0.8;margin:2px 0}"
    ".exo-err{color:#e03131;font-size:0.8em;font-weight:600}</style>"
)


# uPlot's y axis (the Movements and Design tools charts): tick labels such as "-2,000" are
# right-aligned AXIS_INSET_PX inside the axis' width (ticks 10 px + gap 5 px), in 12 px
# system-ui, which is DejaVu Sans on the Debian machines. uPlot's default width, 50 px, leaves
# 35 px: "-2,000" needs 39 px and loses its minus sign.
AXIS_INSET_PX = 15
_AXIS_CHAR_PX = {",": 3.82, ".": 3.82, "-": 4.34}  # DejaVu Sans at 12 px; digits 7.64 px


def axis_label_px(label: str) -> float:
    """The width of a tick label in uPlot's 12 px axis font, px (DejaVu Sans advances; a
    character not listed counts as a digit, the widest)."""
    return sum(_AXIS_CHAR_PX.get(c, 7.64) for c in label)


def y_axis_size(values: Iterable[float], least_px: int = 50) -> int:
    """The width of a uPlot y axis, px, that holds every tick label a chart of ``values`` can
    show: uPlot pads its automatic range and rounds it to round numbers, so the widest label is
    taken as that of the next round number past 1.1 x the largest magnitude ("-3,000" for data
    down to -2,100), with its minus sign when a value is negative. At least ``least_px``."""
    vals = [float(v) for v in values if math.isfinite(v)]
    if not vals:
        return least_px
    big = 1.1 * max(abs(v) for v in vals)
    if big >= 1:
        step = 10.0 ** math.floor(math.log10(big))
        big = math.ceil(big / step) * step
    label = ("-" if min(vals) < 0 else "") + f"{big:,.0f}"
    return max(least_px, math.ceil(AXIS_INSET_PX + axis_label_px(label) + 2))


def num(value_nmm: float) -> str:
    """A signed torque in whole N*mm ("+1234", "-56"; "0" below half a unit)."""
    return f"{value_nmm:+.0f}" if abs(value_nmm) >= 0.5 else "0"


def error_html(text: str | None, testid: str, ok: str = "") -> str:
    """An error next to the controls that caused it (empty element when there is none; ``ok``
    is a plain confirmation shown instead)."""
    if not text:
        body = f'<span style="font-size:0.8em">{html.escape(ok)}</span>' if ok else ""
        return f'<div data-testid="{testid}">{body}</div>'
    return f'{STYLE}<div class="exo-err" data-testid="{testid}">⚠ {html.escape(text)}</div>'
