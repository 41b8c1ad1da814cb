"""Design study tab: a grid study of two design keys drawn as a heat map (apply a cell, undo),
a random sample of the same two keys drawn as a Pareto chart, and a population check of the
current design drawn as a histogram.

Each runs in a worker thread with a progress bar (app/ui/jobs.py: the chunks of app.studies.study
run one after the other through its ``map_chunks`` hook, each advancing the bar). The pictures
are the SVG of app/ui/figures/ in HTML elements, their captions app/ui/readouts/study.py.

Choosing a cell: viser 1.1.1 sends no clicks back from an HTML element (its content is inert
markup; a page script would have to fake input events on viser's own controls), so a cell is
picked with two dropdowns holding the two axes' values (the chosen cell is outlined in red on
the map; hovering a cell shows its values), or with "Pick the best cell for this figure".
"Apply" sets the two keys on the live design; "Undo" puts the previous values back.

Any valid design can be studied: device masses, a payload and catalogue spring parts enter
the batch kernel (app.model.kernel's extra-mass packing) as they enter ``evaluate``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import viser

from app.core.errors import InputError
from app.design.actuators import MOTOR_JOINTS
from app.design.design import DESCRIPTIONS, FIELDS, UNITS, Design
from app.io.trajectory import task_segments
from app.model import kernel
from app.model.springs import stiffness_n_per_mm
from app.studies import population, study
from app.ui.figures.heatmap import study_heatmap_svg
from app.ui.figures.histogram import population_histogram_svg
from app.ui.figures.merit import FIGURES
from app.ui.figures.pareto import pareto_svg
from app.ui.handles import set_value
from app.ui.jobs import Jobs, error_next_to
from app.ui.readouts.common import NMM_PER_NM, error_html
from app.ui.readouts.study import (
    cell_html,
    fit,
    map_html,
    pareto_html,
    population_words,
    value_text,
)
from app.ui.state import AppContext, Update

TASKS = {"Mov 1-3 (Table 3)": "movements", "Workspace (wearable poses)": "workspace"}
# the figures offered for the map, in the order of the dropdown
MAP_FIGURES = (
    *(f"peak_{j}" for j in ("R4", "R5", "R2", "R3", "R1")),
    "worst_motor_use",
    *(f"motor_use_{j}" for j in MOTOR_JOINTS),
    *(f"spring_share_{j}" for j in ("R1", "R4", "R5")),
    *(f"spring_force_{j}" for j in ("R1", "R4", "R5")),
)
FIGURE_LABELS = {f"{FIGURES[k].label}, {FIGURES[k].unit}": k for k in MAP_FIGURES}
# the Pareto chart's figures: those to be small (not the springs' shares)
PARETO_LABELS = {lbl: k for lbl, k in FIGURE_LABELS.items() if not k.startswith("spring_share")}
KEY_LABELS = {f"{k}, {UNITS[k]} · {DESCRIPTIONS[k]}": k for k in study.VARIABLE_KEYS}
# per axis: a 61 x 61 map is about 0.8 MB of SVG, sent to every page at each redraw; the panel's
# picture has no room for finer cells anyway (a finer grid: the study command)
MAX_POINTS = 61
PEOPLE = ("500", "2000", "10000")
SAMPLES = ("500", "2000", "20000")
HIST_JOINTS = {
    "R4 motor (shoulder flexion)": "R4",
    "R5 motor (elbow)": "R5",
    "R2 motor (abduction)": "R2",
    "R3 motor (horizontal swing)": "R3",
    "R1 residual (carried by the wearer)": "R1",
}


def default_range(design: Design, key: str) -> tuple[float, float]:
    """A first range for ``key``: about half to one and a half times the design's value (the
    stiffness: the one in use), out to round numbers, free lengths from 0, within the key's
    plausible range."""
    v = getattr(design, key)
    if v is None and key in ("k1", "k4", "k5"):  # a synthesised stiffness, or a part's
        v = float(stiffness_n_per_mm(design)[("k1", "k4", "k5").index(key)])
    elif v is None:  # a free length given by a catalogue part: its equivalent d0
        v = float(design.spring("R" + key[-1])[2])
    if v <= 0:
        lo, hi = 0.0, 100.0
    else:  # out to round numbers: steps of half the value's decade
        step = 10.0 ** math.floor(math.log10(v)) / 2
        lo, hi = math.floor(0.5 * v / step) * step, math.ceil(1.5 * v / step) * step
    if key.startswith("d0"):
        lo = 0.0  # down to zero-free-length springs
    rng = FIELDS[key][2]
    if rng is not None:
        lo, hi = max(lo, rng.lo), min(hi, rng.hi)
    return float(f"{lo:.6g}"), float(f"{hi:.6g}")


def ratings_nm(catalogue) -> list[float]:
    """Continuous rating of the motor fitted at R2..R5, N*m."""
    return [catalogue.fitted_actuator(j).continuous_torque_nm for j in MOTOR_JOINTS]


class StudyPanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        gui = ctx.gui
        d = ctx.state.design
        self.result: study.StudyResult | None = None
        self.pop: population.PopulationResult | None = None
        self.sample: study.StudyResult | None = None  # the random sample of the Pareto chart
        self.own_peaks_nmm: np.ndarray | None = None  # (6,) the design's own subject
        self.before: dict[str, float | None] | None = None  # what "undo" puts back
        self.jobs = Jobs()
        self._guard = False
        self._view: tuple | None = None  # what the map shows now (see redraw)
        self._runs = 0  # grid studies done
        self.h_tasks = gui.add_dropdown("Task set", tuple(TASKS), initial_value=tuple(TASKS)[0])
        with gui.add_folder("Design map (two keys on a grid)"):
            self.h_key: list[viser.GuiDropdownHandle] = []
            self.h_lo: list[viser.GuiNumberHandle] = []
            self.h_hi: list[viser.GuiNumberHandle] = []
            self.h_n: list[viser.GuiNumberHandle] = []
            for axis, (key, n) in enumerate((("b4", 21), ("d04", 16))):
                label = next(lbl for lbl, k in KEY_LABELS.items() if k == key)
                h = gui.add_dropdown(f"Key {axis + 1}", tuple(KEY_LABELS), initial_value=label)
                lo, hi = default_range(d, key)
                self.h_key.append(h)
                unit = UNITS[key]
                self.h_lo.append(gui.add_number(f"Key {axis + 1} from, {unit}", lo, step=0.001))
                self.h_hi.append(gui.add_number(f"Key {axis + 1} to, {unit}", hi, step=0.001))
                self.h_n.append(
                    gui.add_number(f"Key {axis + 1} points", n, min=1, max=MAX_POINTS, step=1)
                )
                h.on_update(self._key_cb(axis))
            self.h_figure = gui.add_dropdown(
                "Figure", tuple(FIGURE_LABELS), initial_value=tuple(FIGURE_LABELS)[0]
            )
            self.h_figure.on_update(lambda _: self.redraw())
            self.h_run = gui.add_button("Run study", icon=viser.Icon.CHART_GRID_DOTS)
            self.h_run.on_click(lambda _: self.start())
            self.h_progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self.h_run_msg = gui.add_html(error_html(None, "study-error"))
            self.map_job = self.jobs.add(
                self.h_run, self.h_progress, error_next_to(self.h_run_msg, "study-error")
            )
            self.h_map = gui.add_html('<div data-testid="study-map"></div>')
            self.h_cell: list[viser.GuiDropdownHandle] = [
                gui.add_dropdown(f"Cell: key {a + 1}", ("–",), disabled=True) for a in range(2)
            ]
            for h in self.h_cell:
                h.on_update(lambda _: None if self._guard else self.redraw())
            self.h_cell_text = gui.add_html('<div data-testid="study-cell"></div>')
            self.h_best = gui.add_button(
                "Pick the best cell for this figure", icon=viser.Icon.STAR, disabled=True
            )
            self.h_best.on_click(lambda _: self.pick_best())
            self.h_apply = gui.add_button(
                "Apply this cell's design", icon=viser.Icon.CHECK, disabled=True
            )
            self.h_apply.on_click(lambda _: self.apply_cell())
            self.h_undo = gui.add_button("Undo", icon=viser.Icon.ARROW_BACK_UP, disabled=True)
            self.h_undo.on_click(lambda _: self.undo())
            self.h_apply_msg = gui.add_html(error_html(None, "study-apply-error"))
        with gui.add_folder("Random sample (Pareto chart)"):
            gui.add_markdown(
                "Draws designs at random with the two keys above uniform within their ranges "
                "and plots two figures, both to be small; orange: the designs no other beats "
                "in both (the Pareto front)."
            )
            self.h_samples = gui.add_dropdown("Designs", SAMPLES, initial_value="2000")
            labels = tuple(PARETO_LABELS)
            self.h_px = gui.add_dropdown("Across", labels, initial_value=_label_of("peak_R4"))
            self.h_py = gui.add_dropdown("Up", labels, initial_value=_label_of("spring_force_R4"))
            for h in (self.h_px, self.h_py):
                h.on_update(lambda _: self.redraw_pareto())
            self.h_sample_run = gui.add_button("Sample at random", icon=viser.Icon.CHART_DOTS)
            self.h_sample_run.on_click(lambda _: self.start_sample())
            self.h_sample_progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self.h_sample_msg = gui.add_html(error_html(None, "sample-error"))
            self.sample_job = self.jobs.add(
                self.h_sample_run,
                self.h_sample_progress,
                error_next_to(self.h_sample_msg, "sample-error"),
            )
            self.h_pareto = gui.add_html('<div data-testid="pareto"></div>')
        with gui.add_folder("Population check (this design, many wearers)"):
            gui.add_markdown(
                "Samples wearers by sex from ANSUR II stature and mass (means and SDs), scales "
                "arm masses and lengths as the Body tab does, and runs the task set for each."
            )
            self.h_people = gui.add_dropdown("People", PEOPLE, initial_value="2000")
            self.h_retune = gui.add_checkbox(
                "Re-tune free lengths d0 per person", initial_value=False
            )
            self.h_pop_run = gui.add_button("Check population", icon=viser.Icon.USERS)
            self.h_pop_run.on_click(lambda _: self.start_population())
            self.h_pop_progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self.h_pop_msg = gui.add_html(error_html(None, "population-error"))
            self.pop_job = self.jobs.add(
                self.h_pop_run,
                self.h_pop_progress,
                error_next_to(self.h_pop_msg, "population-error"),
            )
            self.h_pop_summary = gui.add_html('<div data-testid="population-summary"></div>')
            self.h_hist_joint = gui.add_dropdown(
                "Histogram of", tuple(HIST_JOINTS), initial_value=tuple(HIST_JOINTS)[0]
            )
            self.h_hist_joint.on_update(lambda _: self.redraw_population())
            self.h_hist = gui.add_html('<div data-testid="population-histogram"></div>')

    # ---- the grid ---------------------------------------------------------------------------
    def _key_changed(self, axis: int) -> None:
        key = KEY_LABELS[self.h_key[axis].value]
        with self.ctx.lock:
            lo, hi = default_range(self.ctx.state.design, key)
        set_value(self.h_lo[axis], lo)
        set_value(self.h_hi[axis], hi)
        self.h_lo[axis].label = f"Key {axis + 1} from, {UNITS[key]}"
        self.h_hi[axis].label = f"Key {axis + 1} to, {UNITS[key]}"

    def axes(self) -> list[study.Axis]:
        """The two axes as the controls say (raises ExoProtoError for a bad request)."""
        out = []
        for a in range(2):
            key = KEY_LABELS[self.h_key[a].value]
            n = self.h_n[a].value
            if not (isinstance(n, int | float) and n == int(n) and 1 <= n <= MAX_POINTS):
                raise InputError(f"Key {a + 1} points", n, f"a whole number 1..{MAX_POINTS}")
            lo, hi = float(self.h_lo[a].value), float(self.h_hi[a].value)
            out.append(study.Axis.parse(f"{key}={lo!r}:{hi if int(n) > 1 else lo!r}:{int(n)}"))
        return out

    def start(self) -> None:
        """Check the request, then run the study in a worker thread. A refused request shows
        its message next to the button and changes nothing."""
        self.map_job.start(self._prepare_map, self._run_map, self._map_done, name="exoproto-study")

    def _tasks(self, design: Design) -> study.Tasks:
        return study.Tasks.from_segments(task_segments(design, [TASKS[self.h_tasks.value]]))

    def _prepare_map(self) -> tuple:
        with self.ctx.lock:
            design = self.ctx.state.design
        axes = self.axes()
        return design, axes, study.grid_values(design, axes), self._tasks(design)

    def _run_map(self, design: Design, axes, values, tasks: study.Tasks) -> study.StudyResult:
        size = len(next(iter(values.values())))
        kernel.warm_up(size * len(tasks))
        return study.run(
            design, values, tasks, ratings_nm(self.ctx.catalogue), axes=axes,
            map_chunks=self.map_job.chunk_map(), chunk=max(1, math.ceil(size / 20)),
        )  # fmt: skip

    def _key_cb(self, axis: int) -> Callable[[viser.GuiEvent], None]:
        """Key ``axis``'s dropdown callback."""
        return lambda _: self._key_changed(axis)

    def _map_done(self, result: study.StudyResult) -> None:
        assert result.axes is not None  # the panel runs grid studies
        self.result = result
        self._runs += 1
        self.before = None
        self.h_undo.disabled = True
        self._guard = True
        try:
            for h, ax in zip(self.h_cell, result.axes, strict=True):
                h.options = tuple(value_text(ax.key, v) for v in ax.values)
                h.disabled = False
                h.label = f"Cell: {ax.key}"
            best = self.best()
            self._select(best if best is not None else 0)
        finally:
            self._guard = False
        self.h_best.disabled = best is None
        self.redraw()

    def selected(self) -> tuple[int, int] | None:
        """(i, j) of the chosen cell, or None before a study."""
        r = self.result
        if r is None:
            return None
        assert r.axes is not None  # a grid study (_map_done)
        i, j = (
            h.options.index(h.value) if h.value in h.options else 0
            for h, ax in zip(self.h_cell, r.axes, strict=True)
        )
        return i, j

    def selected_index(self) -> int | None:
        cell, r = self.selected(), self.result
        return None if cell is None or r is None else int(np.ravel_multi_index(cell, r.shape))

    def select(self, i: int, j: int) -> None:
        """Choose cell (i, j) (as the two dropdowns do)."""
        assert self.result is not None  # after a study
        self._select(int(np.ravel_multi_index((i, j), self.result.shape)))
        self.redraw()

    def _select(self, flat: int) -> None:
        assert self.result is not None  # after a study
        cell = np.unravel_index(flat, self.result.shape)
        guard, self._guard = self._guard, True
        try:
            for h, k in zip(self.h_cell, cell, strict=True):
                set_value(h, h.options[int(k)])
        finally:
            self._guard = guard

    def best(self) -> int | None:
        """The valid cell with the best value of the figure shown: the smallest, or the largest
        share carried by the springs; the worst motor use's ties (a motor that the two keys
        do not reach) broken by the sum of the motor uses (StudyResult.best)."""
        r, fig = self.result, self.figure()
        if r is None or not np.any(r.valid):
            return None
        if fig == "worst_motor_use":
            return r.best()
        v = FIGURES[fig].values(r)
        v = -v if fig.startswith("spring_share") else v
        return int(np.nanargmin(np.where(r.valid, v, np.nan)))

    def pick_best(self) -> None:
        best = self.best()
        if best is not None:
            self._select(best)
            self.redraw()

    def figure(self) -> str:
        return FIGURE_LABELS[self.h_figure.value]

    def redraw(self) -> None:
        """The map and the chosen cell's figures, for the current design's marker."""
        r = self.result
        if r is None:
            return
        with self.ctx.lock:
            current = self.ctx.state.design
        cell = self.selected()
        stale = _other_changes(r.base, current, r.varied_keys())
        # what the picture depends on: redraw (and send) only when that changed
        marker = tuple(getattr(current, k) for k in r.varied_keys())
        view = (self._runs, self.figure(), cell, marker, tuple(stale))
        if view == self._view:
            return
        self._view = view
        fig = FIGURES[self.figure()]
        svg = study_heatmap_svg(r, self.figure(), current=current, width=460, height=380,
                                selected=cell, title=fig.label)  # fmt: skip
        self.h_map.content = map_html(r, self.figure(), svg, stale)
        idx = self.selected_index()
        assert idx is not None  # a result is shown
        self.h_cell_text.content = cell_html(r, idx, self.figure())
        self.h_apply.disabled = idx is None or not bool(r.valid[idx])

    def apply_cell(self) -> None:
        """Set the chosen cell's two keys on the live design (refused: a message, no change)."""
        r, idx = self.result, self.selected_index()
        if r is None or idx is None:
            return
        msg = lambda text: setattr(  # noqa: E731
            self.h_apply_msg, "content", error_html(text, "study-apply-error")
        )
        if not r.valid[idx]:
            msg(f"This cell is not a design: {r.reason[idx]}")
            return
        with self.ctx.lock:
            current = self.ctx.state.design
            changes = {k: float(r.values[k][idx]) for k in r.varied_keys()}
            before = {k: getattr(current, k) for k in changes}
        self.ctx.apply(lambda s: s.with_design_values("study", **changes), sync="all")
        error = self.ctx.state.messages.get("study")
        msg(error)
        if error is None:
            self.before = before
            self.h_undo.disabled = False

    def undo(self) -> None:
        if self.before is None:
            return
        before = self.before
        self.ctx.apply(lambda s: s.with_design_values("study", **before), sync="all")
        self.before = None
        self.h_undo.disabled = True

    # ---- random sample ----------------------------------------------------------------------
    def start_sample(self) -> None:
        """Sample designs with the two keys uniform within the ranges of the map's controls."""
        self.sample_job.start(
            self._prepare_sample, self._run_sample, self._sample_done, name="exoproto-sample"
        )

    def _prepare_sample(self) -> tuple:
        with self.ctx.lock:
            design = self.ctx.state.design
        bounds = {}
        for a in range(2):
            key = KEY_LABELS[self.h_key[a].value]
            lo, hi = float(self.h_lo[a].value), float(self.h_hi[a].value)
            bounds.update(study.parse_bounds({key: [lo, hi]}))
        if len(bounds) != 2:
            raise InputError("Key 2", KEY_LABELS[self.h_key[1].value], "a key other than key 1")
        values = study.sample_values(design, bounds, int(self.h_samples.value), seed=0)
        return design, values, self._tasks(design), tuple(bounds)

    def _run_sample(self, design: Design, values, tasks: study.Tasks, keys) -> study.StudyResult:
        size = len(next(iter(values.values())))
        kernel.warm_up(size * len(tasks))
        return study.run(
            design, values, tasks, ratings_nm(self.ctx.catalogue), varied=keys,
            map_chunks=self.sample_job.chunk_map(), chunk=max(1, math.ceil(size / 20)),
        )  # fmt: skip

    def _sample_done(self, sample: study.StudyResult) -> None:
        self.sample = sample
        self.redraw_pareto()

    def redraw_pareto(self) -> None:
        if self.sample is None:
            return
        x, y = PARETO_LABELS[self.h_px.value], PARETO_LABELS[self.h_py.value]
        n = int(self.sample.valid.sum())
        title = f"{n} random designs ({', '.join(self.sample.varied)})"
        svg = pareto_svg(self.sample, x, y, width=460, height=380, title=title)
        self.h_pareto.content = pareto_html(svg, x, y)

    # ---- the population ---------------------------------------------------------------------
    def start_population(self) -> None:
        self.pop_job.start(
            self._prepare_population, self._run_population, self._population_done,
            name="exoproto-population",
        )  # fmt: skip

    def _prepare_population(self) -> tuple:
        with self.ctx.lock:
            design = self.ctx.state.design
        tasks = self._tasks(design)
        return design, tasks, int(self.h_people.value), bool(self.h_retune.value)

    def _run_population(self, design: Design, tasks: study.Tasks, n: int, retune: bool) -> tuple:
        kernel.warm_up(n * len(tasks))
        bodies = population.sample_bodies(n, seed=0)
        ratings = ratings_nm(self.ctx.catalogue)
        pop = population.run(
            design, bodies, tasks, ratings, retune_d0=retune,
            map_chunks=self.pop_job.chunk_map(), chunk=max(1, math.ceil(n / 20)),
        )  # fmt: skip
        own = study.run(design, study.base_values(design, 1), tasks, ratings)
        return pop, own

    def _population_done(self, result: tuple) -> None:
        self.pop, own = result
        self.own_peaks_nmm = own.peak_balanced[0] * NMM_PER_NM
        self.redraw_population()

    def redraw_population(self) -> None:
        pop = self.pop
        if pop is None:
            return
        joint = HIST_JOINTS[self.h_hist_joint.value]
        col = int(joint[1])
        assert self.own_peaks_nmm is not None  # set with self.pop
        svg = population_histogram_svg(
            pop, joint, marker_nmm=float(self.own_peaks_nmm[col]), width=460, height=320,
            title=f"{len(pop.bodies)} people, springs {pop.to_json()['springs']}",
        )  # fmt: skip
        self.h_hist.content = f"<div data-testid='population-histogram'>{fit(svg)}</div>"
        self.h_pop_summary.content = population_words(pop, joint)

    # ---- life cycle -------------------------------------------------------------------------
    def busy(self) -> bool:
        return self.jobs.busy()

    def wait(self, timeout_s: float = 120.0) -> None:
        """Wait for a running study or population check to finish (tests, screenshots)."""
        self.jobs.wait(timeout_s)

    def update(self, u: Update) -> None:
        if u.design_changed and self.result is not None:
            self.redraw()

    def close(self) -> None:
        self.jobs.close()


def _label_of(figure: str) -> str:
    return next(lbl for lbl, k in FIGURE_LABELS.items() if k == figure)


def _other_changes(base: Design, current: Design, varied: list[str]) -> list[str]:
    """The design fields (besides the map's keys) in which ``current`` differs from ``base``."""
    return [
        f.name
        for f in dataclasses.fields(Design)
        if f.name not in varied and getattr(base, f.name) != getattr(current, f.name)
    ]
