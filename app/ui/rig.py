"""A URDF drawn in viser whose joints can be moved one at a time.

viser's ``ViserUrdf.update_cfg`` recomputes and re-sends every joint frame (18 here) on each
call: 3.8 ms of a 4.3 ms slider event. A slider moves one joint, so this rig sends only the
frames of the joints that changed (the joint and the mimic joints that follow it). The frame
of a revolute joint turns about its axis at a fixed origin: only its orientation is sent.

Node names follow the URDF's link tree (``/exo/visual/<link>/<child link>/...``), as
``ViserUrdf`` names them, so that other scene nodes can be attached below a joint's frame
(``frame_name``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
import viser
import yourdfpy
from viser import transforms as tf


@dataclass
class _Follower:
    """One joint frame driven by an actuated joint: q = multiplier * q_actuated + offset."""

    frame: viser.FrameHandle
    origin: tf.SO3  # rotation of the joint's origin (parent -> joint frame at q = 0)
    origin_wxyz: tuple[float, float, float, float]
    axis: np.ndarray  # unit axis in the joint frame
    multiplier: float
    offset: float
    revolute: bool
    origin_xyz: np.ndarray


class UrdfRig:
    """The URDF's links as viser frames and meshes. ``set(i, q)`` moves actuated joint ``i``."""

    def __init__(
        self,
        scene: viser.SceneApi,
        urdf_path: Path,
        root: str = "/exo",
        ghost: tuple[tuple[int, int, int], float] | None = None,
        skip_links: tuple[str, ...] = (),
    ):
        """``ghost``: (RGB, opacity) drawn instead of the meshes' own colours; ``skip_links``:
        links whose name starts with one of these get no mesh (the mannequin in a ghost)."""
        self.urdf = yourdfpy.URDF.load(
            str(urdf_path),
            build_scene_graph=True,
            load_meshes=True,
            build_collision_scene_graph=False,
        )
        self.root = root
        self._nodes: list[viser.SceneNodeHandle] = [scene.add_frame(root, show_axes=False)]
        joints = list(self.urdf.joint_map.values())
        parent_joint = {j.child: j for j in joints}
        self._link_path: dict[str, str] = {}
        self._frames: dict[str, viser.FrameHandle] = {}
        self._parent_link = {j.child: j.parent for j in joints}

        def path(link: str) -> str:
            if link not in self._link_path:
                j = parent_joint.get(link)
                self._link_path[link] = (
                    f"{root}/{link}" if j is None else f"{path(j.parent)}/{link}"
                )
            return self._link_path[link]

        self.actuated: tuple[str, ...] = tuple(self.urdf.actuated_joint_names)
        self._followers: dict[str, list[_Follower]] = {n: [] for n in self.actuated}
        for j in joints:
            origin = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
            frame = scene.add_frame(
                path(j.child),
                show_axes=False,
                wxyz=tf.SO3.from_matrix(origin[:3, :3]).wxyz,
                position=origin[:3, 3],
            )
            self._nodes.append(frame)
            self._frames[j.child] = frame
            if j.type == "fixed":
                continue
            driver, mult, off = j.name, 1.0, 0.0
            w, x, y, z = tf.SO3.from_matrix(origin[:3, :3]).wxyz
            if j.mimic is not None:
                driver, mult, off = j.mimic.joint, float(j.mimic.multiplier), float(j.mimic.offset)
            if driver not in self._followers:
                raise ValueError(f"joint {j.name} follows {driver}, which is not actuated")
            self._followers[driver].append(
                _Follower(
                    frame=frame,
                    origin=tf.SO3.from_matrix(origin[:3, :3]),
                    origin_wxyz=(float(w), float(x), float(y), float(z)),
                    axis=np.asarray(j.axis, dtype=float) / np.linalg.norm(j.axis),
                    multiplier=mult,
                    offset=off,
                    revolute=j.type in ("revolute", "continuous"),
                    origin_xyz=origin[:3, 3],
                )
            )
        scene_graph = self.urdf.scene
        for geom_name, mesh in scene_graph.geometry.items():
            assert isinstance(mesh, trimesh.Trimesh)
            link = scene_graph.graph.transforms.parents[geom_name]
            T = self.urdf.get_transform(geom_name, link)
            if skip_links and link.startswith(skip_links):
                continue
            mesh = mesh.copy()
            mesh.apply_transform(T)
            name = f"{path(link)}/{geom_name}"
            if ghost is None:
                self._nodes.append(scene.add_mesh_trimesh(name, mesh))
            else:
                rgb, opacity = ghost
                node = scene.add_mesh_simple(
                    name,
                    vertices=mesh.vertices.astype(np.float32),
                    faces=mesh.faces.astype(np.uint32),
                    color=rgb,
                    opacity=opacity,
                    cast_shadow=False,
                    receive_shadow=False,
                )
                self._nodes.append(node)
        self._q = np.full(len(self.actuated), np.nan)

    def frame_name(self, joint: str) -> str:
        """The scene name of ``joint``'s frame (its child link), for nodes that move with it."""
        return self._link_path[self.urdf.joint_map[joint].child]

    def link_pose(self, link: str) -> np.ndarray:
        """4x4 pose of ``link`` in the rig's root frame, from the poses the frames were sent."""
        T = np.eye(4)
        while link in self._frames:
            f = self._frames[link]
            T = tf.SE3.from_rotation_and_translation(tf.SO3(f.wxyz), f.position).as_matrix() @ T
            link = self._parent_link[link]
        return T

    def set_all(self, q: Sequence[float]) -> None:
        for i, v in enumerate(q):
            self.set(i, float(v))

    def set(self, i: int, q: float) -> None:
        """Move actuated joint ``i`` (in ``self.actuated`` order) to ``q`` (rad or m)."""
        if self._q[i] == q:
            return
        self._q[i] = q
        for f in self._followers[self.actuated[i]]:
            v = f.multiplier * q + f.offset
            if f.revolute:
                f.frame.wxyz = _turn(f.origin_wxyz, f.axis, v)
            else:
                f.frame.position = f.origin_xyz + f.origin.apply(f.axis * v)

    def remove(self) -> None:
        for node in reversed(self._nodes):  # children first: no "already removed" warnings
            node.remove()
        self._nodes = []


def _turn(
    q: tuple[float, float, float, float], axis: np.ndarray, angle: float
) -> tuple[float, float, float, float]:
    """q * (rotation by ``angle`` about unit ``axis``), quaternions (w, x, y, z). Plain floats:
    viser's SO3 product takes 0.3 ms per call through its array machinery, this 2 us."""
    h = 0.5 * angle
    c, s = math.cos(h), math.sin(h)
    bw, bx, by, bz = c, s * float(axis[0]), s * float(axis[1]), s * float(axis[2])
    aw, ax, ay, az = q
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )
