"""The heat map of a two-key grid study: cells coloured by a figure, axes with units, the current
design ringed, the chosen cell outlined, grey cells that are not designs (hover: why)."""

from __future__ import annotations

import html
import math
from collections.abc import Callable, Sequence

import numpy as np

from app.design.design import UNITS, Design
from app.studies.study import StudyResult
from app.ui.figures.axes import (
    FONT,
    INVALID_FILL,
    colour,
    fmt,
    log_ticks,
    nice_ticks,
    tick_text,
)
from app.ui.figures.merit import FIGURES


def heatmap_svg(
    x_label: str,
    x_values: Sequence[float] | np.ndarray,
    y_label: str,
    y_values: Sequence[float] | np.ndarray,
    z: np.ndarray,
    z_label: str,
    title: str = "",
    marker: tuple[float, float] | None = None,
    invalid_reason: Callable[[int, int], str] | None = None,
    log: bool = False,
    width: int = 640,
    height: int = 440,
    selected: tuple[int, int] | None = None,
) -> str:
    """A heat map: z[i, j] at (x_values[i], y_values[j]); NaN cells grey (invalid designs).

    x runs left to right, y bottom to top; ``marker`` (x, y) is drawn as a ring with a label
    (the current design), left out when outside the grid. ``log``: colours by log10(z) (for
    figures that span decades, such as torques near the end of the valid range)."""
    z = np.asarray(z, dtype=float)
    nx, ny = len(x_values), len(y_values)
    if z.shape != (nx, ny):
        raise ValueError(f"z has shape {z.shape}, expected ({nx}, {ny})")
    left, right, top, bottom = 78, 118, 40, 58
    pw, ph = width - left - right, height - top - bottom
    cw, ch = pw / nx, ph / ny
    finite = z[np.isfinite(z)]
    if log:
        finite = finite[finite > 0]
    z_lo, z_hi = (float(finite.min()), float(finite.max())) if finite.size else (1.0, 10.0)

    def scaled(v: float) -> float:  # 0..1 along the colour bar
        if log:
            a, b = math.log10(z_lo), math.log10(z_hi)
            return (math.log10(max(v, z_lo)) - a) / (b - a) if b > a else 0.5
        return (v - z_lo) / (z_hi - z_lo) if z_hi > z_lo else 0.5

    x = np.asarray(x_values, dtype=float)
    y = np.asarray(y_values, dtype=float)

    def px(v: float) -> float:  # x value -> pixel (cell centres at the values)
        return (
            left + (0.5 + (v - x[0]) / (x[-1] - x[0]) * (nx - 1)) * cw if nx > 1 else left + pw / 2
        )

    def py(v: float) -> float:
        return (
            top + ph - (0.5 + (v - y[0]) / (y[-1] - y[0]) * (ny - 1)) * ch
            if ny > 1
            else top + ph / 2
        )

    out = [
        f"<svg xmlns='http://www.w3.org/2000/svg' width='{width}' height='{height}' "
        f"viewBox='0 0 {width} {height}' {FONT} font-size='12' data-kind='heatmap'>",
        f"<rect width='{width}' height='{height}' fill='white'/>",
        f"<text x='{left}' y='22' font-size='14' font-weight='bold'>{html.escape(title)}</text>",
    ]
    for i in range(nx):
        for j in range(ny):
            v = z[i, j]
            xx, yy = left + i * cw, top + ph - (j + 1) * ch
            if np.isfinite(v):
                fill = colour(scaled(v))
                tip = f"{x_label} = {fmt(x[i])}, {y_label} = {fmt(y[j])}: {fmt(v)} {z_label}"
                value = f" data-value='{float(v)!r}'"
            else:
                fill = INVALID_FILL
                why = invalid_reason(i, j) if invalid_reason else "invalid design"
                tip = f"{x_label} = {fmt(x[i])}, {y_label} = {fmt(y[j])}: not a design ({why})"
                value = " data-invalid='1'"
            out.append(
                f"<rect x='{xx:.2f}' y='{yy:.2f}' width='{cw + 0.3:.2f}' height='{ch + 0.3:.2f}' "
                f"fill='{fill}' data-i='{i}' data-j='{j}'{value}><title>{html.escape(tip)}"
                "</title></rect>"
            )
    out.append(f"<rect x='{left}' y='{top}' width='{pw}' height='{ph}' fill='none' stroke='#333'/>")
    if selected is not None:  # the cell chosen for "apply": a red outline
        si, sj = selected
        out.append(
            f"<rect x='{left + si * cw:.2f}' y='{top + ph - (sj + 1) * ch:.2f}' width='{cw:.2f}' "
            f"height='{ch:.2f}' fill='none' stroke='#e03131' stroke-width='2.5' "
            f"data-selected='{si},{sj}'/>"
        )
    # axes: ticks at round values within the range
    for v in nice_ticks(x[0], x[-1]) if nx > 1 else [x[0]]:
        p = px(v)
        out.append(
            f"<line x1='{p:.1f}' y1='{top + ph}' x2='{p:.1f}' y2='{top + ph + 5}' stroke='#333'/>"
        )
        out.append(
            f"<text x='{p:.1f}' y='{top + ph + 18}' text-anchor='middle'>{tick_text(v)}</text>"
        )
    for v in nice_ticks(y[0], y[-1]) if ny > 1 else [y[0]]:
        p = py(v)
        out.append(f"<line x1='{left - 5}' y1='{p:.1f}' x2='{left}' y2='{p:.1f}' stroke='#333'/>")
        out.append(f"<text x='{left - 8}' y='{p + 4:.1f}' text-anchor='end'>{tick_text(v)}</text>")
    out.append(
        f"<text x='{left + pw / 2}' y='{height - 14}' text-anchor='middle' data-axis='x'>"
        f"{html.escape(x_label)}</text>"
    )
    out.append(
        f"<text transform='translate(18 {top + ph / 2}) rotate(-90)' text-anchor='middle' "
        f"data-axis='y'>{html.escape(y_label)}</text>"
    )
    # colour bar
    bx, bw = left + pw + 22, 16
    steps = 40
    for k in range(steps):
        yy = top + ph - (k + 1) * ph / steps
        out.append(
            f"<rect x='{bx}' y='{yy:.2f}' width='{bw}' height='{ph / steps + 0.3:.2f}' "
            f"fill='{colour((k + 0.5) / steps)}'/>"
        )
    out.append(f"<rect x='{bx}' y='{top}' width='{bw}' height='{ph}' fill='none' stroke='#333'/>")
    ticks = log_ticks(z_lo, z_hi) if log else nice_ticks(z_lo, z_hi, 4)
    for v in ticks if z_hi > z_lo else [z_lo]:
        p = top + ph - scaled(v) * ph
        out.append(f"<text x='{bx + bw + 4}' y='{p + 4:.1f}'>{tick_text(v)}</text>")
    out.append(
        f"<text transform='translate({width - 8} {top + ph / 2}) rotate(-90)' "
        f"text-anchor='middle' data-axis='z'>{html.escape(z_label)}"
        f"{' (log scale)' if log else ''}</text>"
    )
    if marker is not None:
        mx, my = marker
        inside = x.min() <= mx <= x.max() and y.min() <= my <= y.max()
        if inside:
            cx, cy = px(mx), py(my)
            out.append(
                f"<g data-marker='current'><circle cx='{cx:.1f}' cy='{cy:.1f}' r='7' fill='none' "
                f"stroke='white' stroke-width='3'/><circle cx='{cx:.1f}' cy='{cy:.1f}' r='7' "
                f"fill='none' stroke='black' stroke-width='1.2'/><text x='{cx + 10:.1f}' "
                f"y='{cy - 8:.1f}' fill='black' stroke='white' stroke-width='3' "
                "paint-order='stroke'>current design</text></g>"
            )
    if np.any(~np.isfinite(z)):
        out.append(
            f"<rect x='8' y='{height - 26}' width='12' height='12' "
            f"fill='{INVALID_FILL}' stroke='#333'/><text x='24' y='{height - 16}'>"
            "not a design</text>"
        )
    out.append("</svg>")
    return "\n".join(out)


