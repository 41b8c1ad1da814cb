"""The report's wearer block over the paper's movements: the moments the wearer's
muscles supply about the shoulder centre and at the elbow without the device, with the springs
only and with the motors on, the relief, the shoulder misalignment, the cuffs' peak pressures
against the published thresholds, and the range-of-motion check (N*mm, %, mm, N, kPa).

The movements are checked, not altered: a movement that leaves the wearer's range is said so
and evaluated as given. The numbers are app.wearer.wearer_report's, one call over the poses of
all the movements, sliced per movement.
"""

from __future__ import annotations

import textwrap
from typing import Any

import numpy as np

from app.design.design import Design
from app.studies.movements import Movement, paper_movements
from app.wearer import anatomy, moments, wearer_report
from app.wearer.poses import Poses

CASES = ("unassisted", "springs_only", "device")
PARTS = ("shoulder", "elbow")
CUFF_SUPPORT = ("springs_only", "device")


def _pct(value: float | np.ndarray) -> float | None:  # a float, or a 0-d array
    return None if np.isnan(value) else round(float(value), 2)


def _loads(doc: dict, rows: slice) -> dict[str, Any]:
    """Mean and peak magnitudes (N*mm) per part and case over ``rows`` of a wearer_report
    document, and the relief (%) of the mean and of the peak against the unassisted."""
    out: dict[str, Any] = {}
    for part in PARTS:
        m = {c: np.asarray(doc[f"{part}_moment_nmm"][c])[rows] for c in CASES}
        out[f"{part}_moment_nmm"] = {
            c: {"mean": round(float(v.mean()), 1), "peak": round(float(v.max()), 1)}
            for c, v in m.items()
        }
        out[f"{part}_relief_pct"] = {
            c: {
                "mean": _pct(moments.relief_pct(m["unassisted"].mean(), m[c].mean())),
                "peak": _pct(moments.relief_pct(m["unassisted"].max(), m[c].max())),
            }
            for c in CASES[1:]
        }
    return out


def _mean_max(x: np.ndarray) -> dict[str, float]:
    return {"mean": round(float(x.mean()), 2), "max": round(float(x.max()), 2)}


def _cuffs(doc: dict) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for cuff in ("upper_arm", "forearm"):
        c = doc["cuffs"][cuff]
        kpa = np.asarray(c["pressure_kpa"])
        i = int(np.argmax(kpa))
        out[cuff] = {
            "peak_pressure_kpa": round(float(kpa[i]), 2),
            "peak_force_n": round(float(max(c["force_n"])), 2),
            "area_mm2": c["area_mm2"],
            "level": c["level"][i],
        }
    return out


# samples per movement of the default Mov 1-3 in the elastic reading: each pose is an
# equilibrium to find (about 3 ms a pose); the means and peaks of these smooth movements are
# the same to a tenth of a percent as at the movements' 1001 samples
ELASTIC_SAMPLES = 101


def wearer_block(
    design: Design,
    movements: dict[str, Movement] | None = None,
    rom: str | anatomy.RangeOfMotion | None = None,
    coupling: str = "elastic",
) -> dict[str, Any]:
    """The wearer's side over ``movements`` (default Mov 1-3; ELASTIC_SAMPLES poses each in the
    elastic reading), per movement and overall (all their poses together): moments, relief,
    misalignment, cuffs, range of motion, read as ``coupling`` (app.wearer.wearer_report)."""
    if movements is None:
        movements = paper_movements(ELASTIC_SAMPLES) if coupling == "elastic" else paper_movements()
    table = anatomy.rom_table(rom)
    names = list(movements)
    dtheta = np.vstack([movements[n].dtheta_rad for n in names])
    bounds = np.cumsum([0] + [len(movements[n].dtheta_rad) for n in names])
    rows = {
        n: slice(int(a), int(b)) for n, a, b in zip(names, bounds[:-1], bounds[1:], strict=True)
    }
    poses = Poses(design, dtheta)  # the kinematics and loads once, for both cuff modes
    docs = {
        mode: wearer_report(design, poses, table, cuff_mode=mode, coupling=coupling)
        for mode in CUFF_SUPPORT
    }
    doc = docs["device"]
    inside = np.asarray(doc["within_rom"])
    mis = np.asarray(doc["misalignment_mm"])
    per_movement = {}
    for n, r in rows.items():
        per_movement[n] = _loads(doc, r) | {
            "poses": r.stop - r.start,
            "outside_rom": int((~inside[r]).sum()),
            "misalignment_mm": _mean_max(mis[r]),
        }
    return {
        "units": {"moment": "N*mm", "relief": "%", "misalignment": "mm", "pressure": "kPa"},
        "coupling": coupling,
        "samples_per_movement": {n: r.stop - r.start for n, r in rows.items()},
        "movements": per_movement,
        "overall": _loads(doc, slice(None)),
        "misalignment_mm": _mean_max(mis) | {"fitted": doc["shoulder_fitted"]},
        "cuffs": {
            "support": {mode: _cuffs(d) for mode, d in docs.items()},
            "stiffness_n_per_mm": doc["cuffs"]["stiffness_n_per_mm"],
            "thresholds_kpa": doc["cuffs"]["thresholds_kpa"],
        },
        "rom": {
            "table": table.name,
            "source": table.source,
            "elbow_flexion_deg": list(table.elbow_flexion_deg),
            "checked": list(anatomy.ROM_CHECKS),
            "poses": int(len(inside)),
            "outside": int((~inside).sum()),
            "within_rom": bool(inside.all()),
            "elbow_flexion_range_deg": [
                round(float(min(doc["elbow_flexion_deg"])), 2),
                round(float(max(doc["elbow_flexion_deg"])), 2),
            ],
            "humeral_elevation_range_deg": [
                round(float(min(doc["humeral_elevation_deg"])), 2),
                round(float(max(doc["humeral_elevation_deg"])), 2),
            ],
            "note": anatomy.rom_note(design, dtheta, table, inside=inside, what="pose"),
        },
    }


