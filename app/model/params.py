"""A design packed into the parameter vector of the model's terms (app.model.terms: the
layout and its named offsets), for one design or for a batch of study candidates. SI; no I/O.

Both the numpy route (app.model.torques) and the compiled kernel (app.model._kernel_jit) read
these vectors, so a design is packed in one place.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from app.core.joints import SPRING_JOINTS, spring_key
from app.core.units import MM, G
from app.design.bodies import has_extra_masses
from app.design.design import Design
from app.model import terms
from app.model.extra_masses import design_extra_row, extra_params
from app.springs import synthesis
from app.springs.geometry import SpringInstallation

N_PARAMS = terms.N_PARAMS
# the scalar design keys the torques depend on (l5 only through a5 = a5_frac l5)
TORQUE_KEYS = (
    "l1", "m1", "m2", "a4_frac", "l4", "a5_frac", "l5",
    "b1", "c1", "d01", "k1", "b4", "c4", "d04", "k4", "b5", "c5", "d05", "k5",
)  # fmt: skip


def weight_moments_nm(l1_m, l4_m, a4_m, a5_m, m1_kg, m2_kg) -> tuple:
    """The three numbers the two masses enter the holding torques through, N*m (floats or
    arrays (C,)): GIRDLE = -g l1 (m1 + m2), ARM = g (m1 a4 + m2 l4), FORE = g m2 a5 (the
    numerators of Eqs. 42-44 in SI; app.model.terms.arm_holding)."""
    return -G * l1_m * (m1_kg + m2_kg), G * (m1_kg * a4_m + m2_kg * l4_m), G * m2_kg * a5_m


def pack(l1_m, l4_m, a4_m, a5_m, m1_kg, m2_kg, springs, device=None) -> np.ndarray:
    """Parameter rows (C, N_PARAMS) from the arm (m, kg; floats or arrays (C,)), the three
    installed springs (SpringInstallation, R1, R4, R5) and the DEVICE block ((13,) or (C, 13),
    N*m; None: no device mass)."""
    size = np.broadcast(l1_m, m1_kg, *(sp.b_m for sp in springs)).size
    P = np.empty((size, N_PARAMS))
    P[:, terms.DEVICE : terms.DEVICE + terms.N_DEVICE] = 0.0 if device is None else device
    P[:, terms.GIRDLE], P[:, terms.ARM], P[:, terms.FORE] = weight_moments_nm(
        l1_m, l4_m, a4_m, a5_m, m1_kg, m2_kg
    )
    for block, sp in zip(terms.SPRING_BLOCKS, springs, strict=True):
        P[:, block + terms.B2C2] = sp.b2_plus_c2_m2
        P[:, block + terms.TWO_BC] = sp.two_bc_m2
        P[:, block + terms.KBC] = sp.kbc_nm
        P[:, block + terms.D0] = sp.d0_m
        P[:, block + terms.K] = sp.k_n_per_m
        P[:, block + terms.SLACK] = sp.slack_below_m
    return P


@functools.lru_cache(maxsize=64)
def params(design: Design) -> np.ndarray:
    """The parameter vector (N_PARAMS,) of one design, read-only: its springs as installed
    (app.model.springs.installations: catalogue parts with their slack length, overrides, the
    synthesis that also balances device masses) and its device masses and payload. Cached per
    design (a frozen, hashable value), so that a single pose costs microseconds."""
    from app.model.springs import installations

    d = design
    device = design_extra_row(d) if has_extra_masses(d) else None
    out = pack(d.l1 * MM, d.l4 * MM, d.a4 * MM, d.a5 * MM, d.m1, d.m2, installations(d), device)[0]
    out.flags.writeable = False
    return out


# ---- a batch of candidates (design studies) -------------------------------------------------
def design_values(design: Design) -> dict[str, float]:
    """The scalar keys of TORQUE_KEYS for ``design`` (k None -> NaN: synthesised); a catalogue
    part's rate and equivalent free length (``Design.spring``) stand for its k and d0."""
    out = {}
    for key in TORQUE_KEYS:
        v = getattr(design, key)
        out[key] = float("nan") if v is None else float(v)
    for joint in SPRING_JOINTS:
        if design.spring_part(joint)[0] is not None:
            _, _, d0, k = design.spring(joint)
            assert k is not None  # a catalogue part has its own rate
            out[spring_key("d0", joint)], out[spring_key("k", joint)] = float(d0), float(k)
    return out


def synthesised_stiffness_n_per_mm(values: dict[str, Any], load_kgmm=None) -> np.ndarray:
    """Eqs. 42-44 (app.springs.synthesis) for a batch of designs, N/mm, (C, 3) in
    SPRING_JOINTS order. ``values`` maps each key of TORQUE_KEYS to an array (C,) (file units:
    mm, kg); ``load_kgmm`` (C, 3), the device's extra first moments the springs also balance
    (app.model.extra_masses.extra_params; None: the two-mass model)."""
    v = _key_arrays(values)
    extra = (0.0, 0.0, 0.0) if load_kgmm is None else tuple(np.asarray(load_kgmm).T)
    moments = synthesis.balance_moments_nmm(
        v["l1"], v["l4"], v["a4_frac"] * v["l4"], v["a5_frac"] * v["l5"], v["m1"], v["m2"], extra
    )
    cols = [
        synthesis.stiffness_n_per_mm(
            moment, v[spring_key("b", j)], v[spring_key("c", j)], v[spring_key("d0", j)]
        )
        for j, moment in zip(SPRING_JOINTS, moments, strict=True)
    ]
    return np.stack(cols, axis=-1)


def stiffness_n_per_mm(values: dict[str, Any], load_kgmm=None) -> np.ndarray:
    """The stiffness in use, N/mm, (C, 3): the k keys where finite, else Eqs. 42-44 (with the
    device's ``load_kgmm``, see :func:`synthesised_stiffness_n_per_mm`)."""
    v = _key_arrays(values)
    synth = synthesised_stiffness_n_per_mm(v, load_kgmm)
    given = np.stack([v[spring_key("k", j)] for j in SPRING_JOINTS], axis=-1)
    return np.where(np.isfinite(given), given, synth)


def _key_arrays(values: dict[str, Any]) -> dict[str, np.ndarray]:
    """TORQUE_KEYS -> float64 arrays broadcast to one shape (C,)."""
    arrays = np.broadcast_arrays(
        *[np.atleast_1d(np.asarray(values[k], np.float64)) for k in TORQUE_KEYS]
    )
    return dict(zip(TORQUE_KEYS, arrays, strict=True))


def params_batch(values: dict[str, Any], design: Design | None = None) -> np.ndarray:
    """Parameter rows (C, N_PARAMS) from key arrays (C,) in file units (mm, kg, N/mm), the
    springs idealised (no slack length) as :class:`SpringInstallation` objects of the
    candidates' arrays. ``design``: the base design (its device masses and payload,
    app.model.extra_masses); None: no device mass."""
    v = _key_arrays(values)
    device, load = extra_params(design, values, v["l1"].shape[0])
    k = stiffness_n_per_mm(v, load)
    springs = tuple(
        SpringInstallation.from_mm(
            j, v[spring_key("b", j)], v[spring_key("c", j)], v[spring_key("d0", j)], k[:, col]
        )
        for col, j in enumerate(SPRING_JOINTS)
    )
    l4 = v["l4"]
    a4, a5 = v["a4_frac"] * l4, v["a5_frac"] * v["l5"]
    return pack(v["l1"] * MM, l4 * MM, a4 * MM, a5 * MM, v["m1"], v["m2"], springs, device)
