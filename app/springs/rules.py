"""Installation rules of catalogue springs: what a designer accepts, numpy only.

Physics refuses a part stretched past its maximum extended length or load within its joint's
range (:func:`over_extension_words`, :func:`refuse_over_extension`: the design is refused). Beyond
that a designer wants margins, :class:`InstallRules` (the design keys of the same names,
app.design.fields): the working load at most a fraction of the maximum load, a length margin to
the maximum extension (at least the free-length tolerance), the coil clear of the joint housing
(c >= outer_d / 2 + clearance), a threaded adjuster in place of a bare cable (a length range and
a travel kept for fitting) and a force limit. :func:`rule_findings` says which are broken or
bind; app.springs.parts.check_part reports them, the parts optimiser keeps to them.
Lengths in mm, forces in N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from app.core.errors import DesignError
from app.springs.geometry import SPRING_JOINTS, SpringInstallation


class SpringPart(Protocol):
    """What the rules read of a catalogue part (app.springs.parts.SpringPart, which imports
    this module: a protocol here keeps the two off an import cycle)."""

    # read-only (properties): the catalogue's part is a frozen dataclass
    @property
    def part(self) -> str: ...

    @property
    def outer_d_mm(self) -> float: ...

    @property
    def max_load_n(self) -> float: ...

    @property
    def max_extended_length_mm(self) -> float: ...

    @property
    def free_length_tolerance_mm(self) -> float: ...

    def force_n(self, d_mm, cable_mm): ...


@dataclass(frozen=True)
class InstallRules:
    """What a designer accepts for a catalogue spring (the design keys of the same names,
    app.design.fields): mm, N, fractions."""

    load_fraction: float = 0.8  # working load <= this x the part's maximum load
    margin_mm: float = 5.0  # to the maximum extended length (and >= the free-length tolerance)
    clearance_mm: float = 20.0  # c >= outer_d / 2 + this (the joint housing)
    adjuster_min_mm: float = 15.0  # threaded adjuster: shortest and longest length
    adjuster_max_mm: float = 40.0
    adjuster_travel_mm: float = 10.0  # +- kept for fitting around the design's setting
    force_max_n: float = 300.0  # largest pull over the joint's range

    def inconsistency(self) -> str | None:
        """Why the adjuster's keys contradict each other (min > max), or None."""
        if self.adjuster_min_mm <= self.adjuster_max_mm:
            return None
        return f"<= adjuster_max_mm = {self.adjuster_max_mm:g} mm (a length range: min <= max)"

    def setting_range_mm(self) -> tuple[float, float]:
        """(lo, hi) of the adjuster's design setting (cable*): its length range. At fitting it
        moves up to +-travel from there, within the same range (:meth:`fitting_range_mm`)."""
        return self.adjuster_min_mm, self.adjuster_max_mm

    def fitting_range_mm(self, setting_mm: float) -> tuple[float, float]:
        """(lo, hi) the adjuster reaches at fitting from the design's setting, mm."""
        t = self.adjuster_travel_mm
        lo, hi = self.setting_range_mm()
        return max(lo, setting_mm - t), min(hi, setting_mm + t)

    def long_margin_mm(self, part: SpringPart) -> float:
        """Margin required to L_max: the larger of margin_mm and the free-length tolerance."""
        return max(self.margin_mm, part.free_length_tolerance_mm)

    def load_cap_n(self, part: SpringPart) -> float:
        """Largest accepted pull of ``part``: min(fraction x F_max, force_max_n), N."""
        return min(self.load_fraction * part.max_load_n, self.force_max_n)

    def c_min_mm(self, part: SpringPart) -> float:
        """Least anchor distance c for ``part``: outer_d / 2 + clearance, mm."""
        return 0.5 * part.outer_d_mm + self.clearance_mm


PERMISSIVE_RULES = InstallRules(1.0, 0.0, 0.0, 0.0, 1e9, 0.0, math.inf)  # physics only

# a rule "binds" when the design sits this close to its limit (what the optimiser leans on)
BINDS_MM = 0.2
BINDS_N = 1.0