def reading_words(coupling: str) -> str:
    """Which reading of the worn device a block is, in plain words (``coupling``: "elastic" or
    "rigid", app.wearer.wearer_report)."""
    if coupling == "elastic":
        return "the device at rest against the arm through elastic cuffs"
    return "the device and the arm as one rigid body, aligned at the shoulder"


def format_wearer(block: dict[str, Any]) -> list[str]:
    """Plain-text lines of :func:`wearer_block`."""
    rom = block["rom"]
    lo, hi = rom["elbow_flexion_deg"]
    el, eh = rom["elbow_flexion_range_deg"]
    hl, hh = rom["humeral_elevation_range_deg"]
    names = list(block["movements"])
    over = "Mov 1-3" if names == ["mov1", "mov2", "mov3"] else ", ".join(names)
    reading = reading_words(block.get("coupling", "rigid"))
    lines = ["", f"The wearer's side over {over} ({reading}):"]
    if rom["within_rom"]:
        lines += _para(
            f"Every pose is one a wearer can take ({rom['table']} range of motion: elbow flexion "
            f"{lo:g}-{hi:g} deg, humeral elevation within the shoulder's range); the movements "
            f"span elbow flexion {el:.0f}-{eh:.0f} deg and humeral elevation {hl:.0f}-{hh:.0f} deg."
        )
    else:
        by = ", ".join(
            f"{n} {m['outside_rom']}" for n, m in block["movements"].items() if m["outside_rom"]
        )
        lines += _para(
            f"Range of motion: {rom['note']}. Per movement: {by}. The movements are evaluated "
            "as the paper gives them."
        )
    for part, what in (("shoulder", "about the shoulder centre"), ("elbow", "at the elbow")):
        lines += _para(
            f"Moment the wearer's muscles supply {what}, N*mm, mean over each movement "
            "(relief: the share taken off the unassisted wearer):"
        )
        lines.append(
            f"    {'movement':<10}{'unassisted':>11}{'springs only':>14}{'relief':>8}"
            f"{'motors on':>11}{'relief':>8}"
        )
        total = "Mov 1-3" if over == "Mov 1-3" else "all"
        for name, m in [*block["movements"].items(), (total, block["overall"])]:
            mm, rel = m[f"{part}_moment_nmm"], m[f"{part}_relief_pct"]
            lines.append(
                f"    {name:<10}{mm['unassisted']['mean']:11.0f}{mm['springs_only']['mean']:14.0f}"
                f"{_pct_text(rel['springs_only']['mean']):>8}{mm['device']['mean']:11.0f}"
                f"{_pct_text(rel['device']['mean']):>8}"
            )
    o = block["overall"]
    so = o["shoulder_relief_pct"]["springs_only"]
    peak = o["shoulder_moment_nmm"]
    lines += _para(
        f"In plain words: with the motors off, the springs alone {_share(so['mean'])} the "
        f"shoulder moment over {over} on average; the largest moment left to the wearer is "
        f"{peak['springs_only']['peak']:.0f} N*mm against {peak['unassisted']['peak']:.0f} N*mm "
        f"without the device ({_change(so['peak'])}). "
        + (
            "With the motors on (each delivering the model's balanced torque) the wearer still "
            f"supplies {peak['device']['mean']:.0f} N*mm on average: what does not reach the arm "
            "through the cuffs as the model assumes (R0 and R1 have no motor, the cuffs stretch, "
            "the shoulder centres do not meet)."
            if block.get("coupling") == "elastic"
            else "With the motors on (no torque limit) the device holds the arm and the wearer "
            "supplies nothing statically."
        )
    )
    mis = block["misalignment_mm"]
    where = (
        "where the device rests (motors on)"
        if block.get("coupling") == "elastic"
        else "where R0 and R1 put it"
    )
    lines += _para(
        "Shoulder misalignment (the wearer's glenohumeral centre, which rises with the arm's "
        f"elevation, against the device's S {where}, fitted at the {mis['fitted']} pose): mean "
        f"{mis['mean']:.1f} mm, largest {mis['max']:.1f} mm."
    )
    for mode, label in (("device", "motors on"), ("springs_only", "springs only")):
        c = block["cuffs"]["support"][mode]
        u, f = c["upper_arm"], c["forearm"]
        lines += _para(
            f"Peak cuff pressure ({label}): upper arm {u['peak_pressure_kpa']:.1f} kPa "
            f"({u['peak_force_n']:.0f} N on {u['area_mm2']:.0f} mm^2, {u['level']}), forearm "
            f"{f['peak_pressure_kpa']:.1f} kPa ({f['peak_force_n']:.0f} N on "
            f"{f['area_mm2']:.0f} mm^2, {f['level']})."
        )
    th = {t["name"]: t for t in block["cuffs"]["thresholds_kpa"]}
    d, p = th["discomfort"], th["pain"]
    lines += _para(
        f"Thresholds: discomfort from {d['range'][0]:g} kPa, pain from {p['range'][0]:g} kPa "
        f"({d['site']}, {d['source']}; none is published for the upper arm)."
    )
    return lines


