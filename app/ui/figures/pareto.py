"""The Pareto chart of a (random or grid) study: two figures to be small, every design a dot,
the designs no other beats in both (the front) joined and labelled."""

from __future__ import annotations

import html
import math

import numpy as np

from app.design.design import UNITS
from app.studies.study import StudyResult
from app.ui.figures.axes import FONT, fmt, log_ticks, nice_ticks, tick_text
from app.ui.figures.merit import FIGURES


def pareto_front(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the points not dominated when both x and y are to be small (NaN ignored),
    ordered by x. A point is dominated by another with x' <= x and y' <= y, one of them <."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    idx = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    order = idx[np.lexsort((y[idx], x[idx]))]
    front = []
    best_y = np.inf
    for i in order:
        if y[i] < best_y:
            front.append(i)
            best_y = y[i]
    return np.asarray(front, dtype=int)


BULK_PERCENTILE = 95.0  # an axis covers the front and this share of the candidates
HALO = "stroke='white' stroke-width='3' paint-order='stroke'"  # text readable over points
PAD = 0.04  # of the axis span, each side, so that no point is cut by the frame
LOG_RATIO = 10.0  # a logarithmic axis where the range spans more than this factor


def _axis_range(v: np.ndarray, front: np.ndarray) -> tuple[float, float, float, bool]:
    """(lo, hi, reach, log) of an axis. ``reach``: the larger of the front's largest value and
    the ``BULK_PERCENTILE``-th percentile (a few extreme candidates would otherwise squeeze the
    rest into a corner); the axis runs from the smallest value to ``reach``, padded by ``PAD``
    of the span each side; logarithmic where that range spans more than LOG_RATIO."""
    if not v.size:
        return 0.0, 1.0, 1.0, False
    lo = float(v.min())
    reach = max(float(np.percentile(v, BULK_PERCENTILE)), float(front.max()) if front.size else lo)
    hi = reach if reach > lo else lo + 1.0
    if lo > 0 and hi > LOG_RATIO * lo:
        f = (hi / lo) ** PAD
        return lo / f, hi * f, reach, True
    pad = PAD * (hi - lo)
    return lo - pad, hi + pad, reach, False


def pareto_svg(
    result: StudyResult,
    x_figure: str = "peak_R4",
    y_figure: str = "spring_force_R4",
    width: int = 640,
    height: int = 440,
    title: str | None = None,
) -> str:
    """Scatter of two figures of a (random or grid) study, both to be small, with the Pareto
    front drawn (data-front='1' on its points; hover: the candidate's keys and figures)."""
    for f in (x_figure, y_figure):
        if f not in FIGURES:
            raise ValueError(f"figure = {f!r} is invalid: expected one of {sorted(FIGURES)}")
    fx, fy = FIGURES[x_figure], FIGURES[y_figure]
    x = np.where(result.valid, fx.values(result), np.nan)
    y = np.where(result.valid, fy.values(result), np.nan)
    front = pareto_front(x, y)
    ok = np.isfinite(x) & np.isfinite(y)
    left, right, top, bottom = 78, 24, 40, 58
    pw, ph = width - left - right, height - top - bottom
    x_lo, x_hi, x_reach, x_log = _axis_range(x[ok], x[front])
    y_lo, y_hi, y_reach, y_log = _axis_range(y[ok], y[front])
    # points past an axis' reach (a few extreme candidates) are drawn on its edge, open
    beyond = ok & ((x > x_reach) | (y > y_reach))

    def axis(v: float, lo: float, hi: float, log: bool) -> float:
        if log:
            return (math.log10(v) - math.log10(lo)) / (math.log10(hi) - math.log10(lo))
        return (v - lo) / (hi - lo)

    def px(v: float) -> float:  # beyond the reach: on the right edge
        return left + (axis(v, x_lo, x_hi, x_log) if v <= x_reach else 1.0) * pw

    def py(v: float) -> float:  # beyond the reach: on the top edge
        return top + ph - (axis(v, y_lo, y_hi, y_log) if v <= y_reach else 1.0) * ph

    keys = result.varied_keys()
    out = [
        f"<svg xmlns='http://www.w3.org/2000/svg' width='{width}' height='{height}' "
        f"viewBox='0 0 {width} {height}' {FONT} font-size='12' data-kind='pareto'>",
        f"<rect width='{width}' height='{height}' fill='white'/>",
        f"<text x='{left}' y='22' font-size='14' font-weight='bold'>"
        f"{html.escape(title or f'{int(ok.sum())} candidates: {fx.label} vs {fy.label}')}</text>",
        f"<rect x='{left}' y='{top}' width='{pw}' height='{ph}' fill='none' stroke='#333'/>",
    ]
    on_front = set(front.tolist())
    for i in np.flatnonzero(ok).tolist():
        if i in on_front:
            continue
        look = (
            "r='2.2' fill='none' stroke='#6b7aa1' data-beyond='1'"
            if beyond[i]
            else "r='1.6' fill='#9aa5c4'"
        )
        out.append(f"<circle cx='{px(x[i]):.1f}' cy='{py(y[i]):.1f}' {look} data-index='{i}'/>")
    if front.size:
        path = " ".join(f"{px(x[i]):.1f},{py(y[i]):.1f}" for i in front.tolist())
        out.append(f"<polyline points='{path}' fill='none' stroke='#d95f02' stroke-width='1.5'/>")
    for i in front.tolist():
        tip = ", ".join(f"{k} = {fmt(result.values[k][i])} {UNITS[k]}" for k in keys)
        tip += f": {fmt(x[i])} {fx.unit}, {fmt(y[i])} {fy.unit}"
        out.append(
            f"<circle cx='{px(x[i]):.1f}' cy='{py(y[i]):.1f}' r='3.5' fill='#d95f02' "
            f"data-index='{i}' data-front='1'><title>{html.escape(tip)}</title></circle>"
        )
    for v in log_ticks(x_lo, x_hi) if x_log else nice_ticks(x_lo, x_hi):
        p = px(v)
        out.append(
            f"<text x='{p:.1f}' y='{top + ph + 18}' text-anchor='middle'>{tick_text(v)}</text>"
        )
    for v in log_ticks(y_lo, y_hi) if y_log else nice_ticks(y_lo, y_hi):
        p = py(v)
        out.append(f"<text x='{left - 8}' y='{p + 4:.1f}' text-anchor='end'>{tick_text(v)}</text>")
    x_name = f"{fx.label}, {fx.unit}" + (" (log scale)" if x_log else "")
    y_name = f"{fy.label}, {fy.unit}" + (" (log scale)" if y_log else "")
    out.append(
        f"<text x='{left + pw / 2}' y='{height - 14}' text-anchor='middle' data-axis='x'>"
        f"{html.escape(x_name)}</text>"
        f"<text transform='translate(18 {top + ph / 2}) rotate(-90)' text-anchor='middle' "
        f"data-axis='y'>{html.escape(y_name)}</text>"
        f"<text x='{left + pw - 4}' y='{top + 16}' text-anchor='end' fill='#d95f02' {HALO}>"
        "Pareto front (both smaller is better)</text>"
    )
    if beyond.any():
        n = int(beyond.sum())
        out.append(
            f"<text x='{left + pw - 4}' y='{top + 32}' text-anchor='end' fill='#4a5680' {HALO} "
            f"data-beyond='{n}'>{n} {'design lies' if n == 1 else 'designs lie'} beyond the "
            "axes (open, on the edge)</text>"
        )
    out.append("</svg>")
    return "\n".join(out)
