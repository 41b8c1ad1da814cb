"""Extension springs as parts one can buy: force, working span and margins (numpy only).

One balancing spring is a stock extension spring in line with a cable (or rod) of length L_c
between the anchor and the attachment, so the anchor-to-attachment distance d is

    anchor --- cable L_c --- [hook | closed coils | hook] --- attachment

A vendor's table gives, per part: the length inside the hooks with the coils closed L0 (the
"free length"), the rate k, the initial tension F0 (the pull needed to open the coils), the
maximum load F_max and the maximum extended length L_max (inside the hooks). In its working span

    L_c + L0  <=  d  <=  L_c + L_max
    F = F0 + k (d - L_c - L0) = k (d - d0),   d0 = L_c + L0 - F0 / k

so the part is exactly the model's NZFL spring of stiffness k and *equivalent free length* d0
(the paper's d0), which is shorter than the part itself by F0 / k. Outside the span the formula
no longer holds and the functions here say so instead of extrapolating:

- d < L_c + L0 with a cable: the coils are closed and the cable goes slack (no force at all);
  without a cable (L_c = 0) the coils are closed and the hooks ride loose on their pins (an
  extension spring cannot push): slack, no force either (:meth:`SpringPart.force_n`
  gives 0 below the span, the one rule app.springs.geometry.SpringInstallation applies);
- d > L_c + L_max: over-extended, the coils take a permanent set (a design is refused);
- F > F_max: over its maximum load (for a consistent part the same as over-extended).

A designer also wants margins, :class:`InstallRules` (app.springs.rules): the working load at
most a fraction of the maximum load, a length margin to the maximum extension (and at least the
free-length tolerance), the coil clear of the joint housing (c >= outer_d / 2 + clearance), a
threaded adjuster in place of the cable (a length range and a travel kept for fitting) and a
force limit. :func:`check_part` states each one that is broken or that binds.

The textbook relations used to check a part against its own geometry (and to generate the
shipped catalogue, ``scripts/make_spring_catalogue.py``) are here too, with their sources.
Lengths in mm, forces in N, stresses in MPa (N/mm^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.springs.rules import InstallRules, rule_findings

# ---- material and stress relations ------------------------------------------------------------


@dataclass(frozen=True)
class Material:
    """Spring wire: shear modulus and the tensile strength law R_m = A / d^m."""

    name: str
    shear_modulus_mpa: float  # G, N/mm^2
    strength_a_mpa: float  # A, MPa mm^m
    strength_m: float  # m
    source: str


MATERIALS: dict[str, Material] = {
    "music wire": Material(
        "music wire",
        81_500.0,  # EN 13906-2 value for patented cold-drawn wire (EN 10270-1)
        2211.0,  # Shigley's Mechanical Engineering Design, Table 10-4, A228 music wire
        0.145,
        "G: EN 13906-2 (81.5 GPa, EN 10270-1 wire); R_m = 2211/d^0.145 MPa: Shigley Table 10-4",
    ),
    "stainless 302": Material(
        "stainless 302",
        69_000.0,  # Shigley Table 10-5, A313 (302) stainless
        1867.0,  # Shigley Table 10-4, A313 (302) stainless
        0.146,
        "G = 69.0 GPa: Shigley Table 10-5; R_m = 1867/d^0.146 MPa: Shigley Table 10-4",
    ),
}

ALLOWED_SHEAR_FRACTION = 0.45  # static limit of an extension-spring body, x R_m (Shigley 10-9)
HOOK_BENDING_FRACTION = 0.75  # hook bending limit, x R_m (ODOP's extension-spring model)
INDEX_RANGE = (4.0, 20.0)  # EN 13906-2 scope for cold-coiled springs
MIN_ACTIVE_COILS = 3.0  # EN 13906-2
KSI_MPA = 6.894757  # 1 ksi in MPa
# Achievable initial-tension stress (uncorrected), falling with the index C:
# (27.4 .. 45.0 ksi) x exp(-0.105 C) (ODOP's extension-spring equations; Shigley Eq. 10-20 gives
# the same band as 33.5 ksi exp(-0.105 C) +- 1 ksi (4 - (C - 3)/6.5)).
INITIAL_TENSION_BAND_KSI = (27.4, 45.0)
INITIAL_TENSION_EXP = 0.105

# Stock tolerances used by the sensitivity check: rate +-10% (Associated Spring's stock catalogue
# tolerances: "all rates have a tolerance of +-10%"); initial tension is listed as "approximate"
# by vendors: +-20% is assumed here (about the half-width of the achievable band above).
RATE_TOLERANCE = 0.10
INITIAL_TENSION_TOLERANCE = 0.20
# Free length (inside the hooks): +-2% of L0, at least +-0.5 mm (an assumption in the range of
# stock catalogues' free-length tolerances, which list about +-2% or a fixed +-0.4..0.8 mm).
FREE_LENGTH_TOLERANCE_FRACTION = 0.02
FREE_LENGTH_TOLERANCE_MIN_MM = 0.5
# Density of music wire (steel, EN 10270-1), kg/mm^3; a hook holds about one coil's wire.
WIRE_DENSITY_KG_PER_MM3 = 7.85e-6
HOOK_COILS = 2.0

# An idealised spring stretched beyond this many times its free length is flagged: no part of the
# shipped catalogue reaches more than about 4.2 x its length inside the hooks (high index, many
# coils; see the tests), and 2-3 x is usual.
PLAUSIBLE_STRETCH_RATIO = 4.5


def rate_n_per_mm(g_mpa: float, wire_d_mm, mean_d_mm, active_coils):
    """k = G d^4 / (8 D^3 n), N/mm (EN 13906-2; Shigley Eq. 10-9)."""
    return g_mpa * np.power(wire_d_mm, 4) / (8.0 * np.power(mean_d_mm, 3) * active_coils)


def bergstrasser(index):
    """Stress correction K_B = (4C + 2)/(4C - 3) (Shigley Eq. 10-5)."""
    return (4.0 * index + 2.0) / (4.0 * index - 3.0)


def wahl(index):
    """Stress correction K_W = (4C - 1)/(4C - 4) + 0.615/C (Shigley Eq. 10-4), for reference."""
    return (4.0 * index - 1.0) / (4.0 * index - 4.0) + 0.615 / index


def tensile_strength_mpa(material: Material, wire_d_mm):
    """R_m = A / d^m, MPa (Shigley Eq. 10-14 and Table 10-4)."""
    return material.strength_a_mpa / np.power(wire_d_mm, material.strength_m)


def allowed_shear_mpa(material: Material, wire_d_mm):
    """Allowed body shear stress at the maximum load: 0.45 R_m."""
    return ALLOWED_SHEAR_FRACTION * tensile_strength_mpa(material, wire_d_mm)


def shear_stress_mpa(force_n, wire_d_mm, mean_d_mm):
    """Corrected body shear stress tau = K_B 8 F D / (pi d^3), MPa."""
    index = mean_d_mm / wire_d_mm
    return bergstrasser(index) * 8.0 * force_n * mean_d_mm / (math.pi * np.power(wire_d_mm, 3))


def hook_bending_stress_mpa(force_n, wire_d_mm, mean_d_mm):
    """Bending stress at the hook's root, full loop of the coil's mean radius (Shigley Eq. 10-34):
    sigma = F (K1 16 D / (pi d^3) + 4 / (pi d^2)), K1 = (4 C1^2 - C1 - 1) / (4 C1 (C1 - 1)),
    C1 = 2 r1 / d = C."""
    c1 = mean_d_mm / wire_d_mm
    k1 = (4.0 * c1 * c1 - c1 - 1.0) / (4.0 * c1 * (c1 - 1.0))
    d = wire_d_mm
    return force_n * (k1 * 16.0 * mean_d_mm / (math.pi * d**3) + 4.0 / (math.pi * d * d))


def initial_tension_band_n(wire_d_mm, mean_d_mm) -> tuple[float, float]:
    """(low, high) achievable initial tension, N: the uncorrected stress band times pi d^3/(8 D)."""
    index = mean_d_mm / wire_d_mm
    per_mpa = math.pi * wire_d_mm**3 / (8.0 * mean_d_mm)
    fall = math.exp(-INITIAL_TENSION_EXP * index)
    lo, hi = (x * KSI_MPA * fall for x in INITIAL_TENSION_BAND_KSI)
    return lo * per_mpa, hi * per_mpa


# ---- the part ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class SpringPart:
    """One extension spring of a catalogue (a vendor table's columns). mm, N, N/mm."""

    part: str
    wire_d_mm: float
    outer_d_mm: float
    active_coils: float
    free_length_mm: float  # L0: inside the hooks, coils closed
    initial_tension_n: float  # F0
    rate_n_per_mm: float  # k
    max_load_n: float  # F_max
    max_extended_length_mm: float  # L_max: inside the hooks
    material: str

    @property
    def mean_d_mm(self) -> float:
        return self.outer_d_mm - self.wire_d_mm

    @property
    def index(self) -> float:
        return self.mean_d_mm / self.wire_d_mm

    @property
    def free_length_tolerance_mm(self) -> float:
        """+- tolerance of L0, mm: FREE_LENGTH_TOLERANCE_FRACTION of it, at least the minimum."""
        return max(
            FREE_LENGTH_TOLERANCE_FRACTION * self.free_length_mm, FREE_LENGTH_TOLERANCE_MIN_MM
        )

    @property
    def mass_kg(self) -> float:
        """Wire mass, kg: density x (pi d^2 / 4) x pi D (active coils + two hooks of about one
        coil each)."""
        wire_mm = math.pi * self.mean_d_mm * (self.active_coils + HOOK_COILS)
        return WIRE_DENSITY_KG_PER_MM3 * 0.25 * math.pi * self.wire_d_mm**2 * wire_mm

    def equivalent_free_length_mm(self, cable_mm: float):
        """d0 = L_c + L0 - F0 / k, mm: the free length of the model's NZFL spring."""
        return cable_mm + self.free_length_mm - self.initial_tension_n / self.rate_n_per_mm

    def span_mm(self, cable_mm: float) -> tuple[float, float]:
        """(L_c + L0, L_c + L_max): the anchor-to-attachment distances of the working span."""
        return cable_mm + self.free_length_mm, cable_mm + self.max_extended_length_mm

    def force_n(self, d_mm, cable_mm: float):
        """F0 + k (d - L_c - L0) in the span, 0 below it (slack: no force), N. Beyond the span
        the line is continued (a design never gets there: it is refused, see
        :func:`pose_status`)."""
        d_mm = np.asarray(d_mm, dtype=float)
        lo = cable_mm + self.free_length_mm
        taut = self.initial_tension_n + self.rate_n_per_mm * (d_mm - lo)
        return np.where(d_mm < lo, 0.0, taut)


# ---- status and margins -----------------------------------------------------------------------

OK = "ok"
SLACK = "slack"
COMPRESSED = "compressed"
OVER_EXTENDED = "over-extended"
OVER_LOAD = "over max load"

STATUS_WORDS = {
    OK: "within its working span",
    SLACK: "shorter than its closed coils plus cable: the cable goes slack (without a cable "
    "the hooks ride loose on their pins), no spring force",
    COMPRESSED: "pushed shorter than its free length: an extension spring cannot be compressed",
    OVER_EXTENDED: "stretched past its maximum extended length: it would take a permanent set",
    OVER_LOAD: "pulled harder than its maximum load",
}


def pose_status(part: SpringPart, cable_mm: float, d_mm) -> np.ndarray:
    """Status code per distance d (mm), array of str: ok, slack/compressed, over-extended or
    over max load. The span's ends belong to the span (d = L_c + L0 gives F0, in span)."""
    d_mm = np.asarray(d_mm, dtype=float)
    lo, hi = part.span_mm(cable_mm)
    force = part.force_n(d_mm, cable_mm)
    out = np.full(d_mm.shape, OK, dtype=object)
    out[force > part.max_load_n] = OVER_LOAD
    out[d_mm > hi] = OVER_EXTENDED
    out[d_mm < lo] = SLACK  # cable loose, or below the body length: no force either way
    return out


def ideal_pose_status(d0_mm: float, d_mm) -> np.ndarray:
    """Status per distance of an idealised spring (no part): compressed where d < d0."""
    d_mm = np.asarray(d_mm, dtype=float)
    out = np.full(d_mm.shape, OK, dtype=object)
    out[d_mm < d0_mm] = COMPRESSED
    return out


@dataclass(frozen=True)
class SpanCheck:
    """One spring over the whole permitted range of its joint. mm and N.

    ``margin_short_mm``: how much shorter it could get before leaving the span (slack or
    compressed; negative: it does leave). ``margin_long_mm`` and ``margin_load_n``: room left
    before the maximum extended length and the maximum load (None for an idealised spring).
    ``reasons``: plain words, empty when the spring stays in its span; ``warnings``: what is
    not a failure of the model but worth saying (an idealised spring stretched implausibly far).
    """

    joint: str
    part: str | None
    cable_mm: float
    rate_n_per_mm: float
    free_length_mm: float  # d0, the equivalent free length
    length_min_mm: float  # anchor-to-attachment distance d over the range
    length_max_mm: float
    force_min_n: float
    force_max_n: float
    margin_short_mm: float
    margin_long_mm: float | None
    margin_load_n: float | None
    stretch_ratio: float  # d_max / d0 (inf for d0 <= 0)
    status: str
    reasons: tuple[str, ...]
    warnings: tuple[str, ...] = ()
    broken_rules: tuple[str, ...] = ()  # installation rules not met (InstallRules)
    binding_rules: tuple[str, ...] = ()  # rules met with (almost) nothing to spare

    @property
    def ok(self) -> bool:
        """True when the spring stays in its working span over the whole range."""
        return not self.reasons

    @property
    def accepted(self) -> bool:
        """True when it stays in its span and meets every installation rule."""
        return self.ok and not self.broken_rules

    @property
    def words(self) -> str:
        """The reasons (or warnings) in plain words; "within its working span" when none."""
        if self.part is None and self.ok and not self.warnings:
            return "never compressed over the range (an idealised spring: no part chosen)"
        return "; ".join(self.reasons + self.warnings) or STATUS_WORDS[OK]

    @property
    def outcome(self) -> str:
        """PASSED, WARNED, RULE_BROKEN or FAILED: see :func:`check_outcome`."""
        return check_outcome(self)


# ---- a check's outcome and the one word it is printed with ------------------------------------
PASSED = "passed"  # in its span, every rule met, nothing to warn of
WARNED = "warning"  # in its span, but implausible as built (an idealised spring stretched far)
RULE_BROKEN = "rule not met"  # in its span, but an installation rule is not met
FAILED = "failed"  # out of its span somewhere in the joint's range
OUTCOME_WORDS = {PASSED: "OK", WARNED: "WARNING", RULE_BROKEN: "RULE NOT MET",
                 FAILED: "NOT BUILDABLE"}  # fmt: skip


def check_outcome(chk: SpanCheck) -> str:
    """The outcome of a span check, the worst that applies: FAILED (out of span: its
    ``reasons``), RULE_BROKEN (``broken_rules``), WARNED (``warnings``), else PASSED."""
    if chk.reasons:
        return FAILED
    if chk.broken_rules:
        return RULE_BROKEN
    if chk.warnings:
        return WARNED
    return PASSED


def outcome_word(chk: SpanCheck) -> str:
    """The one word every view prints a span check with ("OK" only for PASSED)."""
    return OUTCOME_WORDS[check_outcome(chk)]


def check_part(
    joint: str,
    part: SpringPart,
    cable_mm: float,
    d_min_mm: float,
    d_max_mm: float,
    rules: InstallRules | None = None,
    c_mm: float = math.inf,
) -> SpanCheck:
    """Check ``part`` behind a cable over distances d in [d_min, d_max] (the joint's range);
    with ``rules`` (and the anchor distance ``c_mm``) also the installation rules. The force
    range is the part's (0 where slack)."""
    lo, hi = part.span_mm(cable_mm)
    f_min = float(part.force_n(d_min_mm, cable_mm))
    f_max = float(part.force_n(d_max_mm, cable_mm))
    short = d_min_mm - lo
    long_ = hi - d_max_mm
    load = part.max_load_n - f_max
    reasons = []
    status = OK
    if short < 0:
        status = SLACK
        reasons.append(f"{STATUS_WORDS[status]} (down to {d_min_mm:.1f} mm against {lo:.1f} mm)")
    if long_ < 0:
        status = OVER_EXTENDED if status == OK else status
        reasons.append(
            f"{STATUS_WORDS[OVER_EXTENDED]} (up to {d_max_mm:.1f} mm against {hi:.1f} mm)"
        )
    if load < 0:
        status = OVER_LOAD if status == OK else status
        reasons.append(f"{STATUS_WORDS[OVER_LOAD]} ({f_max:.0f} N against {part.max_load_n:.0f} N)")
    d0 = float(part.equivalent_free_length_mm(cable_mm))
    broken, binding = ((), ()) if rules is None else rule_findings(
        part, cable_mm, c_mm, d_max_mm, rules
    )  # fmt: skip
    return SpanCheck(
        joint, part.part, float(cable_mm), part.rate_n_per_mm, d0,
        float(d_min_mm), float(d_max_mm), f_min, f_max, float(short), float(long_), float(load),
        _ratio(d_max_mm, d0), status, tuple(reasons), (), broken, binding,
    )  # fmt: skip


def check_ideal(
    joint: str, k_n_per_mm: float, d0_mm: float, d_min_mm: float, d_max_mm: float
) -> SpanCheck:
    """Check an idealised spring (stiffness k, free length d0) over d in [d_min, d_max]: it must
    never be shorter than d0 (it would push); a stretch beyond PLAUSIBLE_STRETCH_RATIO times its
    free length is a warning (a ZFL spring, d0 = 0, always gets it: it needs a pulley or a
    pretensioned cable arrangement to be built)."""
    short = d_min_mm - d0_mm
    ratio = _ratio(d_max_mm, d0_mm)
    reasons = []
    warnings = []
    status = OK
    if short < 0:
        status = COMPRESSED
        reasons.append(
            f"{STATUS_WORDS[COMPRESSED]} (down to {d_min_mm:.1f} mm against {d0_mm:.1f} mm)"
        )
    if ratio > PLAUSIBLE_STRETCH_RATIO:
        times = "an unbounded number of" if math.isinf(ratio) else f"{ratio:.1f}"
        warnings.append(
            f"stretched to {times} times its free length ({d_max_mm:.1f} mm against "
            f"{d0_mm:.1f} mm): a real extension spring reaches about {PLAUSIBLE_STRETCH_RATIO:g} "
            "times; choose a part and a cable (part1/cable1...) to check a real spring"
        )
    return SpanCheck(
        joint, None, 0.0, float(k_n_per_mm), float(d0_mm), float(d_min_mm), float(d_max_mm),
        float(k_n_per_mm * (d_min_mm - d0_mm)), float(k_n_per_mm * (d_max_mm - d0_mm)),
        float(short), None, None, ratio, status, tuple(reasons), tuple(warnings),
    )  # fmt: skip


def _ratio(d_max_mm: float, d0_mm: float) -> float:
    return float(d_max_mm / d0_mm) if d0_mm > 0 else math.inf
