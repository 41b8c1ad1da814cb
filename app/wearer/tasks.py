"""Tasks written from the wearer's side: a task is a set of postures, each with a time share.

A posture is how ergonomics writes the arm relative to the trunk, in the ISB convention of
app.wearer.anatomy (Wu et al., J Biomech 38:981, 2005; humerus in thorax, Y-X-Y):
``plane_of_elevation_deg`` (0 abduction, 90 forward flexion), ``elevation_deg`` (0 hanging,
90 horizontal, 180 overhead), ``axial_rotation_deg`` (ISB's third angle, internal +) and
``elbow_flexion_deg``; ``share`` the part of the task's time spent in it (> 0, summing to 1).

:func:`posture_increments` gives the device's increments that put the arm in each posture with
R0 and R1 at their initial angles (the aligned pose the coupled model starts from): the upper
arm's orientation R_h/t = Ry(plane) Rx(-elevation) Ry(axial) is split into R2, R3, R4 (the chain
R3 = Rz(th0) Rx(th2) Rz(th3), the upper arm R3 Ry(th4)) and R5 from the flexion (th4 - th5).
The device's angles at rest then come from the coupled model (app.wearer.coupled) through
:func:`app.wearer.wearer_report`; :func:`task_relief` weighs its per-pose figures by the shares.

Pure: numbers in, numbers out; files are read at the edge (app.io.tasks).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from app.core.errors import InputError
from app.design.design import Design
from app.wearer import anatomy
from app.wearer.anatomy import RangeOfMotion

SHARE_TOL = 1e-6  # the shares must sum to 1 within this
_REACH_TOL_RAD = 1e-12  # an increment this far past a Table 2 limit still counts as on it
_SCAN_DEG = 1.0  # the axial rotations the device reaches are looked for this finely
FIELDS = (
    "plane_of_elevation_deg",
    "elevation_deg",
    "axial_rotation_deg",
    "elbow_flexion_deg",
    "share",
)
# Each angle's own range (the range of motion is checked on top of it).
_RANGES = {
    "plane_of_elevation_deg": (-180.0, 180.0),
    "elevation_deg": (0.0, 180.0),
    "axial_rotation_deg": (-180.0, 180.0),
}


@dataclass(frozen=True)
class Posture:
    """One posture of the arm (deg, ISB convention, see the module) and its time share."""

    plane_of_elevation_deg: float
    elevation_deg: float
    axial_rotation_deg: float
    elbow_flexion_deg: float
    share: float = 1.0


class Task(NamedTuple):
    """A task of the library: its postures and where they come from."""

    postures: tuple[Posture, ...]
    source: str


# ---- the orientation split -------------------------------------------------------------------
def _humerus_global(plane: np.ndarray, elev: np.ndarray, axial: np.ndarray) -> np.ndarray:
    """(N, 3, 3): the humerus axes X_h, Y_h, Z_h (columns) in global axes, from the ISB angles
    (rad). R_h/t = Ry(plane) Rx(-elevation) Ry(axial) in thorax axes (X_t = x, Y_t = z,
    Z_t = -y of the global ones)."""
    n = len(plane)
    z0, o = np.zeros(n), np.ones(n)

    def ry(a):
        c, s = np.cos(a), np.sin(a)
        return np.stack([c, z0, s, z0, o, z0, -s, z0, c], -1).reshape(n, 3, 3)

    def rx(a):
        c, s = np.cos(a), np.sin(a)
        return np.stack([o, z0, z0, z0, c, -s, z0, s, c], -1).reshape(n, 3, 3)

    r_ht = ry(plane) @ rx(-elev) @ ry(axial)
    thorax_in_global = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    return thorax_in_global @ r_ht


def _joint_angles(design: Design, p: np.ndarray) -> np.ndarray:
    """Absolute joint angles (N, 6) rad for postures ``p`` (N, 4) deg (plane, elevation,
    axial, flexion), R0 and R1 at their initial angles, unchecked."""
    th0 = np.radians(np.asarray(design.theta0_deg, dtype=float))
    plane, elev, axial, flex = np.radians(p).T
    h = _humerus_global(plane, elev, axial)
    # R3 Ry(th4) maps x, y, z of frame 4 to -X_h, -Z_h, -Y_h (u4 = -Y_h, Z_h = -y3)
    r = -h[:, :, [0, 2, 1]]
    c0, s0 = np.cos(th0[0]), np.sin(th0[0])
    rz0_t = np.array([[c0, s0, 0.0], [-s0, c0, 0.0], [0.0, 0.0, 1.0]])  # Rz(-th0)
    m = rz0_t @ r  # = Rx(th2) Rz(th3) Ry(th4): an X-Z-Y split (as shoulder.follow)
    th3 = np.arcsin(np.clip(-m[:, 0, 1], -1.0, 1.0))
    th2 = np.arctan2(m[:, 2, 1], m[:, 1, 1])
    th4 = np.arctan2(m[:, 0, 2], m[:, 0, 0])
    th2 = th0[2] + (th2 - th0[2] + np.pi) % (2 * np.pi) - np.pi  # nearest the initial angle
    th4 = th0[4] + (th4 - th0[4] + np.pi) % (2 * np.pi) - np.pi
    n = len(p)
    out = np.empty((n, 6))
    out[:, 0], out[:, 1] = th0[0], th0[1]
    out[:, 2], out[:, 3], out[:, 4] = th2, th3, th4
    out[:, 5] = th4 - flex
    return out


def _reached(design: Design, theta: np.ndarray) -> np.ndarray:
    """(N, 6) bool: each joint within its Table 2 range."""
    th0 = np.radians(np.asarray(design.theta0_deg, dtype=float))
    inc = theta - th0
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    return (inc >= lo - _REACH_TOL_RAD) & (inc <= hi + _REACH_TOL_RAD)


# ---- checks ----------------------------------------------------------------------------------
def _as_array(postures: Sequence[Posture]) -> np.ndarray:
    if len(postures) == 0:
        raise InputError("postures", [], "at least one posture")
    return np.array(
        [[getattr(q, f) for f in FIELDS] for q in postures], dtype=float
    )  # (N, 5); a text raises here, named below


def _labels(n: int, where: Sequence[str] | None) -> list[str]:
    """Per posture, its fields' name with ``{field}`` for the field (default
    ``postures[i].{field}``)."""
    return list(where) if where is not None else [f"postures[{i}].{{field}}" for i in range(n)]


def _name(label: str, field: str) -> str:
    return label.replace("{field}", field)


def check_postures(
    postures: Sequence[Posture],
    rom: str | RangeOfMotion | None = None,
    where: Sequence[str] | None = None,
) -> np.ndarray:
    """The postures as (N, 5) floats (FIELDS' order) once every value is a finite number in its
    range, within the wearer's range of motion (``rom``, app.wearer.anatomy.rom_table: the
    elbow flexion, and the elevation against the limit in its plane) and the shares are > 0
    and sum to 1 (within SHARE_TOL); else one InputError naming the posture's field (``where``
    labels each posture: a name with ``{field}`` for the field, default
    ``postures[i].{field}``), the value and the valid range."""
    labels = _labels(len(postures), where)
    for label, q in zip(labels, postures, strict=True):
        for f in FIELDS:
            v = getattr(q, f)
            ok = isinstance(v, int | float | np.floating | np.integer) and not isinstance(v, bool)
            if not ok or not np.isfinite(v):
                raise InputError(_name(label, f), v, "a finite number")
    p = _as_array(postures)
    table = anatomy.rom_table(rom)
    for i, label in enumerate(labels):
        for j, f in enumerate(FIELDS[:3]):
            lo, hi = _RANGES[f]
            if not lo <= p[i, j] <= hi:
                raise InputError(_name(label, f), float(p[i, j]), f"within [{lo:g}, {hi:g}] deg")
        lo, hi = table.elbow_flexion_deg
        if not lo <= p[i, 3] <= hi:
            raise InputError(
                _name(label, "elbow_flexion_deg"),
                float(p[i, 3]),
                f"within [{lo:g}, {hi:g}] deg: the normal active range of motion ({table.source})",
            )
        limit = float(table.elevation_limit_deg(p[i, 0]))
        if p[i, 1] > limit:
            raise InputError(
                _name(label, "elevation_deg"),
                float(p[i, 1]),
                f"<= {limit:.4g} deg in the plane of elevation {p[i, 0]:g} deg: the normal "
                f"active range of motion ({table.source})",
            )
        if not p[i, 4] > 0:
            raise InputError(_name(label, "share"), float(p[i, 4]), "a time share > 0")
    total = float(p[:, 4].sum())
    if abs(total - 1.0) > SHARE_TOL:
        raise InputError(
            "share",
            round(total, 9),
            f"the shares of the {len(p)} postures summing to 1 (within {SHARE_TOL:g})",
        )
    return p


def _intervals(values: np.ndarray, ok: np.ndarray) -> str:
    """'[a, b], [c, d]' of the runs of ``values`` where ``ok``, or 'none'."""
    runs, start = [], None
    for v, good, nxt in zip(values, ok, np.append(ok[1:], False), strict=True):
        if good and start is None:
            start = v
        if good and not nxt:
            runs.append(f"[{start:g}, {v:g}]")
            start = None
    return ", ".join(runs) if runs else "none"


def _unreachable(
    design: Design, label: str, p: np.ndarray, reached: np.ndarray, table: RangeOfMotion
) -> InputError:
    """The refusal for a posture ``p`` (5,) the device's Table 2 ranges cannot reach."""
    th = _joint_angles(design, p[None, :4])[0]
    joints = ", ".join(f"R{j}" for j in np.flatnonzero(~reached))
    if reached[2:5].all():  # only R5: the elbow flexion it reaches at this arm orientation
        th0 = np.radians(design.theta0_deg[5])
        lo5 = th0 + np.radians(design.dtheta_min_deg[5])
        hi5 = th0 + np.radians(design.dtheta_max_deg[5])
        lo = max(np.degrees(th[4] - hi5), table.elbow_flexion_deg[0])  # and within the ROM
        hi = min(np.degrees(th[4] - lo5), table.elbow_flexion_deg[1])
        return InputError(
            _name(label, "elbow_flexion_deg"),
            float(p[3]),
            f"within [{lo:.4g}, {hi:.4g}] deg, what the device's R5 (Table 2) reaches with the "
            f"arm in this orientation, within the range of motion ({table.name})",
        )
    axial = np.arange(-180.0, 180.0 + _SCAN_DEG / 2, _SCAN_DEG)
    grid = np.column_stack(
        [np.full_like(axial, p[0]), np.full_like(axial, p[1]), axial, np.full_like(axial, p[3])]
    )
    ok = _reached(design, _joint_angles(design, grid))[:, 2:5].all(axis=1)
    where = (
        f"(the device's Table 2 ranges: {joints} out of range; at plane of elevation "
        f"{p[0]:g} deg and elevation {p[1]:g} deg)"
    )
    if not ok.any():
        return InputError(
            _name(label, "elevation_deg"),
            float(p[1]),
            f"an elevation the device reaches in the plane of elevation {p[0]:g} deg at some "
            f"axial rotation {where}",
        )
    return InputError(
        _name(label, "axial_rotation_deg"),
        float(p[2]),
        f"within {_intervals(axial, np.asarray(ok))} deg {where}",
    )


