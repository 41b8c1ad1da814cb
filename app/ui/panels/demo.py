"""Demo mode: for visitors and clinicians. A switch (or ``?demo=1`` in the page's address) hides
the technical tabs and tables and answers the clinician's three questions in plain words, each
with one figure (the shoulder, the elbow, the cuffs' comfort; app.wearer's numbers), then a
body-size picker and the movements as big buttons, each with one line on what it does to the
arm; the hand gizmo, the load rings and the cuffs stay in the scene, their technical labels go.

The mode belongs to each page (its view), not to the shared design: every page has its own
switch, figures and lines (``DemoView``, built in the page's own GUI inside the shared folder),
hides the technical blocks for itself alone with a style sheet in an element only it receives
(viser has no per-page visibility of a shared element); the scene's technical labels go for
that page through its own overlay parts (the app's ``on_toggle``: each page part with
``show_technical``, app/ui/panels/load.py and wearer.py, shadows the shared labels with hidden
ones of its own of the same names). ``?demo=1`` is
read by the page itself: a tiny script in an HTML element (an image's error handler, since
viser inserts HTML without running ``<script>``) ticks that page's switch once when the page
opens.

Below the movements, one sentence on overhead work (the shoulder's relief over the task library's
overhead tasks, app.wearer.tasks, springs alone) with a picture of the poses where the device
gets in the way (the shoulder relief map, app/ui/panels/relief.py, worked out in the background):
the sentence is shared by the pages and made once per design.
"""

from __future__ import annotations

import dataclasses
import functools
import threading
from collections.abc import Callable

import numpy as np
import viser

from app.core.errors import ExoProtoError
from app.design.design import Design
from app.design.kinematics import forward, theta_rad
from app.io.report_wearer import ELASTIC_SAMPLES
from app.ui.handles import set_value
from app.ui.panels.body import PRESET_BY_LABEL, apply_preset, preset_label
from app.ui.panels.movements import Player
from app.ui.panels.relief import ReliefMaps
from app.ui.readouts.common import SCROLLBAR_PX
from app.ui.readouts.demo import (
    WearerFigures,
    demo_figures,
    movement_html,
    movement_line,
    movement_words,
    movements_title,
)
from app.ui.readouts.relief import hinder_picture, hinder_where, overhead_sentence
from app.ui.state import AppContext, Guard, Page, PrototypeState, Update
from app.wearer import Poses, anatomy, cuffs, tasks, wearer_report

SWITCH_LABEL = "Demo mode"
Overhead = tuple[float | None, dict[int, float | None]]  # overhead_relief_pct's (mean, heights)
OVERHEAD_TASKS = ("overhead_90", "overhead_120", "overhead_150")  # app.wearer.tasks, equal time
# the figures keep clear of the panel's scrollbar (drawn over the panel's right edge)
DEMO_LAYOUT_CSS = (
    f'<style>[data-testid="demo-figures"]{{padding-right:{SCROLLBAR_PX}px;'
    "box-sizing:border-box}</style>"
)

# Ticks the demo switch once per page when the address has ?demo=1 (demo=0 unticks it).
URL_HOOK_HTML = (
    '<img alt="" style="display:none" src="data:image/gif;base64,AA==" onerror="'
    "(function(){var q=new URLSearchParams(location.search).get('demo');"
    "if(q===null||window.__exoDemoUrl)return;window.__exoDemoUrl=1;var n=0;"
    "var t=setInterval(function(){n++;var l=[].slice.call(document.querySelectorAll('label'))"
    ".find(function(e){return e.textContent.trim()==='" + SWITCH_LABEL + "';});"
    "var i=l&&document.getElementById(l.htmlFor);"
    "if(i){clearInterval(t);if(i.checked!==(q==='1'))i.click();}if(n>100)clearInterval(t);"
    '},100);})()">'
)


