"""The DEVICE block of the model's parameter vector (app.model.terms): the first moments of the
device's links, motors and payload (app.design.bodies.moments) times g, and the springs' extra
load (``spring_load_moments_kgmm``), for one design or a batch of study candidates.

Both are affine in the lengths LENGTH_KEYS (the bodies' masses and centre keys are not study
keys), so a batch costs the base design's row plus one row per varied length. SI (N*m) and
kg*mm; no I/O.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
from typing import Any

import numpy as np

from app.core.units import MM
from app.design.bodies import (
    Moments,
    device_bodies,
    has_extra_masses,
    moments,
    spring_load_moments_kgmm,
)
from app.design.design import Design, G

# the lengths the device's first moments depend on (affinely: app.design.bodies.moments), mm
LENGTH_KEYS = ("l1", "r2", "r3", "l4", "l5")


class _Lengths:
    """``design`` with some of LENGTH_KEYS replaced (mm), read by app.design.bodies'
    device_bodies / moments / spring_load_moments_kgmm only (no Design is built or checked)."""

    link_com_mm = Design.link_com_mm

    def __init__(self, design: Design, **lengths_mm: float | None):
        self._design = design
        self.__dict__.update(lengths_mm)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._design, name)


def moments_row(mo: Moments, l1_m: float) -> np.ndarray:
    """The DEVICE block (13,) of app.model.terms, SI (N*m), of the bodies summarised by ``mo``
    (app.design.bodies.Moments): g times [p1_y - l1 (m_f1 + m2 + m3), p1_z, p2_y, p2_z, K, U,
    F], the coefficients of app.model.terms.device_holding."""
    head = [mo.p1[1] - l1_m * (mo.m_f1 + mo.m2 + mo.m3), mo.p1[2], mo.p2[1], mo.p2[2]]
    return G * np.concatenate([head, mo.K, mo.U, mo.F])


def extra_row(design) -> np.ndarray:
    """The DEVICE block of ``design`` (a Design or :class:`_Lengths`): :func:`moments_row` of
    its device's bodies and payload."""
    return moments_row(moments(design, device_bodies(design)), design.l1 * MM)


@lru_cache(maxsize=64)
def design_extra_row(design: Design) -> np.ndarray:
    """:func:`extra_row` of a Design, cached per design (every evaluate of it asks), read-only."""
    row = extra_row(design)
    row.flags.writeable = False
    return row


def _load_row(design) -> np.ndarray:
    """The device's first moments the springs balance (no payload), kg*mm, (3,)."""
    return np.array(spring_load_moments_kgmm(design))


def extra_params(
    design: Design | None, values: dict[str, Any], size: int
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The DEVICE blocks of ``size`` candidates of ``design`` (C, 13)
    SI and the springs' extra load (C, 3) kg*mm, or (None, None) when ``design`` is None or has
    no device mass or payload. Both are affine in the lengths LENGTH_KEYS (the bodies' masses
    are not study keys): the base design's row plus, for each length that varies, its slope
    (the row at base + 100 mm minus the base row) times the change."""
    if design is None or not has_extra_masses(design):
        return None, None
    base_e, base_l = extra_row(design), _load_row(design)
    extra = np.repeat(base_e[None, :], size, 0)
    load = np.repeat(base_l[None, :], size, 0)
    for key in LENGTH_KEYS:
        if key not in values:
            continue
        change = np.broadcast_to(np.asarray(values[key], float), (size,)) - getattr(design, key)
        if not np.any(change):
            continue
        step = _Lengths(design, **{key: getattr(design, key) + 100.0})
        extra += change[:, None] * ((extra_row(step) - base_e) / 100.0)
        load += change[:, None] * ((_load_row(step) - base_l) / 100.0)
    # the affine route checked on the candidate furthest from the base, every varied key set
    # directly (a body whose centre depended on another key, or not linearly, would show here):
    # where it disagrees, every row is computed directly instead (slower, never wrong)
    keys = [k for k in values if np.ndim(values[k]) and k in _DESIGN_KEYS]
    cols = {k: np.broadcast_to(np.asarray(values[k], float), (size,)) for k in keys}
    far = int(np.argmax(sum(np.abs(np.nan_to_num(c - _base(design, k))) for k, c in
                            cols.items()))) if cols else 0  # fmt: skip
    if not _close(far, extra, load, design, cols):
        for i in range(size):
            d = _Lengths(design, **{k: _value(c[i]) for k, c in cols.items()})
            extra[i], load[i] = extra_row(d), _load_row(d)
    return extra, load


_DESIGN_KEYS = frozenset(f.name for f in dataclasses.fields(Design))


def _base(design: Design, key: str) -> float:
    v = getattr(design, key)
    return np.nan if v is None else float(v)


def _value(x: float) -> float | None:
    return None if np.isnan(x) else float(x)


def _close(i: int, extra, load, design: Design, cols) -> bool:
    d = _Lengths(design, **{k: _value(c[i]) for k, c in cols.items()})
    e, ld = extra_row(d), _load_row(d)
    scale_e, scale_l = max(1e-12, float(np.abs(e).max())), max(1e-12, float(np.abs(ld).max()))
    return bool(np.abs(extra[i] - e).max() <= 1e-12 * scale_e) and bool(
        np.abs(load[i] - ld).max() <= 1e-12 * scale_l
    )
