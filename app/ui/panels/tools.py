"""Design tools tab: the spring optimiser (apply / undo) and motor sizing.

The optimiser is the CLI's (app.studies.spring_optimiser.optimise, the same defaults: catalogue
parts within the installation rules; idealised springs only when picked, and then labelled so),
and its result is judged as the CLI judges it (app.io.optimiser.optimiser_summary)."""

from __future__ import annotations

import numpy as np
import viser
from viser import uplot

from app.core.errors import ExoProtoError
from app.design.design import Design
from app.io.optimiser import optimiser_summary
from app.io.spring_table import verdict_words
from app.io.trajectory import task_poses
from app.model.evaluate import evaluate
from app.model.springs import stiffness_n_per_mm
from app.studies.movements import paper_movements
from app.studies.sizing import motor_verdict
from app.studies.spring_optimiser import SpringOptimisation, optimise
from app.ui.jobs import Jobs
from app.ui.readouts.common import NMM_PER_NM, y_axis_size
from app.ui.readouts.tools import (
    optimiser_error_html,
    optimiser_result_html,
    sizing_html,
    wearer_result_html,
)
from app.ui.state import AppContext, Update

# what the optimiser sets: every spring's mounting, free length, rate, part and adjuster
SPRING_KEYS = tuple(f"{k}{n}" for n in "145" for k in ("b", "c", "d0", "k", "part", "cable"))
TASKS = {"Mov 1-3 (Table 3)": "movements", "Workspace (wearable poses)": "workspace"}
OBJECTIVES = {"Worst case (peak)": "max", "Average (RMS)": "rms"}
# the CLI's default first (catalogue parts); idealised only when picked (the CLI's --ideal)
KINDS = {
    "Catalogue parts (installation rules)": "parts",
    "Idealised springs (b, c, d0, k)": "ideal",
}
# what the springs are chosen for: the device's motors (the default) or the wearer's shoulder
# (app.studies.wearer_design, the CLI's --for wearer --task; catalogue parts only)
FOR = {"The device (motor torque)": "device", "The wearer (shoulder relief)": "wearer"}
WEARER_WORKSPACE_POSES = 200  # the CLI's --poses default for --task workspace


def _wearer_tasks() -> tuple[str, ...]:
    from app.io.tasks import task_names

    return (*task_names(), "workspace")