def posture_increments(
    design: Design,
    postures: Sequence[Posture],
    rom: str | RangeOfMotion | None = None,
    where: Sequence[str] | None = None,
) -> np.ndarray:
    """The device's increments (N, 6) rad that put the arm in each posture with R0 and R1 at
    their initial angles (see the module). Refused with one InputError (:func:`check_postures`;
    a posture the device's Table 2 ranges cannot reach names the angle to change and the range
    the device reaches). The result round-trips: app.wearer.anatomy.angles of it gives the
    postures back (the plane and ISB axial rotation where the arm is lifted)."""
    p = check_postures(postures, rom, where)
    theta = _joint_angles(design, p[:, :4])
    reached = _reached(design, theta)
    labels = _labels(len(p), where)
    for i in np.flatnonzero(~reached.all(axis=1)):
        raise _unreachable(design, labels[i], p[i], reached[i], anatomy.rom_table(rom))
    th0 = np.radians(np.asarray(design.theta0_deg, dtype=float))
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    return np.clip(theta - th0, lo, hi)  # only the last bits of rounding on a limit


def postures_of(design: Design, dtheta_rad) -> tuple[Posture, ...]:
    """The postures of device poses (increments (N, 6) rad), equal shares: how a movement of
    the device reads as a task."""
    a = anatomy.angles(design, dtheta_rad)
    n = len(a.theta)
    return tuple(
        Posture(
            float(a.plane_of_elevation_deg[i]),
            float(a.humeral_elevation_deg[i]),
            float(a.isb_axial_rotation_deg[i]),
            float(a.elbow_flexion_deg[i]),
            1.0 / n,
        )
        for i in range(n)
    )


