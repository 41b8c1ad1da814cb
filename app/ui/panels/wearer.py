"""Wearer tab: the person inside the device. The wearer's angles against the normal range of
motion, the effort the wearer's muscles make alone / with the springs / with the motors, the
shoulder misalignment, the cuffs' pressure; a "follow the shoulder" box; in the scene, the cuffs
coloured by pressure and the misalignment drawn. Whether the scene shows them is each page's
own setting (``WearerView``: its switch, and demo mode's hiding of the misalignment's label);
the shared scene draws them for every page, and a page that hides them shadows them with
hidden nodes of its own of the same names (viser 1.1.1's ``client.scene``).

Every figure is app.wearer's (``wearer_report`` at the shown pose; the muscle chart
app.wearer.muscles', a few ms more, with the optional extra). That costs about 1.6 ms a
pose (benchmarks/bench_wearer.py) and the drawing about 1 ms, together about as much as the rest
of a slider event, so it runs in a worker thread: each change only records the pose, the worker
computes the newest pose recorded (a fast drag's intermediate poses are skipped, and it computes
at most every MIN_INTERVAL_S) and shows it under the app's lock if it is still the pose shown.
``wait()`` blocks until the tab shows the current pose (tests, screenshots).
"""

from __future__ import annotations

import threading
import time

import numpy as np
import viser

from app.core.errors import ExoProtoError
from app.design.kinematics import forward
from app.ui.handles import set_value
from app.ui.readouts.common import error_html
from app.ui.readouts.wearer import PRESSURE_RGB, follow_html, wearer_html
from app.ui.state import AppContext, Guard, Page, PrototypeState, Update
from app.ui.wearer_scene import WearerScene
from app.wearer import Cuffs, Poses, shoulder, wearer_report
from app.wearer.anatomy import rom_table

FOLLOW_LABEL = "Follow the shoulder (R0, R1)"
# The worker computes at most this often: while a slider is dragged the tab and the cuffs update
# about 20 times a second. The slider events share the interpreter with the worker: at ~1.6 ms
# per pose (report and scene places, one kinematics shared) plus ~1 ms of drawing, the worker
# takes about 5% of it at this rate, too little to slow the events; an unthrottled worker
# computing every pose of a fast drag would compete with them for the interpreter.
MIN_INTERVAL_S = 0.05
NO_TASK = "(none)"


def _key(s: PrototypeState) -> tuple:
    return (s.design, s.dtheta_deg, s.height_m)


class WearerPanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self._guard = Guard()
        self.cuff_set = Cuffs()
        gui = ctx.gui
        self.h_readout = gui.add_html('<div data-testid="wearer">Computing…</div>')
        self.h_muscles = gui.add_html('<div data-testid="wearer-muscles">Computing…</div>')
        self.h_follow = gui.add_checkbox(
            FOLLOW_LABEL,
            initial_value=False,
            hint="Move R0 and R1 with the wearer's shoulder as the arm is raised "
            "(scapulohumeral rhythm, Klopcar & Lenarcic); the arm keeps its direction",
        )
        self.h_follow.on_update(self._follow_cb)
        self.h_follow_note = gui.add_html(follow_html(False, [], None))
        self.box = gui.add_folder(None)  # each page's "Cuffs and shoulder" switch
        from app.io.tasks import task_names

        self.h_task = gui.add_dropdown(
            "Task posture",
            (NO_TASK, *task_names()),
            initial_value=NO_TASK,
            hint="Set the pose to a task's first posture (app.wearer.tasks: the library, "
            "with its sources; `wearer --list-tasks`)",
        )
        self.h_task.on_update(self._task_cb)
        d = ctx.state.design
        radii = (
            self.cuff_set.upper_arm_circumference_mm / (2 * np.pi),
            self.cuff_set.forearm_circumference_mm / (2 * np.pi),
        )
        widths = (self.cuff_set.upper_arm_width_mm, self.cuff_set.forearm_width_mm)
        self.scene = WearerScene(ctx.scene.server.scene, radii, widths)
        self.doc: dict | None = None  # the report shown (one pose)
        self._shown_key: tuple | None = None
        self._pending: PrototypeState | None = None
        self._closed = False
        self._cond = threading.Condition()
        del d
        self._thread = threading.Thread(target=self._run, name="exoproto-wearer", daemon=True)
        self._thread.start()

    # ---- controls -------------------------------------------------------------------------
    def _follow_cb(self, _event: viser.GuiEvent) -> None:
        if self._guard:
            return
        on = bool(self.h_follow.value)
        self.ctx.apply(lambda s: s.with_follow(on), sync="joints")

    def _task_cb(self, _event: viser.GuiEvent) -> None:
        name = str(self.h_task.value)
        if self._guard or name == NO_TASK:
            return
        from dataclasses import replace

        from app.io.tasks import load_task
        from app.wearer.tasks import posture_increments

        design = self.ctx.state.design
        try:
            first = replace(load_task(design, name).postures[0], share=1.0)
            pose = np.degrees(posture_increments(design, [first])[0])
        except ExoProtoError as exc:  # this design's ranges may not reach it
            self.h_follow_note.content = error_html(str(exc), "wearer-task-error")
            return
        self.ctx.apply(lambda st: st.with_pose(pose), sync="joints")

    def attach(self, page: Page) -> WearerView:
        return WearerView(self, page)

    def update(self, u: Update) -> None:
        s = u.new
        if s.follow_shoulder != bool(self.h_follow.value):
            with self._guard:
                set_value(self.h_follow, s.follow_shoulder)
        if _key(s) != _key(u.old) or self._shown_key is None or u.sync_all:
            with self._cond:
                self._pending = s
                self._cond.notify_all()
        self._follow_note(s)

    def _follow_note(self, s: PrototypeState) -> None:
        mis = None if self.doc is None else self.doc["misalignment_mm"][0]
        self.h_follow_note.content = follow_html(s.follow_shoulder, list(s.follow_ran_out), mis)

    # ---- the worker -----------------------------------------------------------------------
    def _run(self) -> None:
        last = -np.inf
        while True:
            with self._cond:
                while self._pending is None and not self._closed:
                    self._cond.wait()
                # a burst of changes: wait out the interval, then take the newest
                while not self._closed and time.monotonic() - last < MIN_INTERVAL_S:
                    self._cond.wait(timeout=MIN_INTERVAL_S - (time.monotonic() - last))
                if self._closed:
                    return
                s, self._pending = self._pending, None
                assert s is not None  # the wait above ends on a pending state (or returns)
                last = time.monotonic()
            try:
                shown = self._compute(s)
                error = None
            except ExoProtoError as exc:  # shown in the tab, never only printed
                shown, error = None, str(exc)
            with self.ctx.lock:
                if _key(self.ctx.state) != _key(s):
                    continue  # a newer pose is pending (or comes): show that one
                if error is not None:
                    self.h_readout.content = error_html(error, "wearer-error")
                else:
                    self._show(s, *shown)  # type: ignore[misc]
            with self._cond:
                self._shown_key = _key(s)
                self._cond.notify_all()

    def _compute(self, s: PrototypeState) -> tuple:
        d = s.design
        poses = Poses(d, np.radians(s.dtheta_deg))  # one kinematics for the report and the scene
        # the device at rest against the arm (elastic cuffs); following the shoulder is the
        # rigid reading's bound (R0, R1 set from the rhythm), so it is shown rigid
        coupling = "rigid" if s.follow_shoulder else "elastic"
        doc = wearer_report(d, poses, cuff_set=self.cuff_set, coupling=coupling)
        limit = float(rom_table(None).elevation_limit_deg(doc["plane_of_elevation_deg"][0]))
        centre = shoulder.centre_m(d, poses.theta)[0]
        if coupling == "elastic":  # draw the device where it rests
            rest = np.radians(doc["equilibrium"]["motors_on"]["dtheta_deg"])
            kin = forward(d, np.radians(np.asarray(d.theta0_deg)) + rest)
        else:
            kin = poses.kinematics
        S, E = kin.S[0], kin.elbow[0]
        u4 = (E - S) / np.linalg.norm(E - S)
        u5 = kin.com_forearm[0] - E
        u5 = u5 / np.linalg.norm(u5)
        up_mm, fore_mm = self.cuff_set.positions_mm(d)
        places = {
            "upper_arm": (S + up_mm * 1e-3 * u4, u4),
            "forearm": (E + fore_mm * 1e-3 * u5, u5),
        }
        return doc, limit, places, S, centre, _muscles(d, poses, self.cuff_set)

    def _show(self, s: PrototypeState, doc: dict, limit: float, places, S, centre, muscles) -> None:
        """Write the readout and the scene (under the app's lock)."""
        self.doc = doc
        self.h_readout.content = wearer_html(doc, limit)
        self.h_muscles.content = muscles
        self._follow_note(s)
        sc = self.ctx.scene
        rgb = {k: PRESSURE_RGB[doc["cuffs"][k]["level"][0]] for k in places}
        R = sc.T_world_base[:3, :3]
        self.scene.draw(
            {k: sc.to_world(p) for k, (p, _a) in places.items()},
            {k: R @ a for k, (_p, a) in places.items()},
            rgb,
            sc.to_world(S),
            sc.to_world(centre),
            doc["misalignment_mm"][0],
        )

    def wait(self, timeout_s: float = 30.0) -> None:
        """Until the tab shows the current pose."""
        with self._cond:
            ok = self._cond.wait_for(
                lambda: self._pending is None and self._shown_key == _key(self.ctx.state),
                timeout=timeout_s,
            )
        if not ok:
            raise TimeoutError("the Wearer tab did not catch up with the pose")

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._cond.notify_all()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout=10)


