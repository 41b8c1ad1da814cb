"""The shoulder relief map in words and pictures (app.studies.relief_map): the workspace cloud's
legend when it is coloured by relief, and demo mode's sentence on overhead work with a small
picture of the poses where the device gets in the way. Pure: numbers in, HTML out."""

from __future__ import annotations

import html

import numpy as np

from app.core.units import MM_PER_M
from app.studies.relief_map import CLASSES, HELPS_PCT, HINDERS_PCT

# class -> (RGB for the cloud, CSS colour, plain words): blue and orange, which readers with
# the common red-green colour blindness still tell apart (and apart from the grey)
HINDERS_CSS = "#e8590c"
RELIEF_CLASSES = {
    "helps": ((25, 113, 194), "#1971c2", "the device helps here"),
    "same": ((173, 181, 189), "#adb5bd", "about the same"),
    "hinders": ((232, 89, 12), HINDERS_CSS, "it gets in the way here"),
}
assert tuple(RELIEF_CLASSES) == CLASSES
READING = (
    "the effort of the shoulder muscles holding the arm still, with the device worn (springs "
    "only, motors off; the device resting on the arm through the cuffs) against no device"
)


def relief_rgb(classes: np.ndarray) -> np.ndarray:
    """(N, 3) uint8 colours of the classes (N,) of app.studies.relief_map.classify."""
    rgb = np.zeros((len(classes), 3), np.uint8)
    for name, (colour, _css, _words) in RELIEF_CLASSES.items():
        rgb[np.asarray(classes) == name] = colour
    return rgb


def _class_words(name: str) -> str:
    if name == "helps":
        return f"the shoulder works at least {HELPS_PCT:.0f}% less than with no device"
    if name == "hinders":
        return f"the shoulder works at least {-HINDERS_PCT:.0f}% more than with no device"
    return f"within ±{HELPS_PCT:.0f}% of no device"


def relief_legend(counts: dict[str, int], n: int) -> str:
    """The cloud's legend when coloured by relief: each class's colour, words, threshold and
    number of poses (``data-testid="relief-legend"``, ``data-state="ready"``, ``data-n``, and
    ``data-helps`` / ``data-same`` / ``data-hinders``: the counts)."""
    rows = "".join(
        f'<div data-testid="relief-class-{name}"><span style="color:{css}">■</span> '
        f"<b>{html.escape(words)}</b>: {html.escape(_class_words(name))} "
        f"({counts[name]} poses)</div>"
        for name, (_rgb, css, words) in RELIEF_CLASSES.items()
    )
    data = " ".join(f'data-{k}="{counts[k]}"' for k in CLASSES)
    return (
        f'<div data-testid="relief-legend" data-state="ready" data-n="{n}" {data} '
        f'style="font-size:0.8em"><b>Shoulder relief</b>: {html.escape(READING)}.{rows}'
        f"Each dot is where the hand is in one of {n} poses a wearer can take (the same "
        "sample every time; the Points and bench settings do not apply).</div>"
    )


def relief_waiting(stale: bool) -> str:
    """The legend while the map is worked out (the bar under the controls shows how far);
    ``stale``: a map was shown for an earlier design and is hidden now."""
    why = "The design changed: the old map is hidden. " if stale else ""
    return (
        '<div data-testid="relief-legend" data-state="working" style="font-size:0.8em">'
        f"<b>Shoulder relief</b>: {why}Working out where the device helps and where it gets "
        "in the way (a few seconds)…</div>"
    )


def relief_error(text: str) -> str:
    return (
        '<div data-testid="relief-legend" data-state="error" style="font-size:0.8em;'
        f'color:#e03131"><b>Shoulder relief</b>: no map for this design: {html.escape(text)}'
        "</div>"
    )


# ---- demo mode -------------------------------------------------------------------------------
PIC_W, PIC_H, PIC_PAD = 120.0, 110.0, 6.0  # one view of the picture, px


