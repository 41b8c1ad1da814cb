"""The load drawn in the scene: at each joint a ring about its axis whose size is the torque and
whose colour is the motor's use of its rating (green fine, amber high, red too high, or where no
catalogue motor fits; grey where there is no motor), with a label in N·m and % of the motor: the
motor of the one verdict (app.studies.sizing.motor_verdict over Mov 1-3 at 5 s). A switch picks
what is drawn: the motor torque still needed after the springs, the holding torque without
springs, or the springs' help. The spring lines keep their tension colours.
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
from app.ui.state import AppContext, Update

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


class LoadRings:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self.h_mode = ctx.gui.add_dropdown(
            "Load drawn at the joints",
            tuple(MODES),
            initial_value="Motor torque still needed",
            hint="Ring size = torque; colour = motor use (green fine, amber high, red too high)",
        )
        self.h_mode.on_update(self._mode_cb)
        self.h_legend = ctx.gui.add_html(load_legend())
        self._torus = trimesh.creation.torus(1.0, 0.09, major_sections=48, minor_sections=8)
        self._rings: dict[str, viser.MeshHandle] = {}
        self._labels: dict[str, viser.LabelHandle] = {}
        self._sent: dict[int, dict[str, object]] = {}  # what was last assigned, per handle
        self._generation = -1

    def _mode_cb(self, _event: viser.GuiEvent) -> None:
        with self.ctx.lock:
            self._draw(self.ctx.state.evaluation())

    def _build(self) -> None:
        """(Re)attach one ring and one label to each joint frame of the current robot."""
        scene = self.ctx.scene
        robot = scene.robot
        api = scene.server.scene
        self._rings, self._labels = {}, {}
        for j in JOINTS:
            axis = tuple(int(round(a)) for a in robot.urdf.joint_map[j].axis)
            frame = robot.frame_name(j)
            self._rings[j] = api.add_mesh_simple(
                f"{frame}/load_ring",
                vertices=self._torus.vertices.astype(np.float32),
                faces=self._torus.faces.astype(np.uint32),
                color=NO_MOTOR_RGB,
                opacity=0.85,
                wxyz=_AXIS_TO_WXYZ.get(axis, (1.0, 0.0, 0.0, 0.0)),
                scale=RING_MIN_M,
                cast_shadow=False,
                receive_shadow=False,
            )
            self._labels[j] = api.add_label(
                f"{frame}/load_label",
                "",
                font_screen_scale=0.8,
                anchor="bottom-left",
            )
        self._generation = scene.generation
        self._sent = {}

    def update(self, u: Update) -> None:
        self._draw(u.evaluation)

    def _draw(self, ev: Evaluation) -> None:
        if self._generation != self.ctx.scene.generation:
            self._build()
        mode = MODES[self.h_mode.value]
        visible = mode != "off"
        verdict = motor_verdict(ev.design)  # cached per design (app.studies.sizing)
        loads = joint_loads(ev, mode if visible else "balanced", verdict)
        order = sorted(range(6), key=lambda i: -abs(loads[i][0]))
        labelled = self._label_places(
            [JOINTS[i] for i in order[:LABELLED] if abs(loads[i][0]) >= 0.05]
        )
        for j, (tau, level, text) in zip(JOINTS, loads, strict=True):
            # 1 mm steps of radius, and only what changed is assigned (viser's own check of an
            # unchanged value costs ~10 us per property, 0.6 ms per event for all 36)
            r = round(min(RING_MIN_M + RING_PER_NM_M * abs(tau), RING_MAX_M), 3)
            show = visible and not (mode == "spring" and j not in SPRING_JOINTS)
            if level == "spring":
                colour = SPRING_RGB
            elif level:
                colour = _hex_rgb(LEVEL_COLOURS[level])
            else:
                colour = NO_MOTOR_RGB
            self._set(self._rings[j], visible=show, scale=r, color=colour)
            on = show and j in labelled
            if on:
                pos, anchor = labelled[j]
                self._set(self._labels[j], visible=True, text=text, position=pos, anchor=anchor)
            else:
                self._set(self._labels[j], visible=False)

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

    def _set(self, handle: viser.SceneNodeHandle, **props: object) -> None:
        sent = self._sent.setdefault(id(handle), {})
        for k, v in props.items():
            if sent.get(k) != v:
                setattr(handle, k, v)
                sent[k] = v

    @property
    def rings(self) -> dict[str, viser.MeshHandle]:
        return dict(self._rings)

    @property
    def labels(self) -> dict[str, viser.LabelHandle]:
        return dict(self._labels)

    def close(self) -> None:
        pass
