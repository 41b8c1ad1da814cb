"""``evaluate``: one design and a batch of joint increments in, every model quantity out (SI)."""

from __future__ import annotations

import warnings
from functools import cached_property

import numpy as np

from app.core.errors import InputError
from app.design import kinematics
from app.design.design import Design
from app.model import springs
from app.model.kernel import torques


class Evaluation:
    """The model's answer for one design and N poses. SI units throughout.

    dtheta: (N, 6) joint increments, rad.   theta: (N, 6) absolute angles, rad.
    holding: (N, 6) holding torque tau = dV/dth, N*m (what an actuator supplies to hold).
    spring: (N, 3) torque each spring (R1, R4, R5) applies about its joint, N*m.
    balanced: (N, 6) holding - spring (R0, R2, R3 unchanged), N*m.
    stiffness: (3,) stiffness in use for R1, R4, R5, N/m.
    velocity, acceleration: (N, 6) rad/s, rad/s^2, or None (static, the paper's model).
    inertial: (N, 6) the part of the joint torque due to motion, M(q) a + C(q, v) v, N*m, by
        the recursive Newton-Euler algorithm of ``app.model.rnea`` on the design's kinematic
        tree (the URDF's; tested against Pinocchio's RNEA); exactly zero when velocity and
        acceleration are both None.
    required: (N, 6) balanced + inertial, N*m: what the motors (and at R0, R1 the wearer's
        shoulder girdle) must supply.
    holding, spring and balanced come from one pass of the kernel; theta, Q, kinematics,
    spring_length, inertial: computed on first access.
    """

    def __init__(
        self,
        design: Design,
        dtheta: np.ndarray,
        velocity: np.ndarray | None = None,
        acceleration: np.ndarray | None = None,
    ):
        self.design = design
        self.dtheta = dtheta
        self.velocity = velocity
        self.acceleration = acceleration
        theta0 = np.radians(np.asarray(design.theta0_deg))
        self.holding, self.spring, self.balanced = torques(design, dtheta, theta0)
        self.stiffness = np.array(springs.stiffness_n_per_mm(design)) * 1e3

    @cached_property
    def theta(self) -> np.ndarray:
        """Absolute angles th0 + dth, rad, (N, 6): the same sums the torques were computed at."""
        return kinematics.theta_rad(self.design, self.dtheta)

    def __len__(self) -> int:
        return self.dtheta.shape[0]

    @cached_property
    def inertial(self) -> np.ndarray:
        """M(q) a + C(q, v) v in N*m, (N, 6); zeros when the motion is not given."""
        if self.velocity is None and self.acceleration is None:
            return np.zeros_like(self.holding)
        from app.model.rnea import inverse_dynamics  # loaded only for motion

        zero = np.zeros_like(self.dtheta)
        v = zero if self.velocity is None else self.velocity
        a = zero if self.acceleration is None else self.acceleration
        return inverse_dynamics(self.design, self.dtheta, v, a)

    @cached_property
    def required(self) -> np.ndarray:
        """balanced + inertial, N*m, (N, 6): what the motors must supply."""
        return self.balanced + self.inertial

    @cached_property
    def Q(self) -> np.ndarray:  # noqa: N802 - the paper's symbol
        """End effector (Eq. 18), m, (N, 3), base frame."""
        return kinematics.end_effector(self.design, self.theta)

    @cached_property
    def kinematics(self) -> kinematics.Kinematics:
        return kinematics.forward(self.design, self.theta)

    @cached_property
    def spring_length(self) -> np.ndarray:
        """d1, d4, d5 in m, (N, 3)."""
        return springs.lengths_from_sincos(self.design, np.sin(self.theta), np.cos(self.theta))

    @cached_property
    def spring_force(self) -> np.ndarray:
        """Spring force k (d - d0) in N, (N, 3): positive in tension; 0 where a catalogue part
        is slack (app.springs.geometry's one rule)."""
        return springs.forces_from_lengths(self.design, self.spring_length)

    @property
    def free_length(self) -> np.ndarray:
        return np.array([self.design.spring(j)[2] for j in springs.SPRING_JOINTS]) * 1e-3


_RANGE_TOL_RAD = 1e-9  # increments this far past a limit count as on it (degree round trips)
_warned_degrees = False


