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
- :mod:`app.wearer.coupled`: the worn device as one system, its joints at rest against the
  wearer's arm through elastic cuffs (the default reading of ``wearer_report``)
"""

from __future__ import annotations

import numpy as np

from app.core.errors import InputError
from app.design.design import Design
from app.wearer import anatomy, coupled, cuffs, moments, shoulder
from app.wearer.anatomy import RangeOfMotion, within_rom
from app.wearer.cuffs import Cuffs
from app.wearer.poses import Poses

__all__ = ["Cuffs", "Poses", "RangeOfMotion", "task_relief_of", "wearer_report", "within_rom"]


def _rounded(values: np.ndarray, decimals: int) -> list:
    return (np.round(np.asarray(values, dtype=float), decimals) + 0.0).tolist()  # floats


def _relief(unassisted: np.ndarray, assisted: np.ndarray) -> dict[str, float | None]:
    mean = float(moments.relief_pct(unassisted.mean(), assisted.mean()))
    peak = float(moments.relief_pct(unassisted.max(), assisted.max()))
    return {
        "mean_pct": None if np.isnan(mean) else round(mean, 2),
        "peak_pct": None if np.isnan(peak) else round(peak, 2),
    }


def task_relief_of(doc: dict, rows: slice) -> dict[str, dict[str, float | None]]:
    """The ``relief`` section of a :func:`wearer_report` document over its poses ``rows``."""
    return {
        f"{part}_{name}": _relief(
            np.asarray(doc[f"{part}_moment_nmm"]["unassisted"])[rows],
            np.asarray(doc[f"{part}_moment_nmm"][name])[rows],
        )
        for part in ("shoulder", "elbow")
        for name in ("springs_only", "device")
    }


def wearer_report(
    design: Design,
    dtheta_rad,
    rom: str | RangeOfMotion | None = None,
    cuff_set: Cuffs | None = None,
    cuff_mode: str = "device",
    fitted: str = "initial",
    coupling: str = "elastic",
) -> dict:
    """The wearer's side at poses ``dtheta_rad`` ((6,) or (N, 6) rad, within Table 2) as a JSON
    document, one entry per pose in each list: the wearer's angles (deg) and ``within_rom``
    against ``rom`` (see anatomy.rom_table), the moments about the shoulder centre and at the
    elbow (N*mm magnitudes) unassisted, with springs only and with the motors on, the relief
    over the poses (%), the misalignment of the shoulder centres (mm) and the cuffs' forces (N),
    pressures (kPa) and areas (mm^2) with the device supporting the arm as in ``cuff_mode``
    ('device': motors on, the default; 'springs_only'), the shoulder fitted as ``fitted``
    ('rest' or 'initial', app.wearer.shoulder). ``dtheta_rad`` may be app.wearer.poses.Poses
    (the caller's kinematics then shared).

    ``coupling``: 'elastic' (the default): the worn device as one system, its joints at rest
    against the wearer's arm through the elastic cuffs (app.wearer.coupled; the document then
    also holds ``equilibrium``, per case and pose); 'rigid': the device and the arm moved as
    one rigid body, the device's joint torques mapped to the wearer's joints
    (app.wearer.moments) and the cuffs' forces from the arm's statics (app.wearer.cuffs)."""
    if coupling not in coupled.COUPLINGS:
        raise InputError(
            "coupling", coupling, f"one of {', '.join(repr(c) for c in coupled.COUPLINGS)}"
        )
    poses = Poses.of(design, dtheta_rad)  # each part computed once, shared by the sections
    table = anatomy.rom_table(rom)
    cuff_set = Cuffs() if cuff_set is None else cuff_set
    a = poses.angles
    if coupling == "rigid":
        loads = {
            "unassisted": moments.unassisted(design, poses),
            "springs_only": moments.springs_only(design, poses),
            "device": moments.device(design, poses),
        }
        mis = shoulder.misalignment(design, poses, fitted).mm
        cl = cuffs.cuff_loads(design, poses, cuff_set, mode=cuff_mode, fitted=fitted)
        forces = {"upper_arm": cl.force_n("upper_arm"), "forearm": cl.force_n("forearm")}
        twist = cl.upper_twist_nm
    else:
        eqs = {m: _equilibrium(design, poses, m, cuff_set, fitted) for m in ("off", "on")}
        alone = poses.once(f"alone {fitted}", lambda: coupled.unassisted(design, poses.dtheta,
                                                                        fitted))  # fmt: skip
        loads = {
            "unassisted": moments.WearerLoad(*alone),
            "springs_only": moments.WearerLoad(eqs["off"].shoulder_nm, eqs["off"].elbow_nm),
            "device": moments.WearerLoad(eqs["on"].shoulder_nm, eqs["on"].elbow_nm),
        }
        shown = eqs["on" if cuff_mode == "device" else "off"]
        mis = shown.misalignment_mm
        f = np.linalg.norm(shown.cuff_force_n, axis=2)
        forces = {"upper_arm": f[:, 0], "forearm": f[:, 1]}
        u4 = poses.kinematics.elbow - poses.kinematics.S
        u4 = u4 / np.linalg.norm(u4, axis=1, keepdims=True)
        twist = np.einsum("ni,ni->n", shown.cuff_couple_nm[:, 0], u4)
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
        "coupling": coupling,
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
        "upper_arm_twist_nmm": _rounded(twist * 1e3, 3),
        "thresholds_kpa": [
            {"name": t.name, "range": [t.lo_kpa, t.hi_kpa], "site": t.site, "source": t.source}
            for t in cuffs.THRESHOLDS
        ],
    }
    up_mm, fore_mm = cuff_set.positions_mm(design)
    areas = cuff_set.areas_mm2()
    for cuff, pos, width, area in (
        ("upper_arm", up_mm, cuff_set.upper_arm_width_mm, areas[0]),
        ("forearm", fore_mm, cuff_set.forearm_width_mm, areas[1]),
    ):
        kpa = forces[cuff] / area * 1e3  # N/mm^2 = MPa; x 1000 = kPa
        doc["cuffs"][cuff] = {
            "position_mm": pos,
            "width_mm": width,
            "area_mm2": area,
            "force_n": _rounded(forces[cuff], 3),
            "pressure_kpa": _rounded(kpa, 3),
            "level": [str(v) for v in cuffs.pressure_level(kpa)],
        }
    if coupling == "elastic":
        doc["equilibrium"] = _equilibrium_doc(eqs, alone, cuff_set)
    return doc


def _equilibrium(design: Design, poses: Poses, motors: str, cuff_set: Cuffs, fitted: str):
    """coupled.equilibrium at the poses, kept with them (a report asks for it twice)."""
    return poses.once(
        f"equilibrium {motors} {fitted} {cuff_set!r}",
        lambda: coupled.equilibrium(design, poses.dtheta, motors, cuff_set, fitted),
    )


def _equilibrium_doc(eqs: dict, alone: tuple, cuff_set: Cuffs) -> dict:
    """Per case (unassisted, springs_only, motors_on) and pose: what anyone needs to check the
    balance at each joint. Units in the keys; vectors in the world frame (x forward, y left,
    z up); forces are the cuffs' on the device (on the arm: the opposite)."""

    def case(eq) -> dict:
        kpa = eq.pressure_kpa(cuff_set)
        return {
            "dtheta_deg": _rounded(np.degrees(eq.dtheta), 4),
            "at_stop": eq.at_stop.tolist(),
            "stop_torque_nmm": _rounded(eq.stop_torque_nm * 1e3, 3),
            "misalignment_mm": _rounded(eq.misalignment_mm, 3),
            "cuffs": {
                name: {
                    "force_on_device_n": _rounded(eq.cuff_force_n[:, i], 4),
                    "couple_on_device_nmm": _rounded(eq.cuff_couple_nm[:, i] * 1e3, 3),
                    "point_mm": _rounded(eq.cuff_point_m[:, i] * 1e3, 4),
                    "pressure_kpa": _rounded(kpa[:, i], 3),
                }
                for i, name in enumerate(("upper_arm", "forearm"))
            },
            "shoulder_moment_nmm": _rounded(eq.shoulder_nm * 1e3, 3),
            "elbow_moment_nmm": _rounded(eq.elbow_nm * 1e3, 3),
            "residual_nmm": _rounded(eq.residual_nm * 1e3, 6),
            "stops": eq.stops(),
        }

    off, on = eqs["off"], eqs["on"]
    return {
        "motors": {
            "springs_only": "off: every joint passive, the springs alone",
            "motors_on": "on: each motor at R2..R5 delivers the model's balanced torque at the "
            "posture, constant while the device settles; R0 and R1 passive",
        },
        "passive": {
            "springs_only": ["R0", "R1", "R2", "R3", "R4", "R5"],
            "motors_on": ["R0", "R1"],
        },
        "dtheta_wearer_deg": _rounded(np.degrees(off.dtheta_wearer), 4),
        "wearer_centre_mm": _rounded(off.centre_m * 1e3, 4),
        "unassisted": {
            "shoulder_moment_nmm": _rounded(alone[0] * 1e3, 3),
            "elbow_moment_nmm": _rounded(alone[1] * 1e3, 3),
        },
        "springs_only": case(off),
        "motors_on": case(on),
    }