# ---- the share-weighted summary --------------------------------------------------------------
def task_summary(doc: dict, shares) -> dict:
    """The share-weighted summary of a :func:`app.wearer.wearer_report` document over a task's
    poses (``shares`` (N,), one per pose, summing to 1): per part (shoulder, elbow) the
    share-weighted mean moment the wearer supplies (N*mm) alone, with the springs only and
    with the motors on, and the relief of those means (%, as the report's ``relief``); the
    cuffs' peak pressure (kPa, the largest over the poses) and their share-weighted mean; the
    misalignment's share-weighted mean and largest (mm)."""
    from app.wearer.moments import relief_pct

    w = np.asarray(shares, dtype=float)
    if w.shape != (doc["poses"],):
        raise InputError("shares", w.shape, f"one share per pose: ({doc['poses']},)")
    out: dict = {"poses": int(doc["poses"]), "coupling": doc["coupling"]}
    for part in ("shoulder", "elbow"):
        m = {k: float(w @ np.asarray(v)) for k, v in doc[f"{part}_moment_nmm"].items()}
        out[part] = {
            "unassisted_nmm": round(m["unassisted"], 3),
            "springs_only_nmm": round(m["springs_only"], 3),
            "device_nmm": round(m["device"], 3),
            **{
                f"relief_{case}_pct": _pct(relief_pct(np.array(m["unassisted"]), np.array(m[case])))
                for case in ("springs_only", "device")
            },
        }
    out["cuffs"] = {"support": doc["cuffs"]["support"]}
    for cuff in ("upper_arm", "forearm"):
        kpa = np.asarray(doc["cuffs"][cuff]["pressure_kpa"])
        out["cuffs"][cuff] = {
            "peak_kpa": round(float(kpa.max()), 3),
            "mean_kpa": round(float(w @ kpa), 3),
        }
    mis = np.asarray(doc["misalignment_mm"])
    out["misalignment_mm"] = {"mean": round(float(w @ mis), 3), "max": round(float(mis.max()), 3)}
    return out


