"""The load drawn in the scene: at each joint a ring about its axis whose size is the torque and
whose colour is the motor's use of its rating (green fine, amber high, red too high, or where no
catalogue motor fits; grey where there is no motor), with a label in N·m and % of the motor: the
motor of the one verdict (app.studies.sizing.motor_verdict over Mov 1-3 at 5 s). A switch picks
what is drawn: the motor torque still needed after the springs, the holding torque without
springs, or the springs' help. The spring lines keep their tension colours.

The switch is a view setting of each page (``LoadView``, in the page's own GUI inside the
shared tab). The shared scene draws the default (the motor torque still needed) with its
labels; a page that picks another drawing, or none, or hides the technical labels (demo mode)
gets rings and labels of its own under the shared nodes' names in its ``client.scene``, which
take the place of the shared ones for that page alone (viser 1.1.1). What each drawing shows
is computed once per change for every page (``LoadRings.plan``).
"""

from __future__ import annotations

import numpy as np
import trimesh
import viser

from app.design.actuators import MOTOR_JOINTS
from app.design.design import JOINTS, SPRING_JOINTS
from app.model.evaluate import Evaluation
from app.studies.sizing import MotorVerdict, motor_level, motor_verdict
from app.ui.readouts.common import LEVEL_COLOURS
from app.ui.readouts.load import load_legend
from app.ui.state import AppContext, Page, Update

JOINT_SHORT = {
    "R0": "shoulder girdle fwd/back",
    "R1": "shoulder girdle up/down",
    "R2": "shoulder abduction",
    "R3": "shoulder swing",
    "R4": "shoulder flexion",
    "R5": "elbow",
}
MODES = {
    "Motor torque still needed": "balanced",
    "Holding torque (no springs)": "holding",
    "Spring help": "spring",
    "Off": "off",
}
DEFAULT_MODE = "Motor torque still needed"
RING_MIN_M = 0.04  # radius of a ring at zero torque (just outside the joint's housing)
RING_PER_NM_M = 0.018  # radius added per N*m
RING_MAX_M = 0.13
LABEL_OFFSET_M = 0.06  # labels sit this far above or below their joint
LABELLED = 2  # labels on the joints that work hardest (more overlap at the shoulder)
SPRING_RGB = (34, 139, 230)
NO_MOTOR_RGB = (134, 142, 150)
_AXIS_TO_WXYZ: dict[
    tuple[int, ...], tuple[float, float, float, float]
] = {  # turns the torus' z axis onto the joint's axis
    (1, 0, 0): (np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0),
    (0, 1, 0): (np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0),
    (0, 0, 1): (1.0, 0.0, 0.0, 0.0),
}


def _hex_rgb(colour: str) -> tuple[int, int, int]:
    r, g, b = (int(colour[i : i + 2], 16) for i in (1, 3, 5))
    return r, g, b


def joint_loads(ev: Evaluation, mode: str, verdict: MotorVerdict) -> list[tuple[float, str, str]]:
    """Per joint R0..R5: (torque N*m, level word or '' , label text) for ``mode``; a motor's
    level is its use of the continuous rating of the motor the one verdict gives the design
    (app.studies.sizing.motor_verdict; where none fits, the strongest, and never 'fine')."""
    if mode == "spring":
        tau = np.zeros(6)
        for n, j in enumerate(SPRING_JOINTS):
            tau[JOINTS.index(j)] = ev.spring[0, n]
    else:
        tau = (ev.balanced if mode == "balanced" else ev.holding)[0]
    motors = verdict.actuators()
    out = []
    for i, j in enumerate(JOINTS):
        t = float(tau[i])
        name = JOINT_SHORT[j]
        if mode == "spring":
            out.append((t, "spring", f"{j} {name}: the spring gives {abs(t):.1f} N·m"))
        elif j in MOTOR_JOINTS:
            u = abs(t) / motors[j].continuous_torque_nm
            fits = verdict.joints[j].fits
            level = motor_level(fits, u)
            whose = "its motor" if fits else f"the strongest, {motors[j].model}: none fits"
            out.append((t, level, f"{j} {name}: {abs(t):.1f} N·m, {u:.0%} of {whose}"))
        else:
            out.append((t, "", f"{j} {name}: {abs(t):.1f} N·m (no motor)"))
    return out


