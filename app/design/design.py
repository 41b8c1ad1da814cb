"""The one design object: every parameter of the exoskeleton, named with the paper's symbols.

Units are those of the design file (and of the paper's tables): lengths in mm, masses in kg,
stiffness in N/mm, angles in degrees (the key table is app.design.fields). The math modules
convert to SI once (app.core.units; the springs through app.model.springs.installations), so
that ``evaluate`` works in metres, kilograms and newtons.

Defaults are the paper's: Table 1 (geometry and masses), Table 2 (initial angles and permitted
increments) and the spring installation of Sect. 4.3 (b1 = 0.5 l1, b4 = a4, b5 = a5,
c = 30 mm, d01 = 20 mm, d04 = 50 mm, d05 = 35 mm). The whole-load keys (payload, the
exoskeleton's link and motor masses, the arm's radii of gyration) default to the paper's model:
no mass beyond m1 and m2 (app.design.bodies turns them into bodies).
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from app.core.errors import DesignError, InputError
from app.core.joints import JOINT_COLUMN, JOINTS, SPRING_JOINTS, SPRING_LINK
from app.core.units import G
from app.design.fields import (
    ANGLE_LISTS,
    DESCRIPTIONS,
    DEVICE_LINKS,
    FIELDS,
    FREE_LENGTHS,
    GYRATION_KEYS,
    JOINT_SPAN_DEG,
    LINK_COM_KEYS,
    PAPER_A4_FRAC,
    PAPER_A5_FRAC,
    PAPER_L1,
    PAPER_L4,
    PAPER_L5,
    PAPER_RG4,
    PAPER_RG5,
    PART_KEYS,
    SPAN_REASON,
    STIFFNESS_KEYS,
    STIFFNESS_RANGE,
    UNITS,
    Range,
)
from app.springs import synthesis
from app.springs.geometry import SpringInstallation
from app.springs.rules import InstallRules, refuse_over_extension, rules_of

if TYPE_CHECKING:
    from app.springs.catalogue import SpringCatalogue
    from app.springs.parts import SpringPart

# The field table (app.design.fields), the joints (app.core.joints) and g (app.core.units) are
# re-exported here: ``from app.design.design import Design, FIELDS, UNITS, G, JOINTS`` works.
__all__ = [
    "DESCRIPTIONS",
    "DEVICE_LINKS",
    "FIELDS",
    "G",
    "JOINTS",
    "JOINT_SPAN_DEG",
    "SPAN_REASON",
    "SPRING_JOINTS",
    "STIFFNESS_RANGE",
    "UNITS",
    "Design",
    "DesignError",
    "Range",
    "field_names",
]


@dataclass(frozen=True)
class Design:
    """Every parameter of one exoskeleton design (immutable; use :meth:`replace` to vary it).

    Lengths in mm, masses in kg, stiffness in N/mm, angles in degrees: the file's units.

    Springs: each of R1, R4, R5 is either idealised (``k`` null = synthesised by Eqs. 42-44,
    ``d0`` its free length) or a catalogue part (``part*``) in line with a cable (``cable*``,
    mm): then k is the part's rate and d0 = cable + L0 - F0/k its equivalent free length, and
    ``d0*``/``k*`` must be null. Part numbers are looked up in ``catalogue`` (a
    :class:`~app.springs.catalogue.SpringCatalogue`; None: the shipped ``assets/springs.csv``).
    The catalogue is not a design key: it is not written to the file and not compared.
    """

    l1: float = PAPER_L1
    r1: float = 125.0
    r2: float = 75.0
    r3: float = 95.0
    l4: float = PAPER_L4
    l5: float = PAPER_L5
    m1: float = 2.1
    m2: float = 1.2
    a4_frac: float = PAPER_A4_FRAC
    a5_frac: float = PAPER_A5_FRAC
    b1: float = 0.5 * PAPER_L1
    c1: float = 30.0
    d01: float | None = 20.0
    b4: float = PAPER_A4_FRAC * PAPER_L4
    c4: float = 30.0
    d04: float | None = 50.0
    b5: float = PAPER_A5_FRAC * PAPER_L5
    c5: float = 30.0
    d05: float | None = 35.0
    k1: float | None = None
    k4: float | None = None
    k5: float | None = None
    part1: str | None = None
    cable1: float = 0.0
    part4: str | None = None
    cable4: float = 0.0
    part5: str | None = None
    cable5: float = 0.0
    theta0_deg: tuple[float, ...] = (0.0, -38.0, 0.0, 0.0, 106.0, 90.0)
    dtheta_min_deg: tuple[float, ...] = (-15.0, -40.0, -60.0, -70.0, -75.0, -140.0)
    dtheta_max_deg: tuple[float, ...] = (20.0, 10.0, 60.0, 80.0, 75.0, 0.0)
    payload_kg: float = 0.0
    link1_kg: float = 0.0
    link1_com_mm: float | None = None
    link2_kg: float = 0.0
    link2_com_mm: float | None = None
    link3_kg: float = 0.0
    link3_com_mm: float | None = None
    link4_kg: float = 0.0
    link4_com_mm: float | None = None
    link5_kg: float = 0.0
    link5_com_mm: float | None = None
    motor_masses: bool = False
    rg4: tuple[float, float] = PAPER_RG4
    rg5: tuple[float, float] = PAPER_RG5
    spring_load_fraction: float = 0.8
    spring_margin_mm: float = 5.0
    spring_clearance_mm: float = 20.0
    adjuster_min_mm: float = 15.0
    adjuster_max_mm: float = 40.0
    adjuster_travel_mm: float = 10.0
    adjuster_kg: float = 0.015
    spring_force_max_n: float = 300.0
    catalogue: SpringCatalogue | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        for key in ANGLE_LISTS + GYRATION_KEYS:
            value = getattr(self, key)
            if isinstance(value, list):
                object.__setattr__(self, key, tuple(value))
        _validate(self)

    # ---- construction -------------------------------------------------------------------
    @classmethod
    def paper(cls) -> Design:
        """The paper's design: Tables 1-2 and the spring parameters of Sect. 4.3 (built and
        validated once: a Design is immutable, so every caller can share it)."""
        if cls is not Design:
            return cls()
        global _PAPER_DESIGN
        if _PAPER_DESIGN is None:
            _PAPER_DESIGN = cls()
        return _PAPER_DESIGN

    @classmethod
    def from_dict(cls, data: dict[str, Any], catalogue: SpringCatalogue | None = None) -> Design:
        """Build a design from flat file keys; missing keys take the paper's values. A spring
        with a part takes null k and d0 unless the file gives them (which is refused)."""
        if not isinstance(data, dict):
            raise DesignError("<design>", type(data).__name__, "a JSON object of design keys")
        known = set(field_names())
        for key in data:
            if key not in known:
                raise DesignError(key, data[key], f"a known key, one of {sorted(known)}")
        clean: dict[str, Any] = {}
        for key, value in data.items():
            clean[key] = _coerce(key, value)
        for n in (joint[1] for joint in SPRING_JOINTS):
            if clean.get("part" + n) is not None:
                clean.setdefault("d0" + n, None)
        return cls(**clean, catalogue=catalogue)

    @classmethod
    def from_json(cls, text: str, catalogue: SpringCatalogue | None = None) -> Design:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise DesignError(
                "<file>", text[:40], f"valid JSON ({exc.msg} at line {exc.lineno})"
            ) from None
        return cls.from_dict(data, catalogue)

    @classmethod
    def load(cls, path: str | Path, catalogue: SpringCatalogue | None = None) -> Design:
        """Read a design JSON file (mm, kg, N/mm, degrees); parts from ``catalogue``."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8-sig")  # tolerate a spreadsheet BOM
        except OSError as exc:
            expected = f"a readable design file ({exc.strerror})"
            raise DesignError("<file>", str(p), expected) from None
        return cls.from_json(text, catalogue)

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for name in field_names():
            value = getattr(self, name)
            out[name] = list(value) if isinstance(value, tuple) else value
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def save(self, path: str | Path) -> None:
        """Write the design file (JSON) at ``path``; its folder must exist (it names it if not)."""
        path = Path(path)
        folder = path.parent
        if not folder.is_dir():
            raise InputError(
                "path", str(path), f"a file in an existing folder: {folder} is not one"
            )
        path.write_text(self.to_json(), encoding="utf-8")

    def replace(self, **changes: Any) -> Design:
        """A copy with some fields changed (validated like a file).

        Setting a part clears that spring's d0 and k (the part gives them) unless they are
        given too (refused). Clearing a part (``part1=None``) keeps the spring's figures as an
        idealised spring: d0 = its equivalent free length, k = its rate, cable 0.
        """
        for key in changes:
            if key not in field_names():
                raise DesignError(key, changes[key], f"a known key, one of {field_names()}")
        clean = {k: _coerce(k, v) for k, v in changes.items()}
        for joint in SPRING_JOINTS:
            n = joint[1]
            if "part" + n not in clean:
                continue
            if clean["part" + n] is not None:
                clean.setdefault("d0" + n, None)
                clean.setdefault("k" + n, None)
            elif getattr(self, "part" + n) is not None:
                _, _, d0, k = self.spring(joint)
                clean.setdefault("d0" + n, d0)
                clean.setdefault("k" + n, k)
                clean.setdefault("cable" + n, 0.0)
        return dataclasses.replace(self, **clean)

    # ---- derived quantities (file units) -----------------------------------------------------
    @property
    def a4(self) -> float:
        """Upper-arm centre of mass distance from S, mm."""
        return self.a4_frac * self.l4

    @property
    def a5(self) -> float:
        """Forearm centre of mass distance from the elbow, mm."""
        return self.a5_frac * self.l5

    def link_com_mm(self, link: str) -> float:
        """Centre of mass of exoskeleton ``link`` ('link1'..'link5') along it, mm (the key's
        value, or the middle of the link when the key is null)."""
        value = getattr(self, f"{link}_com_mm")
        if value is not None:
            return value
        length = {"link1": self.l1, "link2": self.r3, "link3": self.r2, "link4": self.l4}
        return 0.5 * length.get(link, self.l5)

    def spring(self, joint: str) -> tuple[float, float, float, float | None]:
        """(b, c, d0, k override) of the spring at ``joint`` ('R1', 'R4' or 'R5'), mm and N/mm.

        The one place the model reads a spring: with a catalogue part, d0 is the part's
        equivalent free length behind its cable and k its rate."""
        n = {"R1": "1", "R4": "4", "R5": "5"}[joint]
        part, cable = self.spring_part(joint)
        if part is not None:
            d0 = float(part.equivalent_free_length_mm(cable))
            return getattr(self, "b" + n), getattr(self, "c" + n), d0, part.rate_n_per_mm
        return (
            getattr(self, "b" + n),
            getattr(self, "c" + n),
            getattr(self, "d0" + n),
            getattr(self, "k" + n),
        )

    def install_rules(self) -> InstallRules:
        """The installation rules of catalogue springs (the spring_*/adjuster_* keys)."""
        return rules_of(self)

    def joint_range_rad(self, joint: str) -> tuple[float, float]:
        """(lowest, highest) absolute angle of ``joint`` ('R0'..'R5') permitted by Table 2, rad."""
        i = JOINT_COLUMN[joint]
        lo = self.theta0_deg[i] + self.dtheta_min_deg[i]
        hi = self.theta0_deg[i] + self.dtheta_max_deg[i]
        return float(np.radians(lo)), float(np.radians(hi))

    def spring_part(self, joint: str) -> tuple[SpringPart | None, float]:
        """(catalogue part or None for an idealised spring, cable length mm) at ``joint``."""
        i = SPRING_JOINTS.index(joint)
        return self._parts[i], getattr(self, "cable" + joint[1])  # type: ignore[attr-defined]


