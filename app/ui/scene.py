"""The shared 3D scene: mannequin + exoskeleton URDF, springs, A's ghost (viser). A page's own
overlays (its workspace cloud) are drawn in its own scene by their panels."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import viser

from app.design.design import SPRING_JOINTS, Design
from app.export.urdf import ACTUATED_JOINTS, T_world_base, write_urdf_folder
from app.model.evaluate import Evaluation
from app.model.springs import endpoints
from app.ui.colours import A_RGB, GREY, RAMP_CSS, ramp_colors, tension_colors
from app.ui.readouts.spans import OUT_OF_SPAN_RGB, spring_span_colors, spring_span_marks
from app.ui.rig import UrdfRig

GHOST_RGB = A_RGB  # design A: its own colour (app.ui.colours), translucent
GHOST_OPACITY = 0.5
OUT_OF_SPAN_THICKNESS = 0.03  # the springs' lines are 0.01

__all__ = ["GREY", "RAMP_CSS", "Scene", "ramp_colors", "tension_colors"]


def _transform(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ T[:3, :3].T + T[:3, 3]


class Scene:
    """Owns every scene node. Call from one thread at a time (the app holds a lock)."""

    def __init__(self, server: viser.ViserServer):
        self.server = server
        self._dir = Path(tempfile.mkdtemp(prefix="exoproto-urdf-"))
        self._robot: UrdfRig | None = None
        self._ghost: UrdfRig | None = None
        self._ghost_generation = 0
        self._ghost_order: list[int] = []
        self._generation = 0
        self.T_world_base = np.eye(4)
        server.scene.set_up_direction("+z")
        # Shadows cost most of a software-rendered frame (headless Chromium, laptops without a
        # GPU) and add little to a static pose: off.
        server.scene.configure_default_lights(cast_shadow=False)
        server.scene.add_grid(
            "/floor",
            width=3.0,
            height=3.0,
            plane="xy",
            cell_size=0.1,
            section_size=0.5,
            cell_color=(200, 200, 200),
            section_color=(140, 140, 140),
        )
        self._springs = server.scene.add_line_segments(
            "/springs",
            points=np.zeros((3, 2, 3), dtype=np.float32),
            colors=np.full((3, 2, 3), 170, dtype=np.uint8),
            thickness=0.01,
        )
        # a spring out of its working span here is drawn again, thick and red, over its line,
        # with a label beside it: apart from the tension colours at a glance
        self._springs_out = server.scene.add_line_segments(
            "/springs_out_of_span",
            points=np.zeros((1, 2, 3), dtype=np.float32),
            colors=np.full((1, 2, 3), OUT_OF_SPAN_RGB, dtype=np.uint8),
            thickness=OUT_OF_SPAN_THICKNESS,
            visible=False,
        )
        self._span_labels = {
            j: server.scene.add_label(
                f"/span_label_{j}", "", font_screen_scale=0.8, anchor="bottom-left", visible=False
            )
            for j in SPRING_JOINTS
        }

    def load_robot(self, design: Design, height_m: float) -> None:
        """(Re)generate the URDF for ``design`` and show it; the old robot is removed."""
        self._generation += 1
        folder = self._dir / f"gen{self._generation}"
        urdf_path = write_urdf_folder(design, folder, height_m=height_m)
        if self._robot is not None:
            self._robot.remove()
        self.T_world_base = np.asarray(T_world_base(design, height_m=height_m), dtype=float)
        self._robot = UrdfRig(self.server.scene, Path(urdf_path), root="/exo")
        self._order = [ACTUATED_JOINTS.index(n) for n in self._robot.actuated]
        old = self._dir / f"gen{self._generation - 1}"
        if old.exists():
            shutil.rmtree(old, ignore_errors=True)

    def show_ghost(self, design: Design | None, height_m: float | None) -> None:
        """Draw ``design``'s exoskeleton as a translucent ghost (design A of an A/B comparison),
        at the same pose as the live one; None removes it (``height_m`` is None with it)."""
        if self._ghost is not None:
            self._ghost.remove()
            self._ghost = None
        if design is None or height_m is None:
            return
        self._ghost_generation += 1
        folder = self._dir / f"ghost{self._ghost_generation}"
        path = write_urdf_folder(design, folder, height_m=height_m)
        self._ghost = UrdfRig(
            self.server.scene,
            Path(path),
            root="/ghost_a",
            ghost=(GHOST_RGB, GHOST_OPACITY),
            skip_links=("mannequin", "human_"),
        )
        self._ghost_order = [ACTUATED_JOINTS.index(n) for n in self._ghost.actuated]
        old = self._dir / f"ghost{self._ghost_generation - 1}"
        if old.exists():
            shutil.rmtree(old, ignore_errors=True)

    @property
    def ghost(self) -> UrdfRig | None:
        return self._ghost

    @property
    def generation(self) -> int:
        """How many times the robot was (re)built: once per change of the lengths."""
        return self._generation

    def set_pose(self, design: Design, ev: Evaluation, joints: Sequence[int] = range(6)) -> None:
        """Move the robot to ``ev``'s first pose and redraw the springs. Only the joints in
        ``joints`` (indices R0..R5) are sent; the others are taken as unchanged."""
        assert self._robot is not None
        for k, i in enumerate(self._order):
            if i in joints:
                self._robot.set(k, float(ev.dtheta[0, i]))
        if self._ghost is not None:
            for k, i in enumerate(self._ghost_order):
                self._ghost.set(k, float(ev.dtheta[0, i]))  # unchanged joints are not sent
        kin = ev.kinematics
        ends = endpoints(design, kin.T_base_frame[:1], ev.theta[:1])[0]  # (3, 2, 3) base
        world = _transform(self.T_world_base, ends.reshape(-1, 3)).reshape(3, 2, 3)
        # tension colours, but a spring out of its working span here is drawn red and labelled
        marks = spring_span_marks(ev)
        rgb = spring_span_colors(tension_colors(ev.spring_force[0]), marks)
        self._springs.points = world.astype(np.float32)
        self._springs.colors = np.repeat(rgb[:, None, :], 2, axis=1)
        out_rows = [n for n, m in enumerate(marks) if m.rgb is not None]
        if out_rows:
            self._springs_out.points = world[out_rows].astype(np.float32)
            self._springs_out.colors = np.full((len(out_rows), 2, 3), OUT_OF_SPAN_RGB, np.uint8)
        if self._springs_out.visible != bool(out_rows):
            self._springs_out.visible = bool(out_rows)
        for n, m in enumerate(marks):
            label = self._span_labels[m.joint]
            out = m.rgb is not None
            if out:
                label.text = f"⚠ {m.joint} spring {m.here}"
                cx, cy, cz = world[n].mean(axis=0)
                label.position = (float(cx), float(cy), float(cz))
            if label.visible != out:
                label.visible = out

    @property
    def spring_colors(self) -> np.ndarray:
        """The springs' line colours as sent, (3, 2, 3) uint8 (R1, R4, R5; both ends)."""
        return np.asarray(self._springs.colors)

    @property
    def spring_points(self) -> np.ndarray:
        """The springs' end points as sent, world frame, m, (3, 2, 3) (R1, R4, R5)."""
        return np.asarray(self._springs.points)

    @property
    def springs_out_of_span(self) -> viser.LineSegmentsHandle:
        """The thick red line drawn over each spring out of its span here (hidden if none)."""
        return self._springs_out

    @property
    def span_labels(self) -> dict[str, viser.LabelHandle]:
        """The out-of-span label of each spring (visible while it is out of span here)."""
        return dict(self._span_labels)

    def to_world(self, points_base: np.ndarray) -> np.ndarray:
        """Base-frame points (..., 3), m -> world frame."""
        return _transform(self.T_world_base, np.asarray(points_base, dtype=float))

    def to_base(self, points_world: np.ndarray) -> np.ndarray:
        """World-frame points (..., 3), m -> base frame."""
        T = self.T_world_base
        return (np.asarray(points_world, dtype=float) - T[:3, 3]) @ T[:3, :3]

    @property
    def robot(self) -> UrdfRig:
        assert self._robot is not None
        return self._robot

    def close(self) -> None:
        shutil.rmtree(self._dir, ignore_errors=True)