class DesignTools:
    """Builds its controls in the current GUI container; runs the optimiser off the lock."""

    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        gui = ctx.gui
        self.result: SpringOptimisation | None = None
        self.wearer_result = None  # app.studies.wearer_design.WearerDesign of a wearer run
        self.before: Design | None = None  # the design "undo" returns to
        self.jobs = Jobs()
        with gui.add_folder("Spring optimiser"):
            gui.add_markdown(
                "Chooses the three springs to minimise the motor torque left at R1, R4, R5, "
                "as `optimize-springs` does: by default a catalogue part, its adjuster and "
                "b, c of each, within the installation rules (Springs tab), ranked by the worst "
                "case over the stock tolerances; idealised springs (b, c, d0, k, no part) only "
                "when picked."
            )
            self.h_for = gui.add_dropdown("Design for", tuple(FOR), initial_value=tuple(FOR)[0])
            self.h_kind = gui.add_dropdown(
                "Spring type", tuple(KINDS), initial_value=tuple(KINDS)[0]
            )
            self.h_wearer_task = gui.add_dropdown(
                "Wearer task", _wearer_tasks(), initial_value=_wearer_tasks()[0], visible=False
            )

            @self.h_for.on_update
            def _(_event) -> None:
                wearer = FOR[self.h_for.value] == "wearer"
                self.h_wearer_task.visible = wearer
                self.h_tasks.visible = self.h_kind.visible = not wearer

            self.h_tasks = gui.add_dropdown("Task set", tuple(TASKS), initial_value=tuple(TASKS)[0])
            self.h_obj = gui.add_dropdown(
                "Objective", tuple(OBJECTIVES), initial_value=tuple(OBJECTIVES)[0]
            )
            self.h_run = gui.add_button("Optimise springs", icon=viser.Icon.ADJUSTMENTS)
            self.h_run.on_click(lambda _: self.start())
            self.h_progress = gui.add_progress_bar(0.0, visible=False, animated=True)
            self.h_result = gui.add_html('<div data-testid="optimiser-result"></div>')
            self.job = self.jobs.add(
                self.h_run, self.h_progress, self._show_error, errors=(ValueError, ExoProtoError)
            )
            self.h_apply = gui.add_button(
                "Apply optimised springs", disabled=True, icon=viser.Icon.CHECK
            )
            self.h_apply.on_click(lambda _: self.apply())
            self.h_undo = gui.add_button("Undo", disabled=True, icon=viser.Icon.ARROW_BACK_UP)
            self.h_undo.on_click(lambda _: self.undo())
            self.h_plots = []
            for j in (1, 4, 5):
                series: tuple[uplot.Series, ...] = (
                    {"label": "t, s"},
                    {"label": f"R{j} holding, N·mm", "stroke": "#adb5bd", "width": 1.5},
                    {"label": "current springs", "stroke": "#1971c2", "width": 2},
                    {"label": "optimised", "stroke": "#2f9e44", "width": 2},
                )
                self.h_plots.append(
                    gui.add_uplot(
                        data=tuple(np.zeros(2) for _ in series),
                        series=series,
                        title=f"R{j} motor torque on Mov 3, N·mm",
                        scales={"x": {"time": False}},
                        aspect=2.2,
                        visible=False,
                    )
                )
        with gui.add_folder("Motor sizing"):
            self.h_sizing = gui.add_html("")
        self.refresh_sizing()

    # ---- optimiser ------------------------------------------------------------------------
    def start(self) -> None:
        self.job.start(lambda: (), self._run, self._done, name="exoproto-optimiser")

    def _show_error(self, error: str | None) -> None:
        if error:  # (the last result stays while the optimiser runs again)
            self.h_result.content = optimiser_error_html(error)

    def _run(self) -> tuple:
        with self.ctx.lock:
            design = self.ctx.state.design
        if FOR[self.h_for.value] == "wearer":
            return self._run_wearer(design)
        tasks = task_poses(design, TASKS[self.h_tasks.value])
        objective = OBJECTIVES[self.h_obj.value]
        result = optimise(
            design,
            tasks,
            objective,
            ideal=KINDS[self.h_kind.value] == "ideal",
            progress=lambda _what, fraction: self.job.progress(fraction),
        )
        # judged as the CLI judges its written file: a fresh evaluation, not the optimiser's
        summary = optimiser_summary(design, result.design, tasks, objective)
        return design, result, tasks, summary

    def _run_wearer(self, design: Design) -> tuple:
        from app.io.tasks import wearer_task
        from app.studies.wearer_design import optimise_for_wearer

        name, dth, shares = wearer_task(design, self.h_wearer_task.value, WEARER_WORKSPACE_POSES)
        result = optimise_for_wearer(
            design,
            dth,
            shares,
            objective=OBJECTIVES[self.h_obj.value],
            progress=lambda _what, fraction: self.job.progress(fraction),
        )
        return ("wearer", name, len(dth), result)

    def _done(self, out: tuple) -> None:
        if out[0] == "wearer":
            _, name, n, wd = out
            self.wearer_result = wd
            self.result = SpringOptimisation(wd.design, "wearer", "parts", None)  # type: ignore[arg-type]
            self.h_result.content = wearer_result_html(wd, name, n)
            self.h_apply.disabled = False
            for h in self.h_plots:
                h.visible = False
            return
        design, result, tasks, summary = out
        self.result = result
        self.h_result.content = self._result_html(design, result, summary, len(tasks))
        self.h_apply.disabled = False
        self._plot(design, result.design, result.idealised)

    def _result_html(
        self, design: Design, result: SpringOptimisation, summary: dict, n_tasks: int
    ) -> str:
        label = "peak" if result.objective == "max" else "RMS"
        k_now = stiffness_n_per_mm(design)
        rows, notes = [], []
        for n, s in enumerate(summary["springs"]):
            joint = s["joint"]
            b0, c0, d00, _ = design.spring(joint)
            check = s["check"]
            rows.append(
                {
                    "joint": joint,
                    "b": (b0, s["b_mm"]),
                    "c": (c0, s["c_mm"]),
                    "d0": (d00, s["d0_mm"]),
                    "k": (k_now[n], s["k_n_per_mm"]),
                    "motor": (s["before_nmm"], s["after_nmm"]),
                    "part": s["part"],
                    "cable": s["cable_mm"],
                    "verdict": check["verdict"],
                    "outcome": check["outcome"],
                    "words": verdict_words(check),
                }
            )
            if s["after_nmm"] > s["before_nmm"]:
                what = "idealised spring" if result.idealised else "spring within the rules"
                notes.append(
                    f"{joint}: no {what} does better than the current one "
                    f"({s['after_nmm']:.0f} against {s['before_nmm']:.0f} N·mm): the result is "
                    "the best one found, not an improvement."
                )
        return optimiser_result_html(rows, label, n_tasks, result.idealised, notes)

    def _plot(self, current: Design, optimised: Design, idealised: bool) -> None:
        mov = paper_movements()["mov3"]
        idx = np.linspace(0, len(mov) - 1, 200).round().astype(int)
        ev0 = evaluate(current, mov.dtheta_rad[idx])
        ev1 = evaluate(optimised, mov.dtheta_rad[idx])
        for h, j in zip(self.h_plots, (1, 4, 5), strict=True):
            lines = (
                ev0.holding[:, j] * NMM_PER_NM,
                ev0.balanced[:, j] * NMM_PER_NM,
                ev1.balanced[:, j] * NMM_PER_NM,
            )
            # a y axis wide enough for the labels ("-2,000": the default clips the sign)
            axes: tuple[uplot.Axis, ...] = ({}, {"size": y_axis_size(np.concatenate(lines))})
            if h.axes != axes:
                h.axes = axes
            h.data = (mov.t_s[idx], *lines)
            name = "optimised, idealised" if idealised else "optimised, parts"
            if h.series[3]["label"] != name:
                h.series = (*h.series[:3], {**h.series[3], "label": name})
            h.visible = True

    def apply(self) -> None:
        if self.result is None:
            return
        opt = self.result.design
        with self.ctx.lock:
            self.before = self.ctx.state.design
            changes = {k: getattr(opt, k) for k in SPRING_KEYS}
        self.ctx.apply(lambda s: s.with_design_values("springs", **changes), sync="all")
        self.h_undo.disabled = False
        self.h_apply.disabled = True

    def undo(self) -> None:
        if self.before is None:
            return
        before = self.before
        changes = {k: getattr(before, k) for k in SPRING_KEYS}
        self.ctx.apply(lambda s: s.with_design_values("springs", **changes), sync="all")
        self.before = None
        self.h_undo.disabled = True
        self.h_apply.disabled = self.result is None

    # ---- sizing ---------------------------------------------------------------------------
    def refresh_sizing(self) -> None:
        verdict = motor_verdict(self.ctx.state.design)  # the one verdict (app.studies.sizing)
        self.h_sizing.content = sizing_html(verdict, self.ctx.catalogue.stand_in)

    def update(self, u: Update) -> None:
        if u.design_changed:
            self.refresh_sizing()

    def wait(self, timeout_s: float = 120.0) -> None:
        """Wait for a running optimisation to finish (tests)."""
        self.jobs.wait(timeout_s)

    def close(self) -> None:
        self.jobs.close()
