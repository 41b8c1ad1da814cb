"""The paper's three test movements (Table 3) and user trajectories (CSV), degrees and seconds."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from app.core.errors import InputError, TrajectoryError, choice_error

DURATION_S = 5.0  # Sect. 4.3: 5 s per movement, slow enough to exclude inertia
DEFAULT_SAMPLES = 1001
# Time profiles of the paper's movements: "linear" is the paper's ramp (constant speed; the
# start and stop are steps in speed, whose impulses are not modelled), "minimum-jerk" the smooth
# s = 10 u^3 - 15 u^4 + 6 u^5 of u = t / duration (zero speed and acceleration at both ends).
PROFILES = ("linear", "minimum-jerk")

# Table 3: final increments dth0..dth5 in degrees, applied from the initial pose.
TABLE3_DEG: dict[str, tuple[float, ...]] = {
    "mov1": (-5.0, -10.0, -20.0, -40.0, -20.0, -10.0),
    "mov2": (10.0, -10.0, -15.0, 35.0, -30.0, -25.0),
    "mov3": (0.0, -15.0, -5.0, 15.0, -45.0, -100.0),
}


@dataclass(frozen=True)
class Movement:
    """A sampled joint-space motion. t_s: (N,) seconds; dtheta_deg: (N, 6) increments, degrees;
    velocity_deg_s, acceleration_deg_s2: (N, 6) deg/s, deg/s^2, or None (not known: static)."""

    name: str
    t_s: np.ndarray
    dtheta_deg: np.ndarray
    velocity_deg_s: np.ndarray | None = None
    acceleration_deg_s2: np.ndarray | None = None
    timed: bool = True  # False: a file without a time column (t_s then spaces samples 10 ms)

    @property
    def dtheta_rad(self) -> np.ndarray:
        return np.radians(self.dtheta_deg)

    @property
    def velocity_rad_s(self) -> np.ndarray | None:
        return None if self.velocity_deg_s is None else np.radians(self.velocity_deg_s)

    @property
    def acceleration_rad_s2(self) -> np.ndarray | None:
        a = self.acceleration_deg_s2
        return None if a is None else np.radians(a)

    def __len__(self) -> int:
        return self.t_s.shape[0]


def profile(u: np.ndarray, kind: str = "linear") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fraction of the movement done, s(u), and its derivatives ds/du, d2s/du2 at u = t / T."""
    if kind == "linear":
        return u.copy(), np.ones_like(u), np.zeros_like(u)
    if kind == "minimum-jerk":
        u2 = u * u
        s = u2 * u * (10.0 - 15.0 * u + 6.0 * u2)
        ds = 30.0 * u2 * (1.0 - 2.0 * u + u2)
        dds = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2)
        return s, ds, dds
    raise choice_error("profile", kind, PROFILES)


def paper_movement(
    name: str,
    samples: int = DEFAULT_SAMPLES,
    duration_s: float = DURATION_S,
    profile_kind: str = "linear",
) -> Movement:
    """Mov 1-3 of Table 3 from the initial pose over ``duration_s`` (the paper: 5 s) with a
    ``profile_kind`` time profile (the paper: linear), with its exact velocity and acceleration."""
    if name not in TABLE3_DEG:
        raise choice_error("movement", name, TABLE3_DEG)
    if samples < 2:
        raise InputError("samples", samples, "at least 2")
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise InputError("duration", duration_s, "a finite duration in seconds, > 0")
    t = np.linspace(0.0, duration_s, samples)
    s, ds, dds = profile(t / duration_s, profile_kind)
    final = np.asarray(TABLE3_DEG[name])[None, :]
    return Movement(
        name,
        t,
        s[:, None] * final,
        ds[:, None] * final / duration_s,
        dds[:, None] * final / duration_s**2,
    )


def paper_movements(
    samples: int = DEFAULT_SAMPLES, duration_s: float = DURATION_S, profile_kind: str = "linear"
) -> dict[str, Movement]:
    return {name: paper_movement(name, samples, duration_s, profile_kind) for name in TABLE3_DEG}


# ---- time derivatives of sampled trajectories -------------------------------------------------
LOWPASS_ORDER = 4


def derivatives(
    t_s: np.ndarray, values: np.ndarray, lowpass_hz: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives of ``values`` (N, k) sampled at times ``t_s`` (N,),
    in units per second and per second^2: numpy.gradient over t (second order inside and at the
    ends). With ``lowpass_hz`` the values are first smoothed by a zero-phase (forward-backward)
    4th-order Butterworth low-pass filter, for measured data; that needs evenly spaced samples.
    One sample: both zero."""
    t = np.asarray(t_s, dtype=float)
    x = np.asarray(values, dtype=float)
    n = t.shape[0]
    if n == 1:
        return np.zeros_like(x), np.zeros_like(x)
    if lowpass_hz is not None:
        x = lowpass(t, x, lowpass_hz)
    edge: Literal[1, 2] = 2 if n >= 3 else 1
    v = np.gradient(x, t, axis=0, edge_order=edge)
    a = np.gradient(v, t, axis=0, edge_order=edge)
    return v, a


def lowpass(t_s: np.ndarray, values: np.ndarray, cutoff_hz: float) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass of ``values`` (N, k) along time (scipy)."""
    from scipy.signal import butter, filtfilt

    dt = np.diff(t_s)
    if np.ptp(dt) > 1e-3 * np.mean(dt):
        raise TrajectoryError(
            f"--lowpass needs evenly spaced samples: the time steps range from {dt.min():.6g} s "
            f"to {dt.max():.6g} s"
        )
    fs = 1.0 / float(np.mean(dt))
    if not (math.isfinite(cutoff_hz) and 0 < cutoff_hz < 0.5 * fs):
        raise InputError(
            "lowpass",
            cutoff_hz,
            f"a cut-off in Hz between 0 and half the sampling rate, {0.5 * fs:g} Hz",
        )
    b, a = butter(LOWPASS_ORDER, cutoff_hz, fs=fs)
    pad = 3 * max(len(a), len(b))
    if values.shape[0] <= pad:
        raise TrajectoryError(
            f"--lowpass needs more than {pad} samples for the filter: the trajectory has "
            f"{values.shape[0]}"
        )
    return filtfilt(b, a, values, axis=0)


def with_derivatives(mov: Movement, lowpass_hz: float | None = None) -> Movement:
    """``mov`` with velocity and acceleration from its time column (see :func:`derivatives`).
    A trajectory read without a time column stays static (no speed is known: guessing one
    would invent inertial torques); ``lowpass_hz`` then is refused."""
    if not mov.timed:
        if lowpass_hz is not None:
            raise InputError("lowpass", lowpass_hz, "a trajectory with a time column (t, s)")
        return mov
    v, a = derivatives(mov.t_s, mov.dtheta_deg, lowpass_hz)
    return Movement(mov.name, mov.t_s, mov.dtheta_deg, v, a)
