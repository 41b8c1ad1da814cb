"""The wearer's side of the device: anatomy and range of motion, the wearer's load
and the device's relief, the moving shoulder, the cuffs. Units at this edge: deg, N*mm, N, kPa,
mm. Modules:

- :mod:`app.wearer.anatomy`: the wearer's angles from any pose; ROM tables; ``within_rom``
- :mod:`app.wearer.moments`: the moments the wearer's muscles supply (unassisted, springs only,
  motors on) and the relief
- :mod:`app.wearer.shoulder`: the glenohumeral centre's rhythm, misalignment, follow mode
- :mod:`app.wearer.cuffs`: the cuffs' forces and pressures
- :mod:`app.wearer.arm_angles`: the angles' closed form (elementwise, each computed when read)
- :mod:`app.wearer.poses`: ``Poses``, the kinematics and loads of some poses kept for the
  functions above to share (what ``wearer_report`` and the browser's Wearer tab pass them)
"""

from __future__ import annotations

import numpy as np

from app.design.design import Design
from app.wearer import anatomy, cuffs, moments, shoulder
from app.wearer.anatomy import RangeOfMotion, within_rom
from app.wearer.cuffs import Cuffs
from app.wearer.poses import Poses

__all__ = ["Cuffs", "Poses", "RangeOfMotion", "wearer_report", "within_rom"]


def _rounded(values: np.ndarray, decimals: int) -> list:
    return (np.round(np.asarray(values, dtype=float), decimals) + 0.0).tolist()  # floats


def _relief(unassisted: np.ndarray, assisted: np.ndarray) -> dict[str, float | None]:
    mean = float(moments.relief_pct(unassisted.mean(), assisted.mean()))
    peak = float(moments.relief_pct(unassisted.max(), assisted.max()))
    return {
        "mean_pct": None if np.isnan(mean) else round(mean, 2),
        "peak_pct": None if np.isnan(peak) else round(peak, 2),
    }


def wearer_report(
    design: Design,
    dtheta_rad,
    rom: str | RangeOfMotion | None = None,
    cuff_set: Cuffs | None = None,
    cuff_mode: str = "device",
    fitted: str = "initial",
) -> dict:
    """The wearer's side at poses ``dtheta_rad`` ((6,) or (N, 6) rad, within Table 2) as a JSON
    document, one entry per pose in each list: the wearer's angles (deg) and ``within_rom``
    against ``rom`` (see anatomy.rom_table), the moments about the shoulder centre and at the
    elbow (N*mm magnitudes) unassisted, with springs only and with the motors on, the relief
    over the poses (%), the misalignment of the shoulder centres (mm) and the cuffs' forces (N),
    pressures (kPa) and areas (mm^2) with the device supporting the arm as in ``cuff_mode``
    ('device': motors on, the default; 'springs_only'), the shoulder fitted as ``fitted``
    ('rest' or 'initial', app.wearer.shoulder). ``dtheta_rad`` may be app.wearer.poses.Poses
    (the caller's kinematics then shared)."""
    poses = Poses.of(design, dtheta_rad)  # each part computed once, shared by the sections
    table = anatomy.rom_table(rom)
    cuff_set = Cuffs() if cuff_set is None else cuff_set
    a = poses.angles
    loads = {
        "unassisted": moments.unassisted(design, poses),
        "springs_only": moments.springs_only(design, poses),
        "device": moments.device(design, poses),
    }
    mis = shoulder.misalignment(design, poses, fitted).mm
    cl = cuffs.cuff_loads(design, poses, cuff_set, mode=cuff_mode, fitted=fitted)
    up_mm, fore_mm = cuff_set.positions_mm(design)
    doc: dict = {
        "units": "deg, N*mm, N, kPa, mm, mm^2",
        "poses": len(poses),
        "elbow_flexion_deg": _rounded(a.elbow_flexion_deg, 4),
        "humeral_elevation_deg": _rounded(a.humeral_elevation_deg, 4),
        "plane_of_elevation_deg": _rounded(a.plane_of_elevation_deg, 4),
        "humeral_rotation_deg": _rounded(a.humeral_rotation_deg, 4),
        "forearm_elevation_deg": _rounded(a.forearm_elevation_deg, 4),
        "within_rom": [bool(v) for v in anatomy.within_rom(design, poses, table)],
        "rom": table.to_dict(),
    }
    for part in ("shoulder", "elbow"):
        doc[f"{part}_moment_nmm"] = {
            name: _rounded(getattr(load, f"{part}_magnitude_nmm"), 3)
            for name, load in loads.items()
        }
    doc["relief"] = {
        f"{part}_{name}": _relief(
            getattr(loads["unassisted"], f"{part}_magnitude_nmm"),
            getattr(loads[name], f"{part}_magnitude_nmm"),
        )
        for part in ("shoulder", "elbow")
        for name in ("springs_only", "device")
    }
    doc["misalignment_mm"] = _rounded(mis, 3)
    doc["shoulder_fitted"] = fitted
    doc["cuffs"] = {
        "support": cuff_mode,
        "stiffness_n_per_mm": cuff_set.stiffness_n_per_mm,
        "upper_arm_twist_nmm": _rounded(cl.upper_twist_nm * 1e3, 3),
        "thresholds_kpa": [
            {"name": t.name, "range": [t.lo_kpa, t.hi_kpa], "site": t.site, "source": t.source}
            for t in cuffs.THRESHOLDS
        ],
    }
    for cuff, pos, width, area in (
        ("upper_arm", up_mm, cuff_set.upper_arm_width_mm, cl.area_mm2[0]),
        ("forearm", fore_mm, cuff_set.forearm_width_mm, cl.area_mm2[1]),
    ):
        kpa = cl.pressure_kpa(cuff)
        doc["cuffs"][cuff] = {
            "position_mm": pos,
            "width_mm": width,
            "area_mm2": area,
            "force_n": _rounded(cl.force_n(cuff), 3),
            "pressure_kpa": _rounded(kpa, 3),
            "level": [str(v) for v in cuffs.pressure_level(kpa)],
        }
    return doc
