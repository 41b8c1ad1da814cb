"""One design worn by many people: a sampled population of bodies over the task set.

Bodies: stature and body mass by sex, normal with the ANSUR II means and SDs that the body
presets use (Gordon et al. 2014: women 162.8 +/- 6.4 cm, 67.8 +/- 11.9 kg; men 175.6 +/- 6.9 cm,
85.5 +/- 14.2 kg), kept within the ranges the body sliders accept (app.design.body: 40-140 kg,
1.4-2.1 m; a draw outside is drawn again). Stature and mass are independent unless a
correlation ``rho`` is given (ANSUR II publishes one; the project's references give means and
SDs only, so the default is 0, which spreads body build more than real people do).

Segments are scaled as app.design.body does (the paper's 80 kg, 1.8 m subject gives the paper's
design): m1, m2 with body mass, l4, l5 with stature. The device keeps its springs (b, c, d0 and
the stiffness in use for the design's own body); with ``retune_d0`` each person's free lengths
are re-set to the value that balances their arm with that stiffness (Eqs. 42-44 solved for
d0), where the spring allows it (d0 >= 0).

The wearer's side (``wearer_relief``): each person wears the design refitted to their body by
app.design.body.fit_to_body, and the shoulder relief with springs only is given per person and
as a distribution over the people.

Math only: no files, no printing.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.core.errors import InputError, choice_error
from app.core.joints import JOINTS, MOTOR_JOINTS, SPRING_JOINTS, spring_key
from app.core.units import NMM_PER_NM
from app.design import body
from app.design.design import Design
from app.design.fields import STIFFNESS_KEYS
from app.model import extra_masses, kernel
from app.model import params as model_params
from app.model import springs as model_springs
from app.springs import synthesis
from app.studies import study
from app.studies.movements import paper_movements
from app.wearer import moments as wearer_moments


@dataclass(frozen=True)
class Group:
    label: str
    stature_mean_m: float
    stature_sd_m: float
    mass_mean_kg: float
    mass_sd_kg: float


ANSUR_SOURCE = "ANSUR II (Gordon et al. 2014), as app/design/body.py's presets"
ANSUR_II = {
    "female": Group("women", 1.628, 0.064, 67.8, 11.9),
    "male": Group("men", 1.756, 0.069, 85.5, 14.2),
}
HISTOGRAM_BINS = 40


@dataclass(frozen=True)
class Bodies:
    """N people: sex (N,) 'female'/'male', stature (N,) m, body mass (N,) kg."""

    sex: np.ndarray
    stature_m: np.ndarray
    mass_kg: np.ndarray

    def __len__(self) -> int:
        return self.sex.shape[0]


def sample_bodies(
    n: int,
    female_share: float = 0.5,
    rho: float = 0.0,
    seed: int = 0,
    sd_scale: float = 1.0,
    groups: dict[str, Group] = ANSUR_II,
) -> Bodies:
    """``n`` bodies, a share ``female_share`` of women, reproducible by ``seed``.
    ``sd_scale`` multiplies every SD (0: everyone is the mean of their sex)."""
    if n < 1:
        raise InputError("--n", n, "at least 1 person")
    if not 0.0 <= female_share <= 1.0:
        raise InputError("--female-share", female_share, "a share from 0 to 1")
    if not -1.0 < rho < 1.0:
        raise InputError("--rho", rho, "a correlation strictly between -1 and 1")
    if not (math.isfinite(sd_scale) and sd_scale >= 0):
        raise InputError("sd_scale", sd_scale, "a finite number >= 0")
    rng = np.random.default_rng(seed)
    female = rng.random(n) < female_share
    stature = np.empty(n)
    mass = np.empty(n)
    (h_lo, h_hi), (m_lo, m_hi) = body.HEIGHT_RANGE_M, body.BODY_MASS_RANGE_KG
    for sex, mask in (("female", female), ("male", ~female)):
        g = groups[sex]
        todo = np.flatnonzero(mask)
        while todo.size:  # truncated normal: draw again outside the accepted ranges
            z1 = rng.standard_normal(todo.size)
            z2 = rho * z1 + math.sqrt(1.0 - rho * rho) * rng.standard_normal(todo.size)
            h = g.stature_mean_m + sd_scale * g.stature_sd_m * z1
            m = g.mass_mean_kg + sd_scale * g.mass_sd_kg * z2
            ok = (h >= h_lo) & (h <= h_hi) & (m >= m_lo) & (m <= m_hi)
            stature[todo[ok]] = h[ok]
            mass[todo[ok]] = m[ok]
            todo = todo[~ok]
    return Bodies(np.where(female, "female", "male"), stature, mass)


def segment_values(bodies: Bodies) -> dict[str, np.ndarray]:
    """m1, m2 (kg), l4, l5 (mm) of each body, scaled as app.design.body.segments_for_body."""
    paper = Design.paper()
    ms = bodies.mass_kg / body.PAPER_BODY_MASS_KG
    hs = bodies.stature_m / body.PAPER_HEIGHT_M
    return {"m1": paper.m1 * ms, "m2": paper.m2 * ms, "l4": paper.l4 * hs, "l5": paper.l5 * hs}


def person_values(
    design: Design, bodies: Bodies, retune_d0: bool = False
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Candidate key arrays, one person a row, and (N, 3) True where a re-tuned spring could
    not balance the person (it would need d0 < 0: the spring is too weak; d0 stays 0)."""
    values = study.base_values(design, len(bodies))
    values.update(segment_values(bodies))
    k_fixed = np.array(model_springs.stiffness_n_per_mm(design))  # the device's springs, N/mm
    short = np.zeros((len(bodies), 3), dtype=bool)
    for col, joint in enumerate(SPRING_JOINTS):
        n = joint[1]
        values["k" + n] = np.full(len(bodies), k_fixed[col])
    if retune_d0:
        v = values
        _, load = extra_masses.extra_params(design, v, len(bodies))  # the device's links and motors
        extra = (0.0, 0.0, 0.0) if load is None else tuple(load.T)
        moments = synthesis.balance_moments_nmm(
            v["l1"],
            v["l4"],
            v["a4_frac"] * v["l4"],
            v["a5_frac"] * v["l5"],
            v["m1"],
            v["m2"],
            extra,
        )
        for col, joint in enumerate(SPRING_JOINTS):
            b, c = v[spring_key("b", joint)], v[spring_key("c", joint)]
            # Eqs. 42-44 solved for d0 at the device's stiffness
            d0 = synthesis.free_length_mm(moments[col], k_fixed[col], b, c)
            short[:, col] = d0 < 0.0
            v[spring_key("d0", joint)] = np.maximum(d0, 0.0)
    return values, short