def _column_extremes(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-column min and max of a C-ordered (N, 6) array. numpy reduces along axis 0 of a
    narrow array ten times slower than over wide rows, so blocks of 100 poses are laid out as
    rows of 600 first."""
    n = (x.shape[0] // 100) * 100
    parts_min, parts_max = [], []
    if n:
        wide = np.ascontiguousarray(x[:n]).reshape(-1, 600)
        parts_min.append(wide.min(axis=0).reshape(-1, 6).min(axis=0))
        parts_max.append(wide.max(axis=0).reshape(-1, 6).max(axis=0))
    if n < x.shape[0]:
        parts_min.append(x[n:].min(axis=0))
        parts_max.append(x[n:].max(axis=0))
    return np.min(parts_min, axis=0), np.max(parts_max, axis=0)


def within_limits(
    design: Design, dtheta_rad: np.ndarray, clip: bool = False, name: str = "dtheta"
) -> np.ndarray:
    """``dtheta_rad`` (N, 6) checked against the design's permitted increments (Table 2).

    Outside them: an InputError naming the element, the value and the range, or, with
    ``clip``, the values clipped onto the range. Warns once per process when the values look
    like degrees (some |value| > pi rad: no joint of a valid design can turn that far).
    """
    global _warned_degrees
    lo = np.radians(design.dtheta_min_deg)
    hi = np.radians(design.dtheta_max_deg)
    if dtheta_rad.size == 0:
        return dtheta_rad
    # two reductions over the batch, then six comparisons: the check costs little next to the
    # torques; the element-wise search runs only when something is outside
    col_min, col_max = _column_extremes(dtheta_rad)
    largest = float(max(-col_min.min(), col_max.max()))
    looks_like_degrees = largest > np.pi
    if looks_like_degrees and not _warned_degrees:
        _warned_degrees = True
        warnings.warn(
            f"{name} has values above pi rad (largest {largest:.4g}): these look like degrees; "
            "evaluate() takes radians (use np.radians)",
            stacklevel=3,
        )
    if np.all(col_min >= lo - _RANGE_TOL_RAD) and np.all(col_max <= hi + _RANGE_TOL_RAD):
        return dtheta_rad
    if clip:
        return np.clip(dtheta_rad, lo, hi)
    outside = (dtheta_rad < lo - _RANGE_TOL_RAD) | (dtheta_rad > hi + _RANGE_TOL_RAD)
    i, j = np.argwhere(outside)[0]
    hint = " (it looks like degrees: pass np.radians(...))" if looks_like_degrees else ""
    raise InputError(
        f"{name}[{i}, {j}]",
        float(dtheta_rad[i, j]),
        f"an increment of R{j} within [{lo[j]:.6g}, {hi[j]:.6g}] rad = "
        f"[{design.dtheta_min_deg[j]:g}, {design.dtheta_max_deg[j]:g}] deg (Table 2 limits "
        f"of the design), or evaluate(..., clip=True){hint}",
    )


# Speeds no arm reaches (a fast human reach peaks near 10 rad/s and 100 rad/s^2; this device's
# motors turn at most about 6 rad/s): beyond them the numbers look like deg/s and deg/s^2.
MOTION_LOOKS_LIKE_DEGREES = {"velocity": 20.0, "acceleration": 300.0}  # rad/s, rad/s^2
_warned_motion: set[str] = set()


def _warn_if_degrees(name: str, values: np.ndarray) -> None:
    """Warn once per process when ``velocity`` or ``acceleration`` look like degrees."""
    limit = MOTION_LOOKS_LIKE_DEGREES[name]
    largest = float(np.abs(values).max()) if values.size else 0.0
    if largest > limit and name not in _warned_motion:
        _warned_motion.add(name)
        unit = "rad/s" if name == "velocity" else "rad/s^2"
        warnings.warn(
            f"{name} reaches {largest:.4g} {unit}, above the {limit:g} {unit} no arm reaches: "
            f"if these are degrees, evaluate() takes {unit} (use np.radians); from a "
            "trajectory, check its time column",
            stacklevel=3,
        )


def evaluate(
    design: Design,
    dtheta_rad: np.ndarray | list | tuple,
    velocity: np.ndarray | list | tuple | None = None,
    acceleration: np.ndarray | list | tuple | None = None,
    *,
    clip: bool = False,
) -> Evaluation:
    """Evaluate ``design`` at joint increments ``dtheta_rad``, (6,) or (N, 6), radians.

    Zero increments are the initial pose of Table 2. Increments outside the design's limits
    are refused (InputError) unless ``clip`` is true, which clips them onto the limits.
    ``velocity`` (rad/s) and ``acceleration`` (rad/s^2), each shaped like the increments, add
    the inertial torque (``.inertial``, ``.required``); without them the model is static, as in
    the paper. Returns an :class:`Evaluation` whose arrays always have a leading batch axis.
    """
    dtheta = within_limits(design, kinematics.as_batch(dtheta_rad), clip=clip)
    motion: list[np.ndarray | None] = []
    for name, values in (("velocity", velocity), ("acceleration", acceleration)):
        if values is None:
            motion.append(None)
            continue
        arr = kinematics.as_batch(values, name)
        if arr.shape != dtheta.shape:
            raise InputError(name, f"shape {arr.shape}", f"shape {dtheta.shape} like dtheta")
        _warn_if_degrees(name, arr)
        motion.append(arr)
    return Evaluation(design, dtheta, *motion)