def study_heatmap_svg(
    result: StudyResult,
    figure: str = "worst_motor_use",
    current: Design | None = None,
    **kwargs,
) -> str:
    """The heat map of a two-key grid study for ``figure`` (a key of FIGURES), the design
    ``current`` marked (default: the study's base design)."""
    if not result.axes or len(result.axes) != 2:
        raise ValueError("a heat map needs a grid study over exactly two keys")
    if figure not in FIGURES:
        raise ValueError(f"figure = {figure!r} is invalid: expected one of {sorted(FIGURES)}")
    fig = FIGURES[figure]
    ax, ay = result.axes
    z = np.where(result.valid, fig.values(result), np.nan).reshape(result.shape)
    current = result.base if current is None else current

    def why(i: int, j: int) -> str:
        return str(result.reason[int(np.ravel_multi_index((i, j), result.shape))])

    def label(key: str) -> str:
        return f"{key}, {UNITS[key]}"

    marker = (getattr(current, ax.key), getattr(current, ay.key))
    title = kwargs.pop("title", f"{fig.label} over {', '.join(result.tasks.names)}")
    kwargs.setdefault("log", fig.unit != "%" and bool(np.nanmax(z) > 20 * np.nanmin(z)))
    return heatmap_svg(
        label(ax.key), ax.values, label(ay.key), ay.values, z, f"{fig.label}, {fig.unit}",
        title=title, marker=marker, invalid_reason=why, **kwargs,
    )  # fmt: skip