@dataclass
class PopulationResult:
    bodies: Bodies
    result: study.StudyResult
    short: np.ndarray  # (N, 3) re-tuning could not reach balance
    retune_d0: bool
    rho: float
    female_share: float
    margin: float

    def within_rating(self, margin: float = 1.0) -> np.ndarray:
        """(N,) every motor's peak x margin within the continuous rating of its fitted motor."""
        return np.all(self.result.motor_use * margin <= 1.0, axis=1) & self.result.valid

    def to_json(self) -> dict[str, Any]:
        r = self.result
        pb = r.peak_balanced * NMM_PER_NM
        out: dict[str, Any] = {
            "units": {"torque": "N*mm", "stature": "m", "mass": "kg"},
            "people": len(self.bodies),
            "source": ANSUR_SOURCE,
            "groups": {k: vars(g) for k, g in ANSUR_II.items()},
            "female_share": self.female_share,
            "rho": self.rho,
            "springs": "d0 re-tuned per person" if self.retune_d0 else "fixed (the design's)",
            "tasks": list(r.tasks.names),
            "kernel": kernel.in_use(),
            "seconds": r.seconds,
            "valid": int(r.valid.sum()),
            "bodies": {
                sex: {
                    "n": int(np.sum(self.bodies.sex == sex)),
                    "stature_m": _range(self.bodies.stature_m[self.bodies.sex == sex]),
                    "mass_kg": _range(self.bodies.mass_kg[self.bodies.sex == sex]),
                }
                for sex in ANSUR_II
            },
            "peak_motor_nmm": {j: distribution(pb[r.valid, i]) for i, j in
                               enumerate(JOINTS) if i >= 2},
            "residual_R1_nmm": distribution(pb[r.valid, 1]),
            "motor_ratings_nmm": dict(zip(MOTOR_JOINTS, (r.ratings_nm * NMM_PER_NM).tolist(),
                                          strict=True)),
            "within_rating_share": float(np.mean(self.within_rating())),
            "within_rating_with_margin_share": float(np.mean(self.within_rating(self.margin))),
            "margin": self.margin,
            "within_rating_share_by_sex": {
                sex: float(np.mean(self.within_rating()[self.bodies.sex == sex]))
                if np.any(self.bodies.sex == sex) else None
                for sex in ANSUR_II
            },
            "spring_slack_share": float(np.mean(r.slack[r.valid])) if r.valid.any() else None,
        }  # fmt: skip
        if self.retune_d0:
            out["retune_short_share"] = {
                j: float(np.mean(self.short[:, i])) for i, j in enumerate(SPRING_JOINTS)
            }
        return out


