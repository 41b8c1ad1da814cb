"""The 3D scene: mannequin + exoskeleton URDF, springs, workspace cloud (viser)."""

from __future__ import annotations

import shutil
import tempfile
import warnings
from pathlib import Path

import numpy as np
import viser
from viser.extras import ViserUrdf

from ..design import Design
from ..model import Evaluation
from ..springs import endpoints
from ..urdf import ACTUATED_JOINTS, T_world_base, write_urdf_folder

# Colour ramp (viridis anchors) for scalar fields, 0..1 -> RGB 0..255.
_RAMP = np.array(
    [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], dtype=float
)
RAMP_CSS = (
    "linear-gradient(to right, "
    + ", ".join(f"rgb({int(r)},{int(g)},{int(b)})" for r, g, b in _RAMP)
    + ")"
)
GREY = np.array([150, 150, 150], dtype=np.uint8)


def ramp_colors(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Map values to uint8 RGB (N, 3) on the viridis-like ramp between lo and hi."""
    span = hi - lo if hi > lo else 1.0
    x = np.clip((np.asarray(values, dtype=float) - lo) / span, 0.0, 1.0) * (len(_RAMP) - 1)
    i = np.minimum(x.astype(int), len(_RAMP) - 2)
    f = (x - i)[:, None]
    return (_RAMP[i] * (1 - f) + _RAMP[i + 1] * f).astype(np.uint8)


def tension_colors(force_n: np.ndarray, scale_n: float = 60.0) -> np.ndarray:
    """Spring colour by force: grey at rest, red when stretched, blue when compressed."""
    x = np.clip(np.asarray(force_n) / scale_n, -1.0, 1.0)[:, None]
    rest = np.array([170.0, 170.0, 170.0])
    stretched = np.array([224.0, 49.0, 49.0])
    compressed = np.array([34.0, 139.0, 230.0])
    out = np.where(x >= 0, rest + (stretched - rest) * x, rest + (compressed - rest) * (-x))
    return out.astype(np.uint8)


def _transform(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ T[:3, :3].T + T[:3, 3]


class Scene:
    """Owns every scene node. Call from one thread at a time (the app holds a lock)."""

    def __init__(self, server: viser.ViserServer):
        self.server = server
        self._dir = Path(tempfile.mkdtemp(prefix="exoproto-urdf-"))
        self._robot: ViserUrdf | None = None
        self._generation = 0
        self.T_world_base = np.eye(4)
        self._workspace: viser.PointCloudHandle | None = None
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

    def load_robot(self, design: Design, height_m: float) -> None:
        """(Re)generate the URDF for ``design`` and show it; the old robot is removed."""
        self._generation += 1
        folder = self._dir / f"gen{self._generation}"
        urdf_path = write_urdf_folder(design, folder, height_m=height_m)
        if self._robot is not None:
            with warnings.catch_warnings():
                # ViserUrdf.remove() removes each mesh after its parent frame already took it
                # along, and warns for each; the scene ends up clean either way.
                warnings.filterwarnings("ignore", "Attempted to remove already removed node")
                self._robot.remove()
        self.T_world_base = np.asarray(T_world_base(design, height_m=height_m), dtype=float)
        self._robot = ViserUrdf(self.server, Path(urdf_path), root_node_name="/exo")
        self._robot_joint_order = self._robot.get_actuated_joint_names()
        old = self._dir / f"gen{self._generation - 1}"
        if old.exists():
            shutil.rmtree(old, ignore_errors=True)

    def set_pose(self, design: Design, ev: Evaluation) -> None:
        """Move the robot to ``ev``'s first pose and redraw the springs."""
        assert self._robot is not None
        values = dict(zip(ACTUATED_JOINTS, ev.dtheta[0], strict=True))
        self._robot.update_cfg(np.array([values[n] for n in self._robot_joint_order]))
        kin = ev.kinematics
        ends = endpoints(design, kin.T_base_frame[:1], ev.theta[:1])[0]  # (3, 2, 3) base
        world = _transform(self.T_world_base, ends.reshape(-1, 3)).reshape(3, 2, 3)
        colors = np.repeat(tension_colors(ev.spring_force[0])[:, None, :], 2, axis=1)
        self._springs.points = world.astype(np.float32)
        self._springs.colors = colors

    def show_workspace(self, Q_base: np.ndarray | None, colors: np.ndarray | None) -> None:
        """Show (or, with None, hide) the workspace cloud; points in the base frame, m."""
        if Q_base is None or colors is None:
            if self._workspace is not None:
                self._workspace.visible = False
            return
        pts = _transform(self.T_world_base, Q_base).astype(np.float32)
        if self._workspace is None:
            self._workspace = self.server.scene.add_point_cloud(
                "/workspace", points=pts, colors=colors, point_size=0.004, point_shape="circle"
            )
        else:
            self._workspace.points = pts
            self._workspace.colors = colors
            self._workspace.visible = True

    def close(self) -> None:
        shutil.rmtree(self._dir, ignore_errors=True)