_PAPER_DESIGN: Design | None = None


def field_names() -> list[str]:
    """The design keys (the file's keys): every field but the catalogue."""
    return [f.name for f in dataclasses.fields(Design) if f.name != "catalogue"]


# ---- validation -------------------------------------------------------------------------------
def _coerce(key: str, value: Any) -> Any:
    if key in ANGLE_LISTS:
        if not isinstance(value, list | tuple) or len(value) != 6:
            raise DesignError(key, value, "a list of 6 numbers (degrees, R0..R5)")
        return tuple(_number(f"{key}[{i}]", v) for i, v in enumerate(value))
    if key in GYRATION_KEYS:
        if not isinstance(value, list | tuple) or len(value) != 2:
            raise DesignError(key, value, "a list of 2 fractions [transverse, longitudinal]")
        return tuple(_number(f"{key}[{i}]", v) for i, v in enumerate(value))
    if key == "motor_masses":
        if not isinstance(value, bool | np.bool_):
            raise DesignError(key, value, "true or false")
        return bool(value)
    if key in STIFFNESS_KEYS + FREE_LENGTHS + PART_KEYS + LINK_COM_KEYS and value is None:
        return None
    if key in PART_KEYS:
        if not isinstance(value, str) or not value.strip():
            raise DesignError(key, value, "a catalogue part number (text) or null")
        return value.strip()
    return _number(key, value)