def _muscles(design, poses: Poses, cuff_set: Cuffs) -> str:
    """The muscle chart's HTML at the pose (app.wearer.muscles, the equilibria shared with the
    report through ``poses``); without the optional extra, or for a pose outside the model's
    range, the chart's place says so."""
    from app.ui.readouts.muscles import muscles_html
    from app.wearer.muscles import GROUPS, INSTALL, available, muscles, muscles_doc
    from app.wearer.muscles.model import ABSENT_GROUPS

    if not available():
        return muscles_html(None, GROUPS, ABSENT_GROUPS, f"To see the muscles: {INSTALL}.")
    try:
        doc = muscles_doc(muscles(design, poses, cuff_set))[0]
    except ExoProtoError as exc:
        return muscles_html(None, GROUPS, ABSENT_GROUPS, str(exc))
    return muscles_html(doc, GROUPS, ABSENT_GROUPS)


class WearerView:
    """One page's switch for the cuffs and the misalignment line (in the page's own GUI inside
    the shared tab). Off, or with the technical labels off (demo mode: ``show_technical``), the
    page hides the shared nodes for itself with hidden nodes of its own of the same names. A
    stand-in page (tests) shares the scene: its switch hides the shared nodes."""

    def __init__(self, panel: WearerPanel, page: Page):
        self.panel = panel
        self.page = page
        self.technical = True
        self._shadows: dict[str, viser.LabelHandle] = {}  # a shared node's name -> its shadow
        with panel.box:
            self.h_show = page.gui.add_checkbox(
                "Cuffs and shoulder in the scene",
                initial_value=True,
                hint="Draw the cuffs coloured by pressure and the shoulder misalignment "
                "(this page only)",
            )
        self.h_show.on_update(self._show_cb)

    def _show_cb(self, _event: viser.GuiEvent) -> None:
        with self.panel.ctx.lock:
            self.refresh()

    def show_technical(self, on: bool) -> None:
        """This page's misalignment label on or off (demo mode turns it off)."""
        with self.panel.ctx.lock:
            self.technical = on
            self.refresh()

    def update(self, u: Update) -> None:
        pass  # the shared scene follows the pose; the shadows are fixed nodes

    def refresh(self) -> None:
        """Shadow what this page must not show (under the lock)."""
        sc = self.panel.scene
        show = bool(self.h_show.value)
        if self.page.scene is self.panel.ctx.scene.server.scene:
            sc.set_visible(show)
            return
        label = sc.label.name
        want = set() if show else {h.name for h in sc.cuffs.values()} | {sc.misalignment.name}
        if not show or not self.technical:
            want.add(label)
        for name in [n for n in self._shadows if n not in want]:
            self._shadows.pop(name).remove()
        for name in sorted(want - set(self._shadows)):
            self._shadows[name] = self.page.scene.add_label(name, "", visible=False)

    @property
    def shadowed(self) -> list[str]:
        """The names of the shared nodes this page hides for itself, sorted."""
        return sorted(self._shadows)

    @property
    def hidden_labels(self) -> list[str]:
        """The names of the shared labels this page hides for itself."""
        return [n for n in self.shadowed if n == self.panel.scene.label.name]

    def close(self) -> None:
        pass