def _range(x: np.ndarray) -> dict[str, float] | None:
    if x.size == 0:
        return None
    return {"min": float(x.min()), "mean": float(x.mean()), "max": float(x.max())}


def distribution(x: np.ndarray, bins: int = HISTOGRAM_BINS) -> dict[str, Any]:
    """Percentiles and a histogram of ``x`` (same units)."""
    if x.size == 0:
        return {"n": 0}
    pct = np.percentile(x, [5, 50, 95])
    counts, edges = np.histogram(x, bins=bins)
    return {
        "n": int(x.size),
        "min": float(x.min()),
        "p5": float(pct[0]),
        "p50": float(pct[1]),
        "p95": float(pct[2]),
        "max": float(x.max()),
        "histogram": {"edges": edges.tolist(), "counts": counts.tolist()},
    }


def run(
    design: Design,
    bodies: Bodies,
    tasks: study.Tasks,
    ratings_nm,
    retune_d0: bool = False,
    margin: float = 1.25,
    map_chunks: study.ChunkMap | None = None,
    rho: float = 0.0,
    female_share: float = 0.5,
    chunk: int | None = None,
) -> PopulationResult:
    values, short = person_values(design, bodies, retune_d0)
    res = study.run(
        design, values, tasks, ratings_nm, varied=("m1", "m2", "l4", "l5"),
        map_chunks=map_chunks, chunk=chunk,
    )  # fmt: skip
    return PopulationResult(bodies, res, short, retune_d0, rho, female_share, margin)


# ---- the wearer's relief over a population --------------------------------------------------
# Samples per paper movement for the wearer's relief: Mov 1-3 are smooth ramps, and 101 samples
# give the paper design's per-movement shoulder relief within 0.04 percentage points of 1001.
WEARER_SAMPLES = 101


