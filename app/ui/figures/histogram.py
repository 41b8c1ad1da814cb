"""The histogram of a population check: people per bin of a peak torque, the fitted motor's
rating as a limit line, the design's own subject marked."""

from __future__ import annotations

import html
from collections.abc import Sequence

import numpy as np

from app.ui.figures.axes import FONT, fmt, nice_ticks, tick_text

MARGIN_PX = 12  # the least room between the axis and the range's first value, px


def histogram_svg(
    counts: Sequence[int] | np.ndarray,
    edges: Sequence[float] | np.ndarray,
    x_label: str,
    title: str = "",
    limit: float | None = None,
    limit_label: str = "rating",
    marker: float | None = None,
    marker_label: str = "",
    width: int = 640,
    height: int = 360,
) -> str:
    """A histogram (bars of ``counts`` between ``edges``), an optional vertical limit line
    (e.g. the motor's rating) and an optional marker (e.g. the paper's man)."""
    counts = np.asarray(counts, dtype=float)
    edges = np.asarray(edges, dtype=float)
    if edges.shape != (counts.size + 1,):
        raise ValueError("edges must have one more entry than counts")
    # top: room for the title and, between it and the plot, the marker's label
    left, right, top, bottom = 64, 24, 50, 56
    pw, ph = width - left - right, height - top - bottom
    lo = float(min(edges[0], limit if limit is not None else edges[0]))
    hi = float(max(edges[-1], limit if limit is not None else edges[-1]))
    if marker is not None:
        lo, hi = min(lo, marker), max(hi, marker)
    # a margin each side: 3% of the range, and at least MARGIN_PX, so that a line at the
    # range's end (the marker, the limit) stands clear of the axis
    pad = max(0.03, MARGIN_PX / pw) * (hi - lo or 1.0)
    lo, hi = lo - pad, hi + pad
    c_hi = 1.12 * max(1.0, float(counts.max()) if counts.size else 1.0)  # headroom for labels

    def px(v: float) -> float:
        return left + (v - lo) / (hi - lo) * pw

    def py(c: float) -> float:
        return top + ph - c / c_hi * ph

    out = [
        f"<svg xmlns='http://www.w3.org/2000/svg' width='{width}' height='{height}' "
        f"viewBox='0 0 {width} {height}' {FONT} font-size='12' data-kind='histogram'>",
        f"<rect width='{width}' height='{height}' fill='white'/>",
        f"<text x='{left}' y='22' font-size='14' font-weight='bold'>{html.escape(title)}</text>",
    ]
    for k, c in enumerate(counts):
        x0, x1 = px(edges[k]), px(edges[k + 1])
        over = limit is not None and edges[k + 1] > limit
        fill = "#d95f02" if over else "#3b528b"
        out.append(
            f"<rect x='{x0:.2f}' y='{py(c):.2f}' width='{max(x1 - x0 - 0.5, 0.5):.2f}' "
            f"height='{top + ph - py(c):.2f}' fill='{fill}' data-count='{int(c)}'><title>"
            f"{fmt(edges[k])} to {fmt(edges[k + 1])}: {int(c)} people</title></rect>"
        )
    out.append(
        f"<line x1='{left}' y1='{top + ph}' x2='{left + pw}' y2='{top + ph}' stroke='#333'/>"
        f"<line x1='{left}' y1='{top}' x2='{left}' y2='{top + ph}' stroke='#333'/>"
    )
    for v in nice_ticks(lo, hi, 6):
        p = px(v)
        out.append(
            f"<line x1='{p:.1f}' y1='{top + ph}' x2='{p:.1f}' y2='{top + ph + 5}' stroke='#333'/>"
        )
        out.append(
            f"<text x='{p:.1f}' y='{top + ph + 18}' text-anchor='middle'>{tick_text(v)}</text>"
        )
    for v in nice_ticks(0, c_hi, 4):
        p = py(v)
        out.append(f"<text x='{left - 6}' y='{p + 4:.1f}' text-anchor='end'>{tick_text(v)}</text>")
    out.append(
        f"<text x='{left + pw / 2}' y='{height - 14}' text-anchor='middle' data-axis='x'>"
        f"{html.escape(x_label)}</text>"
        f"<text transform='translate(16 {top + ph / 2}) rotate(-90)' text-anchor='middle' "
        "data-axis='y'>people</text>"
    )
    if limit is not None:
        p = px(limit)
        out.append(
            f"<g data-limit='{float(limit)!r}'><line x1='{p:.1f}' y1='{top}' x2='{p:.1f}' "
            f"y2='{top + ph}' stroke='#b2182b' stroke-width='2' stroke-dasharray='6 3'/>"
            f"<text x='{p - 4:.1f}' y='{top + 12}' text-anchor='end' fill='#b2182b'>"
            f"{html.escape(limit_label)}</text></g>"
        )
    if marker is not None:  # the line through the plot, its label above the plot (no bars)
        p = px(marker)
        # the label starts at the line, or ends there when it would run off the right
        end = p + 0.62 * 12 * len(marker_label) > width - 4
        out.append(
            f"<g data-marker='{float(marker)!r}'><line x1='{p:.1f}' y1='{top - 4}' "
            f"x2='{p:.1f}' y2='{top + ph}' stroke='white' stroke-width='4'/><line "
            f"x1='{p:.1f}' y1='{top - 4}' x2='{p:.1f}' y2='{top + ph}' stroke='black' "
            "stroke-width='1.5' data-line='1'/>"
            f"<text x='{p + (-4 if end else -2):.1f}' y='{top - 8}' "
            f"text-anchor='{'end' if end else 'start'}'>{html.escape(marker_label)}</text></g>"
        )
    out.append("</svg>")
    return "\n".join(out)


def population_histogram_svg(pop, joint: str = "R4", marker_nmm: float | None = None, **kw) -> str:
    """Histogram of the peak motor torque at ``joint`` (R2..R5, or R1 for the wearer's residual)
    over a population check (app.studies.population.PopulationResult), with the fitted motor's
    continuous rating as a limit line; ``marker_nmm`` e.g. the design's own subject."""
    js = pop.to_json()
    if joint == "R1":
        dist, label, limit = js["residual_R1_nmm"], "peak |R1 residual| (the wearer), N·mm", None
    else:
        dist = js["peak_motor_nmm"][joint]
        label = f"peak |{joint} motor torque| over {', '.join(js['tasks'])}, N·mm"
        limit = js["motor_ratings_nmm"][joint]
    h = dist["histogram"]
    share = js["within_rating_share"]
    title = kw.pop(
        "title",
        f"{js['people']} people, springs {js['springs']}: all motors within rating for {share:.1%}",
    )
    return histogram_svg(
        h["counts"], h["edges"], label, title=title, limit=limit,
        limit_label=f"{joint} continuous rating" if limit else "", marker=marker_nmm,
        marker_label="the design's own subject", **kw,
    )  # fmt: skip
