"""What every study picture shares: the viridis colour of a value, round tick values (linear
and logarithmic), number and tick text, the font and the grey of a cell that is not a design."""

from __future__ import annotations

import math

# viridis (matplotlib's, public domain), 9 anchors; linear in between
_VIRIDIS = (
    (68, 1, 84), (71, 44, 122), (59, 81, 139), (44, 113, 142), (33, 144, 141),
    (39, 173, 129), (92, 200, 99), (170, 220, 50), (253, 231, 37),
)  # fmt: skip
INVALID_FILL = "#d9d9d9"  # a cell that is not a design
FONT = "font-family='DejaVu Sans, Arial, sans-serif'"


def colour(t: float) -> str:
    """Viridis colour of t in [0, 1] as #rrggbb."""
    t = min(1.0, max(0.0, t)) * (len(_VIRIDIS) - 1)
    i = min(int(t), len(_VIRIDIS) - 2)
    f = t - i
    rgb = [round(a + (b - a) * f) for a, b in zip(_VIRIDIS[i], _VIRIDIS[i + 1], strict=True)]
    return "#{:02x}{:02x}{:02x}".format(*rgb)


def nice_ticks(lo: float, hi: float, count: int = 5) -> list[float]:
    """About ``count`` round numbers (1, 2, 2.5, 5 x 10^k steps) covering [lo, hi]."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return []
    if hi <= lo:
        return [lo]
    raw = (hi - lo) / max(1, count)
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    first = math.ceil(lo / step - 1e-9) * step
    ticks = []
    k = 0
    while first + k * step <= hi + 1e-9 * step:
        ticks.append(round(first + k * step, 12))
        k += 1
    return ticks


def log_ticks(lo: float, hi: float) -> list[float]:
    """1, 2, 5 x 10^k within [lo, hi] (lo > 0); thinned to decades when there are many."""
    if not (lo > 0 and hi >= lo):
        return []
    ticks = [
        m * 10.0**k
        for k in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)
        for m in (1, 2, 5)
        if lo <= m * 10.0**k <= hi
    ]
    return [t for t in ticks if f"{t:.0e}".startswith("1")] if len(ticks) > 7 else ticks


def fmt(v: float) -> str:
    return f"{v:.4g}"


def tick_text(v: float) -> str:
    """A tick label: whole numbers up to a million with thousands separators ("12,500", not
    "1.25e+04", which is wider and runs into the axis name), others as ``fmt``."""
    if abs(v) < 1e6 and float(v) == round(v) and abs(v) >= 1000:
        return f"{v:,.0f}"
    return fmt(v)
