"""The wearer's angles in closed form (the conventions: app.wearer.anatomy's docstring).

Everything is elementwise on (N,) arrays of the joint angles' sines and cosines, no (N, 3, 3)
stacks and no matrix products: R3 = Rz(th0) Rx(th2) Rz(th3) (Euler Z-X-Z, the chain's frame 3)
applied to (sin a, 0, cos a) gives the upper arm (a = th4), the forearm (a = th5) and X_h
(a = th4 - 90 deg); Z_h is -R3's y column; the thorax axes are the global x, z and -y. Each angle
of :class:`Angles` is computed when first read, so a check needs only what it reads.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

_EPS = 1e-9


def _wrap_deg(a: np.ndarray) -> np.ndarray:
    return (a + 180.0) % 360.0 - 180.0


def _in_global(r3: tuple, s: np.ndarray, c: np.ndarray) -> tuple:
    """R3 (s, 0, c) in global axes, (x, y, z) each (N,), with R3 = Rz(th0) Rx(th2) Rz(th3)
    written out elementwise; ``r3`` = (sin th0, cos th0, sin th2, cos th2, sin th3, cos th3).
    u4 is (s, c) = (sin th4, cos th4), u5 (sin th5, cos th5), X_h (-cos th4, sin th4)."""
    s0, c0, s2, c2, s3, c3 = r3
    x3, y3 = c3 * s, s3 * s  # Rz(th3) (s, 0, c) = (c3 s, s3 s, c)
    y2, z2 = c2 * y3 - s2 * c, s2 * y3 + c2 * c  # then Rx(th2)
    return c0 * x3 - s0 * y2, s0 * x3 + c0 * y2, z2  # then Rz(th0)


def _elbow_axis(r3: tuple) -> tuple:
    """Z_h = -y3 = -R3 (0, 1, 0) in global axes, (x, y, z) each (N,), elementwise."""
    s0, c0, s2, c2, s3, c3 = r3
    y2, z2 = c2 * c3, s2 * c3  # Rx(th2) Rz(th3) (0, 1, 0) = (-s3, c2 c3, s2 c3)
    return c0 * s3 + s0 * y2, s0 * s3 - c0 * y2, -z2  # Rz(th0), negated


class Angles:
    """The wearer's angles at N poses, degrees, each (N,), from the absolute joint angles
    ``theta`` (N, 6) rad. Each angle is computed on first access and kept (a range-of-motion
    check that reads elbow flexion, humeral elevation and plane of elevation pays for those
    three only); read-only."""

    FIELDS = (
        "elbow_flexion_deg",
        "humeral_elevation_deg",
        "plane_of_elevation_deg",
        "isb_axial_rotation_deg",
        "humeral_rotation_deg",
        "forearm_elevation_deg",  # the forearm's angle from the trunk's downward axis
        "forearm_plane_deg",  # its direction seen from above: 0 lateral, 90 forward
    )
    theta: np.ndarray  # (N, 6) rad, set once in __init__

    def __init__(self, theta: np.ndarray):
        object.__setattr__(self, "theta", theta)

    def __setattr__(self, name: str, value) -> None:
        raise AttributeError(f"Angles is read-only: {name} cannot be set")

    def __repr__(self) -> str:
        return f"Angles({len(self.theta)} poses)"

    def _sincos(self, joint: int) -> tuple[np.ndarray, np.ndarray]:
        t = self.theta[:, joint]
        return np.sin(t), np.cos(t)

    @cached_property
    def _r3(self) -> tuple:  # sin, cos of th0, th2, th3: R3 = Rz(th0) Rx(th2) Rz(th3)
        return (*self._sincos(0), *self._sincos(2), *self._sincos(3))

    @cached_property
    def _th4(self) -> tuple[np.ndarray, np.ndarray]:
        return self._sincos(4)

    @cached_property
    def upper_arm(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The upper arm's direction u4 (S to the elbow), global axes: (x, y, z), each (N,)."""
        return _in_global(self._r3, *self._th4)

    @cached_property
    def _cos_elevation(self) -> np.ndarray:  # Y_h . Y_t = -u4 . z
        return np.clip(-self.upper_arm[2], -1.0, 1.0)

    @cached_property
    def _lifted(self) -> np.ndarray:  # where the plane of elevation is defined
        c = self._cos_elevation
        return np.sqrt(np.maximum(1.0 - c * c, 0.0)) > _EPS

    @cached_property
    def _axial(self) -> np.ndarray:
        """ISB's axial rotation where lifted, the twist about the vertical where hanging, deg.
        R_h/t's columns X_h, Y_h, Z_h in thorax axes (x, z, -y of the global ones):
        axial = atan2(-R[1, 0], R[1, 2]); hanging, R = Ry(plane + axial) and its sum is
        atan2(R[0, 2], R[0, 0])."""
        s4, c4 = self._th4
        xh = _in_global(self._r3, -c4, s4)  # X_h = R3 (-c4, 0, s4)
        zh = _elbow_axis(self._r3)
        axial = np.degrees(np.arctan2(-xh[2], zh[2]))
        hanging_twist = np.degrees(np.arctan2(zh[0], xh[0]))
        return np.where(self._lifted, axial, hanging_twist)

    @cached_property
    def elbow_flexion_deg(self) -> np.ndarray:
        return np.degrees(self.theta[:, 4] - self.theta[:, 5])

    @cached_property
    def humeral_elevation_deg(self) -> np.ndarray:
        return np.degrees(np.arccos(self._cos_elevation))

    @cached_property
    def plane_of_elevation_deg(self) -> np.ndarray:
        # column Y_h = (sa sb, cb, ca sb) with sb = -sin(elevation): atan2(u4 . x, -u4 . y)
        x, y, _ = self.upper_arm
        return np.where(self._lifted, np.degrees(np.arctan2(x, -y)), 0.0)

    @cached_property
    def isb_axial_rotation_deg(self) -> np.ndarray:
        return np.where(self._lifted, self._axial, 0.0)

    @cached_property
    def humeral_rotation_deg(self) -> np.ndarray:
        return _wrap_deg(
            np.where(self._lifted, self.plane_of_elevation_deg + self._axial, self._axial)
        )

    @cached_property
    def _u5(self) -> tuple:  # the forearm's direction u5 = R3 (sin th5, 0, cos th5)
        return _in_global(self._r3, *self._sincos(5))

    @cached_property
    def forearm_elevation_deg(self) -> np.ndarray:
        return np.degrees(np.arccos(np.clip(-self._u5[2], -1.0, 1.0)))

    @cached_property
    def forearm_plane_deg(self) -> np.ndarray:
        x, y, _ = self._u5
        return np.degrees(np.arctan2(x, -y))


def humerus_in_thorax(theta: np.ndarray) -> np.ndarray:
    """R_h/t (N, 3, 3): the humerus axes (columns X_h, Y_h, Z_h) in thorax axes, from the
    absolute joint angles ``theta`` (N, 6) rad, closed form (elementwise, as :class:`Angles`)."""
    a = Angles(theta)
    s4, c4 = a._th4
    xh = _in_global(a._r3, -c4, s4)
    yh = tuple(-v for v in a.upper_arm)
    zh = _elbow_axis(a._r3)
    out = np.empty((len(theta), 3, 3))
    for j, (x, y, z) in enumerate((xh, yh, zh)):  # thorax axes: X_t = x, Y_t = z, Z_t = -y
        out[:, 0, j], out[:, 1, j], out[:, 2, j] = x, z, -y
    return out
