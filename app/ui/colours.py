"""Colours of the scene and its legends (numpy only)."""

from __future__ import annotations

import numpy as np

# Colour ramp (viridis anchors) for scalar fields, 0..1 -> RGB 0..255.
_RAMP = np.array(
    [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], dtype=float
)
RAMP_CSS = (
    "linear-gradient(to right, "
    + ", ".join(f"rgb({int(r)},{int(g)},{int(b)})" for r, g, b in _RAMP)
    + ")"
)
GREY = np.array([150, 150, 150], dtype=np.uint8)
# Design A of an A/B comparison, everywhere it is drawn (the scene's ghost, the charts' dashed
# line, the table's and legends' "A"): purple, apart from every other colour of the charts
# (holding grey, after the springs blue, motion orange, required green, now red).
A_RGB = (174, 62, 201)
A_HEX = "#ae3ec9"


def ramp_colors(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Map values to uint8 RGB (N, 3) on the viridis-like ramp between lo and hi."""
    span = hi - lo if hi > lo else 1.0
    x = np.clip((np.asarray(values, dtype=float) - lo) / span, 0.0, 1.0) * (len(_RAMP) - 1)
    i = np.minimum(x.astype(int), len(_RAMP) - 2)
    f = (x - i)[:, None]
    return (_RAMP[i] * (1 - f) + _RAMP[i + 1] * f).astype(np.uint8)


def tension_colors(force_n: np.ndarray, scale_n: float = 60.0) -> np.ndarray:
    """Spring colour by force: grey at rest, red when stretched, blue when compressed."""
    x = np.clip(np.asarray(force_n) / scale_n, -1.0, 1.0)[:, None]
    rest = np.array([170.0, 170.0, 170.0])
    stretched = np.array([224.0, 49.0, 49.0])
    compressed = np.array([34.0, 139.0, 230.0])
    out = np.where(x >= 0, rest + (stretched - rest) * x, rest + (compressed - rest) * (-x))
    return out.astype(np.uint8)