# what one ring and one label show: (ring: visible, scale, colour; label: visible, text,
# position in the joint frame, anchor)
Ring = tuple[bool, float, tuple[int, int, int]]
Label = tuple[bool, str, tuple[float, ...], str]


def _new_ring(
    api: viser.SceneApi, name: str, torus: trimesh.Trimesh, axis: tuple
) -> viser.MeshHandle:
    return api.add_mesh_simple(
        name,
        vertices=torus.vertices.astype(np.float32),
        faces=torus.faces.astype(np.uint32),
        color=NO_MOTOR_RGB,
        opacity=0.85,
        wxyz=_AXIS_TO_WXYZ.get(axis, (1.0, 0.0, 0.0, 0.0)),
        scale=RING_MIN_M,
        cast_shadow=False,
        receive_shadow=False,
    )


def _new_label(api: viser.SceneApi, name: str) -> viser.LabelHandle:
    return api.add_label(name, "", font_screen_scale=0.8, anchor="bottom-left", visible=False)


class _Sender:
    """Assigns only what changed (viser's own check of an unchanged value costs ~10 us per
    property, 0.6 ms per event for all 36), and draws a plan on a set of rings and labels."""

    def __init__(self) -> None:
        self._sent: dict[int, dict[str, object]] = {}  # what was last assigned, per handle

    def set(self, handle: viser.SceneNodeHandle, **props: object) -> None:
        sent = self._sent.setdefault(id(handle), {})
        for k, v in props.items():
            if sent.get(k) != v:
                setattr(handle, k, v)
                sent[k] = v

    def forget(self) -> None:
        self._sent = {}

    def forget_handle(self, handle: viser.SceneNodeHandle) -> None:
        self._sent.pop(id(handle), None)

    def draw(
        self,
        plan: dict[str, tuple[Ring, Label]],
        rings: dict[str, viser.MeshHandle],
        labels: dict[str, viser.LabelHandle],
        show_labels: bool = True,
    ) -> None:
        for j, ((show, r, colour), (on, text, pos, anchor)) in plan.items():
            if j in rings:
                self.set(rings[j], visible=show, scale=r, color=colour)
            if j not in labels:
                continue
            if on and show_labels:
                self.set(labels[j], visible=True, text=text, position=pos, anchor=anchor)
            else:
                self.set(labels[j], visible=False)


