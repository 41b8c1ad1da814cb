"""The design keys: each key's unit, plain-words description and plausible range (the one table
read by the design's validation, the CLI, the browser app, the studies and the error messages),
and the paper's values that the defaults are made of.

Units are those of the design file (and of the paper's tables): lengths in mm, masses in kg,
stiffness in N/mm, angles in degrees.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "DESCRIPTIONS",
    "DEVICE_LINKS",
    "FIELDS",
    "JOINT_SPAN_DEG",
    "SPAN_REASON",
    "STIFFNESS_RANGE",
    "UNITS",
    "RULE_KEYS",
    "Range",
]

PAPER_L1 = 121.0
PAPER_L4 = 307.0
PAPER_L5 = 225.0
PAPER_A4_FRAC = 0.44
PAPER_A5_FRAC = 0.425


# Field metadata: unit and a short plain-words description, used by the CLI, UI and errors.
_LENGTHS = ("l1", "r1", "r2", "r3", "l4", "l5")
_SPRING_LENGTHS = ("b1", "c1", "b4", "c4", "b5", "c5")
FREE_LENGTHS = ("d01", "d04", "d05")
STIFFNESS_KEYS = ("k1", "k4", "k5")
PART_KEYS = ("part1", "part4", "part5")
_CABLES = ("cable1", "cable4", "cable5")
ANGLE_LISTS = ("theta0_deg", "dtheta_min_deg", "dtheta_max_deg")
# The whole load: a tool in the hand, the exoskeleton's own links and motors, and the
# arm segments' radii of gyration for dynamics. Every default gives the paper's model exactly.
DEVICE_LINKS = ("link1", "link2", "link3", "link4", "link5")
_LINK_MASSES = tuple(f"{k}_kg" for k in DEVICE_LINKS)
LINK_COM_KEYS = tuple(f"{k}_com_mm" for k in DEVICE_LINKS)
GYRATION_KEYS = ("rg4", "rg5")
PAPER_RG4 = (0.277, 0.158)  # de Leva 1996 Table 4, males: mean of sagittal/transverse, long.
PAPER_RG5 = (0.2705, 0.121)


@dataclass(frozen=True)
class Range:
    """The plausible values of one design key: ``lo <= value <= hi`` (``lo_open``: ``lo <``),
    in the file's unit, and the reason for the bounds in plain words."""

    lo: float
    hi: float
    reason: str
    lo_open: bool = False

    def contains(self, value):
        """True where lo <= value <= hi; works on floats and numpy arrays (then elementwise)."""
        above = value > self.lo if self.lo_open else value >= self.lo
        return above & (value <= self.hi)

    def text(self, unit: str) -> str:
        lo = f"{self.lo:g} <" if self.lo_open else f"{self.lo:g} <="
        return f"{lo} value <= {self.hi:g} {unit} ({self.reason})"


_BODY = "adult arms, 5th-percentile woman to beyond the 95th-percentile man"
_DEVICE = "the device's size, a wearable frame around the shoulder"
_SPRING = "a spring mounting that fits on the device"
_CABLE = "a short cable in line with the spring, on the device"
_LINK = "an aluminium or carbon link of a wearable device; 0: massless, the paper"