def _number(key: str, value: Any) -> float:
    # numbers.Real admits numpy scalars (np.float32, np.int64) from scripts; bool is refused
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise DesignError(key, value, f"a number ({UNITS.get(key.split('[')[0], '')})")
    return float(value)


def _validate(d: Design) -> None:
    parts = _resolve_parts(d)  # part*/cable* first: with a part, d0 and k are null
    # NaN and inf are refused with the same valid range as any other bad value.
    for key, (unit, _, rng) in FIELDS.items():
        if rng is None or key in ANGLE_LISTS:
            continue
        value = getattr(d, key)
        if value is None and key in FREE_LENGTHS:
            continue  # given by a part, or refused below
        value = _number(key, value)
        if not (math.isfinite(value) and rng.contains(value)):
            raise DesignError(key, value, "a finite number, " + rng.text(unit))
    for i, joint in enumerate(SPRING_JOINTS):
        n = joint[1]
        b, c, d0, k = (getattr(d, key + n) for key in ("b", "c", "d0", "k"))
        link = SPRING_LINK[joint]
        if b > getattr(d, link):
            expected = f"b{n} <= {link} = {getattr(d, link):g} mm (the spring attaches on the link)"
            raise DesignError("b" + n, b, expected)
        if parts[i] is not None:
            continue  # k and d0 come from the part (checked in _resolve_parts)
        if d0 is None:
            raise DesignError("d0" + n, d0, f"a free length in mm, or a catalogue part in part{n}")
        limit = float(synthesis.free_length_limit_mm(b, c))
        if not d0 < limit:
            expected = (
                f"0 <= d0{n} < sqrt(b{n}^2 + c{n}^2) = {limit:.3f} mm "
                "(otherwise no positive stiffness balances the joint, Eq. 8)"
            )
            raise DesignError("d0" + n, d0, expected)
        if k is not None:
            value = _number("k" + n, k)
            if not (math.isfinite(value) and STIFFNESS_RANGE.contains(value)):
                expected = "a finite stiffness, " + STIFFNESS_RANGE.text("N/mm") + ", or null"
                raise DesignError("k" + n, k, expected + " to synthesise")
    theta0_range = FIELDS["theta0_deg"][2]
    assert theta0_range is not None  # the table gives theta0_deg a range
    for key in ANGLE_LISTS:
        values = getattr(d, key)
        if not isinstance(values, tuple) or len(values) != 6:
            raise DesignError(key, values, "a list of 6 numbers (degrees, R0..R5)")
        for i, v in enumerate(values):
            _number(f"{key}[{i}]", v)
            if not math.isfinite(v):
                raise DesignError(f"{key}[{i}]", v, "a finite number of degrees")
    for i, v in enumerate(d.theta0_deg):
        if not theta0_range.contains(v):
            raise DesignError(f"theta0_deg[{i}]", v, theta0_range.text("deg"))
    for i, (lo, hi) in enumerate(zip(d.dtheta_min_deg, d.dtheta_max_deg, strict=True)):
        if lo > 0:
            expected = f"<= 0 deg so that the initial pose of R{i} is permitted"
            raise DesignError(f"dtheta_min_deg[{i}]", lo, expected)
        if hi < 0:
            expected = f">= 0 deg so that the initial pose of R{i} is permitted"
            raise DesignError(f"dtheta_max_deg[{i}]", hi, expected)
        if not lo < hi:
            raise DesignError(f"dtheta_min_deg[{i}]", lo, f"< dtheta_max_deg[{i}] = {hi:g}")
        span = JOINT_SPAN_DEG[i]
        if hi - lo > span:
            # name the limit that reaches further: that is the one a user typed wrong
            key, value, other = (
                (f"dtheta_min_deg[{i}]", lo, f"dtheta_max_deg[{i}] = {hi:g}")
                if -lo >= hi
                else (f"dtheta_max_deg[{i}]", hi, f"dtheta_min_deg[{i}] = {lo:g}")
            )
            expected = (
                f"a total travel max - min <= {span:g} deg at R{i} ({SPAN_REASON}) with {other}"
            )
            raise DesignError(key, value, expected)
    _check_springs_never_collapse(d)
    refuse_over_extension(d, parts)  # an over-extended part: refused, never extrapolated
    if words := d.install_rules().inconsistency():
        raise DesignError("adjuster_min_mm", d.adjuster_min_mm, words)
    _validate_load(d)


