"""Spring optimiser on real parts, and the stock-tolerance sensitivity (numpy only).

Per spring (R1, R4, R5; each acts on its own joint only) choose a catalogue part, a cable
length and the mounting distances b, c within the designer's bounds, so that the spring stays in
its working span over the WHOLE permitted range of its joint (Table 2), with a length margin at
both ends, and the peak (or RMS) |balanced| torque over the task poses is least.

Why it is a direct evaluation: for fixed (b, c) and a part, the spring torque is
k u(t) + e v(t) with u = b c dcos/dth, v = -b c (dcos/dth) / d (cos: of the arms' angle), and
e = k d0 = k (L_c + L0) - F0 is affine in the cable length L_c. The span conditions give an
interval of L_c, so the best cable is a 1-D convex problem per part, solved for all parts at
once by app.studies.objectives (RMS: least squares, clipped; worst case: cutting planes), after
ordering the parts by the RMS value, a lower bound of the worst case, so that most parts are
never evaluated. (b, c) is searched on a grid, then refined by Nelder-Mead with the part fixed
and the best part chosen again at the refined point.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from app.core.joints import JOINT_COLUMN, SPRING_JOINTS
from app.core.units import MM, NMM_PER_NM
from app.design.design import Design
from app.design.kinematics import theta_rad
from app.model import springs
from app.model.evaluate import evaluate
from app.model.statics import bodies_holding, holding_torques
from app.springs.catalogue import SpringCatalogue, default_catalogue
from app.springs.geometry import SpringInstallation
from app.springs.parts import (
    INITIAL_TENSION_TOLERANCE,
    RATE_TOLERANCE,
    SpanCheck,
    SpringPart,
)
from app.springs.rules import InstallRules
from app.studies.objectives import fit_rows, objective_value
from app.studies.optimize import Bounds, _nelder_mead, checked_tasks
from app.studies.optimize_tuning import Sensitivity, tolerance_sensitivity, tuned_worst

__all__ = [
    "MODES",
    "PartBounds",
    "PartChoice",
    "PartsResult",
    "Sensitivity",
    "optimise_spring_parts",
    "tolerance_sensitivity",
]
# how candidates are ranked: "tuned" (default): the worst over the tolerance corners after the
# adjuster is re-set at fitting (app.studies.optimize_tuning); "untuned": the worst over the
# corners with the design's setting (the CLI's --robust); "nominal": the catalogue's part as listed
MODES = ("tuned", "untuned", "nominal")

SEARCH_POSES = 300  # task poses used while searching (every n-th); the result uses them all
# parts fitted at a time, best lower bound first: a small chunk stops soon after the best part, a
# large one vectorises the fit; 8 is the fastest of 2-64
CHUNK = 8
SEEDS = 3  # distinct parts refined from the grid
# Nelder-Mead's iterations per refinement, by ranking. On the worst case (piecewise linear) it
# crawls along a ridge rather than converging, and b, c are rounded to 0.1 mm after it. The
# tuned ranking costs five corners and a fit per evaluation: over Mov 1-3, 30 iterations reach
# the design 60 reach (R5 101.56 against 101.58 N*mm) with 60% of the evaluations; the cheap
# rankings keep 60 (at 30 their listed parts come out up to 1 N*mm worse).
NM_ITERS = {"tuned": 30, "untuned": 60, "nominal": 60}
TUNED_PENALTY = 10.0  # N*mm of tuned worst case per N*mm the listed part exceeds its cap


@dataclass(frozen=True)
class PartBounds:
    """The designer's limits for parts mode: b and c as in :class:`app.studies.optimize.Bounds`;
    the cable (the threaded adjuster's setting) within the installation rules' setting range
    and at most ``cable_max_mm``; ``margin_mm`` of length kept from the slack end of the working
    span over the whole joint range (the long end: the rules' margin); optional ``max_force_n``
    (largest pull over the range, on top of the rules' limit) and ``max_length_mm`` (longest
    the spring itself gets, hooks included, cable excluded). ``rules``: None, the design's
    (app.springs.rules.InstallRules: load fraction, margin, clearance, adjuster, force)."""

    # b up to 95% of its link: with the force and load rules R4 needs the longer lever
    geometry: Bounds = field(default_factory=lambda: Bounds(b_max_frac=0.95))
    cable_max_mm: float = 100.0
    margin_mm: float = 1.0
    max_force_n: float | None = None
    max_length_mm: float | None = None
    rules: InstallRules | None = None


@dataclass(frozen=True)
class PartChoice:
    joint: str
    part: str
    cable_mm: float
    b_mm: float
    c_mm: float
    before_nmm: float  # objective with the starting spring over the tasks, N*mm
    after_nmm: float  # objective with the chosen part, N*mm (the written design, re-evaluated)
    check: SpanCheck  # the chosen spring over the whole range of its joint


@dataclass(frozen=True)
class PartsResult:
    design: Design  # the full design with part*/cable*/b*/c* set
    objective: str
    springs: tuple[PartChoice, ...]


class _PartArrays:
    def __init__(self, parts: list[SpringPart]):
        self.parts = parts
        self.k = np.array([p.rate_n_per_mm for p in parts])
        self.f0 = np.array([p.initial_tension_n for p in parts])
        self.l0 = np.array([p.free_length_mm for p in parts])
        self.lmax = np.array([p.max_extended_length_mm for p in parts])
        self.fmax = np.array([p.max_load_n for p in parts])
        self.tol = np.array([p.free_length_tolerance_mm for p in parts])
        self.half_mass = np.array([0.5 * p.mass_kg for p in parts])  # kg, at the attachment
        self.od = np.array([p.outer_d_mm for p in parts])


class _Joint:
    """Everything about one spring's joint that does not depend on the part: the holding torque
    and arm geometry at the task poses, the arm-cosine extremes over the joint's range."""

    def __init__(
        self, design, joint, hold, s, c, bounds: PartBounds, parts: _PartArrays, mode: str
    ):
        col = JOINT_COLUMN[joint]
        self.joint = joint
        self.hold = hold[:, col] * NMM_PER_NM  # N*mm
        self.cosang, self.dcos = springs.installation(design, joint).arm_from_sincos(
            s[:, col], c[:, col]
        )
        self.joint_range = design.joint_range_rad(joint)
        self.bounds = bounds
        self.p = parts
        self.mode = mode
        rules = bounds.rules or design.install_rules()
        self.rules = rules
        limit = np.inf if bounds.max_force_n is None else bounds.max_force_n
        limit = min(limit, rules.force_max_n)
        self.fcap = np.minimum(rules.load_fraction * parts.fmax, limit)
        self.long_margin = np.maximum(rules.margin_mm, parts.tol)
        self.c_min = 0.5 * parts.od + rules.clearance_mm
        self.setting = rules.setting_range_mm()
        # rate and initial-tension factors judged: the nominal part, or the tolerance corners
        corners = [(1.0, 1.0)]
        if mode != "nominal":
            rt, tt = RATE_TOLERANCE, INITIAL_TENSION_TOLERANCE
            corners = [(1 + a, 1 + b) for a in (-rt, rt) for b in (-tt, tt)]
            if mode == "tuned":  # the listed part first: the design's setting is its best
                corners = [(1.0, 1.0), *corners]
        self.nominal_cap = np.inf
        self.fk = np.array([x[0] for x in corners])
        self.ft = np.array([x[1] for x in corners])

    def span_interval(self, b: float, c: float, idx=slice(None)):
        """(lo, hi) effective cable lengths, mm, keeping every part in its span over the range
        with the margins (slack end: margin_mm; long end: the rules' margin), under its load cap
        at the strongest corner judged, and (lo = inf) none where c is too close for its coil."""
        p, bd = self.p, self.bounds
        # in mm: the installation's formulas are homogeneous in length
        d_min, d_max = SpringInstallation(self.joint, b, c).length_span_m(*self.joint_range)
        k, f0, l0 = p.k[idx], p.f0[idx], p.l0[idx]
        # the load cap at the strongest corner judged; tuned: the listed part's (a stronger
        # delivered part is set longer at fitting, the adjuster's job)
        fk, ft = (1.0, 1.0) if self.mode == "tuned" else (self.fk.max(), self.ft.max())
        lo = np.maximum(
            d_max - p.lmax[idx] + self.long_margin[idx],
            d_max - l0 - (self.fcap[idx] - ft * f0) / (fk * k),
        )
        if bd.max_length_mm is not None:
            lo = np.maximum(lo, d_max - bd.max_length_mm)
        lo = np.where(c < self.c_min[idx] - 1e-9, np.inf, np.maximum(lo, 0.0))
        hi = np.minimum(d_min - l0 - bd.margin_mm, bd.cable_max_mm)
        return lo, hi

    def cable_interval(self, b: float, c: float, idx=slice(None)):
        """(lo, hi) of the design's adjuster setting, mm: the span interval within the rules'
        setting range (the adjuster's length less its travel at both ends)."""
        return self._within_setting(*self.span_interval(b, c, idx))

    def _within_setting(self, lo, hi):
        return np.maximum(lo, self.setting[0]), np.minimum(hi, self.setting[1])

    def tuned(self, sel, h, u, v, setting=None):
        """(setting, value) of parts ``sel``: the tuned worst (:func:`tuned_worst`), plus
        TUNED_PENALTY x how far the listed part's objective exceeds ``nominal_cap`` (the
        starting design's: a robust choice no worse than it as listed)."""
        a, bb = self.residual_terms(sel, h, u, v)
        s_lo, s_hi = self.span_interval_cache
        n_lo, n_hi = np.maximum(s_lo, self.setting[0]), np.minimum(s_hi, self.setting[1])
        setting, worst, nominal = tuned_worst(
            a, bb, s_lo, s_hi, self.p.tol[sel], self.rules.adjuster_travel_mm, self.setting,
            n_lo, n_hi, self.objective, setting,
        )  # fmt: skip
        return setting, worst + TUNED_PENALTY * np.maximum(nominal - self.nominal_cap, 0.0)

    def mass_shape(self, design, s, c) -> None:
        """Holding torque at this joint per kg*m of first moment at the attachment (N*m per
        kg*m, at the task poses): the part's own mass (half at its attachment, app.design.bodies
        .spring_bodies; the anchor half and the adjuster sit proximal of this joint)."""
        from app.design import bodies

        link, point = bodies._spring_ends(design, self.joint)[1]
        unit = np.asarray(point) / max(abs(x) for x in point)  # 1 kg at 1 m along the link
        body = bodies.Body("unit", link, 1.0, tuple(unit), (0.0, 0.0, 0.0))
        self.w = bodies_holding(design, [body], s, c)[:, JOINT_COLUMN[self.joint]]

    def terms(
        self, b: float, c: float, rows: slice | np.ndarray = slice(None)
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """hold (N*mm), u = b c dcos/dth (mm^2) and v = -u / d (mm) at the task poses (b, c mm)."""
        spring = SpringInstallation(self.joint, b, c)  # in mm: homogeneous in length
        u = b * c * self.dcos[rows]
        self._w, self._b = self.w[rows] * NMM_PER_NM * MM, b  # N*mm per kg*mm; mm
        return self.hold[rows], u, -spring.lever_arm_from_arm(self.cosang[rows], self.dcos[rows])

    def residual_terms(self, sel, h, u, v):
        """A, B (parts, corners, poses) with residual = A - L_c B (N*mm), L_c the cable, mm:
        hold - k' u - (k' (L_c + L0) - F0') v with k' = fk k, F0' = ft F0."""
        p = self.p
        kc = p.k[sel, None] * self.fk[None, :]
        e0 = kc * p.l0[sel, None] - self.ft[None, :] * p.f0[sel, None]
        a = h[None, None, :] - kc[..., None] * u[None, None, :] - e0[..., None] * v[None, None, :]
        a = a + (p.half_mass[sel] * self._b)[:, None, None] * self._w[None, None, :]  # own mass
        return a, kc[..., None] * v[None, None, :]

    def value_at(self, b: float, c: float, i: int, cable: float, objective: str) -> float:
        """The objective (N*mm, worst over the corners judged; tuned: after re-setting the
        adjuster per corner) of part ``i`` at (b, c, cable), over every task pose."""
        sel = np.array([i])
        if self.mode == "tuned":
            self.objective = objective
            self.span_interval_cache = self.span_interval(b, c, sel)
            return float(self.tuned(sel, *self.terms(b, c), setting=cable)[1][0])
        a, bb = self.residual_terms(sel, *self.terms(b, c))
        return float(objective_value(a - cable * bb, objective, axis=-1).max())

    def best(self, b: float, c: float, objective: str, idx=None, rows=slice(None)):
        """Best objective (N*mm) and cable (mm) of each part in ``idx`` at (b, c): inf where no
        cable keeps the part in its span."""
        p = self.p
        idx = np.arange(len(p.k)) if idx is None else np.asarray(idx)
        value = np.full(idx.size, np.inf)
        cable = np.full(idx.size, np.nan)
        span = self.span_interval(b, c, idx)
        lo, hi = self._within_setting(*span)
        ok = np.flatnonzero(lo <= hi)
        if ok.size == 0:
            return value, cable
        sel = idx[ok]
        if self.mode == "tuned":  # the adjuster's y ranges over the span, not the setting range
            lo, hi = span
        h, u, v = self.terms(b, c, rows)
        lo, hi = lo[ok], hi[ok]
        closed_form = objective == "rms" and self.fk.size == 1
        if sel.size <= CHUNK and not closed_form:  # one chunk: no bound to order or stop by
            cable[ok], value[ok] = self._fit(sel, h, u, v, lo, hi, objective)
            return value, cable
        n = h.size
        hh, hu, hv, uu, uv, vv = h @ h, h @ u, h @ v, u @ u, u @ v, v @ v
        # with each part's own mass: h_i = h + q_i w, q_i = its attachment half x b (kg*mm)
        w, q = self._w, (p.half_mass[sel] * b)[:, None]
        hh, hu, hv = hh + 2 * q * (h @ w) + q * q * (w @ w), hu + q * (w @ u), hv + q * (w @ v)
        # per corner (k' = fk k, F0' = ft F0): e' = k' (L_c + L0) - F0' is affine in the cable;
        # least squares in e', clipped to the cable interval, gives each corner's least RMS
        k = p.k[sel, None] * self.fk[None, :]
        f0 = p.f0[sel, None] * self.ft[None, :]
        l0 = p.l0[sel, None]
        e_lo, e_hi = k * (lo[:, None] + l0) - f0, k * (hi[:, None] + l0) - f0
        e_ls = np.clip((hv - k * uv) / vv, e_lo, e_hi)
        rms2 = (hh - 2 * k * hu + k * k * uu - 2 * e_ls * (hv - k * uv) + e_ls**2 * vv) / n
        rms_c = np.sqrt(np.maximum(rms2, 0.0))
        if closed_form:
            value[ok] = rms_c[:, 0]
            cable[ok] = ((e_ls + f0) / k - l0)[:, 0]
            return value, cable
        # A lower bound of the objective for any cable: the worst corner's least RMS (the max
        # over poses is >= the RMS; the worst corner at one cable is >= each corner's least).
        rms = rms_c.max(axis=1)
        cab = np.full(sel.size, np.nan)
        vals = np.full(sel.size, np.inf)
        order = np.argsort(rms)
        best = np.inf
        for start in range(0, order.size, CHUNK):
            chunk = order[start : start + CHUNK]
            if rms[chunk[0]] >= best:
                break  # nothing better is left
            cab[chunk], vals[chunk] = self._fit(
                sel[chunk], h, u, v, lo[chunk], hi[chunk], objective
            )
            best = min(best, float(vals[chunk].min()))
        value[ok], cable[ok] = vals, cab
        return value, cable

    def _fit(self, sel, h, u, v, lo, hi, objective: str):
        """(cable, value) of parts ``sel`` with the cable in [lo, hi]: the 1-D fit, after
        tuning in the tuned mode."""
        if self.mode == "tuned":
            self.objective = objective
            self.span_interval_cache = (lo, hi)
            return self.tuned(sel, h, u, v)
        a, bb = self.residual_terms(sel, h, u, v)
        return fit_rows(a, bb, lo, hi, objective)


def _seeds(j: _Joint, box: np.ndarray, objective: str, rows, grid: int) -> list[tuple]:
    """Grid over (b, c): the best (value, b, c, part index) of each cell, best first."""
    out = []
    for b in np.linspace(box[0, 0], box[0, 1], grid):
        for c in np.linspace(box[1, 0], box[1, 1], grid):
            value, _ = j.best(float(b), float(c), objective, rows=rows)
            i = int(np.argmin(value))
            if np.isfinite(value[i]):
                out.append((float(value[i]), float(b), float(c), i))
    out.sort()
    return out


def _refine(j: _Joint, seed: tuple, box: np.ndarray, objective: str, rows) -> tuple:
    """Nelder-Mead over (b, c) with the seed's part, then the best part at that point again."""
    _, b, c, i = seed
    for _ in range(2):
        idx = np.array([i])

        def f(x, idx=idx):
            return float(j.best(float(x[0]), float(x[1]), objective, idx, rows)[0][0])

        x, _ = _nelder_mead(f, np.array([b, c]), box[:2], iters=NM_ITERS[j.mode])
        b, c = float(x[0]), float(x[1])
        value, _ = j.best(b, c, objective, rows=rows)
        i_new = int(np.argmin(value))
        if i_new == i:
            break
        i = i_new
    return float(value[i]), b, c, i


def _finish(j: _Joint, b: float, c: float, i: int, objective: str) -> tuple[float, float, float]:
    """Round b and c to 0.1 mm, re-solve the cable over all task poses and round it to 0.1 mm
    inside its feasible interval: (b, c, cable)."""
    idx = np.array([i])
    b0, c0 = b, c
    b, c = round(b, 1), round(c, 1)
    _, cable = j.best(b, c, objective, idx)
    if not np.isfinite(cable[0]):  # the feasible set is thinner than 0.1 mm: keep b, c as found
        b, c = b0, c0
        _, cable = j.best(b, c, objective, idx)
    lo, hi = j.cable_interval(b, c, idx)
    if not np.isfinite(cable[0]):
        return b, c, float("nan")
    x = float(cable[0])
    for rounded in (round(x, 1), np.floor(x * 10) / 10, np.ceil(x * 10) / 10, round(x, 2)):
        if lo[0] <= rounded <= hi[0]:
            return b, c, float(rounded)
    return b, c, x


def optimise_spring_parts(
    design: Design,
    dtheta_rad: np.ndarray,
    objective: str = "max",
    bounds: PartBounds | None = None,
    catalogue: SpringCatalogue | None = None,
    progress: Callable[[str, float], None] | None = None,
    grid: int = 12,
    robust: bool = False,
    mode: str | None = None,
    targets_nm: dict[str, np.ndarray] | None = None,
) -> PartsResult:
    """Choose part, cable (the adjuster's setting), b and c of the three springs of ``design``
    for the task poses ``dtheta_rad`` (T, 6), rad, within the design's installation rules.
    ``mode`` (MODES): "tuned" (the default) ranks by the worst objective over the stock
    tolerance corners after the adjuster is re-set at fitting; "untuned" (``robust=True``, the
    former choice) by the worst corner at the design's setting; "nominal" by the listed part.
    The robust modes keep the strongest corner under the load cap. ``targets_nm``: per spring
    joint ("R4"), the torque (N*m, (T,)) its spring should deliver at the task poses in place
    of the holding torque (app.studies.wearer_design); the starting design's cap is then not
    applied to it. Raises InputError when no part fits a spring."""
    from app.core.errors import InputError, choice_error

    mode = ("untuned" if robust else "tuned") if mode is None else mode
    if mode not in MODES:
        raise choice_error("mode", mode, MODES)

    dtheta_rad = checked_tasks(dtheta_rad, objective)
    bounds = PartBounds() if bounds is None else bounds
    for name in ("max_force_n", "max_length_mm"):
        value = getattr(bounds, name)
        if value is not None and not (np.isfinite(value) and value > 0):
            raise InputError(name, value, "a finite positive limit, or none")
    catalogue = design.catalogue or default_catalogue() if catalogue is None else catalogue
    parts = _PartArrays(list(catalogue.parts.values()))
    theta = theta_rad(design, dtheta_rad)
    s, c = np.sin(theta), np.cos(theta)
    before_ev = evaluate(design, dtheta_rad)
    step = max(1, len(dtheta_rad) // SEARCH_POSES)
    rows = slice(None, None, step)
    changes: dict[str, object] = {}
    chosen = []
    # R5 first: each spring's mass loads the joints before it, so R4 and then R1 are chosen with
    # the masses of those already chosen (the holding torque of the design so far, this joint's
    # spring taken as massless: its own part's mass is added per candidate)
    for n, joint in enumerate(reversed(SPRING_JOINTS)):
        so_far = design.replace(**changes).replace(**{"part" + joint[1]: None})
        hold = holding_torques(so_far, theta)
        col = JOINT_COLUMN[joint]
        target = (targets_nm or {}).get(joint)
        if target is not None:
            hold = hold.copy()
            hold[:, col] = np.asarray(target, dtype=float)
        j = _Joint(design, joint, hold, s, c, bounds, parts, mode)
        j.mass_shape(design, s, c)
        j.nominal_cap = objective_value(before_ev.balanced[:, col], objective) * NMM_PER_NM
        if target is not None:
            j.nominal_cap = np.inf
        box = bounds.geometry.box(design, joint)
        seeds = _seeds(j, box, objective, rows, grid)
        if not seeds:
            raise InputError(
                f"{joint} spring",
                "no part fits",
                f"a catalogue part that stays in its working span over the whole range of "
                f"{joint} for some b in [{box[0, 0]:g}, {box[0, 1]:g}] mm, c in "
                f"[{box[1, 0]:g}, {box[1, 1]:g}] mm, an adjuster set within "
                f"{j.setting[0]:g}-{j.setting[1]:g} mm, within the installation rules "
                "(loosen --max-force / --max-length, the spring_*/adjuster_* keys, or load a "
                "larger catalogue)",
            )
        if progress is not None:
            progress(joint, (n + 0.5) / len(SPRING_JOINTS))
        picks = [_refine(j, seed, box, objective, rows) for seed in _distinct(seeds, SEEDS)]
        j_nom = j
        if mode == "tuned":
            # also the listed parts' own best: the choice is the least tuned worst case among
            # those no worse as listed than the starting design (else the least as listed)
            j_nom = _Joint(design, joint, hold, s, c, bounds, parts, "nominal")
            j_nom.mass_shape(design, s, c)
            nom_seeds = _seeds(j_nom, box, objective, rows, grid)
            picks += [
                _refine(j_nom, sd, box, objective, rows) for sd in _distinct(nom_seeds, SEEDS)
            ]
        best = None
        for _, b, cc, i in sorted(picks):
            b, cc, cable = _finish(j, b, cc, i, objective)
            if not np.isfinite(cable):
                continue
            value = j.value_at(b, cc, i, cable, objective)
            listed = j_nom.value_at(b, cc, i, cable, objective) if mode == "tuned" else value
            key = (listed > j.nominal_cap + 1e-9, value if listed <= j.nominal_cap else listed)
            if best is None or key < best[0]:
                best = (key, b, cc, cable, parts.parts[i])
        if best is None:
            raise InputError(f"{joint} spring", "no part fits", "a part after rounding")
        _, b, cc, cable, p = best
        nn = joint[1]
        changes.update({f"b{nn}": b, f"c{nn}": cc, f"part{nn}": p.part, f"cable{nn}": cable})
        chosen.append((joint, p.part, cable, b, cc))
        if progress is not None:
            progress(joint, (n + 1) / len(SPRING_JOINTS))
    chosen.sort(key=lambda x: SPRING_JOINTS.index(x[0]))
    out = design.replace(**changes)
    after_ev = evaluate(out, dtheta_rad)
    results = []
    for (joint, part, cable, b, cc), check in zip(chosen, springs.spring_checks(out), strict=True):
        col = JOINT_COLUMN[joint]
        before = objective_value(before_ev.balanced[:, col], objective) * NMM_PER_NM
        after = objective_value(after_ev.balanced[:, col], objective) * NMM_PER_NM
        results.append(PartChoice(joint, part, cable, b, cc, before, after, check))
    return PartsResult(out, objective, tuple(results))


def _distinct(seeds: list[tuple], n: int) -> list[tuple]:
    """The best ``n`` seeds with different parts."""
    out, seen = [], set()
    for seed in seeds:
        if seed[3] not in seen:
            out.append(seed)
            seen.add(seed[3])
        if len(out) == n:
            break
    return out
