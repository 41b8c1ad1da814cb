"""The design workspace (Fig. 9): end-effector points over the poses a wearer can take.

Two samplers: ``sample_increments`` is uniform over Table 2's ranges (a bench test without a
wearer reaches all of them); ``sample_wearable_increments`` keeps the first ``n`` of those
draws that a wearer can take (app.wearer.anatomy.within_rom: elbow flexion and humeral
elevation within the normal active range). The workspace cloud (``sample``) and the
"workspace" task set use the second."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.core.joints import MOTOR_COLUMNS, SPRING_JOINT_COLUMNS
from app.core.units import NMM_PER_NM
from app.design.design import Design
from app.model.evaluate import Evaluation, evaluate
from app.wearer.anatomy import RangeOfMotion, within_rom

# Draws per batch of the wearable sampler, as a multiple of the poses still wanted: about
# 60% of uniform Table 2 poses are wearable with th5 fixed (75% over all six joints).
_OVERDRAW = 2
_MAX_BATCHES = 50


@dataclass(frozen=True)
class Workspace:
    """N sampled poses. dtheta_rad: (N, 6); evaluation: their torques and Q (m)."""

    dtheta_rad: np.ndarray
    evaluation: Evaluation

    @property
    def Q(self) -> np.ndarray:  # noqa: N802 - the paper's symbol
        return self.evaluation.Q


def sample_increments(
    design: Design, n: int, all_joints: bool = False, seed: int = 0
) -> np.ndarray:
    """Uniform random increments within Table 2's ranges, rad, (n, 6), reproducible by ``seed``:
    every pose the device can take, wearable or not (the model's bench; a sampler for the
    wearer uses :func:`sample_wearable_increments`).

    As in Fig. 9, th5 stays at th5,0 unless ``all_joints``.
    """
    if n < 1:
        raise InputError("n", n, "at least 1 point")
    rng = np.random.default_rng(seed)
    lo = np.radians(design.dtheta_min_deg)
    hi = np.radians(design.dtheta_max_deg)
    u = rng.random((n, 6))
    dtheta = lo + u * (hi - lo)
    if not all_joints:
        dtheta[:, 5] = 0.0
    return dtheta


def wearable(
    design: Design, dtheta_rad: np.ndarray, rom: str | RangeOfMotion | None = None
) -> np.ndarray:
    """(N,) True where a wearer can take the pose (app.wearer.anatomy.within_rom: elbow
    flexion and humeral elevation within the normal active range ``rom``, AAOS by default)."""
    return within_rom(design, dtheta_rad, rom)


def sample_wearable_increments(
    design: Design,
    n: int,
    all_joints: bool = False,
    seed: int = 0,
    rom: str | RangeOfMotion | None = None,
) -> np.ndarray:
    """``n`` increments (n, 6) rad, uniform within Table 2's ranges and kept to the poses a
    wearer can take (:func:`wearable`): the first ``n`` wearable draws of one random stream,
    reproducible by ``seed``. As in Fig. 9, th5 stays at th5,0 unless ``all_joints``."""
    if n < 1:
        raise InputError("n", n, "at least 1 point")
    rng = np.random.default_rng(seed)
    lo = np.radians(design.dtheta_min_deg)
    hi = np.radians(design.dtheta_max_deg)
    kept: list[np.ndarray] = []
    have = 0
    for _ in range(_MAX_BATCHES):
        dtheta = lo + rng.random((max(_OVERDRAW * (n - have), 64), 6)) * (hi - lo)
        if not all_joints:
            dtheta[:, 5] = 0.0
        ok = dtheta[wearable(design, dtheta, rom)]
        kept.append(ok[: n - have])
        have += len(kept[-1])
        if have == n:
            return np.vstack(kept)
    raise InputError(
        "dtheta_min_deg/dtheta_max_deg",
        f"{have} wearable of {n} after {_MAX_BATCHES} batches",
        "ranges holding poses a wearer can take (elbow flexion and humeral elevation within "
        "the normal range of motion, app.wearer.anatomy)",
    )


def sample(
    design: Design,
    n: int = 20_000,
    all_joints: bool = False,
    seed: int = 0,
    rom: str | RangeOfMotion | None = None,
    bench: bool = False,
) -> Workspace:
    """The workspace cloud: ``n`` wearable poses (:func:`sample_wearable_increments`) with
    their torques and Q; with ``bench``, ``n`` poses over the whole of Table 2
    (:func:`sample_increments`: the device without a wearer, wearable or not)."""
    if bench:
        dtheta = sample_increments(design, n, all_joints, seed)
    else:
        dtheta = sample_wearable_increments(design, n, all_joints, seed, rom)
    return Workspace(dtheta, evaluate(design, dtheta))


# ---- per-point values for colouring (Fig. 9 and the assistance map) ---------------------------
def spring_share(ev: Evaluation) -> np.ndarray:
    """Share of the gravity torque at R1, R4 and R5 that the springs carry, 0..1, (N,).

    1 - sum|balanced| / sum|holding| over the three sprung joints, clipped to [0, 1]: 1 means
    the springs hold the arm alone, 0 means they give no net help (or work against it). Where
    gravity needs nothing at those joints, 1 if nothing is left for the motors either, else 0.
    """
    cols = SPRING_JOINT_COLUMNS
    need = np.abs(ev.holding[:, cols]).sum(axis=1)
    left = np.abs(ev.balanced[:, cols]).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(need > 0, 1.0 - left / np.where(need > 0, need, 1.0), 0.0)
    share = np.where((need == 0) & (left == 0), 1.0, share)
    return np.clip(share, 0.0, 1.0)


def motor_torque_needed_nmm(ev: Evaluation) -> np.ndarray:
    """Largest |motor torque| still needed at R2..R5 after the springs, N*mm, (N,)."""
    return np.abs(ev.balanced[:, MOTOR_COLUMNS]).max(axis=1) * NMM_PER_NM


def peak_spring_share(peak_holding: np.ndarray, peak_balanced: np.ndarray) -> np.ndarray:
    """At one joint, per design of a study: the share of the peak |holding torque| over the
    tasks that its spring takes off the motor (or the wearer, at R1), 1 - peak |balanced| /
    peak |holding| (same units). 1: fully balanced; 0: no help; below 0 (not clipped, unlike
    :func:`spring_share`, the three sprung joints together at one pose): the spring overshoots
    by more than the arm's weight."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return 1.0 - np.asarray(peak_balanced) / np.asarray(peak_holding)