class DemoPanel:
    """The shared part, built at the top of the panel in ``box``: what every page's demo
    shares (the wearer's figures over a movement, cached per design; each movement's line).
    ``attach`` gives a page its own switch and figures. ``on_toggle(page, on)`` is the app's
    part of the switch (narrow that page's panel, move its camera); ``hide_css`` is the style
    sheet that hides the technical blocks, applied to a page while its demo is on (the app's
    ``on_toggle`` also hides the scene's technical labels for that page)."""

    def __init__(
        self,
        ctx: AppContext,
        player: Player,
        box: viser.GuiFolderHandle,
        on_toggle: Callable[[Page, bool], None],
        hide_css: str,
        relief: ReliefMaps | None = None,
    ):
        self.ctx = ctx
        self.player = player
        self.box = box
        self.hide_css = hide_css
        self._on_toggle = on_toggle
        self._movement_cache: tuple[tuple, WearerFigures] | None = None
        self._pose_cache: tuple[tuple, WearerFigures] | None = None
        self._last: tuple[tuple, WearerFigures] | None = None  # the figures computed last
        self._wanted = threading.Event()  # the worker is asked for the state shown
        self._worker: threading.Thread | None = None
        self._muscle_loader: threading.Thread | None = None
        self._closed = False
        self._html_memo: tuple[object, WearerFigures, str] | None = None
        self._lines: dict[str, str] = {}  # movement -> its line (from the design it first met)
        self.cuff_set = cuffs.Cuffs()  # the Wearer tab's cuffs (its defaults)
        self.views: list[DemoView] = []
        player.on_movements_changed(self._movements_changed)
        self.relief = relief
        self._overhead: tuple[tuple, str] | None = None  # (design, cuffs, map known?) -> text
        self._overhead_pct_cache: tuple[tuple, tuple[bool, Overhead | None]] | None = None
        if relief is not None:
            relief.on_ready(self._relief_ready)

    def attach(self, page: Page) -> DemoView:
        view = DemoView(self, page)
        self.views.append(view)
        return view

    def _movements_changed(self) -> None:
        for view in self.views:
            view.add_buttons()

    def toggled(self, page: Page, on: bool) -> None:
        self._on_toggle(page, on)

    def update(self, u: Update) -> None:
        pass  # each page's DemoView draws its own figures

    def _key(self, s: PrototypeState) -> tuple:
        """What the figures depend on: the movement being played, else the pose shown (and
        whether the muscle model is loaded yet)."""
        ready = muscles_ready()
        if self.player.playing:
            return ("movement", s.design, self.player.name, self.player.duration_s,
                    self.player.profile, ready)  # fmt: skip
        return ("pose", s.design, tuple(s.dtheta_deg), ready)

    def figures(self) -> WearerFigures:
        """The wearer's numbers demo mode shows (app.wearer, the Wearer tab's cuffs), computed
        now: over the movement being played (cached per design and movement: the mean relief,
        the highest cuff pressure), else at the pose shown (cached per design and pose: every
        page in demo mode draws the same figures)."""
        s = self.ctx.state
        key = self._key(s)
        if key[0] == "movement":
            if self._movement_cache is None or self._movement_cache[0] != key:
                name = self.player.name
                figs = wearer_figures(
                    s.design, self.player.movement.dtheta_rad, self.cuff_set, name, key[-1]
                )
                self._movement_cache = (key, figs)
                if figs_need_model(figs):
                    self._load_muscles()
            figs = self._movement_cache[1]
        else:
            if self._pose_cache is None or self._pose_cache[0] != key:
                x = np.radians(s.dtheta_deg)[None]
                self._pose_cache = (key, wearer_figures(s.design, x, self.cuff_set, None, key[-1]))
            if figs_need_model(self._pose_cache[1]):
                self._load_muscles()
            figs = self._pose_cache[1]
        self._last = (key, figs)
        return figs

    def latest(self) -> WearerFigures:
        """The figures of the state shown if they are computed, else the last ones computed
        while a worker computes the new ones (at a pose they take about as long as a slider
        event's whole work ten times over: on the update path they would hold every change, on
        every page, back), then redraws every page in demo mode."""
        if self._last is None:
            return self.figures()
        if self._last[0] != self._key(self.ctx.state):
            if self._worker is None:
                self._worker = threading.Thread(target=self._work, daemon=True, name="exo-demo")
                self._worker.start()
            self._wanted.set()
        return self._last[1]

    def _load_muscles(self) -> None:
        """Load the muscle model once, off the update path (a few seconds), then ask the
        worker for figures with the muscles in."""
        if self._muscle_loader is not None:
            return

        def load() -> None:
            from app.wearer.muscles import model

            try:
                model.load()
            except ExoProtoError:
                return  # the figure stays out; the Wearer tab says why
            self._wanted.set()
            if self._worker is None:
                self._worker = threading.Thread(target=self._work, daemon=True, name="exo-demo")
                self._worker.start()

        self._muscle_loader = threading.Thread(target=load, daemon=True, name="exo-muscles")
        self._muscle_loader.start()

    def figures_html(self, ev, wearer: WearerFigures) -> str:
        """``demo_figures`` of ``ev`` and ``wearer``, made once for every page it is drawn on
        (the pages of one update get the same evaluation object; the memo holds it, so its id
        is not reused)."""
        memo = self._html_memo
        if memo is None or memo[0] is not ev or memo[1] is not wearer:
            memo = (ev, wearer, demo_figures(ev, self.ctx.catalogue, wearer))
            self._html_memo = memo
        return memo[2]

    def _work(self) -> None:
        while True:
            self._wanted.wait()
            self._wanted.clear()
            if self._closed:
                return
            try:
                self.figures()
            except ExoProtoError:
                continue  # the pose's readouts say what is wrong; the figures stay
            with self.ctx.lock:
                shown = [view for view in self.views if view.on]
                ev = self.ctx.state.evaluation() if shown else None
                for view in shown:
                    view.draw(ev, self.latest())

    def _relief_ready(self) -> None:
        for view in self.views:
            if view.on:
                view.draw_overhead()

    def _overhead_pct(self, d: Design) -> tuple[bool, Overhead | None]:
        """(reached, (overall %, {height: %}) or None) of overhead_relief_pct, once per design
        and cuffs; not reached: the design's ranges miss an overhead posture."""
        key = (d, repr(self.cuff_set))
        if self._overhead_pct_cache is None or self._overhead_pct_cache[0] != key:
            try:
                found: tuple[bool, Overhead | None] = (True, overhead_relief_pct(d, self.cuff_set))
            except ExoProtoError:
                found = (False, None)
            self._overhead_pct_cache = (key, found)
        return self._overhead_pct_cache[1]

    def overhead_html(self) -> str:
        """The sentence on overhead work for the current design (cached per design and
        whether its relief map is known yet; the map's job is started here); "" without a map
        source or when the design cannot reach the overhead postures."""
        if self.relief is None:
            return ""
        d = self.ctx.state.design
        m = self.relief.current()
        key = (d, repr(self.cuff_set), m is not None)
        if self._overhead is None or self._overhead[0] != key:
            reached, found = self._overhead_pct(d)
            if not reached or found is None:
                text = ""
            elif m is None:
                text = overhead_sentence(found[0], found[1], None)
            else:
                hinders = m.classes == "hinders"
                s_m = forward(d, theta_rad(d, np.zeros((1, 6)))).S[0]
                picture = hinder_picture(m.Q_m, hinders, s_m)
                a = anatomy.angles(d, m.dtheta_rad)
                where = hinder_where(a.humeral_elevation_deg, a.elbow_flexion_deg, hinders)
                text = overhead_sentence(
                    found[0], found[1], picture, int(hinders.sum()), len(m), where
                )
            self._overhead = (key, text)
        if m is None:
            self.relief.request()
        return self._overhead[1]

    def line(self, name: str) -> str:
        """The line under movement ``name``'s button (``describe``), computed once per movement
        for every page."""
        if name not in self._lines:
            movement = self.player.movements[name]
            self._lines[name] = describe(self.ctx.state.design, movement.dtheta_rad)
        return self._lines[name]

    def close(self) -> None:
        self._closed = True
        self._wanted.set()