# The one table of every numeric design key: unit, plain-words description, plausible range and
# its reason. Cross-key rules (b <= link, d0 < sqrt(b^2 + c^2), limits) are in _validate.
FIELDS: dict[str, tuple[str, str, Range | None]] = {
    "l1": ("mm", "link 1 length (shoulder girdle)", Range(40, 250, _DEVICE)),
    "r1": ("mm", "link 2 dimension", Range(40, 250, _DEVICE)),
    "r2": ("mm", "link 3 offset from the arm", Range(20, 200, _DEVICE)),
    "r3": ("mm", "link 2-3 dimension", Range(30, 250, _DEVICE)),
    "l4": ("mm", "upper arm length", Range(200, 450, _BODY)),
    "l5": ("mm", "forearm length", Range(150, 350, _BODY)),
    "m1": ("kg", "upper arm mass", Range(0.5, 6, _BODY)),
    "m2": ("kg", "forearm + hand mass", Range(0.3, 4, _BODY)),
    "a4_frac": (
        "-",
        "upper arm centre of mass, fraction of l4 from the shoulder",
        Range(0.3, 0.8, "segment centres of mass lie at 0.43-0.68 of the segment"),
    ),
    "a5_frac": (
        "-",
        "forearm centre of mass, fraction of l5 from the elbow",
        Range(0.3, 0.8, "segment centres of mass lie at 0.43-0.68 of the segment"),
    ),
    "b1": ("mm", "R1 spring: attachment distance along link 1", Range(5, 250, _SPRING)),
    "c1": ("mm", "R1 spring: anchor distance above the joint", Range(5, 150, _SPRING)),
    "d01": ("mm", "R1 spring: free length", Range(0, 400, _SPRING)),
    "b4": ("mm", "R4 spring: attachment distance along the upper arm link", Range(5, 450, _SPRING)),
    "c4": ("mm", "R4 spring: anchor distance above the joint", Range(5, 150, _SPRING)),
    "d04": ("mm", "R4 spring: free length", Range(0, 400, _SPRING)),
    "b5": ("mm", "R5 spring: attachment distance along the forearm link", Range(5, 350, _SPRING)),
    "c5": ("mm", "R5 spring: anchor distance above the joint", Range(5, 150, _SPRING)),
    "d05": ("mm", "R5 spring: free length", Range(0, 400, _SPRING)),
    "k1": ("N/mm", "R1 spring stiffness override (null: synthesised, Eq. 42)", None),
    "k4": ("N/mm", "R4 spring stiffness override (null: synthesised, Eq. 43)", None),
    "k5": ("N/mm", "R5 spring stiffness override (null: synthesised, Eq. 44)", None),
    "theta0_deg": ("deg", "initial joint angles R0..R5 (Table 2)", Range(-180, 180, "one turn")),
    "dtheta_min_deg": ("deg", "most negative permitted increments R0..R5 (Table 2)", None),
    "dtheta_max_deg": ("deg", "most positive permitted increments R0..R5 (Table 2)", None),
    "payload_kg": (
        "kg",
        "tool or part held in the hand: a point mass at the end effector Q (0: none)",
        Range(0, 10, "a hand tool or part; heavier loads need a lifting aid"),
    ),
    "link1_kg": (
        "kg",
        "exoskeleton link 1 (shoulder girdle bar, both parallelogram bars) mass",
        Range(0, 5, _LINK),
    ),
    "link1_com_mm": (
        "mm",
        "link 1 centre of mass from the R1 axis along the link (null: l1 / 2)",
        None,
    ),
    "link2_kg": ("kg", "exoskeleton link 2 (R2 to R3 motor) mass", Range(0, 5, _LINK)),
    "link2_com_mm": ("mm", "link 2 centre of mass from S up the R3 axis (null: r3 / 2)", None),
    "link3_kg": ("kg", "exoskeleton link 3 (R3 to R4 motor) mass", Range(0, 5, _LINK)),
    "link3_com_mm": (
        "mm",
        "link 3 centre of mass from S out along the R4 axis (null: r2 / 2)",
        None,
    ),
    "link4_kg": (
        "kg",
        "exoskeleton arm link (both parallelogram bars, cuff) mass",
        Range(0, 5, _LINK),
    ),
    "link4_com_mm": (
        "mm",
        "arm link centre of mass from the R4 axis along the link (null: l4 / 2)",
        None,
    ),
    "link5_kg": ("kg", "exoskeleton forearm link (with cuff) mass", Range(0, 5, _LINK)),
    "link5_com_mm": (
        "mm",
        "forearm link centre of mass from the R5 axis along the link (null: l5 / 2)",
        None,
    ),
    "motor_masses": (
        "true/false",
        "carry the catalogue masses of the fitted motors at R2..R5 (false: the paper)",
        None,
    ),
    "rg4": (
        "-",
        "upper arm radii of gyration [transverse, longitudinal], fractions of l4 (de Leva)",
        None,
    ),
    "rg5": (
        "-",
        "forearm radii of gyration [transverse, longitudinal], fractions of l5 (de Leva)",
        None,
    ),
    "part1": (
        "-",
        "R1 spring: catalogue part number (null: the idealised spring of k1, d01)",
        None,
    ),
    "part4": (
        "-",
        "R4 spring: catalogue part number (null: the idealised spring of k4, d04)",
        None,
    ),
    "part5": (
        "-",
        "R5 spring: catalogue part number (null: the idealised spring of k5, d05)",
        None,
    ),
    "cable1": (
        "mm",
        "R1 spring: cable in line with the part, anchor to hook",
        Range(0, 200, _CABLE),
    ),
    "cable4": (
        "mm",
        "R4 spring: cable in line with the part, anchor to hook",
        Range(0, 200, _CABLE),
    ),
    "cable5": (
        "mm",
        "R5 spring: cable in line with the part, anchor to hook",
        Range(0, 200, _CABLE),
    ),
}
# Installation rules of catalogue springs (app.springs.rules.InstallRules): every
# part spring is checked against them (app.model.springs.spring_check says which are broken or
# bind) and the parts optimiser keeps to them. They do not touch idealised springs.
_RULE = "what a designer accepts for a catalogue spring; loosen it knowingly"
RULE_KEYS = (
    "spring_load_fraction", "spring_margin_mm", "spring_clearance_mm", "adjuster_min_mm",
    "adjuster_max_mm", "adjuster_travel_mm", "adjuster_kg", "spring_force_max_n",
)  # fmt: skip
FIELDS.update({
    "spring_load_fraction": ("-", "catalogue springs: largest working load over the joint's "
        "range, as a fraction of the part's maximum load (0.8: room for tolerance and fatigue)",
        Range(0.1, 1.0, _RULE)),
    "spring_margin_mm": ("mm", "catalogue springs: least margin to the maximum extended length "
        "over the joint's range (at least the free-length tolerance)", Range(0, 50, _RULE)),
    "spring_clearance_mm": ("mm", "catalogue springs: the coil clear of the joint housing, "
        "c >= outer diameter / 2 + this (20: c >= 20 mm for any part)", Range(0, 100, _RULE)),
    "adjuster_min_mm": ("mm", "threaded cable adjuster in line with each part: shortest length "
        "(the design's cable* is its setting)", Range(0, 200, "a threaded adjuster or turnbuckle")),
    "adjuster_max_mm": ("mm", "threaded cable adjuster: longest length",
        Range(0, 400, "a threaded adjuster or turnbuckle")),
    "adjuster_travel_mm": ("mm", "threaded cable adjuster: +- travel used for tuning at "
        "fitting from the design's setting (within its length range)",
        Range(0, 100, "a thread's usable length")),
    "adjuster_kg": ("kg", "threaded cable adjuster mass (with its clevis), carried with the "
        "spring", Range(0, 0.5, "an M4-M6 threaded adjuster and clevis, 5-50 g")),
    "spring_force_max_n": ("N", "catalogue springs: largest pull over the joint's range (the "
        "anchors' and cables' limit)", Range(1, 5000, _RULE)),
})  # fmt: skip
# A stiffness override: stock extension springs of this size stay well below 100 N/mm.
STIFFNESS_RANGE = Range(0, 100, "a stock extension spring of this size", lo_open=True)
# How far each joint can turn in all (max - min increment), deg: the wearer's range of motion
# (Norkin & White, AAOS: elbow flexion 150, shoulder flexion + extension 240, abduction 180,
# horizontal swing about 180; shoulder girdle elevation + depression and protraction +
# retraction each well under 90).
JOINT_SPAN_DEG = (60.0, 70.0, 180.0, 180.0, 180.0, 150.0)
SPAN_REASON = "the wearer's range of motion at that joint, after Norkin & White"

UNITS: dict[str, str] = {k: v[0] for k, v in FIELDS.items()}
DESCRIPTIONS: dict[str, str] = {k: v[1] for k, v in FIELDS.items()}
