"""What the charts draw, read back from their text: tick labels that fit the room they are given,
the optimiser's table within the panel's width, the population histogram's marker and label,
the Pareto chart's range and the points beyond it, no run time in the pictures.

Text widths are measured with PIL from DejaVu Sans (the font Chromium draws system-ui and the
panel's text with on these Debian machines), not with the app's own width table.
"""

from __future__ import annotations

import dataclasses
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from helpers_ui import running_app

from app import Design
from app.studies import population, study
from app.studies.tasks import task_segments
from app.ui.figures.axes import nice_ticks
from app.ui.figures.histogram import population_histogram_svg
from app.ui.figures.pareto import pareto_front, pareto_svg
from app.ui.panels.study import ratings_nm
from app.ui.readouts.common import AXIS_INSET_PX, y_axis_size
from app.ui.readouts.study import map_html, pareto_html, population_words

SVG = "{http://www.w3.org/2000/svg}"
FONTS = Path("/usr/share/fonts/truetype/dejavu")
PANEL_TABLE_PX = 360  # the Design tools tab's content width at 1280x800 (about 380 px, less
# the folder's padding), measured on docs/screenshots/optimiser.png
TABLE_FONT_PX = 0.78 * 14  # .exo-t's 0.78em of the panel's 14 px


def text_px(text: str, size: float, bold: bool = False) -> float:
    from PIL import ImageFont

    path = FONTS / ("DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf")
    if not path.exists():
        pytest.skip(f"{path} is absent (apt-get install fonts-dejavu-core)")
    return ImageFont.truetype(str(path), size=size).getlength(text)


@pytest.fixture
def app():
    """A fresh app per test (tests/helpers_ui.py) with the spring optimiser's result shown."""
    with running_app() as proto:
        proto.tools.start()
        proto.tools.wait(300)
        assert proto.tools.result is not None
        yield proto


@pytest.fixture(scope="module")
def tasks():
    return study.Tasks.from_segments(task_segments(Design.paper(), ["movements"]))


# ---- uPlot charts: y tick labels ------------------------------------------------------------
def _uplot_labels(lo: float, hi: float) -> list[str]:
    """Labels uPlot can put on an axis over [lo, hi]: round ticks of the range it pads by 10%
    (en-US thousands separators), and the data's own ends as the widest numbers possible."""
    span = hi - lo or 1.0
    ticks = nice_ticks(lo - 0.1 * span, hi + 0.1 * span, 5)
    return [f"{t:,.0f}" for t in ticks] + [f"{lo:,.0f}", f"{hi:,.0f}"]


def test_optimiser_charts_leave_room_for_their_negative_tick_labels(app):
    """R1 motor torque on Mov 3 runs to about -3,100 N·mm (the holding line): "-2,000" and
    "-3,000" must fit left of the plot, minus sign included (uPlot's default 50 px clips it)."""
    seen_negative = False
    for h in app.tools.h_plots:
        lines = np.concatenate([np.asarray(d, dtype=float) for d in h.data[1:]])
        lo, hi = float(lines.min()), float(lines.max())
        seen_negative |= lo <= -1000
        size = (h.axes or ({}, {}))[1].get("size", 50)  # uPlot's default when not given
        for label in _uplot_labels(lo, hi):
            assert text_px(label, 12) + AXIS_INSET_PX <= size, (h.title, label, size)
    assert seen_negative  # the case that was clipped is among them


@pytest.mark.parametrize(
    "lo, hi", [(-2100.0, 0.0), (-6393.7, 186.8), (-12_345.0, 0.0), (-98_000.0, 4_000.0),
               (0.0, 45_000.0), (-0.4, 0.3)],
)  # fmt: skip
def test_axis_size_holds_negative_and_five_digit_labels(lo, hi):
    size = y_axis_size((lo, hi))
    for label in _uplot_labels(lo, hi):
        assert text_px(label, 12) + AXIS_INSET_PX <= size, (label, size)
    assert size <= 90  # and not much wider than that: the plot keeps the panel's width


def test_movement_charts_hold_five_digit_labels():
    """A heavy tool moved fast: the Movements tab's charts reach past -10,000 N·mm."""
    with running_app() as proto:
        proto.apply(lambda s: s.with_design_values("load", payload_kg=3.0))
        proto.player.h_duration.value = 1.0
        widest = 0.0
        for h in proto.player.h_plots:
            lo, hi = h.scales["y"]["range"]
            widest = max(widest, abs(lo), abs(hi))
            size = h.axes[1]["size"]
            for label in _uplot_labels(lo, hi):
                assert text_px(label, 12) + AXIS_INSET_PX <= size, (h.title, label, size)
        assert widest >= 10_000