class DemoView:
    """One page's demo: its switch, figures, body-size picker and movement buttons, in the
    page's own GUI inside the shared folder; off when the page opens."""

    def __init__(self, panel: DemoPanel, page: Page):
        self.panel = panel
        self.page = page
        self._guard = Guard()
        self._on = False
        ctx = panel.ctx
        gui = page.gui
        with panel.box:
            self.h_hook = gui.add_html(URL_HOOK_HTML)
            self.h_switch = gui.add_checkbox(
                SWITCH_LABEL,
                initial_value=False,
                hint="Large plain figures for visitors; hides the technical tabs on this page "
                "(also ?demo=1)",
            )
            self.h_switch.on_update(self._switch_cb)
            self.h_figures = gui.add_html("", visible=False)
            self.h_preset = gui.add_dropdown(
                "Body size",
                ("Custom", *PRESET_BY_LABEL),
                initial_value=preset_label(ctx.state),
                visible=False,
            )
            self.h_preset.on_update(self._preset_cb)
            self.h_moves = gui.add_html(movements_title(), visible=False)
            self._buttons: dict[str, viser.GuiButtonHandle] = {}
            self._lines: dict[str, viser.GuiHtmlHandle] = {}
            self.h_buttons = gui.add_folder("Movements", expand_by_default=True, visible=False)
            # below the movements: the controls above stay within a small window unscrolled
            self.h_overhead = gui.add_html("", visible=False)
        self.add_buttons()

    @property
    def on(self) -> bool:
        return self._on

    def add_buttons(self) -> None:
        with self.h_buttons:
            for name in self.panel.player.movements:
                if name in self._buttons:
                    continue
                b = self.page.gui.add_button(movement_words(name), icon=viser.Icon.PLAYER_PLAY)
                b.on_click(self._play(name))
                self._buttons[name] = b
                line = movement_html(name, self.panel.line(name))
                self._lines[name] = self.page.gui.add_html(line)

    def _play(self, name: str) -> Callable[[viser.GuiEvent], None]:
        """A button's callback: play movement ``name``."""
        return lambda _e: self.panel.player.play_movement(name)

    def _switch_cb(self, _event: viser.GuiEvent) -> None:
        if self._guard:
            return
        with self.panel.ctx.lock:
            self.show(bool(self.h_switch.value))

    def show(self, on: bool) -> None:
        """This page's demo view on or off, its switch too (call under the lock)."""
        self._on = on
        if self.h_switch.value != on:
            with self._guard:
                set_value(self.h_switch, on)
        self.panel.toggled(self.page, on)
        for h in (self.h_figures, self.h_overhead, self.h_preset, self.h_moves, self.h_buttons):
            h.visible = on
        if on:  # the figures of the state shown, at once
            self.draw(self.panel.ctx.state.evaluation(), self.panel.figures())

    def ready(self, marker_html: str) -> None:
        """Add ``marker_html`` (the page's ready signal) to the page's own address hook, once
        every part of the page is built (one element fewer than a marker of its own)."""
        self.h_hook.content = URL_HOOK_HTML + marker_html

    def _preset_cb(self, _event: viser.GuiEvent) -> None:
        if not self._guard:
            apply_preset(self.panel.ctx, self.h_preset.value)

    def update(self, u: Update) -> None:
        if u.sync_all:
            with self._guard:
                set_value(self.h_preset, preset_label(u.new))
        if self.on:
            self.draw(u.evaluation, self.panel.latest())

    def draw(self, ev, wearer: WearerFigures) -> None:
        """Draw the figures of ``ev`` and the wearer's figures ``wearer`` (under the lock)."""
        # the style sheet that hides the technical blocks rides with the figures: both are
        # this page's alone, and shown only while its demo is on
        figures = self.panel.figures_html(ev, wearer)
        self.h_figures.content = self.panel.hide_css + DEMO_LAYOUT_CSS + figures
        self.draw_overhead()

    def draw_overhead(self) -> None:
        """The sentence on overhead work (sent only when it changes: the picture is large)."""
        text = self.panel.overhead_html()
        if self.h_overhead.content != text:
            self.h_overhead.content = text

    def close(self) -> None:
        if self in self.panel.views:
            self.panel.views.remove(self)


