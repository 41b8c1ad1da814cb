"""The springs' installation geometry (Sect. 3.1, the model notes), numpy only.

Each spring's fixed end sits at distance c from its joint axis along the "up" axis of its
mounting frame and its moving end at distance b along the driven link, so its length is
d^2 = b^2 + c^2 - 2 b c cos(arm angle), the arm angle being the angle between the two arms.
For R1 the link hangs at th1 from -y and the anchor is up (+z): the arms align at th1 = -90 deg
and cos(arm angle) = -sin th1 (d1^2 = b1^2 + c1^2 + 2 b1 c1 sin th1). For R4 and R5 the link is
at th from +z: the arms align at th = 0 and cos(arm angle) = cos th.

:class:`SpringInstallation` holds one installed spring (joint, b, c, d0, k in SI) and gives its
length, extension, force, torque, lever arm, energy and its span over a joint range. The law
itself (length, tension, torque, the slack rule) is stated once in :mod:`app.springs.law`; this
class applies it to one installation. Over-extension is refused by the design
(app.design.design), never extrapolated here. Every spring computation (the model's torques,
the kernel's parameters, the design's checks, the studies' candidate checks, the optimisers)
reads the geometry from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from app.core.joints import JOINT_COLUMN, SPRING_JOINTS
from app.core.units import MM, N_PER_M_PER_N_PER_MM
from app.springs import law

__all__ = [
    "RANGE_GRID",
    "SPRING_JOINTS",
    "SpringInstallation",
    "arm_cos",
    "arm_cos_extremes",
    "range_angles_rad",
]

# joint angle where the spring's two arms align (cos = 1, shortest spring), rad; +pi: opposite
# (longest). R1's arms align a quarter turn before its zero: its arm angle is th1 + pi/2.
_ALIGNED_RAD = {"R1": -np.pi / 2, "R4": 0.0, "R5": 0.0}
RANGE_GRID = 721  # angles of the fine grid over a joint's range (plus the exact extremes)
COLLAPSE_FRACTION = 1e-6  # a spring shorter than this fraction of max(b, c) has met its anchor


def _arm_from_sincos(aligned_rad: float, s, c):
    """cos(arm angle) and its derivative d/dth from sin th, cos th (app.springs.law: arm_hinge
    for the arms aligned at 0, arm_r1 for -pi/2)."""
    return law.arm_hinge(s, c) if aligned_rad == 0.0 else law.arm_r1(s, c)


def arm_cos(joint: str, theta_rad) -> np.ndarray:
    """cos of the angle between the spring's two arms at absolute joint angle(s) th (rad):
    -sin th1 for R1, cos th for R4 and R5 (d^2 = b^2 + c^2 - 2 b c arm_cos)."""
    theta_rad = np.asarray(theta_rad, dtype=float)
    return _arm_from_sincos(_ALIGNED_RAD[joint], np.sin(theta_rad), np.cos(theta_rad))[0]


def range_angles_rad(joint: str, lo_rad: float, hi_rad: float, grid: int = RANGE_GRID):
    """A fine grid over [lo, hi] plus every angle inside where the arms align or point opposite
    (where d has its exact minimum or maximum), sorted, rad."""
    aligned = _ALIGNED_RAD[joint]
    first = int(np.ceil((lo_rad - aligned) / np.pi))
    last = int(np.floor((hi_rad - aligned) / np.pi))
    extremes = aligned + np.pi * np.arange(first, last + 1)
    return np.sort(np.concatenate([np.linspace(lo_rad, hi_rad, grid), extremes]))


@lru_cache(maxsize=256)
def arm_cos_extremes(joint: str, lo_rad: float, hi_rad: float) -> tuple[float, float]:
    """(min, max) of arm_cos over [lo, hi]: exact (the grid contains the extreme angles).
    Remembered per range: the optimisers ask for the same joint range thousands of times."""
    values = arm_cos(joint, range_angles_rad(joint, lo_rad, hi_rad))
    return float(values.min()), float(values.max())


@dataclass(frozen=True)
class SpringInstallation:
    """One balancing spring as installed: its joint ('R1', 'R4' or 'R5'), the attachment
    distance ``b_m`` along the driven link, the anchor distance ``c_m`` above the joint, the
    (equivalent) free length ``d0_m`` (m) and the stiffness ``k_n_per_m`` (N/m).

    Each number may be a float or an array (C,) of candidates (then every result broadcasts).
    Geometry-only uses (lengths, spans) may leave d0 and k out (NaN). The length formulas are
    homogeneous: lengths given in mm give lengths (and lever arms) in mm (app.studies.
    optimize_parts searches in mm that way). Angles are the joint's
    absolute angle th (rad), any shape (N,); complex angles work (complex-step tests).

    ``slack_below_m``: the length (m) below which the spring gives no force and no torque (a
    part: cable + L0, where its force would be F0 > 0, so F jumps from F0 to 0 there; the span's
    end itself is in the span); -inf (the default): an idealised spring, the paper's law
    everywhere. The energy k/2 (max(d, d_s) - d0)^2 stays continuous and -dU/dth is the torque.
    """

    joint: str
    b_m: float | np.ndarray
    c_m: float | np.ndarray
    d0_m: float | np.ndarray = float("nan")
    k_n_per_m: float | np.ndarray = float("nan")
    slack_below_m: float = float("-inf")

    def __post_init__(self) -> None:
        if self.joint not in _ALIGNED_RAD:
            raise KeyError(f"spring joint {self.joint!r}: expected one of {SPRING_JOINTS}")

    @classmethod
    def from_mm(
        cls,
        joint: str,
        b_mm,
        c_mm,
        d0_mm=float("nan"),
        k_n_per_mm=float("nan"),
        slack_below_mm: float = float("-inf"),
    ) -> SpringInstallation:
        """From the design file's units: b, c, d0, slack length in mm, k in N/mm."""
        return cls(
            joint, b_mm * MM, c_mm * MM, d0_mm * MM, k_n_per_mm * N_PER_M_PER_N_PER_MM,
            slack_below_mm * MM,
        )  # fmt: skip

    @property
    def has_slack(self) -> bool:
        """True for a part (a finite slack length), False for an idealised spring."""
        return bool(np.isfinite(self.slack_below_m))

    def can_slack(self, lo_rad: float, hi_rad: float) -> bool:
        """True when the spring goes slack somewhere in [lo, hi] (its shortest length there is
        below slack_below_m): the formulas of the compiled kernel do not hold for it."""
        return self.has_slack and bool(
            np.any(self.length_span_m(lo_rad, hi_rad)[0] < self.slack_below_m)
        )

    # ---- constants of the installation ------------------------------------------------------
    @property
    def column(self) -> int:
        """The joint's column in (N, 6) angle and torque arrays."""
        return JOINT_COLUMN[self.joint]

    @property
    def aligned_rad(self) -> float:
        """Joint angle where the two arms align (the spring is shortest), rad."""
        return _ALIGNED_RAD[self.joint]

    @cached_property
    def b2_plus_c2_m2(self):
        """b^2 + c^2, m^2: d^2 = b2_plus_c2 - two_bc cos(arm angle)."""
        return self.b_m * self.b_m + self.c_m * self.c_m

    @cached_property
    def two_bc_m2(self):
        """2 b c, m^2."""
        return 2.0 * self.b_m * self.c_m

    @cached_property
    def kbc_nm(self):
        """k b c, N*m: the spring torque is kbc (1 - d0/d) d(cos arm)/dth."""
        return self.k_n_per_m * self.b_m * self.c_m

    # ---- along the arm angle: cos(arm angle) (N,) and its derivative -------------------------
    def arm_from_sincos(self, s, c):
        """(cos of the arm angle, its derivative d/dth), from sin th and cos th of the joint."""
        return _arm_from_sincos(self.aligned_rad, s, c)

    def length_sq_from_arm(self, cos_arm):
        """d^2 = b^2 + c^2 - 2 b c cos(arm angle), m^2."""
        return self.b2_plus_c2_m2 - self.two_bc_m2 * cos_arm

    def length_from_arm(self, cos_arm):
        """Spring length d (anchor to attachment), m (:func:`app.springs.law.length`)."""
        return law.length(self.b2_plus_c2_m2, self.two_bc_m2, cos_arm)

    def torque_from_arm(self, cos_arm, dcos):
        """Spring torque about the joint, -dU/dth, N*m (:func:`app.springs.law.torque`; Eqs.
        45-47 read as in the notes: cos th1 for R1, sin th for R4 and R5)."""
        d = self.length_from_arm(cos_arm)
        return law.torque(self.kbc_nm, self.d0_m, self.slack_below_m, d, dcos)

    def lever_arm_from_arm(self, cos_arm, dcos):
        """Torque per newton of spring tension, m: b c dcos/dth / d."""
        return self.b_m * self.c_m * dcos / self.length_from_arm(cos_arm)

    # ---- at joint angles th (rad) -------------------------------------------------------------
    def _arm(self, theta_rad):
        theta_rad = np.asarray(theta_rad)
        return self.arm_from_sincos(np.sin(theta_rad), np.cos(theta_rad))

    def length_m(self, theta_rad):
        """Spring length d at joint angle(s) th, m."""
        return self.length_from_arm(self._arm(theta_rad)[0])

    def extension_m(self, theta_rad):
        """d - d0, m (negative: shorter than its free length, an extension spring is slack)."""
        return self.length_m(theta_rad) - self.d0_m

    def force_from_length(self, d_m):
        """Spring tension at length d (m): k (d - d0), 0 where slack (d < slack_below_m), N
        (:func:`app.springs.law.tension`)."""
        return law.tension(self.k_n_per_m, self.d0_m, self.slack_below_m, d_m)

    def force_n(self, theta_rad):
        """Spring tension k (d - d0) (0 where slack), N."""
        return self.force_from_length(self.length_m(theta_rad))

    def torque_nm(self, theta_rad):
        """Spring torque about the joint, N*m (:meth:`torque_from_arm`)."""
        return self.torque_from_arm(*self._arm(theta_rad))

    def lever_arm_m(self, theta_rad):
        """Torque per newton of tension, m (:meth:`lever_arm_from_arm`)."""
        return self.lever_arm_from_arm(*self._arm(theta_rad))

    def energy_j(self, theta_rad):
        """Stored energy U = k/2 (d - d0)^2, J (a slack part: the value at its slack length,
        constant, so that -dU/dth stays the torque)."""
        d = self.length_m(theta_rad)
        if self.has_slack:
            d = np.where(np.real(d) < self.slack_below_m, self.slack_below_m + 0.0 * d, d)
        x = d - self.d0_m
        return 0.5 * self.k_n_per_m * x * x

    # ---- over a joint range [lo, hi] (rad), exact ---------------------------------------------
    def arm_cos_span(self, lo_rad: float, hi_rad: float) -> tuple[float, float]:
        """(min, max) of cos(arm angle) over the range (:func:`arm_cos_extremes`)."""
        return arm_cos_extremes(self.joint, lo_rad, hi_rad)

    def length_span_m(self, lo_rad: float, hi_rad: float):
        """(shortest, longest) length over the range, m: exact, d falls as cos(arm) rises
        (the shortest clipped at 0 where the two ends can meet)."""
        cos_min, cos_max = self.arm_cos_span(lo_rad, hi_rad)
        shortest = np.sqrt(np.maximum(self.length_sq_from_arm(cos_max), 0.0))
        return shortest, self.length_from_arm(cos_min)

    def collapses(self, lo_rad: float, hi_rad: float):
        """True where the spring's two ends can meet within the range (b = c at the angle where
        the arms align): no torque is defined there, a design must refuse it."""
        cos_max = self.arm_cos_span(lo_rad, hi_rad)[1]
        limit = COLLAPSE_FRACTION * np.maximum(self.b_m, self.c_m)
        return self.length_sq_from_arm(cos_max) <= limit * limit