def _view(points_mm: np.ndarray, red: np.ndarray, s_mm: np.ndarray, axis: int, left: float,
          title: str, body: str) -> str:  # fmt: skip
    """One view: horizontal model axis ``axis`` (0: x forward, 1: y the wearer's left) against
    z up; the hand points (grey) and the hindering ones (red), the shoulder and a sketch of the
    body ("side": head and trunk behind the shoulder line; "front": toward +y)."""
    if body == "side":
        sketch = np.array([[0.0, 0.0, 260.0], [0.0, 0.0, -480.0]])  # head top, hip
    else:
        sketch = np.array([[0.0, 180.0, 260.0], [0.0, 360.0, -480.0]])
    allp = np.vstack([points_mm, s_mm + sketch])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    scale = min((PIC_W - 2 * PIC_PAD) / max(hi[axis] - lo[axis], 1.0),
                (PIC_H - 2 * PIC_PAD - 10) / max(hi[2] - lo[2], 1.0))  # fmt: skip
    ox = left + PIC_W / 2 - scale * (lo[axis] + hi[axis]) / 2
    oy = 10 + (PIC_H - 10) / 2 + scale * (lo[2] + hi[2]) / 2

    def xy(v: np.ndarray) -> tuple[float, float]:
        return ox + scale * float(v[axis]), oy - scale * float(v[2])

    def path(pts: np.ndarray) -> str:
        return "".join("M{:.0f} {:.0f}h0".format(*xy(v)) for v in pts)

    sx, sy = xy(s_mm)
    head_r = 95.0 * scale
    if body == "side":
        hx, hy = sx, sy - 165.0 * scale
        trunk = (
            f'<rect x="{sx - 90 * scale:.1f}" y="{sy - 30 * scale:.1f}" '
            f'width="{180 * scale:.1f}" height="{480 * scale:.1f}" rx="{40 * scale:.1f}"'
        )
    else:
        hx, hy = sx + 180.0 * scale, sy - 165.0 * scale
        trunk = (
            f'<rect x="{sx - 30 * scale:.1f}" y="{sy - 30 * scale:.1f}" '
            f'width="{420 * scale:.1f}" height="{480 * scale:.1f}" rx="{40 * scale:.1f}"'
        )
    cue = "forward →" if body == "side" else "your left →"
    return (
        f'<rect x="{left:.0f}" y="0" width="{PIC_W:.0f}" height="{PIC_H:.0f}" fill="#fbfbfb" '
        f'stroke="#ced4da"/><text x="{left + 4:.0f}" y="10" font-size="9">{title}</text>'
        f'<text x="{left + PIC_W - 4:.0f}" y="{PIC_H - 4:.0f}" font-size="8" fill="#868e96" '
        f'text-anchor="end">{cue}</text>'
        f'<path d="{path(points_mm[~red])}" stroke="#ced4da" stroke-width="2.2" '
        'stroke-linecap="round"/>'
        f'<path data-testid="hinder-points" d="{path(points_mm[red])}" stroke="{HINDERS_CSS}" '
        'stroke-width="2.6" stroke-linecap="round"/>'
        f'{trunk} fill="none" stroke="#495057" stroke-width="1.2"/><circle cx="{hx:.1f}" '
        f'cy="{hy:.1f}" r="{head_r:.1f}" fill="none" stroke="#495057" stroke-width="1.2"/>'
        f'<circle cx="{sx:.1f}" cy="{sy:.1f}" r="3.5" fill="#1c7ed6"/>'
    )


def hinder_picture(q_m: np.ndarray, hinders: np.ndarray, s_m: np.ndarray) -> str:
    """A small SVG: the hand's positions ``q_m`` (N, 3) base frame, m, grey, those in poses
    where the device gets in the way (``hinders`` (N,) bool) red, seen from the wearer's right
    side and from the front, with the shoulder (blue, ``s_m`` (3,)) and a sketch of the body."""
    pts = np.asarray(q_m, dtype=float) * MM_PER_M
    s = np.asarray(s_m, dtype=float) * MM_PER_M
    red = np.asarray(hinders, dtype=bool)
    w = 2 * PIC_W + 8
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" role="img" data-testid="hinder-picture" '
        f'data-red="{int(red.sum())}" viewBox="0 0 {w:.0f} {PIC_H:.0f}" width="100%" '
        'aria-label="where the hand is when the device gets in the way" '
        'font-family="Helvetica, Arial, sans-serif">'
        + _view(pts, red, s, 0, 0.0, "from your right side", "side")
        + _view(pts, red, s, 1, PIC_W + 8, "from the front", "front")
        + "</svg>"
    )