def _pct(value: float) -> float | None:
    return None if value != value else float(value)  # NaN: no effort is needed


def muscles_ready() -> bool:
    """Whether the muscle model is installed and loaded in this process."""
    from app.wearer.muscles import model

    return _installed() and model.loaded()


@functools.cache
def _installed() -> bool:
    from app.wearer.muscles import model

    return model.available()


def figs_need_model(figs: WearerFigures) -> bool:
    return figs.muscles_note == "working"


def wearer_figures(
    design: Design,
    dtheta_rad: np.ndarray,
    cuff_set: cuffs.Cuffs,
    movement: str | None = None,
    with_muscles: bool = False,
) -> WearerFigures:
    """Demo mode's numbers at poses ``dtheta_rad`` (N, 6) rad, the Wearer tab's reading
    (``wearer_report``: the device at rest against the arm through the elastic cuffs): the
    relief of the mean effort at the shoulder and the elbow with the springs alone, and the
    higher cuff's peak pressure with the motors on. A movement is read at ELASTIC_SAMPLES poses
    spread over it (the report's wearer block does the same)."""
    x = np.asarray(dtheta_rad)
    if len(x) > ELASTIC_SAMPLES:
        x = x[np.linspace(0, len(x) - 1, ELASTIC_SAMPLES).round().astype(int)]
    poses = Poses(design, x)
    doc = wearer_report(design, poses, cuff_set=cuff_set)
    relief = {p: doc["relief"][f"{p}_springs_only"]["mean_pct"] for p in ("shoulder", "elbow")}
    kpa = {c: float(max(doc["cuffs"][c]["pressure_kpa"])) for c in ("upper_arm", "forearm")}
    cuff = max(kpa, key=lambda c: kpa[c])
    figs = WearerFigures(relief["shoulder"], relief["elbow"], kpa[cuff], cuff, movement)
    if not _installed():
        return figs
    if not with_muscles:
        return dataclasses.replace(figs, muscles_note="working")
    return dataclasses.replace(figs, muscles_pct=shoulder_muscles_less_pct(design, poses, cuff_set))