# ---- the optimiser's table ------------------------------------------------------------------
def _table_columns_px(table_html: str) -> list[float]:
    """Each column's width: its widest line (cells split at <br>, tags dropped) plus the 3 px
    padding each side that .exo-t gives; header cells in bold. A row of one cell spanning the
    table (what the optimised spring is, white-space: normal) wraps within it: not counted."""
    widths: list[float] = []
    for row in re.findall(r"<tr[^>]*>(.*?)</tr>", table_html, re.S):
        if "colspan" in row:
            continue
        for k, (tag, cell) in enumerate(re.findall(r"<(t[dh])[^>]*>(.*?)</t[dh]>", row, re.S)):
            lines = [re.sub(r"<[^>]+>", "", x) for x in re.split(r"<br\s*/?>", cell)]
            w = max(text_px(x, TABLE_FONT_PX, bold=tag == "th") for x in lines) + 6
            if k == len(widths):
                widths.append(w)
            widths[k] = max(widths[k], w)
    return widths


def test_optimiser_table_fits_the_panel(app):
    content = app.tools.h_result.content
    table = re.search(r"<table.*</table>", content, re.S).group(0)
    cols = _table_columns_px(table)
    assert len(cols) >= 6  # b, c, d0, k and the motor figure, for each spring
    assert sum(cols) <= PANEL_TABLE_PX, cols
    # the figures are all there: every spring's current and optimised b and motor figure
    res, d = app.tools.result, Design.paper()
    text = re.sub(r"<[^>]+>", " ", table)
    for s in res.result.springs:
        assert f"{d.spring(s.joint)[0]:.0f}" in text and f"{s.b_mm:.0f}" in text
        assert f"data-testid='opt-{s.joint}'" in table


def test_screenshot_optimise_runs_and_applies_the_optimiser():
    from app.cli.main import build_parser
    from app.cli.screenshot import _tab
    from app.ui.screenshot import Shot, apply_shot

    args = build_parser().parse_args(["screenshot", "--out", "x.png", "--optimise"])
    assert args.optimise and _tab(args) == "Design tools"
    with running_app() as proto:
        apply_shot(proto, Shot(tab="Design tools", optimise=True))
        res = proto.tools.result
        assert res is not None and proto.state.design == res.design  # applied, parts and all
        assert proto.state.design.b1 == pytest.approx(res.design.b1) != Design.paper().b1


# ---- the population histogram ---------------------------------------------------------------
@pytest.fixture(scope="module")
def pop(tasks):
    d = Design.paper()
    ratings = ratings_nm(_catalogue())
    return population.run(d, population.sample_bodies(500, seed=0), tasks, ratings)


def _catalogue():
    from app.design.actuators import load_catalogue

    return load_catalogue()


def _x_map(root: ET.Element, y_min: float) -> tuple[float, float]:
    """(a, b) with pixel = a + b * value, from the x axis' tick labels (text below ``y_min``)."""
    pts = [
        (float(t.text.replace(",", "")), float(t.get("x")))
        for t in root.iter(SVG + "text")
        if t.get("text-anchor") == "middle"
        and float(t.get("y", 0)) > y_min
        and re.fullmatch(r"-?[\d.,]+", t.text or "")
    ]
    assert len(pts) >= 2
    (v0, p0), (v1, p1) = pts[0], pts[-1]
    b = (p1 - p0) / (v1 - v0)
    return p0 - b * v0, b