ELEVATION_BANDS = (
    (0, 30, "the arm low, below 30°"),
    (30, 60, "the arm raised 30-60°"),
    (60, 90, "the arm raised 60-90°"),
    (90, 181, "the arm above shoulder height"),
)
ELBOW_BANDS = (
    (0, 40, "the elbow nearly straight"),
    (40, 80, "the elbow bent 40-80°"),
    (80, 181, "the elbow bent past 80°"),
)
MIN_BAND_POSES = 20  # a band with fewer poses is not named


def _worst_band(values: np.ndarray, hinders: np.ndarray, bands) -> tuple[str, float] | None:
    best = None
    for lo, hi, words in bands:
        k = (values >= lo) & (values < hi)
        if k.sum() >= MIN_BAND_POSES:
            share = float(hinders[k].mean())
            if best is None or share > best[1]:
                best = (words, share)
    return best


def hinder_where(elevation_deg: np.ndarray, elbow_deg: np.ndarray, hinders: np.ndarray) -> str:
    """One line on where the device gets in the way most often: the band of the arm's
    elevation and the band of the elbow's flexion (deg, (N,) each) with the highest share of
    poses where it does (``hinders`` (N,) bool), each share in %; bands of fewer than
    MIN_BAND_POSES poses are not named."""
    h = np.asarray(hinders, dtype=bool)
    parts = []
    for values, bands in ((elevation_deg, ELEVATION_BANDS), (elbow_deg, ELBOW_BANDS)):
        found = _worst_band(np.asarray(values), h, bands)
        if found is not None and found[1] > 0:
            parts.append(f"{found[0]} ({100 * found[1]:.0f}% of those poses)")
    if not parts:
        return ""
    return (
        '<div data-testid="hinder-where" style="font-size:0.85em;margin:1px 0 3px 0">Most often '
        f"with {' and with '.join(parts)}.</div>"
    )


def height_words(heights: dict[int, float | None]) -> str:
    """Each overhead height's relief in words: "89% with the arm raised 90°", and where the
    device adds to the effort, how many times the effort alone it makes ("2.6 times the
    effort with the arm raised 150°", in red)."""
    parts = []
    for deg, pct in sorted(heights.items()):
        if pct is None:
            parts.append(f"no effort needed with the arm raised {deg}°")
        elif pct >= 0:
            parts.append(f"{pct:.0f}% less effort with the arm raised {deg}°")
        else:
            parts.append(
                f'<span style="color:{HINDERS_CSS}">{1.0 - pct / 100.0:.1f} times the effort '
                f"with the arm raised {deg}°</span>"
            )
    return ", ".join(parts)


def overhead_sentence(overhead_pct: float | None, heights: dict[int, float | None],
                      picture: str | None, n_hinders: int = 0, n: int = 0,
                      where: str = "") -> str:  # fmt: skip
    """Demo mode's sentence: the shoulder relief over overhead work (% with the springs alone;
    None: no effort is needed), each height's own (``heights``: {arm elevation, deg: %}, in
    words: :func:`height_words`) and, once the map is known, the picture of the poses where the
    device gets in the way (``picture``; None: still being worked out)
    (``data-testid="demo-overhead"``, ``data-pct`` the rounded %, ``data-state``)."""
    if overhead_pct is None:
        head = "Working overhead needs no shoulder effort in this model"
        shown = ""
    else:
        shown = f"{abs(overhead_pct):.0f}"
        verb = "relieves" if overhead_pct >= 0 else "adds to the effort of"
        colour = RELIEF_CLASSES["helps"][1] if overhead_pct >= 0 else HINDERS_CSS
        head = (
            f'The device {verb} the shoulder by <span data-testid="demo-overhead-pct" '
            f'style="font-size:1.3em;font-weight:700;color:{colour}">{shown}%</span> when '
            f"working overhead (springs alone): {height_words(heights)}"
        )
    if picture is None:
        tail = "; working out the poses where it gets in the way…"
        state = "working"
    elif n_hinders == 0:
        tail = f"; in none of {n} poses within the normal range of motion does it get in the way."
        state = "ready"
    else:
        tail = (
            f'; in these poses it gets in the way (<span style="color:{HINDERS_CSS}">orange'
            f"</span>: where the hand is, {n_hinders} of {n} poses within the normal range of "
            "motion):"
        )
        state = "ready"
    return (
        f'<div data-testid="demo-overhead" data-state="{state}" data-pct="{shown}" '
        f'style="font-size:0.95em;line-height:1.2;margin:4px 0">{head}{tail}'
        f"{picture or ''}{where}</div>"
    )
