"""A standing wearer's landmarks proportioned from body height (world frame: floor z = 0, between
the feet; x forward, y to the left, z up; metres). Numbers only: the mannequin's meshes are drawn
from these in app.export.urdf.mannequin, and the URDF's base is placed on ``right_shoulder``.

Heights, widths and segment lengths are Drillis & Contini's fractions of body height H, as
tabulated in Winter, *Biomechanics and Motor Control of Human Movement*, Fig. 4.1 (see
``shared/notes/reference-data.md``). Depths, girths and the head shape are not in that table:
they are plausible values for the paper's 1.8 m, 80 kg subject, scaled with H.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Drillis & Contini fractions of height H.
SHOULDER_Z = 0.818  # glenohumeral centre
CHIN_Z = 0.870
HIP_Z = 0.530  # hip joint (greater trochanter)
KNEE_Z = 0.285
ANKLE_Z = 0.039
SHOULDER_WIDTH = 0.259  # outer shoulder breadth
CHEST_WIDTH = 0.174
HIP_WIDTH = 0.191
FOOT_LENGTH = 0.152
FOOT_WIDTH = 0.055
HAND_LENGTH = 0.108
FOREARM_LENGTH = 0.146
# Assumed (not in the table): deltoid thickness lateral of the glenohumeral centre.
DELTOID = 0.025
# Torso cross-sections for H = 1.8 m: (z, half depth x, half width y, centre x), metres.
# Superellipse exponent 2.6: a rounded-rectangle section, flatter on the back than an ellipse.
_TORSO_18 = (
    (0.860, 0.070, 0.095, 0.000),
    (0.920, 0.105, 0.165, -0.005),
    (0.954, 0.110, 0.172, -0.005),
    (1.010, 0.104, 0.160, 0.000),
    (1.080, 0.097, 0.140, 0.005),
    (1.160, 0.100, 0.142, 0.008),
    (1.260, 0.110, 0.155, 0.012),
    (1.340, 0.112, 0.157, 0.010),
    (1.420, 0.106, 0.158, 0.004),
    (1.478, 0.088, 0.140, 0.000),
    (1.515, 0.060, 0.080, 0.000),
)
TORSO_EXPONENT = 2.6
_SECTION_POINTS = 28


@dataclass(frozen=True)
class Proportions:
    """Landmarks of a mannequin of height ``height_m`` (world frame, metres)."""

    height_m: float

    @property
    def scale(self) -> float:
        return self.height_m / 1.8

    @property
    def right_shoulder(self) -> np.ndarray:
        """Right glenohumeral centre: one deltoid thickness medial of the shoulder outline."""
        h = self.height_m
        return np.array([0.0, -(0.5 * SHOULDER_WIDTH - DELTOID) * h, SHOULDER_Z * h])

    @property
    def left_shoulder(self) -> np.ndarray:
        return self.right_shoulder * np.array([1.0, -1.0, 1.0])

    def arm_radii(self) -> tuple[float, float, float, float]:
        """Upper arm at shoulder and elbow, forearm at elbow and wrist, m."""
        s = self.scale
        return 0.046 * s, 0.037 * s, 0.039 * s, 0.026 * s

    @property
    def deltoid_radius(self) -> float:
        return 0.052 * self.scale

    def torso_section(self, z: float) -> tuple[float, float, float]:
        """(half depth, half width, centre x) of the torso at height z, linear between sections
        (clamped to the end sections outside the torso)."""
        t = np.asarray(_TORSO_18) * self.scale
        depth, width, x = (float(np.interp(z, t[:, 0], t[:, k])) for k in (1, 2, 3))
        return depth, width, x

    def back_x(self, y: float, z: float) -> float:
        """x of the torso's back surface at (y, z)."""
        hd, hw, xc = self.torso_section(z)
        u = min(abs(y) / hw, 0.999)
        return xc - hd * (1.0 - u**TORSO_EXPONENT) ** (1.0 / TORSO_EXPONENT)