def rule_findings(
    part: SpringPart, cable_mm: float, c_mm: float, d_max_mm: float, rules: InstallRules
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(broken, binding): the installation rules ``part`` behind an adjuster set to
    ``cable_mm`` at anchor distance ``c_mm`` breaks over a joint range reaching ``d_max_mm``,
    and those it meets with (almost) nothing to spare, in plain words with the key to change."""
    broken: list[str] = []
    binding: list[str] = []
    f_max = float(part.force_n(d_max_mm, cable_mm))

    def judge(room: float, tight: float, words: str) -> None:
        if room < -1e-9:
            broken.append(words)
        elif room <= tight:
            binding.append(words)

    cap = rules.load_fraction * part.max_load_n
    judge(cap - f_max, BINDS_N, f"working load {f_max:.0f} N against {rules.load_fraction:.0%} "
          f"of its maximum load, {cap:.0f} N (spring_load_fraction)")  # fmt: skip
    limit = rules.force_max_n
    judge(limit - f_max, BINDS_N,
          f"force {f_max:.0f} N against the limit {limit:g} N (spring_force_max_n)")  # fmt: skip
    need = rules.long_margin_mm(part)
    room = cable_mm + part.max_extended_length_mm - d_max_mm
    judge(room - need, BINDS_MM, f"{room:.1f} mm to its maximum extension against {need:.1f} mm "
          "(spring_margin_mm, at least the free-length tolerance)")  # fmt: skip
    c_min = rules.c_min_mm(part)
    judge(c_mm - c_min, BINDS_MM, f"anchor at c = {c_mm:.1f} mm against outer_d/2 + "
          f"clearance = {c_min:.1f} mm (spring_clearance_mm: the coil clear of the joint "
          "housing)")  # fmt: skip
    lo, hi = rules.setting_range_mm()
    judge(min(cable_mm - lo, hi - cable_mm), BINDS_MM,
          f"adjuster set to {cable_mm:.1f} mm against its length range {lo:g}-{hi:g} mm (a "
          f"threaded adjuster, +-{rules.adjuster_travel_mm:g} mm of it used at fitting: "
          "adjuster_*_mm)")  # fmt: skip
    return tuple(broken), tuple(binding)


def over_extension_words(
    joint: str, part: SpringPart, cable_mm: float, d_max_mm: float, lo_rad: float, hi_rad: float
) -> str | None:
    """What a design is refused for when ``part`` behind ``cable_mm`` is stretched past its
    maximum extended length or load by a joint range [lo, hi] (rad) reaching ``d_max_mm``: the
    expected-value words naming the spring, the range and the (negative) margin; else None."""
    long_ = cable_mm + part.max_extended_length_mm - d_max_mm
    load = part.max_load_n - float(part.force_n(d_max_mm, cable_mm))
    if long_ >= 0 and load >= 0:
        return None
    n = joint[1]
    poses = f"{math.degrees(lo_rad):.1f} to {math.degrees(hi_rad):.1f} deg"
    what = (
        f"stretched to {d_max_mm:.1f} mm against its maximum extended length "
        f"{cable_mm + part.max_extended_length_mm:.1f} mm (margin {long_:.1f} mm)"
        if long_ < 0
        else f"pulled {part.max_load_n - load:.0f} N against its maximum load "
        f"{part.max_load_n:.0f} N (margin {load:.0f} N)"
    )
    return (
        f"a part, cable{n}, b{n} and c{n} that keep the {joint} spring within its maximum "
        f"extension over the whole range of {joint} ({poses}): {part.part} behind "
        f"{cable_mm:g} mm is {what}; shorten cable{n}, choose a longer part or change b{n}/c{n}"
    )


def rules_of(design) -> InstallRules:
    """The installation rules of a design (its spring_*/adjuster_* keys)."""
    return InstallRules(
        design.spring_load_fraction, design.spring_margin_mm, design.spring_clearance_mm,
        design.adjuster_min_mm, design.adjuster_max_mm, design.adjuster_travel_mm,
        design.spring_force_max_n,
    )  # fmt: skip


def refuse_over_extension(design, parts) -> None:
    """Raise DesignError for the first part of ``design`` (``parts``: per spring joint, a part
    or None) stretched past its maximum extension or load within its joint's range."""
    for joint, part in zip(SPRING_JOINTS, parts, strict=True):
        n = joint[1]
        if part is not None:
            lo, hi = design.joint_range_rad(joint)
            b, c = getattr(design, "b" + n), getattr(design, "c" + n)
            d_max = float(SpringInstallation(joint, b, c).length_span_m(lo, hi)[1])  # mm
            words = over_extension_words(joint, part, getattr(design, "cable" + n), d_max, lo, hi)
            if words:
                raise DesignError("part" + n, part.part, words)