def _para(text: str) -> list[str]:
    """A paragraph of the block, wrapped to 100 columns under a two-space indent."""
    return textwrap.wrap(text, 100, initial_indent="  ", subsequent_indent="    ")


def _share(v: float | None) -> str:
    """'take 24% off' or 'add 12% to' a moment, from a relief in %."""
    if v is None:
        return "change nothing measurable in"
    return f"take {v:.0f}% off" if v >= 0 else f"add {-v:.0f}% to"


def _change(v: float | None) -> str:
    if v is None:
        return "-"
    return f"{v:.0f}% less" if v >= 0 else f"{-v:.0f}% more"


def _pct_text(v: float | None) -> str:
    return "-" if v is None else f"{v:.0f}%"


MUSCLE_CASES = (("unassisted", "alone"), ("springs_only", "springs"), ("motors_on", "motors"))


def muscle_groups(doc: dict) -> dict[str, dict[str, float]]:
    """Per case and group, the share of the group's force at full activation that it uses,
    sum a F / sum F (0-1), from one pose's ``muscles`` object (app.wearer.muscles.muscles_doc)."""
    out: dict[str, dict[str, float]] = {}
    for case, _ in MUSCLE_CASES:
        used: dict[str, float] = {}
        avail: dict[str, float] = {}
        for e in doc["muscles"]:
            used[e["group"]] = used.get(e["group"], 0.0) + e["activation"][case] * e["force_n"]
            avail[e["group"]] = avail.get(e["group"], 0.0) + e["force_n"]
        out[case] = {g: used[g] / avail[g] if avail[g] > 0 else 0.0 for g in used}
    return out


def format_muscles(docs: list[dict], groups: tuple[str, ...], absent: dict[str, str]) -> list[str]:
    """Plain-text lines of the muscles over poses (``docs``: one ``muscles`` object per pose):
    the mean activation per group (%) for the three cases and the relief with the springs
    only (-: the group does next to nothing alone, under 0.5%), the poses the muscles cannot
    hold, the glenohumeral reaction and the glenoid's check."""
    per = [muscle_groups(d) for d in docs]
    model = docs[0]["model"]
    n = len(docs)
    lines = [
        f"muscles ({model['name']}, {model['package']} {model['version']}; static optimisation, "
        f"{n} pose{'s' if n > 1 else ''}); model activation, not EMG:",
        f"    {'group':<26}{'alone':>8}{'springs':>9}{'motors':>8}{'relief springs':>16}",
    ]
    for g in groups:
        if g in absent:
            lines.append(f"    {g:<26}  {absent[g]}")
            continue
        mean = {c: float(np.mean([p[c][g] for p in per])) for c, _ in MUSCLE_CASES}
        alone = mean["unassisted"]
        rel = 100.0 * (1.0 - mean["springs_only"] / alone) if alone >= 0.005 else None
        lines.append(
            f"    {g:<26}{100 * mean['unassisted']:7.1f}%{100 * mean['springs_only']:8.1f}%"
            f"{100 * mean['motors_on']:7.1f}%{_pct_text(rel):>16}"
        )
    for case, label in MUSCLE_CASES:
        bad = sum(not d["feasible"][case] for d in docs)
        out = sum(not d["glenoid"][case]["inside"] for d in docs)
        jrf = [float(np.linalg.norm(d["joint_reaction_n"][case])) for d in docs]
        lines.append(
            f"  {label}: glenohumeral force {np.mean(jrf):.0f} N mean, {max(jrf):.0f} N largest; "
            f"outside the glenoid's cone at {out} of {n}"
            + (f"; the muscles cannot hold {bad} of {n} poses" if bad else "")
        )
    return lines