def test_histogram_marker_at_the_subjects_value_its_label_above_the_bars(pop, tasks):
    d = Design.paper()
    own = study.run(d, study.base_values(d, 1), tasks, ratings_nm(_catalogue()))
    marker = float(own.peak_balanced[0, 4] * 1e3)  # the paper's man: 433.9 N·mm (M4b)
    assert marker == pytest.approx(433.9, abs=0.05)
    svg = population_histogram_svg(pop, "R4", marker_nmm=marker, width=460, height=320)
    root = ET.fromstring(svg)
    bars = [r for r in root.iter(SVG + "rect") if "data-count" in r.attrib]
    plot_top = min(float(b.get("y")) for b in bars)  # the tallest bar
    plot_bottom = max(float(b.get("y")) + float(b.get("height")) for b in bars)
    axis_x = min(
        float(ln.get("x1")) for ln in root.iter(SVG + "line") if ln.get("y1") != ln.get("y2")
    )
    a, b = _x_map(root, plot_bottom)
    g = next(g for g in root.iter(SVG + "g") if "data-marker" in g.attrib)
    line = next(ln for ln in g.iter(SVG + "line") if ln.get("stroke") == "black")
    x = float(line.get("x1"))
    assert x == pytest.approx(a + b * marker, abs=0.6)  # where the subject's value lies
    assert x - axis_x >= 10  # clear of the y axis
    label = next(g.iter(SVG + "text"))
    ly = float(label.get("y"))
    assert ly < plot_top - 4  # above every bar (baseline; the text hangs above it)
    width = text_px(label.text, 12)
    lx = float(label.get("x")) - (width if label.get("text-anchor") == "end" else 0)
    for r in bars:  # and over none of them
        rx, rw, ry = float(r.get("x")), float(r.get("width")), float(r.get("y"))
        assert not (rx < lx + width and lx < rx + rw and ry < ly), r.attrib
    assert lx >= 0 and lx + width <= 460


# ---- the Pareto chart -----------------------------------------------------------------------
def _value(t: ET.Element) -> float:
    return float(t.text.replace(",", ""))


def _axis_map(root: ET.Element, axis: str, log: bool) -> tuple[float, float]:
    """(a, b): pixel = a + b * f(value), f = log10 on a log axis, from the tick labels."""
    texts = [t for t in root.iter(SVG + "text") if re.fullmatch(r"-?[\d.,e+]+", t.text or "")]
    if axis == "x":
        pts = [(_value(t), float(t.get("x"))) for t in texts if t.get("text-anchor") == "middle"]
    else:
        pts = [(_value(t), float(t.get("y")) - 4) for t in texts if t.get("text-anchor") == "end"]
    f = math.log10 if log else float
    (v0, p0), (v1, p1) = pts[0], pts[-1]
    b = (p1 - p0) / (f(v1) - f(v0))
    return p0 - b * f(v0), b


def _pareto_check(res: study.StudyResult, width: int, height: int) -> ET.Element:
    svg = pareto_svg(res, "peak_R4", "spring_force_R4", width=width, height=height)
    root = ET.fromstring(svg)
    frame = next(r for r in root.iter(SVG + "rect") if r.get("fill") == "none")
    fx0, fy0 = float(frame.get("x")), float(frame.get("y"))
    fx1, fy1 = fx0 + float(frame.get("width")), fy0 + float(frame.get("height"))
    circles = list(root.iter(SVG + "circle"))
    assert len(circles) == int(res.valid.sum())  # every design drawn
    for c in circles:  # whole, inside the frame (not cut by it); beyond the axes: on the edge
        cx, cy, r = float(c.get("cx")), float(c.get("cy")), float(c.get("r"))
        if c.get("data-beyond"):
            assert fx0 <= cx <= fx1 and fy0 <= cy <= fy1
            assert abs(cx - fx1) < 0.06 or abs(cy - fy0) < 0.06, c.attrib
            continue
        assert fx0 + r <= cx + 0.05 and cx - 0.05 <= fx1 - r, c.attrib
        assert fy0 + r <= cy + 0.05 and cy - 0.05 <= fy1 - r, c.attrib
    return root


def _drawn_points(root: ET.Element) -> tuple[np.ndarray, np.ndarray]:
    """(front, rest): the (n, 2) pixel centres (cx, cy) of the circles marked data-front and of
    the others (those beyond the axes included, on the edge where they are drawn)."""
    front, rest = [], []
    for c in root.iter(SVG + "circle"):
        (front if c.get("data-front") else rest).append((float(c.get("cx")), float(c.get("cy"))))
    return np.array(front).reshape(-1, 2), np.array(rest).reshape(-1, 2)


def _dominated_front_points(front: np.ndarray, rest: np.ndarray) -> list[int]:
    """The front points some drawn point (front or not) beats: left of or level with it and
    below or level with it (SVG y grows downward: larger cy is smaller data), one strictly.
    This checks the picture as drawn, to its 0.1 px: the rounding is monotone, so a strict
    pixel order is a strict data order, but a difference under 0.05 px is not seen."""
    every = np.vstack([front, rest])
    out = []
    for k, (x, y) in enumerate(front):
        beats = (every[:, 0] <= x) & (every[:, 1] >= y) & ((every[:, 0] < x) | (every[:, 1] > y))
        if beats.any():
            out.append(k)
    return out