@dataclass
class WearerRelief:
    """The shoulder (and elbow) relief with springs only, per person, over named tasks.

    Columns: one per task, then 'overall' (all the tasks' poses together). Arrays (N, T + 1):
    the mean magnitude of the moment the wearer supplies, N*mm, unassisted and with springs
    only, and the relief of that mean, % (app.wearer.moments.relief_pct; the peak's too)."""

    bodies: Bodies
    tasks: tuple[str, ...]
    shoulder_unassisted_nmm: np.ndarray
    shoulder_springs_only_nmm: np.ndarray
    shoulder_mean_pct: np.ndarray
    shoulder_peak_pct: np.ndarray
    elbow_mean_pct: np.ndarray
    female_share: float = 0.5
    rho: float = 0.0
    springs: str = "refitted"

    @property
    def columns(self) -> tuple[str, ...]:
        return (*self.tasks, "overall")

    def to_json(self) -> dict[str, Any]:
        col = self.columns
        sexes = {s: self.bodies.sex == s for s in ANSUR_II}
        return {
            "units": {"relief": "%", "moment": "N*mm", "stature": "m", "mass": "kg"},
            "people": len(self.bodies),
            "source": ANSUR_SOURCE,
            "female_share": self.female_share,
            "rho": self.rho,
            "design": "each person wears the design refitted by app.design.body.fit_to_body "
            "(masses with body mass, links and spring anchors with stature)",
            "springs": WEARER_SPRINGS[self.springs],
            "support": "springs only (the motors off)",
            "coupling": "rigid",
            "coupling_note": RIGID_NOTE,
            "tasks": list(col),
            "shoulder_relief_springs_only_pct": {
                c: distribution(self.shoulder_mean_pct[:, k]) for k, c in enumerate(col)
            },
            "shoulder_peak_relief_springs_only_pct": {
                c: distribution(self.shoulder_peak_pct[:, k]) for k, c in enumerate(col)
            },
            "elbow_relief_springs_only_pct": {
                c: distribution(self.elbow_mean_pct[:, k]) for k, c in enumerate(col)
            },
            "shoulder_moment_nmm": {
                "unassisted": distribution(self.shoulder_unassisted_nmm[:, -1]),
                "springs_only": distribution(self.shoulder_springs_only_nmm[:, -1]),
            },
            "overall_relief_by_sex_pct": {
                s: distribution(self.shoulder_mean_pct[m, -1]) for s, m in sexes.items()
            },
        }

    def csv_rows(self) -> tuple[list[str], list[list[str]]]:
        """Header and one row per person: sex, stature (m), mass (kg), then per task the
        shoulder relief with springs only (%, of the mean) and the means (N*mm)."""
        header = ["sex", "stature_m", "body_mass_kg"]
        for c in self.columns:
            header += [
                f"{c}_shoulder_relief_pct",
                f"{c}_shoulder_unassisted_nmm",
                f"{c}_shoulder_springs_only_nmm",
            ]
        rows = []
        for i in range(len(self.bodies)):
            row = [str(self.bodies.sex[i]), repr(float(self.bodies.stature_m[i]))]
            row.append(repr(float(self.bodies.mass_kg[i])))
            for k in range(len(self.columns)):
                row += [
                    repr(float(self.shoulder_mean_pct[i, k])),
                    repr(float(self.shoulder_unassisted_nmm[i, k])),
                    repr(float(self.shoulder_springs_only_nmm[i, k])),
                ]
            rows.append(row)
        return header, rows


# The population's relief is the rigid reading (app.wearer.moments): the device and the arm
# moved as one body. The elastic equilibrium (app.wearer.coupled, 50-150 ms a pose) is what
# `wearer` reports for one person; over 1000 people x 303 poses it would take hours.
RIGID_NOTE = (
    "rigid reading: the device and the arm moved as one body (an upper bound on the relief); "
    "`wearer` gives one person's relief at the elastic equilibrium (the cuffs as springs, "
    "every joint free), which is lower"
)

WEARER_SPRINGS = {
    "refitted": "refitted with the body (app.design.body: the stiffness re-synthesised for each "
    "arm unless the design fixes k1, k4, k5; anchors c and free lengths d0 kept)",
    "kept": "one device for everyone: the stiffness in use for the design's own body kept "
    "(k1, k4, k5 fixed; anchors c and free lengths d0 kept)",
}