def _validate_load(d: Design) -> None:
    """The whole-load keys: masses >= 0, centres finite, radii of gyration within (0, 1)."""
    # payload_kg and the link masses: their plausible ranges in FIELDS
    for key in LINK_COM_KEYS:
        value = getattr(d, key)
        if value is not None:
            _number(key, value)
            if not math.isfinite(value):
                raise DesignError(key, value, "a finite distance in mm, or null (middle)")
    if not isinstance(d.motor_masses, bool):
        raise DesignError("motor_masses", d.motor_masses, "true or false")
    for key in GYRATION_KEYS:
        values = getattr(d, key)
        if not isinstance(values, tuple) or len(values) != 2:
            raise DesignError(key, values, "a list of 2 fractions [transverse, longitudinal]")
        for i, v in enumerate(values):
            _number(f"{key}[{i}]", v)
            if not (math.isfinite(v) and 0 < v < 1):
                raise DesignError(f"{key}[{i}]", v, "a fraction of the segment length in (0, 1)")


def _resolve_parts(d: Design) -> tuple[SpringPart | None, ...]:
    """Validate part*/cable* and look the parts up; stores them on the design for spring()."""
    out: list[SpringPart | None] = []
    catalogue = None
    for n in (joint[1] for joint in SPRING_JOINTS):
        name, cable = getattr(d, "part" + n), getattr(d, "cable" + n)
        expected = "a finite cable length in mm, >= 0"
        _number("cable" + n, cable)
        if not math.isfinite(cable) or cable < 0:
            raise DesignError("cable" + n, cable, expected)
        if name is None:
            if cable != 0:
                expected = f"0 without a part: a cable goes with a catalogue part (set part{n})"
                raise DesignError("cable" + n, cable, expected)
            out.append(None)
            continue
        for key in ("d0" + n, "k" + n):
            if getattr(d, key) is not None:
                expected = (
                    f"null (or left out) when part{n} = {name!r} is set: the part and "
                    f"cable{n} give the spring's stiffness and free length"
                )
                raise DesignError(key, getattr(d, key), expected)
        if catalogue is None:
            if d.catalogue is None:
                from app.springs.catalogue import default_catalogue

                catalogue = default_catalogue()
            else:
                catalogue = d.catalogue
        part = catalogue.parts.get(name)
        if part is None:
            examples = ", ".join(list(catalogue.parts)[:3])
            expected = (
                f"a part number of the spring catalogue {catalogue.source} "
                f"({len(catalogue.parts)} parts, e.g. {examples})"
            )
            raise DesignError("part" + n, name, expected)
        out.append(part)
    parts = tuple(out)
    object.__setattr__(d, "_parts", parts)
    return parts


def _check_springs_never_collapse(d: Design) -> None:
    """A spring whose two ends can meet (b = c at the joint angle where they align) has no
    defined torque there; refuse such designs instead of producing NaN later."""
    for joint in SPRING_JOINTS:
        n = joint[1]
        b, c = getattr(d, "b" + n), getattr(d, "c" + n)
        # the exact extremes over the range (app.springs.geometry): the aligned angle included
        if SpringInstallation.from_mm(joint, b, c).collapses(*d.joint_range_rad(joint)):
            raise DesignError(
                "b" + n,
                b,
                f"a value different from c{n} = {c} mm: with b{n} = c{n} the {joint} spring "
                "shrinks to zero length within the permitted range",
            )
