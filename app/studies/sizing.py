"""Motor sizing: the smallest catalogue actuator that covers each motor's torque with a margin.

THE verdict is :func:`motor_verdict`: for a design and a task with its duration and
profile, the smallest catalogue motor per joint by holding torque, peak, RMS and speed, or "none
fits" with the shortfall; the report, the duty table, the browser and the exports all read it.
:func:`size_motors` below is its static part alone (peak |balanced| over poses without time).

Static holding is continuous duty, so a motor is sized on its *continuous* rating: the peak
|motor torque| (holding - spring) over the task set, times the margin, must not exceed it.
The paper fits one model per pair of neighbouring motors (FLA-14A-100FB at R2-R3,
FLA-11A-50FB at R4-R5); ``pairs=True`` does the same, sizing each pair for its larger need.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from app.core.errors import InputError
from app.core.joints import MOTOR_COLUMNS
from app.design.actuators import MOTOR_JOINTS, Actuator, Catalogue, load_catalogue, use_level
from app.design.design import Design
from app.model.evaluate import evaluate
from app.studies.movements import DURATION_S, Movement, paper_movements

DEFAULT_MARGIN = 1.25
PAIRS = (("R2", "R3"), ("R4", "R5"))


@dataclass(frozen=True)
class MotorSize:
    joint: str
    peak_nm: float  # max |motor torque| over the task set, N*m
    rms_nm: float  # RMS motor torque over the task set, N*m
    required_nm: float  # peak x margin (of the pair, with pairs=True), N*m
    actuator: Actuator | None  # None: nothing in the catalogue is strong enough

    @property
    def use(self) -> float:
        """Peak / continuous rating of the chosen actuator (inf if none)."""
        if self.actuator is None:
            return float("inf")
        return self.peak_nm / self.actuator.continuous_torque_nm


def smallest_covering(required_nm: float, catalogue: Catalogue) -> Actuator | None:
    """The lightest (then weakest) actuator whose continuous rating covers ``required_nm``."""
    fits = [a for a in catalogue.actuators if a.continuous_torque_nm >= required_nm]
    if not fits:
        return None
    return min(fits, key=lambda a: (a.mass_kg, a.continuous_torque_nm))


def size_motors(
    balanced_nm: np.ndarray,
    margin: float = DEFAULT_MARGIN,
    pairs: bool = True,
    catalogue: Catalogue | None = None,
) -> dict[str, MotorSize]:
    """Size R2..R5 from the motor (balanced) torques of a task set, (T, 6) N*m."""
    if not (np.isfinite(margin) and margin >= 1.0):
        raise InputError("margin", margin, "a number >= 1")
    cat = load_catalogue() if catalogue is None else catalogue
    bal = np.asarray(balanced_nm, dtype=float)
    peak = {j: float(np.max(np.abs(bal[:, 2 + i]))) for i, j in enumerate(MOTOR_JOINTS)}
    rms = {j: float(np.sqrt(np.mean(bal[:, 2 + i] ** 2))) for i, j in enumerate(MOTOR_JOINTS)}
    need = {j: peak[j] * margin for j in MOTOR_JOINTS}
    if pairs:
        for group in PAIRS:
            worst = max(need[j] for j in group)
            for j in group:
                need[j] = worst
    return {
        j: MotorSize(j, peak[j], rms[j], need[j], smallest_covering(need[j], cat))
        for j in MOTOR_JOINTS
    }


# ---- the real duty: torque, heat, speed and power against the ratings ------------------------
LIMITS = ("peak torque", "RMS torque", "speed")


@dataclass(frozen=True)
class MotorDuty:
    """One motor over a task: what it must deliver against its actuator's ratings.

    peak_torque_nm: max |required torque| (balanced + inertial), N*m, against the peak rating;
    rms_torque_nm: RMS of the required torque over the task's time, N*m, against the continuous
    (thermal) rating; peak_speed_rad_s: max |joint speed|, rad/s, against the max speed;
    peak_power_w: max |torque x speed|, W (mechanical, for the drive's supply).
    """

    joint: str
    actuator: Actuator
    peak_torque_nm: float
    rms_torque_nm: float
    peak_speed_rad_s: float
    peak_power_w: float

    @property
    def uses(self) -> dict[str, float]:
        """Fraction of each rating used, by limit (see LIMITS)."""
        a = self.actuator
        return {
            "peak torque": self.peak_torque_nm / a.peak_torque_nm,
            "RMS torque": self.rms_torque_nm / a.continuous_torque_nm,
            "speed": self.peak_speed_rad_s / a.max_speed_rad_s,
        }

    @property
    def binding(self) -> str:
        """The limit closest to (or furthest beyond) its rating."""
        uses = self.uses
        return max(LIMITS, key=lambda k: uses[k])

    @property
    def holds(self) -> bool:
        """True when every use is within its rating (no margin added)."""
        return all(u <= 1.0 for u in self.uses.values())


def motor_duty(
    required_nm: np.ndarray,
    velocity_rad_s: np.ndarray,
    dt_s: np.ndarray | None = None,
    actuators: dict[str, Actuator] | None = None,
) -> dict[str, MotorDuty]:
    """Duty of the motors R2..R5 over a task sampled at T instants: required torque (T, 6) N*m,
    joint velocity (T, 6) rad/s, and optionally the time each sample stands for (T,) s (the RMS
    is weighted by it; default: equal). ``actuators``: joint -> actuator, default the catalogue's
    fitted ones (the paper's choice)."""
    tau = np.asarray(required_nm, dtype=float)[:, MOTOR_COLUMNS]
    w = np.asarray(velocity_rad_s, dtype=float)[:, MOTOR_COLUMNS]
    weights = np.ones(tau.shape[0]) if dt_s is None else np.asarray(dt_s, dtype=float)
    if actuators is None:
        cat = load_catalogue()
        actuators = {j: cat.fitted_actuator(j) for j in MOTOR_JOINTS}
    rms = np.sqrt(np.sum(weights[:, None] * tau**2, axis=0) / np.sum(weights))
    out = {}
    for i, j in enumerate(MOTOR_JOINTS):
        out[j] = MotorDuty(
            j,
            actuators[j],
            float(np.max(np.abs(tau[:, i]))),
            float(rms[i]),
            float(np.max(np.abs(w[:, i]))),
            float(np.max(np.abs(tau[:, i] * w[:, i]))),
        )
    return out


def sample_durations(t_s: np.ndarray) -> np.ndarray:
    """The time each sample of a movement stands for, s (trapezoid weights), (T,)."""
    t = np.asarray(t_s, dtype=float)
    if t.shape[0] < 2:
        return np.ones_like(t)
    dt = np.diff(t)
    return 0.5 * (np.concatenate([dt, [0.0]]) + np.concatenate([[0.0], dt]))


# ---- the one motor verdict -----------------------------------------------------------------
# The limits of the verdict, each need against a rating of the actuator:
#   hold         peak |balanced| (static: the arm may rest at any pose of the task) x margin
#                <= continuous rating (the paper's rule, Sect. 4.3);
#   peak torque  peak |required| (balanced + inertial, at the task's speed) x margin <= peak rating;
#   RMS torque   RMS |required| over the task's time x margin <= continuous rating (heat);
#   speed        peak |joint speed| <= max speed (no margin).
VERDICT_LIMITS = ("hold", *LIMITS)
VERDICT_RULE = (
    "smallest catalogue motor (lightest, then weakest) with peak |balanced| x margin within its "
    "continuous rating (holding any pose of the task), peak |required| x margin within its peak "
    "rating, RMS |required| x margin within its continuous rating, and peak |speed| within its "
    "max speed; required = balanced + inertial over the task at its duration and profile"
)


@dataclass(frozen=True)
class JointVerdict:
    """One motor joint over a task: its needs, the smallest actuator that covers them with the
    margin (``actuator``; None: none fits), and the catalogue's strongest (written into the
    exports where none fits). Torques N*m, speed rad/s, power W."""

    joint: str
    hold_nm: float  # peak |balanced| over the task's poses
    peak_torque_nm: float  # peak |required|
    rms_torque_nm: float  # RMS |required| over the task's time
    peak_speed_rad_s: float
    peak_power_w: float
    margin: float
    actuator: Actuator | None
    strongest: Actuator
    paper: Actuator  # the catalogue's fitted one (the paper's choice)
    pair: tuple[str, ...] = ()  # the joints sized with this one (one model per pair)

    @property
    def fits(self) -> bool:
        return self.actuator is not None

    @property
    def chosen(self) -> Actuator:
        """The actuator the design carries: the fit, or the strongest where none fits."""
        return self.strongest if self.actuator is None else self.actuator

    def uses(self, actuator: Actuator | None = None) -> dict[str, float]:
        """Need / rating of ``actuator`` (default :attr:`chosen`) by limit (VERDICT_LIMITS),
        without the margin."""
        a = self.chosen if actuator is None else actuator
        return {
            "hold": self.hold_nm / a.continuous_torque_nm,
            "peak torque": self.peak_torque_nm / a.peak_torque_nm,
            "RMS torque": self.rms_torque_nm / a.continuous_torque_nm,
            "speed": self.peak_speed_rad_s / a.max_speed_rad_s,
        }

    def covers(self, actuator: Actuator) -> bool:
        """True when ``actuator`` meets every limit of this joint with the margin."""
        u = self.uses(actuator)
        return all(u[k] * self.margin <= 1.0 for k in VERDICT_LIMITS if k != "speed") and (
            u["speed"] <= 1.0
        )

    @property
    def binding(self) -> str:
        """The limit closest to (or furthest beyond) its rating on :attr:`chosen`."""
        u = self.uses()
        return max(VERDICT_LIMITS, key=lambda k: u[k] * (1.0 if k == "speed" else self.margin))

    @property
    def holds(self) -> bool:
        """True when :attr:`chosen` is within every rating without the margin."""
        return all(u <= 1.0 for u in self.uses().values())

    def shortfall(self, typeset: bool = False) -> str:
        """Where none fits: by how much the strongest falls short, in words (else ''); with
        ``typeset``, N·m and ×1.25 as the browser writes them (else the terminal's N*m, x1.25)."""
        if self.fits:
            return ""
        a, u = self.strongest, self.uses()
        k = self.binding
        factor = 1.0 if k == "speed" else self.margin
        need = {"hold": self.hold_nm, "peak torque": self.peak_torque_nm,
                "RMS torque": self.rms_torque_nm, "speed": self.peak_speed_rad_s}[k]  # fmt: skip
        rating = {"hold": a.continuous_torque_nm, "peak torque": a.peak_torque_nm,
                  "RMS torque": a.continuous_torque_nm, "speed": a.max_speed_rad_s}[k]  # fmt: skip
        unit = "rad/s" if k == "speed" else ("N·m" if typeset else "N*m")
        times = "" if k == "speed" else f" {'×' if typeset else 'x'}{self.margin:g}"
        return (
            f"{self.joint}: no catalogue motor fits ({k}: needs {need:.3g} {unit}{times} = "
            f"{need * factor:.3g} {unit}, the strongest, {a.model}, gives {rating:.3g} {unit}; "
            f"{u[k] * factor:.0%} of it)"
        )


def motor_word(fits: bool, margin: float) -> str:
    """The one word a motor's verdict is printed with: "fits x1.25" where a catalogue motor
    covers the task with the margin, else "NONE FITS" (never a word of a passed check)."""
    return f"fits x{margin:g}" if fits else "NONE FITS"


def motor_level(fits: bool, use_fraction: float) -> str:
    """The use level a motor is drawn with ('ok', 'high', 'over'): its use where a catalogue
    motor fits, 'over' where none does (the strongest is shown, never as fine)."""
    return use_level(use_fraction) if fits else "over"


@dataclass(frozen=True)
class MotorVerdict:
    """The motors of a design over a task (see :func:`motor_verdict`)."""

    task: str
    duration_s: float | None  # per movement, s (None: a task given with its own time)
    profile: str | None
    margin: float
    pairs: bool
    joints: dict[str, JointVerdict]
    peak_inertial_nm: float = float("nan")  # max |inertial| over the task, any joint

    @property
    def all_fit(self) -> bool:
        return all(v.fits for v in self.joints.values())

    def unfit(self) -> list[str]:
        return [j for j, v in self.joints.items() if not v.fits]

    def actuators(self) -> dict[str, Actuator]:
        """joint -> the actuator the design carries (the fit, or the strongest)."""
        return {j: v.chosen for j, v in self.joints.items()}

    def warnings(self) -> list[str]:
        """One line per joint no motor fits (empty when every joint has one)."""
        return [
            v.shortfall() + f"; {v.strongest.model} is used" for v in self.joints.values()
            if not v.fits
        ]  # fmt: skip


def verdict_from_task(
    required_nm: np.ndarray,
    balanced_nm: np.ndarray,
    velocity_rad_s: np.ndarray,
    dt_s: np.ndarray | None = None,
    margin: float = DEFAULT_MARGIN,
    pairs: bool = True,
    catalogue: Catalogue | None = None,
    task: str = "task",
    duration_s: float | None = None,
    profile: str | None = None,
    peak_inertial_nm: float = float("nan"),
) -> MotorVerdict:
    """The verdict from a task's torques (T, 6) N*m and joint speeds (T, 6) rad/s, each sample
    standing for ``dt_s`` (T,) s (default equal). ``pairs``: one model per pair R2-R3, R4-R5,
    the smallest that covers both joints (the paper's practice); where no model covers both,
    each joint of the pair gets its own smallest fit (or none)."""
    if not (np.isfinite(margin) and margin >= 1.0):
        raise InputError("margin", margin, "a number >= 1")
    cat = load_catalogue() if catalogue is None else catalogue
    # the task's figures per joint (the actuator passed only labels them: any one will do)
    duty = motor_duty(
        required_nm, velocity_rad_s, dt_s, {j: cat.actuators[0] for j in MOTOR_JOINTS}
    )
    hold = np.abs(np.asarray(balanced_nm, dtype=float)[:, MOTOR_COLUMNS]).max(axis=0)
    strongest = max(cat.actuators, key=lambda a: (a.continuous_torque_nm, a.peak_torque_nm))
    order = sorted(cat.actuators, key=lambda a: (a.mass_kg, a.continuous_torque_nm,
                                                 a.peak_torque_nm))  # fmt: skip
    groups = PAIRS if pairs else tuple((j,) for j in MOTOR_JOINTS)
    joints: dict[str, JointVerdict] = {}
    for group in groups:
        need = {
            j: JointVerdict(
                j,
                float(hold[MOTOR_JOINTS.index(j)]),
                duty[j].peak_torque_nm,
                duty[j].rms_torque_nm,
                duty[j].peak_speed_rad_s,
                duty[j].peak_power_w,
                margin,
                None,
                strongest,
                cat.fitted_actuator(j),
                group,
            )  # fmt: skip
            for j in group
        }
        fit = next((a for a in order if all(v.covers(a) for v in need.values())), None)
        for j, v in need.items():
            if fit is None:  # no model for the whole pair: each joint its own (or none)
                own = next((a for a in order if v.covers(a)), None)
                joints[j] = dataclasses.replace(v, actuator=own, pair=(j,))
            else:
                joints[j] = dataclasses.replace(v, actuator=fit)
    joints = {j: joints[j] for j in MOTOR_JOINTS}
    return MotorVerdict(task, duration_s, profile, margin, pairs, joints, peak_inertial_nm)


def motor_verdict(
    design: Design,
    duration_s: float = DURATION_S,
    profile_kind: str = "linear",
    margin: float = DEFAULT_MARGIN,
    pairs: bool = True,
    movements: dict[str, Movement] | None = None,
) -> MotorVerdict:
    """THE motor verdict of ``design`` (report, duty table, browser and exports read it): over
    Mov 1-3 run in ``duration_s`` each with the ``profile_kind`` time profile (the paper: 5 s,
    linear), or over the given timed ``movements``, the whole load (evaluate(design, dtheta,
    velocity, acceleration): balanced for holding, required for peak and RMS), sized by
    :func:`verdict_from_task` on the catalogue of ``assets/actuators.json``."""
    if movements is None:
        return _paper_task_verdict(design, float(duration_s), profile_kind, float(margin), pairs)
    return _verdict(design, movements, margin, pairs, "the given movements", None, None)


@functools.lru_cache(maxsize=32)
def _paper_task_verdict(
    design: Design, duration_s: float, profile_kind: str, margin: float, pairs: bool
) -> MotorVerdict:
    movements = paper_movements(duration_s=duration_s, profile_kind=profile_kind)
    return _verdict(design, movements, margin, pairs, "Mov 1-3", duration_s, profile_kind)


def _verdict(design, movements, margin, pairs, task, duration_s, profile) -> MotorVerdict:
    for name, m in movements.items():
        if m.velocity_rad_s is None:
            raise InputError(f"movement {name}", "without a time column", "a timed movement")
    evs = [
        evaluate(design, m.dtheta_rad, m.velocity_rad_s, m.acceleration_rad_s2)
        for m in movements.values()
    ]
    return verdict_from_task(
        np.vstack([ev.required for ev in evs]),
        np.vstack([ev.balanced for ev in evs]),
        np.vstack([m.velocity_rad_s for m in movements.values()]),
        np.concatenate([sample_durations(m.t_s) for m in movements.values()]),
        margin, pairs, task=task, duration_s=duration_s, profile=profile,
        peak_inertial_nm=max(float(np.abs(ev.inertial).max()) for ev in evs),
    )  # fmt: skip
