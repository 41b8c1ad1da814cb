"""The candidates of a design study: which keys vary and how (a grid of ``Axis`` or random
samples within bounds), as columns of arrays in the design file's units (mm, kg, N/mm), and
which of them are designs (:func:`check_candidates`, the rules of ``Design`` vectorised).

Candidates never become ``Design`` objects (building and validating one costs about 0.4 ms,
forty times the cost of evaluating it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.core.errors import InputError, choice_error
from app.core.joints import SPRING_JOINTS, SPRING_LINK
from app.design.design import Design
from app.design.fields import FIELDS, STIFFNESS_RANGE, UNITS
from app.springs import synthesis
from app.springs.geometry import SpringInstallation

# every scalar key of a Design can be varied (theta0_deg and the ranges are lists)
VARIABLE_KEYS = (
    "l1", "r1", "r2", "r3", "l4", "l5", "m1", "m2", "a4_frac", "a5_frac",
    "b1", "c1", "d01", "b4", "c4", "d04", "b5", "c5", "d05", "k1", "k4", "k5",
)  # fmt: skip
MAX_CANDIDATES = 2_000_000  # about 1 GB of results; split a larger study


# ---- what varies --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Axis:
    """One varied key and its values (file units), e.g. b4 from 50 to 250 mm in 41 points."""

    key: str
    values: np.ndarray

    @classmethod
    def parse(cls, text: str) -> Axis:
        """'KEY=LO:HI:N' -> N values from LO to HI inclusive."""
        expected = (
            "KEY=LO:HI:N (N evenly spaced values from LO to HI inclusive, N a whole number "
            f">= 1), KEY one of {', '.join(VARIABLE_KEYS)}"
        )
        key, sep, spec = text.partition("=")
        key = key.strip()
        parts = spec.split(":")
        if not sep or len(parts) != 3:
            raise InputError("--vary", text, expected)
        _check_key("--vary", key)
        try:
            lo, hi = float(parts[0]), float(parts[1])
            n_float = float(parts[2])
        except ValueError:
            raise InputError("--vary", text, expected) from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or n_float != int(n_float) or n_float < 1:
            raise InputError("--vary", text, expected)
        n = int(n_float)
        if n == 1 and lo != hi:
            raise InputError("--vary", text, "LO = HI when N = 1 (" + expected + ")")
        return cls(key, np.linspace(lo, hi, n))


def _check_key(field_name: str, key: str) -> None:
    if key not in VARIABLE_KEYS:
        raise choice_error(field_name, key, VARIABLE_KEYS)


def parse_bounds(data: Any) -> dict[str, tuple[float, float]]:
    """Bounds of a random study from a JSON object {"KEY": [LO, HI], ...} (file units)."""
    if not isinstance(data, dict) or not data:
        raise InputError("--bounds", type(data).__name__, 'a JSON object {"KEY": [LO, HI], ...}')
    out = {}
    for key, pair in data.items():
        _check_key("--bounds", key)
        ok = isinstance(pair, list | tuple) and len(pair) == 2
        ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in pair)
        if not ok or not all(math.isfinite(v) for v in pair) or pair[0] > pair[1]:
            raise InputError(
                f"--bounds {key}", pair, f"[LO, HI] with finite LO <= HI ({UNITS[key]})"
            )
        out[key] = (float(pair[0]), float(pair[1]))
    return out


def base_values(design: Design, size: int) -> dict[str, np.ndarray]:
    """Every variable key of ``design`` repeated ``size`` times (k None -> NaN: synthesised);
    at a joint with a catalogue part, d0 and k are the part's equivalent free length and rate
    (``Design.spring``: what the model reads of it)."""
    out = {}
    for key in VARIABLE_KEYS:
        v = getattr(design, key)
        out[key] = np.full(size, np.nan if v is None else float(v))
    for joint in SPRING_JOINTS:
        if design.spring_part(joint)[0] is not None:
            _, _, d0, k = design.spring(joint)
            assert k is not None  # a part gives its rate
            out["d0" + joint[1]] = np.full(size, float(d0))
            out["k" + joint[1]] = np.full(size, float(k))
    return out


def grid_values(design: Design, axes: Sequence[Axis]) -> dict[str, np.ndarray]:
    """Candidates of a grid: C = prod(len(axis)) rows, the first axis varying slowest
    (row i of the flat arrays is cell np.unravel_index(i, shape))."""
    if not axes:
        raise InputError("--vary", "none", "at least one --vary KEY=LO:HI:N")
    keys = [a.key for a in axes]
    if len(set(keys)) != len(keys):
        raise InputError("--vary", keys, "each key varied once")
    size = math.prod(len(a.values) for a in axes)
    _check_size(size)
    values = base_values(design, size)
    mesh = np.meshgrid(*[a.values for a in axes], indexing="ij")
    for axis, m in zip(axes, mesh, strict=True):
        values[axis.key] = m.ravel()
    return values


def sample_values(
    design: Design, bounds: dict[str, tuple[float, float]], n: int, seed: int = 0
) -> dict[str, np.ndarray]:
    """``n`` candidates with the bounded keys uniform at random (reproducible by ``seed``)."""
    if n < 1:
        raise InputError("--sample", n, "at least 1 candidate")
    _check_size(n)
    rng = np.random.default_rng(seed)
    values = base_values(design, n)
    for key, (lo, hi) in bounds.items():
        values[key] = lo + (hi - lo) * rng.random(n)
    return values


def check_parts_fixed(design: Design, values: dict[str, np.ndarray]) -> None:
    """Refuse candidates that change d0 or k at a joint with a catalogue part: the part fixes
    its rate and equivalent free length (its cable sets the latter), so such a candidate would
    be read as an idealised spring the Design does not have."""
    base = base_values(design, 1)
    for joint in SPRING_JOINTS:
        part = design.spring_part(joint)[0]
        if part is None:
            continue
        for key in ("d0" + joint[1], "k" + joint[1]):
            if key in values and np.any(np.asarray(values[key]) != base[key][0]):
                raise InputError(
                    key,
                    "varied",
                    f"fixed at a joint with a catalogue part ({part.part} at {joint} sets the "
                    "rate and, with its cable, the free length): vary it on an idealised spring",
                )


def _check_size(size: int) -> None:
    if size > MAX_CANDIDATES:
        raise InputError(
            "candidates", size, f"at most {MAX_CANDIDATES:,} in one study (split it in parts)"
        )


# ---- which candidates are designs ------------------------------------------------------------
def check_candidates(design: Design, values: dict[str, np.ndarray]) -> tuple[np.ndarray, list]:
    """(valid (C,) bool, reasons: list of C str or None). The rules of ``Design`` for scalar
    keys, vectorised (building a Design per candidate costs 0.4 ms): the plausible ranges of
    app.design.fields.FIELDS, b on its link, 0 <= d0 < sqrt(b^2 + c^2), a stiffness within its range
    where given, no spring that shrinks to zero length within the permitted range; the angles
    are the base design's. tests/test_study.py checks the verdicts against Design's own."""
    size = len(next(iter(values.values())))
    reason: list[str | None] = [None] * size
    bad = np.zeros(size, dtype=bool)

    # text(i): the reason of candidate i; Callable[..., str] as the lambdas below bind their
    # loop's values as default arguments (mypy infers no lambda with defaults for [int])
    def flag(mask: np.ndarray, text: Callable[..., str]) -> None:
        for i in np.flatnonzero(mask & ~bad):
            reason[i] = text(i)
        bad[:] |= mask

    for key, (unit, _, rng) in FIELDS.items():  # the plausible ranges of the design's table
        if rng is None or key not in values:
            continue
        v = values[key]
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(v) & rng.contains(v)
        flag(
            ~ok,
            lambda i, k=key, v=v, r=rng, u=unit: f"{k} = {v[i]:g}: expected {r.text(u)}",
        )
    for joint, link in SPRING_LINK.items():
        n = joint[1]
        b, length = values["b" + n], values[link]
        flag(
            b > length,
            lambda i, n=n, link=link, b=b, length=length: (
                f"b{n} = {b[i]:g} mm: expected b{n} <= {link} = {length[i]:g} mm (the spring "
                "attaches on the link)"
            ),
        )
    for joint in SPRING_JOINTS:
        n = joint[1]
        b, c, d0, k = values["b" + n], values["c" + n], values["d0" + n], values["k" + n]
        with np.errstate(invalid="ignore"):
            limit = synthesis.free_length_limit_mm(b, c)
            flag(
                ~((d0 >= 0) & (d0 < limit)),
                lambda i, n=n, d0=d0, limit=limit: (
                    f"d0{n} = {d0[i]:g} mm: expected 0 <= d0{n} "
                    f"< sqrt(b{n}^2 + c{n}^2) = {limit[i]:.3f} mm (otherwise no positive stiffness "
                    "balances the joint, Eq. 8)"
                ),
            )
            flag(
                ~np.isnan(k) & ~(np.isfinite(k) & STIFFNESS_RANGE.contains(k)),
                lambda i, n=n, k=k: (
                    f"k{n} = {k[i]:g} N/mm: expected {STIFFNESS_RANGE.text('N/mm')}"
                ),
            )
            # the rule of Design's own check, on the arrays (app.springs.geometry)
            spring = SpringInstallation.from_mm(joint, b, c)
            flag(
                spring.collapses(*design.joint_range_rad(joint)),
                lambda i, n=n, b=b, c=c: (
                    f"b{n} = {b[i]:g} mm equals c{n} = {c[i]:g} mm: the "
                    f"R{n} spring shrinks to zero length within the permitted range"
                ),
            )
    return ~bad, reason