class LoadRings:
    """The shared part: the tab's folder for the pages' switches, the legend, and the shared
    scene's rings and labels in ``mode`` (the default drawing; a stand-in page's switch sets
    it)."""

    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self.box = ctx.gui.add_folder(None)
        self.h_legend = ctx.gui.add_html(load_legend())
        self.mode = DEFAULT_MODE
        self.torus = trimesh.creation.torus(1.0, 0.09, major_sections=48, minor_sections=8)
        self._rings: dict[str, viser.MeshHandle] = {}
        self._labels: dict[str, viser.LabelHandle] = {}
        self._sender = _Sender()
        self._generation = -1
        self._plans: tuple[Evaluation | None, dict[str, dict]] = (None, {})

    def attach(self, page: Page) -> LoadView:
        return LoadView(self, page)

    @property
    def generation(self) -> int:
        """The robot the shared rings are attached to (``Scene.generation``)."""
        return self._generation

    def ring_axes(self) -> dict[str, tuple[str, tuple]]:
        """Per joint: its frame's name in the scene and its axis (for a ring about it)."""
        robot = self.ctx.scene.robot
        return {
            j: (robot.frame_name(j), tuple(int(round(a)) for a in robot.urdf.joint_map[j].axis))
            for j in JOINTS
        }

    def _build(self) -> None:
        """(Re)attach one ring and one label to each joint frame of the current robot."""
        api = self.ctx.scene.server.scene
        self._rings, self._labels = {}, {}
        for j, (frame, axis) in self.ring_axes().items():
            self._rings[j] = _new_ring(api, f"{frame}/load_ring", self.torus, axis)
            self._labels[j] = _new_label(api, f"{frame}/load_label")
        self._generation = self.ctx.scene.generation
        self._sender.forget()

    def update(self, u: Update) -> None:
        self._draw(u.evaluation)

    def _draw(self, ev: Evaluation) -> None:
        if self._generation != self.ctx.scene.generation:
            self._build()
        self._sender.draw(self.plan(ev, self.mode), self._rings, self._labels)

    def plan(self, ev: Evaluation, label: str) -> dict[str, tuple[Ring, Label]]:
        """What drawing ``label`` (a key of MODES) shows at ``ev``, per joint: its ring and its
        label; computed once per evaluation and drawing for every page."""
        if self._plans[0] is not ev:
            self._plans = (ev, {})
        plans = self._plans[1]
        if label not in plans:
            plans[label] = self._plan(ev, MODES[label])
        return plans[label]

    def _plan(self, ev: Evaluation, mode: str) -> dict[str, tuple[Ring, Label]]:
        visible = mode != "off"
        verdict = motor_verdict(ev.design)  # cached per design (app.studies.sizing)
        loads = joint_loads(ev, mode if visible else "balanced", verdict)
        order = sorted(range(6), key=lambda i: -abs(loads[i][0]))
        labelled = self._label_places(
            [JOINTS[i] for i in order[:LABELLED] if abs(loads[i][0]) >= 0.05]
        )
        out: dict[str, tuple[Ring, Label]] = {}
        for j, (tau, level, text) in zip(JOINTS, loads, strict=True):
            # 1 mm steps of radius: a drag sends only the rings that grew by a step
            r = round(min(RING_MIN_M + RING_PER_NM_M * abs(tau), RING_MAX_M), 3)
            show = visible and not (mode == "spring" and j not in SPRING_JOINTS)
            if level == "spring":
                colour = SPRING_RGB
            elif level:
                colour = _hex_rgb(LEVEL_COLOURS[level])
            else:
                colour = NO_MOTOR_RGB
            on = show and j in labelled
            pos, anchor = labelled[j] if on else ((0.0, 0.0, 0.0), "bottom-left")
            out[j] = ((show, r, colour), (on, text if on else "", pos, anchor))
        return out

    def _label_places(self, joints: list[str]) -> dict[str, tuple[tuple[float, ...], str]]:
        """Where the labels of ``joints`` (the two hardest-working) sit, in their joint frames:
        the higher joint's (world z) LABEL_OFFSET_M straight up with its text above-left, the
        lower one's straight down with its text below-left, whatever the arm's pose, so that
        the two never overlap on an upright view (at the shoulder R2, R3 and R4 share one
        point) and stay clear of the panel on the right."""
        robot = self.ctx.scene.robot
        frames = {j: robot.link_pose(robot.urdf.joint_map[j].child) for j in joints}
        up = np.array([0.0, 0.0, 1.0])  # the rig's root frame is the world's
        out = {}
        for rank, j in enumerate(sorted(joints, key=lambda j: -frames[j][2, 3])):
            sign, anchor = (1.0, "bottom-right") if rank == 0 else (-1.0, "top-right")
            local = frames[j][:3, :3].T @ (sign * LABEL_OFFSET_M * up)
            out[j] = (tuple(round(float(x), 3) for x in local), anchor)
        return out

    @property
    def rings(self) -> dict[str, viser.MeshHandle]:
        return dict(self._rings)

    @property
    def labels(self) -> dict[str, viser.LabelHandle]:
        return dict(self._labels)

    def close(self) -> None:
        pass