def wearer_relief(
    design: Design,
    bodies: Bodies,
    segments: list[tuple[str, np.ndarray]] | None = None,
    female_share: float = 0.5,
    rho: float = 0.0,
    springs: str = "refitted",
) -> WearerRelief:
    """The relief the springs alone (motors off) give each person's shoulder and elbow over
    ``segments`` (named increments (T, 6) rad; default Mov 1-3 at WEARER_SAMPLES samples), each
    person wearing ``design`` refitted to their body (app.design.body.fit_to_body), with the
    springs as ``springs`` says (WEARER_SPRINGS: 'refitted', the body rule, or 'kept')."""
    if springs not in WEARER_SPRINGS:
        raise choice_error("springs", springs, list(WEARER_SPRINGS))
    if springs == "kept":
        k = model_params.stiffness_n_per_mm(model_params.design_values(design))[0]
        design = design.replace(**{key: float(v) for key, v in zip(STIFFNESS_KEYS, k, strict=True)})
    if segments is None:
        segments = [(n, m.dtheta_rad) for n, m in paper_movements(WEARER_SAMPLES).items()]
    names = tuple(n for n, _ in segments)
    x = np.vstack([np.asarray(s, dtype=float) for _, s in segments])
    edges = np.cumsum([0] + [len(s) for _, s in segments])
    parts = [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]
    parts.append(slice(0, len(x)))
    n, t = len(bodies), len(parts)
    out = {k: np.empty((n, t)) for k in ("un", "so", "mean", "peak", "elbow")}
    for i in range(n):
        d = body.fit_to_body(design, float(bodies.mass_kg[i]), float(bodies.stature_m[i]))
        un, so = wearer_moments.unassisted(d, x), wearer_moments.springs_only(d, x)
        us, ss = un.shoulder_magnitude_nmm, so.shoulder_magnitude_nmm
        ue, se = un.elbow_magnitude_nmm, so.elbow_magnitude_nmm
        for k, r in enumerate(parts):
            out["un"][i, k], out["so"][i, k] = us[r].mean(), ss[r].mean()
            out["mean"][i, k] = wearer_moments.relief_pct(us[r].mean(), ss[r].mean())
            out["peak"][i, k] = wearer_moments.relief_pct(us[r].max(), ss[r].max())
            out["elbow"][i, k] = wearer_moments.relief_pct(ue[r].mean(), se[r].mean())
    return WearerRelief(
        bodies, names, out["un"], out["so"], out["mean"], out["peak"], out["elbow"],
        female_share, rho, springs,
    )  # fmt: skip


def format_wearer_summary(rel: WearerRelief) -> str:
    """Plain-text lines of the wearer's relief over a population."""
    js = rel.to_json()
    head = (
        f"The wearer's relief over {js['people']} people ({rel.female_share:.0%} women; "
        f"{js['source']}; stature-mass correlation {rel.rho:g}); each wears the design refitted "
        f"to their body, motors off (springs only); springs {js['springs']}; {RIGID_NOTE}"
    )
    lines = [
        *textwrap.wrap(head, 100, subsequent_indent="  "),
        "  share of the shoulder moment the springs take off the wearer (mean over the task), %:",
        f"    {'task':<10}{'p5':>8}{'p50':>8}{'p95':>8}{'min':>8}{'max':>8}",
    ]
    for c, d in js["shoulder_relief_springs_only_pct"].items():
        lines.append(
            f"    {c:<10}{d['p5']:8.1f}{d['p50']:8.1f}{d['p95']:8.1f}{d['min']:8.1f}{d['max']:8.1f}"
        )
    by = js["overall_relief_by_sex_pct"]
    lines.append(
        "  overall, median: "
        + ", ".join(f"{ANSUR_II[s].label} {d['p50']:.1f}%" for s, d in by.items() if d["n"])
    )
    m = js["shoulder_moment_nmm"]
    lines.append(
        f"  shoulder moment the wearer supplies, mean over the tasks, median person: "
        f"{m['unassisted']['p50']:.0f} N*mm unassisted, {m['springs_only']['p50']:.0f} N*mm "
        "with the springs only"
    )
    return "\n".join(lines)
