"""Movements tab: Mov 1-3 (Table 3) at a chosen duration and time profile, or an uploaded
trajectory, played back at its real speed with uPlot charts over time of the torque against
gravity (holding, the paper's Figs. 12-16), after the springs, due to motion (inertial) and in
total (required), and the motors' duty over the movement (peak, RMS, speed)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np
import viser
from viser import uplot

from app.core.errors import TrajectoryError
from app.design.design import Design
from app.io.report import PAPER_MAXIMA_NMM, evaluate_movements, paper_figures, torques_csv
from app.io.tables import MAX_UPLOAD_BYTES
from app.io.trajectory import parse_trajectory_csv
from app.model.evaluate import Evaluation, evaluate
from app.studies.movements import DURATION_S, Movement, paper_movements, with_derivatives
from app.studies.sizing import MotorVerdict, motor_duty, motor_verdict, sample_durations
from app.ui.colours import A_HEX
from app.ui.handles import set_value
from app.ui.panels.files import send
from app.ui.readouts.common import NMM_PER_NM, y_axis_size
from app.ui.readouts.movements import duty_html, movement_error_html, movement_maxima_html
from app.ui.state import AppContext, Guard, Update

PLOT_JOINTS = (1, 2, 3, 4, 5)
PLOT_POINTS = 250  # samples drawn per chart (the model keeps every sample)
FPS = 25.0
PAPER_LABELS = {"mov1": "Mov 1", "mov2": "Mov 2", "mov3": "Mov 3"}
PROFILE_LABELS = {
    "Linear (the paper's ramps)": "linear",
    "Minimum-jerk (smooth, as people move)": "minimum-jerk",
}
DURATION_RANGE_S = (0.5, 10.0)
HOLDING_RGB, BALANCED_RGB, INERTIAL_RGB, REQUIRED_RGB = "#868e96", "#1971c2", "#f08c00", "#2f9e44"


def chart_series(j: int) -> tuple[uplot.Series, ...]:
    """The lines of joint ``j``'s chart, labelled in plain words with their unit (N·mm), then
    the marker of the sample shown ("now")."""
    sprung = j not in (2, 3)
    lines: list[uplot.Series] = [
        {"label": "t, s"},
        {
            "label": "gravity (holding still), N·mm" + ("" if sprung else " = motor"),
            "stroke": HOLDING_RGB,
            "width": 2,
        },
    ]
    if sprung:
        lines.append({"label": "after the springs, N·mm", "stroke": BALANCED_RGB, "width": 2})
    lines += [
        {"label": "motion (inertial), N·mm", "stroke": INERTIAL_RGB, "width": 1.5},
        {
            "label": "the motor must give (required), N·mm",
            "stroke": REQUIRED_RGB,
            "width": 2.5,
        },
        {
            "label": "now",
            "stroke": "#e03131",
            "width": 0,
            "points": {"show": True, "size": 9, "fill": "#e03131"},
        },
    ]
    return tuple(lines)


class Player:
    """Owns the movement controls, the charts and the playback thread."""

    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        gui = ctx.gui
        self._time_guard = Guard()  # set while playback moves the time slider
        self._listeners: list[Callable[[], None]] = []
        self.duration_s = DURATION_S
        self.profile = "linear"
        self.movements: dict[str, Movement] = self._paper_movements()
        self.name = "Mov 3"
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.h_select = gui.add_dropdown("Movement", tuple(self.movements), initial_value="Mov 3")
        self.h_select.on_update(lambda _: self._select(self.h_select.value))
        self.h_duration = gui.add_slider(
            "Duration, s",
            min=DURATION_RANGE_S[0],
            max=DURATION_RANGE_S[1],
            step=0.1,
            initial_value=DURATION_S,
            hint="How long Mov 1-3 take. The paper: 5 s, slow enough to leave out the inertia; "
            "a reach takes about 1 s.",
        )
        self.h_profile = gui.add_dropdown(
            "Speed profile",
            tuple(PROFILE_LABELS),
            initial_value=tuple(PROFILE_LABELS)[0],
            hint="Linear: constant speed (the paper). Minimum-jerk: starts and stops smoothly.",
        )
        self.h_duration.on_update(self._timing_cb)
        self.h_profile.on_update(self._timing_cb)
        up = gui.add_upload_button(
            "Upload trajectory (CSV)",
            icon=viser.Icon.UPLOAD,
            mime_type="text/csv",
            hint=f"Columns dtheta0..dtheta5 in degrees and t in s (comma, semicolon or tab); "
            f"at most {MAX_UPLOAD_BYTES // 2**20} MiB, about 1,000,000 rows",
        )
        up.on_upload(self._upload_cb)
        self.h_msg = gui.add_html("")
        buttons = gui.add_button_group("Playback", ("Play", "Pause", "Restart"))
        buttons.on_click(self._button_cb)
        self.h_time = gui.add_slider("Time, s", min=0.0, max=5.0, step=0.01, initial_value=0.0)
        self.h_time.on_update(self._time_cb)
        self.h_maxima = gui.add_html("")
        b = gui.add_button("Download movement torques (CSV)", icon=viser.Icon.DOWNLOAD)
        b.on_click(lambda e: send(e, f"exoproto-{self.name}-torques.csv", self.csv_bytes()))
        self.h_plots: list[viser.GuiUplotHandle] = []
        self._series: list[tuple[uplot.Series, ...]] = []  # per chart, without design A's line
        self._a_figures: tuple[Design, dict[str, float]] | None = None  # A's Sect. 4.3 figures
        self.ev_a: Evaluation | None = None
        for j in PLOT_JOINTS:
            series = chart_series(j)
            self._series.append(series)
            empty = tuple(np.zeros(2) for _ in series)
            self.h_plots.append(
                gui.add_uplot(
                    data=empty,
                    series=series,
                    title=f"R{j} torque over time, N·mm",
                    scales={"x": {"time": False}},
                    axes=({}, {"size": 60}),  # room for "-6,000": the default clips the sign
                    aspect=2.2,
                    legend={"show": True},
                )
            )
        self.h_duty = gui.add_html("")  # below the charts
        self._index = 0
        self._select(self.name)

    # ---- selection and evaluation ---------------------------------------------------------
    def _select(self, name: str) -> None:
        with self.ctx.lock:
            self.pause()
            self.name = name
            self._evaluate()
            self.h_time.max = float(self.movement.t_s[-1]) or 0.01
            set_value(self.h_time, 0.0)

    def _paper_movements(self) -> dict[str, Movement]:
        return {
            PAPER_LABELS[k]: m
            for k, m in paper_movements(
                duration_s=self.duration_s, profile_kind=self.profile
            ).items()
        }

    def set_timing(self, duration_s: float, profile: str) -> None:
        """Re-time Mov 1-3 (``profile`` in movements.PROFILES); uploads keep their own time."""
        with self.ctx.lock:
            self.pause()
            self.duration_s, self.profile = float(duration_s), profile
            self.movements.update(self._paper_movements())
            self._select(self.name)

    def _timing_cb(self, _event) -> None:
        self.set_timing(float(self.h_duration.value), PROFILE_LABELS[self.h_profile.value])

    @property
    def movement(self) -> Movement:
        return self.movements[self.name]

    def _evaluate(self) -> None:
        design, design_a = self.ctx.state.design, self.ctx.state.design_a
        m = self.movement
        motion = (m.velocity_rad_s, m.acceleration_rad_s2)
        self.ev: Evaluation = evaluate(design, m.dtheta_rad, *motion)
        self.ev_a = None if design_a is None else evaluate(design_a, m.dtheta_rad, *motion)
        n = len(self.movement)
        self._plot_idx = np.unique(np.linspace(0, n - 1, min(n, PLOT_POINTS)).round().astype(int))
        paper = self.ctx.paper_evaluations()  # Mov 1-3, for the paper's figures
        self.h_maxima.content = movement_maxima_html(
            self.ev, paper_figures(paper), PAPER_MAXIMA_NMM, self.name, self._figures_a(design_a)
        )
        self.h_duty.content = self.duty_html()
        self._draw_plots()

    def _figures_a(self, design_a: Design | None) -> dict[str, float] | None:
        """The figures of Sect. 4.3 over Mov 1-3 for design A (kept per A: A does not change
        while B does), or None without an A."""
        if design_a is None:
            return None
        if self._a_figures is None or self._a_figures[0] != design_a:
            self._a_figures = (design_a, paper_figures(evaluate_movements(design_a)))
        return self._a_figures[1]

    def verdict(self) -> MotorVerdict:
        """The one motor verdict (app.studies.sizing.motor_verdict) of the design over Mov 1-3
        at this tab's duration and profile: the motors the duty below is read against."""
        return motor_verdict(self.ctx.state.design, self.duration_s, self.profile)

    def duty_html(self) -> str:
        """The verdict's motors' duty over the selected movement at its speed."""
        m = self.movement
        verdict = self.verdict()
        if m.velocity_rad_s is None:
            return duty_html(None, self.name, "no time column: held still, pose by pose", verdict)
        duty = motor_duty(
            self.ev.required, m.velocity_rad_s, sample_durations(m.t_s), verdict.actuators()
        )
        timing = f"{float(m.t_s[-1] - m.t_s[0]):g} s"
        if self.name in PAPER_LABELS.values():
            timing += f", {self.profile}"
        return duty_html(duty, self.name, timing, verdict, self.ctx.catalogue.stand_in)

    def update(self, u: Update) -> None:
        if u.design_changed or u.a_changed:
            self._evaluate()

    def close(self) -> None:
        self.stop()

    def add_movement(self, mov: Movement) -> None:
        with self.ctx.lock:
            label = f"Upload: {mov.name}"
            self.movements[label] = mov
            self.h_select.options = tuple(self.movements)
            set_value(self.h_select, label)  # fires _select
            for cb in self._listeners:
                cb()

    def on_movements_changed(self, cb: Callable[[], None]) -> None:
        """Call ``cb`` (under the lock) when a movement was added (an upload)."""
        self._listeners.append(cb)

    def play_movement(self, name: str) -> None:
        """Select movement ``name`` and play it from its start."""
        with self.ctx.lock:
            if self.h_select.value != name:
                set_value(self.h_select, name)  # fires _select
            self.pause()
            self._set_time(0.0)
            self.show_index(0)
        self.play()

    def torques_csv(self) -> str:
        with self.ctx.lock:
            return torques_csv(self.movement.dtheta_deg, self.movement.t_s, self.ev)

    def csv_bytes(self) -> bytes:
        return self.torques_csv().encode()

    def upload(self, name: str, content: bytes) -> str | None:
        """Parse a trajectory upload and select it; returns an error text, or None."""
        try:
            mov = parse_trajectory_csv(
                content, self.ctx.state.design, name=name, max_bytes=MAX_UPLOAD_BYTES
            )
            mov = with_derivatives(mov)  # speed and acceleration from its t column, if any
        except TrajectoryError as exc:
            return f"{name}: {exc}"
        self.add_movement(mov)
        return None

    # ---- drawing --------------------------------------------------------------------------
    def _draw_plots(self) -> None:
        idx = self._plot_idx
        t = self.movement.t_s[idx]
        now = np.full(t.shape, np.nan)
        k = int(np.searchsorted(idx, self._index).clip(0, len(idx) - 1))
        for h, j, base in zip(self.h_plots, PLOT_JOINTS, self._series, strict=True):
            hold = self.ev.holding[idx, j] * NMM_PER_NM
            bal = self.ev.balanced[idx, j] * NMM_PER_NM
            inertial = self.ev.inertial[idx, j] * NMM_PER_NM
            req = self.ev.required[idx, j] * NMM_PER_NM
            marker = now.copy()
            marker[k] = req[k]
            lines = [hold] if j in (2, 3) else [hold, bal]
            lines += [inertial, req]
            series: list[uplot.Series] = list(base)
            if self.ev_a is not None:  # design A, dashed in A's colour, before the marker
                lines.append(self.ev_a.required[idx, j] * NMM_PER_NM)
                series.insert(
                    -1,
                    {
                        "label": "A: the motor must give, N·mm",
                        "stroke": A_HEX,
                        "width": 1.5,
                        "dash": (6, 4),
                    },
                )
            # uPlot's autoscale turns NaN (the marker's gaps) into an empty chart: fix the range.
            lo = float(min(x.min() for x in lines))
            hi = float(max(x.max() for x in lines))
            pad = max(0.05 * (hi - lo), 1.0)
            scales: dict[str, uplot.Scale] = {
                "x": {"time": False},
                "y": {"auto": False, "range": (lo - pad, hi + pad)},
            }
            if h.scales != scales:
                h.scales = scales
            # room for the labels: "-6,000" needs more than uPlot's default, "-12,000" more
            axes: tuple[uplot.Axis, ...] = (
                {},
                {"size": y_axis_size((lo - pad, hi + pad), least_px=60)},
            )
            if tuple(h.axes or ()) != axes:
                h.axes = axes
            if tuple(h.series) != tuple(series):
                h.series = tuple(series)
            h.data = (t, *lines, marker)

    def show_index(self, i: int) -> None:
        """Put the scene, readouts and chart markers at sample ``i`` of the movement."""
        m = self.movement
        self._index = i = int(np.clip(i, 0, len(m) - 1))
        pose = m.dtheta_deg[i]
        v = None if m.velocity_deg_s is None else m.velocity_deg_s[i]
        a = None if m.acceleration_deg_s2 is None else m.acceleration_deg_s2[i]
        self.ctx.apply(lambda s: s.with_pose(pose, v, a), sync="joints")
        self._draw_plots()

    # ---- callbacks ------------------------------------------------------------------------
    def _time_cb(self, _event) -> None:
        if self._time_guard:
            return
        t = float(self.h_time.value)
        self.show_index(int(np.searchsorted(self.movement.t_s, t - 1e-9)))

    def _button_cb(self, event) -> None:
        label = event.target.value
        if label == "Play":
            self.play()
        elif label == "Pause":
            self.pause()
        else:
            self.pause()
            self._set_time(0.0)
            self.show_index(0)

    def _upload_cb(self, event) -> None:
        f = event.target.value
        error = self.upload(f.name.rsplit(".", 1)[0], f.content)
        self.h_msg.content = movement_error_html(error)

    def _set_time(self, t: float) -> None:
        with self._time_guard:
            set_value(self.h_time, float(t))

    # ---- playback thread ------------------------------------------------------------------
    def play(self) -> None:
        th = self._thread
        if th is not None and th.is_alive():
            if not self._stop.is_set():
                return  # already playing
            th.join(timeout=2.0)  # a paused thread finishing its last frame
        if self._index >= len(self.movement) - 1:
            self._index = 0
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="exoproto-playback", daemon=True)
        self._thread.start()

    def pause(self) -> None:
        """Stop playback. Never waits: callers may hold the app lock the thread needs; the
        thread checks the stop flag under that lock before every frame."""
        self._stop.set()

    def stop(self) -> None:
        """Stop playback and wait for the thread (for shutdown; do not hold the app lock)."""
        self.pause()
        th = self._thread
        if th is not None and th is not threading.current_thread():
            th.join(timeout=2.0)

    @property
    def playing(self) -> bool:
        return self._thread is not None and self._thread.is_alive() and not self._stop.is_set()

    def _run(self) -> None:
        t_mov = self.movement.t_s
        start_wall = time.perf_counter() - float(t_mov[self._index] - t_mov[0])
        while not self._stop.is_set():
            t = t_mov[0] + (time.perf_counter() - start_wall)
            i = int(np.searchsorted(t_mov, t))
            last = i >= len(t_mov) - 1
            with self.ctx.lock:
                if self._stop.is_set():
                    break
                self.show_index(len(t_mov) - 1 if last else i)
                self._set_time(float(t_mov[self._index]))
            if last:
                break
            self._stop.wait(1.0 / FPS)
