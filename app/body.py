"""Body size: segment masses and lengths from body mass and height.

The paper (Sect. 4, ref. [72] Dempster) sizes its arm for an 80 kg, 1.8 m man: m1 = 2.1 kg,
m2 = 1.2 kg (Dempster's fractions 0.0265 and 0.0155 of body mass, rounded), l4 = 307 mm and
l5 = 225 mm. Other bodies keep those fractions: masses scale with body mass, lengths with
height, so the paper's subject gives back the paper's design exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

from .design import Design

PAPER_BODY_MASS_KG = 80.0
PAPER_HEIGHT_M = 1.8
_PAPER = Design.paper()

BODY_MASS_RANGE_KG = (40.0, 140.0)
HEIGHT_RANGE_M = (1.4, 2.1)


@dataclass(frozen=True)
class Preset:
    label: str
    body_mass_kg: float
    height_m: float
    source: str


# Percentiles approximated as mean -/+ 1.645 SD of stature and weight in the ANSUR II survey
# (Gordon et al. 2014, 2012 US Army anthropometric survey: women stature 162.8 +/- 6.4 cm,
# weight 67.8 +/- 11.9 kg; men 175.6 +/- 6.9 cm, 85.5 +/- 14.2 kg), rounded. The middle preset
# is the paper's own subject, close to the median man.
_ANSUR = "ANSUR II (Gordon et al. 2014), mean -/+ 1.645 SD, rounded"
PRESETS: dict[str, Preset] = {
    "female_p5": Preset("5th-percentile woman", 48.0, 1.52, _ANSUR),
    "male_p50": Preset("50th-percentile man (the paper's subject)", 80.0, 1.8, "Sect. 4"),
    "male_p95": Preset("95th-percentile man", 109.0, 1.87, _ANSUR),
}


def segments_for_body(body_mass_kg: float, height_m: float) -> dict[str, float]:
    """m1, m2 (kg) and l4, l5 (mm) for a body, scaled from the paper's 80 kg, 1.8 m subject."""
    lo, hi = BODY_MASS_RANGE_KG
    if not lo <= body_mass_kg <= hi:
        raise ValueError(f"body mass = {body_mass_kg} kg is invalid: expected {lo} to {hi} kg")
    lo, hi = HEIGHT_RANGE_M
    if not lo <= height_m <= hi:
        raise ValueError(f"height = {height_m} m is invalid: expected {lo} to {hi} m")
    ms = body_mass_kg / PAPER_BODY_MASS_KG
    hs = height_m / PAPER_HEIGHT_M
    return {"m1": _PAPER.m1 * ms, "m2": _PAPER.m2 * ms, "l4": _PAPER.l4 * hs, "l5": _PAPER.l5 * hs}
