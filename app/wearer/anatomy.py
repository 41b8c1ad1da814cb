"""The wearer's joint angles at any pose of the device, and the normal active range of motion.

Frames: the global frame of the chain (x forward, y to the wearer's left, z up, the trunk
upright); the device is the right-arm version. Angles follow the ISB recommendation for the
humerus relative to the thorax (Wu et al., J Biomech 38:981, 2005, GH sequence Y-X-Y):

- thorax axes: X_t anterior (+x), Y_t up (+z), Z_t to the right (-y);
- humerus axes: Y_h along the upper arm from the elbow to the glenohumeral centre (-u4),
  Z_h the elbow's flexion axis pointing laterally (-y3: the R5 axis, about which the forearm
  flexes; ISB's second option takes Z_h normal to the arm-forearm plane, the same axis),
  X_h = Y_h x Z_h (anterior with the arm hanging);
- R_h/t = Ry(plane) Rx(-elevation) Ry(axial): ``plane_of_elevation_deg`` 0 in abduction,
  90 in forward flexion, -90 in extension; ``humeral_elevation_deg`` the angle between the
  upper arm and the trunk's downward axis (-z), 0 hanging, 90 horizontal, 180 overhead;
  ``isb_axial_rotation_deg`` ISB's third angle (internal rotation positive).
- ``humeral_rotation_deg`` = plane + ISB axial rotation: the twist of a swing-twist split
  (R = swing about a horizontal axis, then a twist about Y_h); 0 where the forearm points
  where a swing from the hanging arm with the forearm forward takes it, internal positive.
  It is the rotation a goniometer reads in 90 deg of abduction, and defined at every pose
  but straight overhead (the ISB angles lose plane and axial rotation when the arm hangs).

The chain (app.design.kinematics): u4 = R3 (sin th4, 0, cos th4) and u5 = R3 (sin th5, 0,
cos th5) with R3 = Rz(th0) Rx(th2) Rz(th3), both turning about the frame-3 y axis. R5 is
measured in the shoulder-side frame (the parallelogram keeps the forearm's angle when R4
turns), so the **elbow flexion is th4 - th5** (16 deg at the paper's initial pose, Table 2).
Everything is written in closed form from the joint angles, elementwise (no matrix products),
each angle computed when it is first read (app.wearer.arm_angles); the tests recompute it from
the chain's points (S, elbow, wrist) and from rotation matrices built pose by pose.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from app.core.errors import InputError, choice_error
from app.design.design import Design
from app.design.kinematics import as_batch, theta_rad
from app.wearer.arm_angles import Angles, humerus_in_thorax  # noqa: F401 - here for callers
from app.wearer.poses import Poses


def angles(design: Design, dtheta_rad) -> Angles:
    """The wearer's angles (degrees) at increments ``dtheta_rad`` (6,) or (N, 6) of ``design``,
    or app.wearer.poses.Poses (then its own), each computed when first read (:class:`Angles`)."""
    if isinstance(dtheta_rad, Poses):
        return Poses.of(design, dtheta_rad).angles
    return Angles(theta_rad(design, as_batch(dtheta_rad)))


# ---- normal active range of motion ----------------------------------------------------------
@dataclass(frozen=True)
class RangeOfMotion:
    """Normal active ranges of one population, degrees, and where they come from.

    The shoulder figures are of the shoulder complex (humerus relative to the trunk), the
    goniometer's: flexion (elevation in the sagittal plane, forward), abduction (in the
    frontal plane), extension (backward), medial and lateral rotation (measured in 90 deg of
    abduction). Elbow: flexion, and extension past straight (hyperextension) as a negative
    lower bound of the flexion.
    """

    name: str
    source: str
    elbow_flexion_deg: tuple[float, float]
    shoulder_flexion_deg: float
    shoulder_abduction_deg: float
    shoulder_extension_deg: float
    medial_rotation_deg: float
    lateral_rotation_deg: float

    def elevation_limit_deg(self, plane_deg: np.ndarray) -> np.ndarray:
        """Largest humeral elevation in each plane of elevation, deg: linear between the
        three measured planes (-90 extension, 0 abduction, 90 flexion); beyond them (the arm
        across the body, or behind and inward) the nearer measured value (an assumption: no
        source measures those planes; the trunk's own collision is not checked)."""
        planes = np.array([-90.0, 0.0, 90.0])
        limits = np.array(
            [self.shoulder_extension_deg, self.shoulder_abduction_deg, self.shoulder_flexion_deg]
        )
        return np.interp(np.asarray(plane_deg, dtype=float), planes, limits)

    def to_dict(self) -> dict:
        out = asdict(self)
        out["elbow_flexion_deg"] = list(self.elbow_flexion_deg)
        out["humeral_rotation_deg"] = [-self.lateral_rotation_deg, self.medial_rotation_deg]
        out["checked"] = list(ROM_CHECKS)  # the rotation is listed, not checked (ROM_CHECKS)
        return out


_NORKIN = "Norkin & White, Measurement of Joint Motion, 5th ed., Table A.1"
# AAOS (American Academy of Orthopaedic Surgeons) values as tabulated by Norkin & White.
AAOS = RangeOfMotion(
    "AAOS",
    f"AAOS, Joint Motion: Method of Measuring and Recording (1965), as in {_NORKIN}",
    elbow_flexion_deg=(0.0, 150.0),
    shoulder_flexion_deg=180.0,
    shoulder_abduction_deg=180.0,
    shoulder_extension_deg=60.0,
    medial_rotation_deg=70.0,
    lateral_rotation_deg=90.0,
)
# Boone & Azen, J Bone Joint Surg Am 61:756, 1979: 109 males (mean values).
MALE = RangeOfMotion(
    "male",
    f"Boone & Azen, J Bone Joint Surg Am 61:756, 1979 (109 males, means), as in {_NORKIN}",
    elbow_flexion_deg=(-1.0, 143.0),
    shoulder_flexion_deg=167.0,
    shoulder_abduction_deg=184.0,
    shoulder_extension_deg=62.0,
    medial_rotation_deg=69.0,
    lateral_rotation_deg=104.0,
)
# Macedo & Magee, Physiother Theory Pract 25:145, 2009: 90 females aged 18-59 (mean values).
FEMALE = RangeOfMotion(
    "female",
    f"Macedo & Magee, 2009 (90 females aged 18-59, means), as in {_NORKIN}",
    elbow_flexion_deg=(-2.0, 149.0),
    shoulder_flexion_deg=188.0,
    shoulder_abduction_deg=188.0,
    shoulder_extension_deg=70.0,
    medial_rotation_deg=94.0,
    lateral_rotation_deg=108.0,
)
ROM_TABLES: dict[str, RangeOfMotion] = {"aaos": AAOS, "male": MALE, "female": FEMALE}
# The body presets of app.design.body, each with the table of its sex (the sources differ).
PRESET_ROM: dict[str, str] = {"female_p5": "female", "male_p50": "male", "male_p95": "male"}


def rom_table(which: str | RangeOfMotion | None = None) -> RangeOfMotion:
    """A ROM table: None (AAOS, the default), a table name ('aaos', 'male', 'female'), a body
    preset name ('female_p5', 'male_p50', 'male_p95') or a RangeOfMotion itself."""
    if which is None:
        return AAOS
    if isinstance(which, RangeOfMotion):
        return which
    if which in ROM_TABLES:
        return ROM_TABLES[which]
    if which in PRESET_ROM:
        return ROM_TABLES[PRESET_ROM[which]]
    raise choice_error("rom", which, list(ROM_TABLES) + list(PRESET_ROM))


def _elbow_outside(table: RangeOfMotion, a: Angles) -> np.ndarray:
    lo, hi = table.elbow_flexion_deg
    return (a.elbow_flexion_deg < lo) | (a.elbow_flexion_deg > hi)


def _elevation_outside(table: RangeOfMotion, a: Angles) -> np.ndarray:
    return a.humeral_elevation_deg > table.elevation_limit_deg(a.plane_of_elevation_deg)


# What within_rom checks, each check once: (table, angles) -> (N,) bool, True where outside.
# The humeral rotation is reported but not checked: its published ranges are measured in
# 90 deg of abduction only, and no plane-independent neutral exists (Codman's paradox: at
# 90 deg of flexion a swing through the sagittal plane and one through abduction then
# horizontal adduction leave the forearm 90 deg apart without any rotation).
_OUTSIDE = {"elbow_flexion": _elbow_outside, "humeral_elevation": _elevation_outside}
ROM_CHECKS = tuple(_OUTSIDE)


def _checked(table: RangeOfMotion, a: Angles) -> dict[str, np.ndarray]:
    """Per check of ROM_CHECKS, (N,) bool: True where the pose is outside it."""
    return {check: outside(table, a) for check, outside in _OUTSIDE.items()}


def _violations(table: RangeOfMotion, a: Angles) -> dict[str, np.ndarray]:
    rot = a.humeral_rotation_deg
    return {
        **_checked(table, a),
        "humeral_rotation": (rot > table.medial_rotation_deg) | (rot < -table.lateral_rotation_deg),
    }


def rom_violations(
    design: Design, dtheta_rad, rom: str | RangeOfMotion | None = None
) -> dict[str, np.ndarray]:
    """Per check in ROM_CHECKS, (N,) bool: True where the pose is outside the normal range.
    'humeral_rotation' is added for information (outside the range measured in abduction;
    not part of :func:`within_rom`, see ROM_CHECKS)."""
    return _violations(rom_table(rom), angles(design, dtheta_rad))


def within_rom(design: Design, dtheta_rad, rom: str | RangeOfMotion | None = None) -> np.ndarray:
    """(N,) bool: True where a wearer can take the pose (every check of ROM_CHECKS within the
    normal active range of ``rom``, see :func:`rom_table`). ``dtheta_rad``: (6,) or (N, 6) rad.
    This is the function a sampler keeps to. It reads the three angles the checks need (elbow
    flexion, humeral elevation, plane of elevation) and no other."""
    return ~np.logical_or.reduce(
        list(_checked(rom_table(rom), angles(design, dtheta_rad)).values())
    )


def check_within_rom(
    design: Design, dtheta_rad, rom: str | RangeOfMotion | None = None, name: str = "dtheta"
) -> None:
    """Raise InputError naming the first pose outside the range of motion, the angle and the
    range (for a trajectory a wearer is to follow)."""
    table = rom_table(rom)
    a = angles(design, dtheta_rad)
    v = _checked(table, a)
    for check in ROM_CHECKS:
        bad = np.flatnonzero(v[check])
        if bad.size == 0:
            continue
        i = int(bad[0])
        if check == "elbow_flexion":
            value, expected = a.elbow_flexion_deg[i], "elbow flexion within [{:g}, {:g}] deg"
            expected = expected.format(*table.elbow_flexion_deg)
        else:  # humeral_elevation
            value = a.humeral_elevation_deg[i]
            limit = float(table.elevation_limit_deg(a.plane_of_elevation_deg[i]))
            expected = (
                f"humeral elevation <= {limit:.4g} deg in the plane of elevation "
                f"{a.plane_of_elevation_deg[i]:.4g} deg"
            )
        raise InputError(
            f"{name}[{i}] ({check.replace('_', ' ')})",
            round(float(value), 3),
            f"{expected}: the normal active range of motion ({table.source}); "
            f"{int(bad.size)} of {len(v[check])} poses are outside it",
        )


# Rows per block when the range is checked along a long trajectory (bounded memory).
_BLOCK_ROWS = 65_536


def within_rom_blocks(
    design: Design, dtheta_rad, rom: str | RangeOfMotion | None = None
) -> np.ndarray:
    """:func:`within_rom` block by block (the same (N,) bool), for trajectories of millions
    of rows: the angles of one block at a time."""
    dtheta = as_batch(dtheta_rad)
    table = rom_table(rom)
    out = np.empty(len(dtheta), dtype=bool)
    for i in range(0, len(dtheta), _BLOCK_ROWS):
        out[i : i + _BLOCK_ROWS] = within_rom(design, dtheta[i : i + _BLOCK_ROWS], table)
    return out


def rom_note(
    design: Design,
    dtheta_rad,
    rom: str | RangeOfMotion | None = None,
    inside: np.ndarray | None = None,
    what: str = "sample",
) -> str | None:
    """A plain sentence when some poses ``dtheta_rad`` ((6,) or (N, 6) rad) are outside the
    wearer's range of motion: how many, the first and which angle (None when all are inside).
    ``inside``: within_rom's answer if already known. The poses are not altered: the device
    (a bench without a wearer) reaches every pose of Table 2."""
    dtheta = as_batch(dtheta_rad)
    table = rom_table(rom)
    inside = within_rom_blocks(design, dtheta, table) if inside is None else inside
    bad = np.flatnonzero(~np.asarray(inside, dtype=bool))
    if bad.size == 0:
        return None
    i = int(bad[0])
    pose = dtheta[i : i + 1]
    a = angles(design, pose)
    if _elbow_outside(table, a)[0]:
        lo, hi = table.elbow_flexion_deg
        why = f"elbow flexion {a.elbow_flexion_deg[0]:.1f} deg, outside [{lo:g}, {hi:g}] deg"
    else:
        limit = float(table.elevation_limit_deg(a.plane_of_elevation_deg)[0])
        why = (
            f"humeral elevation {a.humeral_elevation_deg[0]:.1f} deg, past {limit:.4g} deg in "
            f"its plane ({a.plane_of_elevation_deg[0]:.1f} deg)"
        )
    where = f"the {what} is" if len(dtheta) == 1 else (
        f"{bad.size} of {len(dtheta)} {what}s are"
    )  # fmt: skip
    first = "" if len(dtheta) == 1 else f"first {what} {i}: "
    return (
        f"{where} outside the wearer's range of motion ({first}{why}; the {table.name} "
        "table): "
        "computed all the same (the device reaches it; a wearer does not)"
    )


# ---- the allowed range of one joint, the others held ------------------------------------------
_SCAN_STEP_RAD = np.radians(0.5)  # the elevation check's sign changes are looked for this finely
_ROOT_TOL_RAD = 1e-12


def _with_joint(dtheta: np.ndarray, joint: int, values: np.ndarray) -> np.ndarray:
    x = np.repeat(dtheta[None, :], len(values), axis=0)
    x[:, joint] = values
    return x


def joint_rom_intervals(
    design: Design, dtheta_rad, joint: int, rom: str | RangeOfMotion | None = None
) -> list[tuple[float, float]]:
    """The increments of joint ``joint`` (0..5, rad) at which the pose ``dtheta_rad`` ((6,) rad,
    the other joints held) is :func:`within_rom`, inside Table 2's range: a list of disjoint
    closed intervals (lo, hi) in rad, ascending; empty when no value is wearable.

    The elbow check is exact in closed form: the flexion is th4 - th5, so R5 must lie in
    [th4 - hi, th4 - lo] and R4 in [th5 + lo, th5 + hi] of the table's elbow range. The humeral
    elevation check (R0, R2, R3, R4 move the upper arm; R1 and R5 do not) has no closed form
    against a limit that changes with the plane of elevation: its boundaries are the roots of
    limit(plane) - elevation (a jump where the plane of elevation wraps past 180 deg), bracketed
    by the changes of the check on a 0.5 deg scan of the range and narrowed to 1e-12 rad, each
    end on its wearable side (a forbidden patch narrower than 0.5 deg could be missed). The
    closed-form elbow ends are moved inward by the last bits of rounding if needed, so every
    end returned passes the check. ``rom``: see :func:`rom_table`."""
    if isinstance(joint, bool) or not isinstance(joint, int | np.integer) or not 0 <= joint < 6:
        raise InputError("joint", joint, "an integer 0..5 (R0..R5)")
    table = rom_table(rom)
    x = as_batch(dtheta_rad)
    if len(x) != 1:
        raise InputError("dtheta", x.shape, "one pose (6,) rad")
    x = x[0].astype(float)
    lo = float(np.radians(design.dtheta_min_deg[joint]))
    hi = float(np.radians(design.dtheta_max_deg[joint]))
    th0 = np.radians(np.asarray(design.theta0_deg, dtype=float))
    flex_lo, flex_hi = np.radians(table.elbow_flexion_deg)
    if joint == 5:  # th5 = th4 - flexion
        th4 = th0[4] + x[4]
        lo, hi = max(lo, th4 - flex_hi - th0[5]), min(hi, th4 - flex_lo - th0[5])
    elif joint == 4:  # th4 = th5 + flexion
        th5 = th0[5] + x[5]
        lo, hi = max(lo, th5 + flex_lo - th0[4]), min(hi, th5 + flex_hi - th0[4])
    else:  # R0 to R3 leave the elbow as it is: it must be within its range
        flex = angles(design, x).elbow_flexion_deg[0]
        if not table.elbow_flexion_deg[0] <= flex <= table.elbow_flexion_deg[1]:
            return []
    if joint in (4, 5):  # rounding: the closed-form ends moved inward until the check holds
        lo, hi = _elbow_inward(design, x, joint, lo, hi, flex_lo, flex_hi)
    if lo > hi:
        return []
    if joint in (1, 5):  # the upper arm does not move: wearable everywhere or nowhere
        free = not rom_violations(design, x, table)["humeral_elevation"][0]
        return [(lo, hi)] if free else []
    return _elevation_intervals(design, x, joint, lo, hi, table)


def _elbow_inward(
    design: Design, x: np.ndarray, joint: int, lo: float, hi: float, flex_lo: float, flex_hi: float
) -> tuple[float, float]:
    lo_deg, hi_deg = np.degrees(flex_lo), np.degrees(flex_hi)
    for _ in range(16):
        f = angles(design, _with_joint(x, joint, np.array([lo, hi]))).elbow_flexion_deg
        good = (f >= lo_deg) & (f <= hi_deg)
        if good.all() or lo > hi:
            break
        lo = lo if good[0] else float(np.nextafter(lo, np.inf))
        hi = hi if good[1] else float(np.nextafter(hi, -np.inf))
    return lo, hi


def _elevation_intervals(
    design: Design, x: np.ndarray, joint: int, lo: float, hi: float, table: RangeOfMotion
) -> list[tuple[float, float]]:
    """Where the humeral elevation is within its limit along joint ``joint`` in [lo, hi]."""

    def ok(values: np.ndarray) -> np.ndarray:  # the elevation check of rom_violations
        return ~_elevation_outside(table, angles(design, _with_joint(x, joint, values)))

    def edge(a: float, b: float, ok_a: bool) -> float:
        """The wearable side of the boundary between a and b (ok(a) = ok_a != ok(b)), to
        _ROOT_TOL_RAD: each round splits the bracket in 64 and keeps the part that changes."""
        while b - a > _ROOT_TOL_RAD:
            pts = np.linspace(a, b, 65)
            k = int(np.argmax(ok(pts) != ok_a))
            if k == 0:  # rounding: no change seen; the bracket is already tight
                break
            a, b = float(pts[k - 1]), float(pts[k])
        return a if ok_a else b

    n = max(int(np.ceil((hi - lo) / _SCAN_STEP_RAD)), 1) + 1
    grid = np.linspace(lo, hi, n)
    flags = ok(grid)
    out: list[tuple[float, float]] = []
    start = lo if flags[0] else None
    for k in range(1, n):
        if flags[k] == flags[k - 1]:
            continue
        e = edge(float(grid[k - 1]), float(grid[k]), bool(flags[k - 1]))
        if flags[k]:
            start = e
        else:
            out.append((float(start), e))  # type: ignore[arg-type]
            start = None
    if start is not None:
        out.append((float(start), hi))
    return out
