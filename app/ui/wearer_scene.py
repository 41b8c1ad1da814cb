"""The wearer in the 3D scene (the Wearer tab, app/ui/panels/wearer.py): the two cuffs drawn
where they sit on the arm, coloured by their pressure on the skin (green comfortable, amber
uncomfortable, red painful: app.wearer.cuffs' thresholds), and the shoulder misalignment as a
short line from the device's shoulder joint S to the wearer's shoulder centre, labelled in mm.

Cheap by construction: the meshes are made once; a pose change assigns only the positions,
orientations, colours and the label text that changed (each assignment is a message to every
browser)."""

from __future__ import annotations

import numpy as np
import trimesh
import viser

from app.core.units import MM

CUFF_OPACITY = 0.6
MISALIGNMENT_RGB = (190, 75, 219)  # violet: apart from the springs' red/blue and the rings
CUFFS = ("upper_arm", "forearm")
# the label below the wearer's shoulder centre, under the lower of the load rings' labels
# (app.ui.panels.load: 6 cm below its joint, text downward)
LABEL_OFFSET_M = np.array([0.0, 0.0, -0.12])


def _wxyz_z_to(u: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion turning +z onto the unit vector ``u`` (the shortest turn)."""
    z = np.array([0.0, 0.0, 1.0])
    c = float(np.dot(z, u))
    if c < -1.0 + 1e-12:
        return (0.0, 1.0, 0.0, 0.0)
    axis = np.cross(z, u)
    w = np.sqrt((1.0 + c) / 2.0)
    xyz = axis / (2.0 * w)
    return (float(w), float(xyz[0]), float(xyz[1]), float(xyz[2]))


class WearerScene:
    """The cuffs and the misalignment line; ``radii_mm`` and ``widths_mm`` per cuff (upper arm,
    forearm): the limb's radius at the cuff and the cuff's width."""

    def __init__(
        self,
        api: viser.SceneApi,
        radii_mm: tuple[float, float],
        widths_mm: tuple[float, float],
    ):
        self._api = api
        self._sent: dict[str, dict[str, object]] = {}
        self.cuffs: dict[str, viser.MeshHandle] = {}
        for name, r, w in zip(CUFFS, radii_mm, widths_mm, strict=True):
            # a little wider than the limb so that it shows around the mannequin's arm
            mesh = trimesh.creation.cylinder(radius=1.15 * r * MM, height=w * MM, sections=24)
            self.cuffs[name] = api.add_mesh_simple(
                f"/wearer/cuff_{name}",
                vertices=mesh.vertices.astype(np.float32),
                faces=mesh.faces.astype(np.uint32),
                color=(47, 158, 68),
                opacity=CUFF_OPACITY,
                cast_shadow=False,
                receive_shadow=False,
            )
        self.misalignment = api.add_line_segments(
            "/wearer/misalignment",
            points=np.zeros((1, 2, 3), dtype=np.float32),
            colors=np.full((1, 2, 3), MISALIGNMENT_RGB, dtype=np.uint8),
            thickness=0.02,
        )
        self.label = api.add_label(
            "/wearer/misalignment_label", "", font_screen_scale=0.8, anchor="top-left"
        )

    def draw(
        self,
        centres_world: dict[str, np.ndarray],
        axes_world: dict[str, np.ndarray],
        rgb: dict[str, tuple[int, int, int]],
        s_world: np.ndarray,
        wearer_world: np.ndarray,
        misalignment_mm: float,
    ) -> None:
        """Place each cuff (its centre and the limb's direction, world frame, m) in its colour,
        and the line from S to the wearer's shoulder centre (world, m) with its label."""
        for name in CUFFS:
            self._set(
                name,
                self.cuffs[name],
                position=tuple(round(float(v), 5) for v in centres_world[name]),
                wxyz=tuple(round(v, 5) for v in _wxyz_z_to(axes_world[name])),
                color=tuple(int(c) for c in rgb[name]),
            )
        seg = np.stack([s_world, wearer_world])[None].astype(np.float32)
        if not np.array_equal(np.asarray(self.misalignment.points), seg):
            self.misalignment.points = seg
        self._set(
            "label",
            self.label,
            text=f"shoulder misalignment {misalignment_mm:.0f} mm",
            position=tuple(round(float(v), 4) for v in wearer_world + LABEL_OFFSET_M),
        )

    def _set(self, key: str, handle: viser.SceneNodeHandle, **props: object) -> None:
        sent = self._sent.setdefault(key, {})
        for k, v in props.items():
            if sent.get(k) != v:
                setattr(handle, k, v)
                sent[k] = v

    def set_visible(self, on: bool) -> None:
        for h in (*self.cuffs.values(), self.misalignment, self.label):
            if h.visible != on:
                h.visible = on
