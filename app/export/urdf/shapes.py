"""Low-poly mesh primitives for the visual geometry (numpy + trimesh, metres).

Every helper returns a watertight ``trimesh.Trimesh`` in the caller's frame. Triangle counts
stay modest because the browser renders in software (SwiftShader).
"""

from __future__ import annotations

from typing import cast

import numpy as np
import trimesh

SPHERE_SUBDIVISIONS = 2  # 320 faces per sphere
TUBE_SECTIONS = 16


def _unit(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def frame_along(p0, p1, normal) -> np.ndarray:
    """4x4 with origin at the midpoint of p0-p1, x along p0->p1, z along ``normal``
    (orthogonalised against x)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    ex = _unit(p1 - p0)
    n = np.asarray(normal, float)
    ez = _unit(n - ex * (n @ ex))
    ey = np.cross(ez, ex)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = ex, ey, ez, 0.5 * (p0 + p1)
    return T


def bar(p0, p1, width: float, thickness: float, normal, overhang: float = 0.0) -> trimesh.Trimesh:
    """Rectangular bar from p0 to p1 (extended by ``overhang`` at both ends); ``thickness``
    along ``normal`` (e.g. the joint axis), ``width`` across in the remaining direction."""
    length = float(np.linalg.norm(np.asarray(p1, float) - np.asarray(p0, float))) + 2 * overhang
    return trimesh.creation.box(
        extents=(length, width, thickness), transform=frame_along(p0, p1, normal)
    )


def box(center, extents) -> trimesh.Trimesh:
    T = np.eye(4)
    T[:3, 3] = center
    return trimesh.creation.box(extents=extents, transform=T)


def cylinder(center, axis, radius: float, length: float, sections: int = 24) -> trimesh.Trimesh:
    """Solid cylinder centred at ``center`` along ``axis``."""
    c, a = np.asarray(center, float), _unit(axis)
    seg = np.array([c - 0.5 * length * a, c + 0.5 * length * a])
    return trimesh.creation.cylinder(radius=radius, segment=seg, sections=sections)


def ring(center, axis, r_in: float, r_out: float, length: float) -> trimesh.Trimesh:
    """Annular cuff centred at ``center`` along ``axis``."""
    c, a = np.asarray(center, float), _unit(axis)
    seg = np.array([c - 0.5 * length * a, c + 0.5 * length * a])
    return trimesh.creation.annulus(r_min=r_in, r_max=r_out, segment=seg, sections=28)


def _unit_sphere() -> np.ndarray:
    return trimesh.creation.icosphere(subdivisions=SPHERE_SUBDIVISIONS).vertices


_SPHERE = _unit_sphere()
_SPHERE_LOW = trimesh.creation.icosphere(subdivisions=1).vertices


def sphere(center, radius: float) -> trimesh.Trimesh:
    m = trimesh.creation.icosphere(subdivisions=SPHERE_SUBDIVISIONS, radius=radius)
    m.apply_translation(center)
    return m


def ellipsoid(center, semi_axes, rotation: np.ndarray | None = None) -> trimesh.Trimesh:
    """Ellipsoid with semi-axes along the columns of ``rotation`` (identity by default)."""
    m = trimesh.creation.icosphere(subdivisions=SPHERE_SUBDIVISIONS)
    v = m.vertices * np.asarray(semi_axes, float)
    if rotation is not None:
        v = v @ np.asarray(rotation, float).T
    return trimesh.Trimesh(v + np.asarray(center, float), m.faces, process=False)


def hull_of_spheres(centers, radii, low: bool = False) -> trimesh.Trimesh:
    """Convex hull of spheres: a tapered capsule for two spheres, a rounded block for more."""
    unit = _SPHERE_LOW if low else _SPHERE
    pts = np.concatenate(
        [np.asarray(c, float) + r * unit for c, r in zip(centers, radii, strict=True)]
    )
    return trimesh.convex.convex_hull(pts)


def superellipse(a: float, b: float, n: float, count: int) -> np.ndarray:
    """(count, 2) points on |x/a|^n + |y/b|^n = 1, starting at +x, counter-clockwise."""
    t = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    e = 2.0 / n
    return np.stack([a * np.sign(c) * np.abs(c) ** e, b * np.sign(s) * np.abs(s) ** e], -1)


def loft(rings: list[np.ndarray], zs: list[float]) -> trimesh.Trimesh:
    """Closed surface through horizontal rings: ``rings[k]`` is (M, 2) xy points at height
    ``zs[k]`` (same M, same start and winding); the first and last rings are capped."""
    m = len(rings[0])
    verts = [np.column_stack([r, np.full(m, z)]) for r, z in zip(rings, zs, strict=True)]
    v = np.concatenate(
        verts + [np.array([[*rings[0].mean(0), zs[0]], [*rings[-1].mean(0), zs[-1]]])]
    )
    faces = []
    idx = np.arange(m)
    nxt = (idx + 1) % m
    for k in range(len(rings) - 1):
        a, b = k * m + idx, k * m + nxt
        c, d = (k + 1) * m + idx, (k + 1) * m + nxt
        faces.append(np.stack([a, b, d], -1))
        faces.append(np.stack([a, d, c], -1))
    bottom, top = len(v) - 2, len(v) - 1
    faces.append(np.stack([np.full(m, bottom), nxt, idx], -1))
    last = (len(rings) - 1) * m
    faces.append(np.stack([np.full(m, top), last + idx, last + nxt], -1))
    mesh = trimesh.Trimesh(v, np.concatenate(faces), process=False)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def grid_shell(outer: np.ndarray, inner: np.ndarray) -> trimesh.Trimesh:
    """Closed slab between two (R, C, 3) point grids of the same shape (e.g. a curved plate)."""
    r, c, _ = outer.shape
    v = np.concatenate([outer.reshape(-1, 3), inner.reshape(-1, 3)])
    off = r * c

    def quad_faces(ids: np.ndarray) -> np.ndarray:
        a, b, cc, d = ids[:-1, :-1], ids[:-1, 1:], ids[1:, :-1], ids[1:, 1:]
        return np.concatenate(
            [np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, cc], -1).reshape(-1, 3)]
        )

    ids = np.arange(off).reshape(r, c)
    faces = [quad_faces(ids), quad_faces(ids + off)[:, ::-1]]
    # side walls: walk the border of the grid and join outer to inner
    border = np.concatenate([ids[0, :], ids[1:, -1], ids[-1, -2::-1], ids[-2:0:-1, 0]])
    nb = np.roll(border, -1)
    faces.append(np.stack([border, border + off, nb], -1))
    faces.append(np.stack([nb, border + off, nb + off], -1))
    mesh = trimesh.Trimesh(v, np.concatenate(faces), process=False)
    trimesh.repair.fix_normals(mesh)
    return mesh


def merge(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    # typed as any Geometry (it joins paths too); meshes in, one mesh out
    return cast(trimesh.Trimesh, trimesh.util.concatenate(meshes))