class LoadView:
    """One page's drawing of the load: its switch (in the page's own GUI inside the shared
    tab) and, while the page shows something else than the shared scene (another drawing, none,
    or no technical labels: ``show_technical``), rings and labels of its own under the shared
    ones' names. A stand-in page (tests) shares the scene: its switch sets the shared drawing."""

    def __init__(self, panel: LoadRings, page: Page):
        self.panel = panel
        self.page = page
        self.technical = True
        self._rings: dict[str, viser.MeshHandle] = {}
        self._labels: dict[str, viser.LabelHandle] = {}
        self._sender = _Sender()
        self._generation = -1
        with panel.box:
            self.h_mode = page.gui.add_dropdown(
                "Load drawn at the joints",
                tuple(MODES),
                initial_value=DEFAULT_MODE,
                hint="Ring size = torque; colour = motor use (green fine, amber high, red too "
                "high); this page only",
            )
        self.h_mode.on_update(self._mode_cb)

    @property
    def stand_in(self) -> bool:
        return self.page.scene is self.panel.ctx.scene.server.scene

    def _mode_cb(self, _event: viser.GuiEvent) -> None:
        with self.panel.ctx.lock:
            self.draw(self.panel.ctx.state.evaluation())

    def show_technical(self, on: bool) -> None:
        """This page's labels in N·m on or off (demo mode turns them off; the rings stay)."""
        with self.panel.ctx.lock:
            self.technical = on
            self.draw(self.panel.ctx.state.evaluation())

    def update(self, u: Update) -> None:
        self.draw(u.evaluation)

    def draw(self, ev: Evaluation) -> None:
        """Bring this page's scene to its drawing at ``ev`` (under the lock)."""
        mode = str(self.h_mode.value)
        if self.stand_in:
            self.panel.mode = mode
            self.panel._draw(ev)
            return
        if self._generation != self.panel.generation:  # a new robot names its nodes anew
            self._remove()
            self._generation = self.panel.generation
        own_rings = mode != DEFAULT_MODE
        own_labels = own_rings or not self.technical
        api = self.page.scene
        axes = (
            self.panel.ring_axes()
            if (own_rings and not self._rings) or (own_labels and not self._labels)
            else {}
        )
        if own_rings and not self._rings:
            for j, (frame, axis) in axes.items():
                self._rings[j] = _new_ring(api, f"{frame}/load_ring", self.panel.torus, axis)
        if own_labels and not self._labels:
            for j, (frame, _axis) in axes.items():
                self._labels[j] = _new_label(api, f"{frame}/load_label")
        if not own_rings:
            self._remove(rings=True, labels=False)
        if not own_labels:
            self._remove(rings=False, labels=True)
        if self._rings or self._labels:
            plan = self.panel.plan(ev, mode)
            self._sender.draw(plan, self._rings, self._labels, self.technical)

    def _remove(self, rings: bool = True, labels: bool = True) -> None:
        for handles, go in ((self._rings, rings), (self._labels, labels)):
            if go:
                for h in handles.values():
                    self._sender.forget_handle(h)
                    h.remove()
                handles.clear()

    @property
    def own_nodes(self) -> list[str]:
        """The names of the shared scene's nodes this page shows its own in place of."""
        return sorted(h.name for h in (*self._rings.values(), *self._labels.values()))

    @property
    def hidden_labels(self) -> list[str]:
        """The names of the shared labels this page hides (its own in their place, hidden)."""
        return sorted(h.name for h in self._labels.values() if not h.visible)

    @property
    def rings(self) -> dict[str, viser.MeshHandle]:
        """The rings this page sees: its own, or the shared ones."""
        return dict(self._rings) or self.panel.rings

    @property
    def labels(self) -> dict[str, viser.LabelHandle]:
        """The labels this page sees: its own, or the shared ones."""
        return dict(self._labels) or self.panel.labels

    def close(self) -> None:
        pass