def shoulder_muscles_less_pct(design: Design, poses: Poses, cuff_set: cuffs.Cuffs) -> float | None:
    """How much less the shoulder muscles (deltoid and rotator cuff: the Wearer tab's chart,
    app.ui.readouts.muscles.SHOULDER) work with the springs alone than with no device, over
    ``poses`` (the relief of the mean activation weighted by force at full activation), %;
    None: outside the model's range, no work needed alone, or a pose the muscles cannot hold."""
    from app.ui.readouts.muscles import SHOULDER
    from app.wearer.muscles import MUSCLES, muscles

    try:
        res = muscles(design, poses, cuff_set)  # the equilibria wearer_report kept
    except ExoProtoError:
        return None
    cols = [j for j, (_, g) in enumerate(MUSCLES) if g in SHOULDER]
    f = res.force[:, cols]
    cases = ("unassisted", "springs_only")
    share = {c: (res.activation[c][:, cols] * f).sum(1) / f.sum(1) for c in cases}
    alone, springs = float(np.mean(share["unassisted"])), float(np.mean(share["springs_only"]))
    if not (np.isfinite(alone) and np.isfinite(springs)) or alone < 0.005:
        return None
    return 100.0 * (1.0 - springs / alone)


def overhead_relief_pct(
    design: Design, cuff_set: cuffs.Cuffs
) -> tuple[float | None, dict[int, float | None]]:
    """The shoulder's relief with the springs alone over the task library's overhead tasks
    (OVERHEAD_TASKS, equal time shares) at the equilibrium (``wearer_report``): (the relief of
    the mean effort over the three, {arm elevation, deg: that posture's own relief}), %; None:
    no effort is needed. The heights are given too, since one mean can hide a height where the
    device adds to the effort."""
    postures = [p for name in OVERHEAD_TASKS for p in tasks.TASKS[name].postures]
    postures = [dataclasses.replace(p, share=1.0 / len(postures)) for p in postures]
    doc = wearer_report(design, Poses(design, tasks.posture_increments(design, postures)),
                        cuff_set=cuff_set)  # fmt: skip
    alone = np.asarray(doc["shoulder_moment_nmm"]["unassisted"], dtype=float)
    springs = np.asarray(doc["shoulder_moment_nmm"]["springs_only"], dtype=float)
    rel = lambda a, s: None if a <= 0 else float(100.0 * (1.0 - s / a))  # noqa: E731
    heights = {
        round(p.elevation_deg): rel(a, s) for p, a, s in zip(postures, alone, springs, strict=True)
    }
    return rel(alone.mean(), springs.mean()), heights


def describe(design: Design, dtheta_rad: np.ndarray) -> str:
    """One line on what a movement (poses (N, 6) rad) does to the wearer's arm, from its first
    and last poses (app.wearer.anatomy's angles)."""
    a = anatomy.angles(design, dtheta_rad[[0, -1]])
    pair = lambda v: (float(v[0]), float(v[1]))  # noqa: E731
    return movement_line(
        pair(a.humeral_elevation_deg), pair(a.plane_of_elevation_deg), pair(a.elbow_flexion_deg)
    )