def _pct(v) -> float | None:
    v = float(v)
    return None if np.isnan(v) else round(v, 2)


def task_relief(
    design: Design,
    postures: Sequence[Posture],
    rom: str | RangeOfMotion | None = None,
    cuff_set=None,
    cuff_mode: str = "device",
    fitted: str = "initial",
    coupling: str = "elastic",
    where: Sequence[str] | None = None,
) -> dict:
    """:func:`task_summary` of :func:`app.wearer.wearer_report` (its default elastic reading:
    the device at rest against the arm) at the task's postures (:func:`posture_increments`),
    weighted by their shares; ``where`` as :func:`check_postures`'s, the other arguments as
    wearer_report's."""
    from app.wearer import wearer_report

    dtheta = posture_increments(design, postures, rom, where)
    doc = wearer_report(design, dtheta, rom, cuff_set, cuff_mode, fitted, coupling)
    return task_summary(doc, [q.share for q in postures])


# ---- the library -----------------------------------------------------------------------------
# Humeral rotation 0 (the forearm where a swing from the hanging arm takes it) is ISB's axial
# rotation = -plane: the sagittal-plane postures below have axial -90.
_OVERHEAD = (
    "overhead work (shoulder flexion above 90 deg: Kim et al. 2018, Van Engelhoven et al. 2018, "
    "Schmalz et al. 2019, as cited by Lauret et al., Wearable Technologies 2025; sustained "
    "elevation above 60 deg a risk in ISO 11226 and EN 1005-4). The elevation is the one asked "
    "for; the plane, rotation and elbow flexion are a chosen example, not a published figure"
)
TASKS: dict[str, Task] = {
    "overhead_90": Task(
        (Posture(90.0, 90.0, -90.0, 90.0),),
        f"{_OVERHEAD}: forward flexion, humeral rotation 0, forearm vertical (elbow 90 deg)",
    ),
    "overhead_120": Task(
        (Posture(90.0, 120.0, -90.0, 60.0),),
        f"{_OVERHEAD}: forward flexion, humeral rotation 0, elbow 60 deg (hands above the head)",
    ),
    "overhead_150": Task(
        (Posture(70.0, 150.0, -70.0, 60.0),),
        f"{_OVERHEAD}: plane of elevation 70 deg, humeral rotation 0, elbow 60 deg (the device's "
        "Table 2 ranges do not reach 150 deg of elevation in the sagittal plane with the "
        "rotation at 0: 70 deg is the nearest plane of the 10-deg steps that it reaches)",
    ),
    "reach_forward": Task(
        (Posture(90.0, 90.0, -90.0, 10.0),),
        "reaching forward at shoulder height: the arm horizontal in the sagittal plane, humeral "
        "rotation 0, elbow nearly straight (10 deg); a chosen example, not a published figure",
    ),
    "chest_height": Task(
        (Posture(60.0, 45.0, -60.0, 90.0),),
        "work at chest height: 45 deg of elevation in the plane 60 deg (between flexion and "
        "abduction), humeral rotation 0, elbow 90 deg (the hands in front of the chest); a "
        "chosen example, not a published figure (below ISO 11226's 60 deg)",
    ),
    "arm_at_rest": Task(
        (Posture(90.0, 10.0, -90.0, 90.0),),
        "the arm at rest: the upper arm hanging (10 deg of elevation, sagittal), elbow 90 deg "
        "(forearm forward, as at a desk); a chosen example, not a published figure. A hanging "
        "forearm is out of the device's reach: near the side R5 (Table 2) needs the elbow "
        "flexed by 80 deg or more",
    ),
}
MOVEMENT_SAMPLES = 21  # poses per paper movement read as a task (app.io.tasks)
MOVEMENT_SOURCE = (
    "the paper's {name} (Bilancia & Berselli 2021, Table 3: the linear ramp from the initial "
    "pose), {n} poses at equal time shares, read as postures through app.wearer.anatomy's "
    "angles; R0 and R1 are put back at their initial angles (the coupled model finds them)"
)