def _unbeaten_rest(front: np.ndarray, rest: np.ndarray) -> list[int]:
    """The other points no front point is left of (or level with) and below (or level with):
    in data terms each of them is beaten by a front point, and rounding keeps x' <= x."""
    return [
        k for k, (x, y) in enumerate(rest) if not np.any((front[:, 0] <= x) & (front[:, 1] >= y))
    ]


def test_pareto_front_lies_left_and_below_the_rest_whole_inside_the_frame():
    """The README's sample (b4, c4, d04; 1500 designs here, 5000 there): its front lies at the
    smallest R4 torque and the smallest spring force, i.e. at the frame's left and bottom: as
    drawn, no point lies left of and below a front point, and every other point lies right of
    (or level with) and above (or level with) one; every point whole inside the frame."""
    d = Design.paper()
    tasks = study.Tasks.from_segments(task_segments(d, ["movements"]))
    bounds = {"b4": (60.0, 240.0), "c4": (10.0, 60.0), "d04": (0.0, 80.0)}
    values = study.sample_values(d, bounds, 1500, seed=2)
    res = study.run(d, values, tasks, ratings_nm(_catalogue()), varied=tuple(bounds))
    root = _pareto_check(res, 640, 440)
    front, rest = _drawn_points(root)
    assert _dominated_front_points(front, rest) == []
    assert _unbeaten_rest(front, rest) == []
    assert len(front) >= 3 and len(rest) >= 1000  # not vacuous: 1,497 designs drawn
    # the checks see a wrong front: the mark moved from a middle front point to a point of the
    # bulk (the median of the others left to right) is caught by both
    circles = list(root.iter(SVG + "circle"))
    marked = sorted((c for c in circles if c.get("data-front")), key=lambda c: float(c.get("cx")))
    bulk = sorted((c for c in circles if not c.get("data-front") and not c.get("data-beyond")),
                  key=lambda c: float(c.get("cx")))  # fmt: skip
    was, now = marked[len(marked) // 2], bulk[len(bulk) // 2]
    del was.attrib["data-front"]
    now.set("data-front", "1")
    wrong_front, wrong_rest = _drawn_points(root)
    at = (float(now.get("cx")), float(now.get("cy")))
    assert [tuple(wrong_front[k]) for k in _dominated_front_points(wrong_front, wrong_rest)] == [at]
    unbeaten = [tuple(wrong_rest[k]) for k in _unbeaten_rest(wrong_front, wrong_rest)]
    assert (float(was.get("cx")), float(was.get("cy"))) in unbeaten


def test_pareto_axes_cover_the_front_and_the_bulk_and_count_the_rest():
    """The browser's sample (b4 50-250, d04 0-150): a few designs reach 1e+05 N·mm; the axes
    end near the 95th percentile (or the front, if further), the rest is counted on the chart
    and drawn on the edge."""
    d = Design.paper()
    tasks = study.Tasks.from_segments(task_segments(d, ["movements"]))
    bounds = {"b4": (50.0, 250.0), "d04": (0.0, 150.0)}
    values = study.sample_values(d, bounds, 2000, seed=0)
    res = study.run(d, values, tasks, ratings_nm(_catalogue()), varied=tuple(bounds))
    x = np.where(res.valid, res.peak_balanced[:, 4] * 1e3, np.nan)
    y = np.where(res.valid, res.spring_force_max[:, 1], np.nan)
    ok = np.isfinite(x)
    assert np.nanmax(x) > 20 * np.nanpercentile(x, 95)  # the outliers this is about
    root = _pareto_check(res, 460, 380)
    names = [t.text for t in root.iter(SVG + "text") if t.get("data-axis")]
    x_log, y_log = ("log scale" in names[0]), ("log scale" in names[1])
    frame = next(r for r in root.iter(SVG + "rect") if r.get("fill") == "none")
    fx1 = float(frame.get("x")) + float(frame.get("width"))
    fy0 = float(frame.get("y"))
    ax, bx = _axis_map(root, "x", x_log)
    ay, by = _axis_map(root, "y", y_log)
    x_top = (fx1 - ax) / bx
    y_top = (fy0 - ay) / by
    x_top, y_top = (10**x_top if x_log else x_top), (10**y_top if y_log else y_top)
    front = pareto_front(x, y)
    reach = []
    for v, top in ((x, x_top), (y, y_top)):
        reach.append(max(np.percentile(v[ok], 95), v[front].max()))
        assert reach[-1] < top <= 1.3 * reach[-1], (reach[-1], top)
    beyond = int(np.sum(ok & ((x > reach[0]) | (y > reach[1]))))
    assert beyond > 0
    note = next(t for t in root.iter(SVG + "text") if t.get("data-beyond"))
    assert int(note.get("data-beyond")) == beyond and note.text.startswith(f"{beyond} designs")
    drawn = [c for c in root.iter(SVG + "circle") if c.get("data-beyond")]
    assert len(drawn) == beyond


# ---- no run time in the pictures ------------------------------------------------------------
def test_study_readouts_do_not_depend_on_the_run_time(pop, tasks):
    d = Design.paper()
    axes = [study.Axis.parse("b4=50:250:3"), study.Axis.parse("d04=0:150:3")]
    r = study.run(d, study.grid_values(d, axes), tasks, ratings_nm(_catalogue()), axes=axes)
    slow = dataclasses.replace(r, seconds=r.seconds + 12.345)
    assert map_html(r, "peak_R4", "<svg></svg>", []) == map_html(slow, "peak_R4", "<svg></svg>", [])
    assert "12.3" not in map_html(slow, "peak_R4", "<svg></svg>", [])
    assert pareto_svg(r) == pareto_svg(slow) and pareto_html("<svg/>", "a", "b").count(" s ") == 0
    pop_slow = dataclasses.replace(pop, result=dataclasses.replace(pop.result, seconds=99.0))
    for j in ("R4", "R1"):
        assert population_words(pop, j) == population_words(pop_slow, j)
        assert population_histogram_svg(pop, j, 434.0) == population_histogram_svg(
            pop_slow, j, 434.0
        )


# ---- SVG charts: tick labels clear of the axis names ----------------------------------------
def _name_x(root: ET.Element, axis: str) -> float:
    """The x of a rotated axis name's baseline (its glyphs reach about 9 px left, 3 px right)."""
    t = next(t for t in root.iter(SVG + "text") if t.get("data-axis") == axis)
    return float(re.search(r"translate\(([-\d.]+)", t.get("transform")).group(1))


def _check_left_ticks(root: ET.Element) -> list[str]:
    room = _name_x(root, "y") + 4
    labels = [t for t in root.iter(SVG + "text") if t.get("text-anchor") == "end" and
              not t.get("data-beyond") and re.fullmatch(r"[-\d.,e+]+", t.text or "")]  # fmt: skip
    assert labels
    for t in labels:
        assert float(t.get("x")) - text_px(t.text, 12) >= room, t.text
    return [t.text for t in labels]


def test_five_digit_ticks_clear_the_axis_names():
    """Keys or figures in the ten thousands (N·mm torques, a grid in N·mm): the labels stay
    left of the plot without running into the axis name, and read as numbers ("12,500")."""
    from app.ui.figures.heatmap import heatmap_svg

    xs, ys = np.linspace(0, 100, 5), np.linspace(10_000, 12_500, 6)
    z = np.linspace(10_000, 62_500, 30).reshape(5, 6)
    svg = heatmap_svg("x, mm", xs, "y, N·mm", ys, z, "z, N·mm", log=False, width=460, height=380)
    root = ET.fromstring(svg)
    assert "12,500" in _check_left_ticks(root)
    z_name = _name_x(root, "z") - 10
    bar = [t for t in root.iter(SVG + "text") if t.get("text-anchor") is None and t.get("x")]
    bar = [t for t in bar if re.fullmatch(r"[-\d.,e+]+", t.text or "")]
    assert len(bar) >= 3
    for t in bar:  # the colour bar's labels, right of it, clear of the z name
        assert float(t.get("x")) + text_px(t.text, 12) <= z_name, t.text
    # a Pareto chart of figures in the ten thousands
    d = Design.paper()
    tasks = study.Tasks.from_segments(task_segments(d, ["movements"]))
    bounds = {"b4": (120.0, 160.0), "d04": (40.0, 60.0)}
    res = study.run(d, study.sample_values(d, bounds, 200, seed=1), tasks, [6.8, 6.8, 2.9, 2.9],
                    varied=tuple(bounds))  # fmt: skip
    big = dataclasses.replace(res, force_max=res.force_max * 50 + 10_000)
    svg = pareto_svg(big, "peak_R4", "spring_force_R4", width=460, height=380)
    assert any(len(t.replace(",", "")) >= 5 for t in _check_left_ticks(ET.fromstring(svg)))
