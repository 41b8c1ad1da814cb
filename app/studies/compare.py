"""A/B comparison of two designs at one pose and over the paper's movements (plain data).

    from app.studies.compare import compare, comparison_csv
    c = compare(design_a, design_b, dtheta_rad)     # dict: A, B, B - A and |B| - |A|
    text = comparison_csv(c)                          # the same as CSV rows

Each design is evaluated on its own (two ``evaluate`` calls); ``diff`` is B - A and
``magnitude_change`` is |B| - |A| (the size of a torque: a motor torque going from +187 to
-197 N*mm grew by 10, it did not fall by 384), with ``reversed`` where the sign flips.
"""

from __future__ import annotations

import csv
import io
import json
from typing import Any

import numpy as np

from app.core.units import N_PER_M_PER_N_PER_MM, NMM_PER_NM
from app.design.actuators import MOTOR_JOINTS, Catalogue, motor_use
from app.design.design import JOINTS, SPRING_JOINTS, Design
from app.model.evaluate import evaluate
from app.studies.movements import paper_movements
from app.studies.workspace import spring_share


def _at_pose(design: Design, dtheta_rad: np.ndarray, catalogue: Catalogue | None) -> dict:
    ev = evaluate(design, dtheta_rad)
    use = motor_use(ev.balanced, catalogue)[0]
    out: dict[str, Any] = {
        "holding_nmm": {j: float(ev.holding[0, i] * NMM_PER_NM) for i, j in enumerate(JOINTS)},
        "balanced_nmm": {j: float(ev.balanced[0, i] * NMM_PER_NM) for i, j in enumerate(JOINTS)},
        "spring_nmm": {j: float(ev.spring[0, n] * NMM_PER_NM) for n, j in enumerate(SPRING_JOINTS)},
        "motor_use_pct": {j: float(u * 100) for j, u in zip(MOTOR_JOINTS, use, strict=True)},
        "spring_share_pct": float(spring_share(ev)[0] * 100),
        "stiffness_n_per_mm": {
            j: float(k / N_PER_M_PER_N_PER_MM)
            for j, k in zip(SPRING_JOINTS, ev.stiffness, strict=True)
        },
    }
    return out


def _movement_maxima(design: Design) -> dict[str, dict[str, float]]:
    """max |balanced torque| per joint over each of Mov 1-3, N*mm."""
    out = {}
    for name, mov in paper_movements().items():
        ev = evaluate(design, mov.dtheta_rad)
        out[name] = {
            j: float(np.abs(ev.balanced[:, i]).max() * NMM_PER_NM) for i, j in enumerate(JOINTS)
        }
    return out


def _diff(a: Any, b: Any) -> Any:
    if isinstance(a, dict):
        return {k: _diff(a[k], b[k]) for k in a}
    return b - a


def _magnitude_change(a: Any, b: Any) -> Any:
    """|B| - |A| for every number of two like-shaped dicts."""
    if isinstance(a, dict):
        return {k: _magnitude_change(a[k], b[k]) for k in a}
    return abs(b) - abs(a)


def _reversed(a: Any, b: Any) -> Any:
    """True where A and B have opposite signs (a torque that changed direction)."""
    if isinstance(a, dict):
        return {k: _reversed(a[k], b[k]) for k in a}
    return bool(a * b < 0)


def _sides(a: dict, b: dict) -> dict[str, Any]:
    return {"A": a, "B": b, "diff": _diff(a, b), "magnitude_change": _magnitude_change(a, b),
            "reversed": _reversed(a, b)}  # fmt: skip


def compare(
    design_a: Design,
    design_b: Design,
    dtheta_rad: np.ndarray,
    catalogue: Catalogue | None = None,
    movements: bool = True,
) -> dict[str, Any]:
    """Both designs at the pose ``dtheta_rad`` ((6,) increments, rad) and, with ``movements``,
    their peak motor torques over Mov 1-3; for every number ``diff`` is B - A,
    ``magnitude_change`` |B| - |A| and ``reversed`` whether the sign flipped."""
    dtheta = np.asarray(dtheta_rad, dtype=float).reshape(6)
    a = _at_pose(design_a, dtheta, catalogue)
    b = _at_pose(design_b, dtheta, catalogue)
    out: dict[str, Any] = {
        "pose_deg": [float(v) for v in np.degrees(dtheta)],
        "design_A": design_a.to_dict(),
        "design_B": design_b.to_dict(),
        "at_pose": _sides(a, b),
    }
    if movements:
        ma, mb = _movement_maxima(design_a), _movement_maxima(design_b)
        out["movement_max_balanced_nmm"] = _sides(ma, mb)
    changed = {
        k: (v, out["design_B"][k]) for k, v in out["design_A"].items() if out["design_B"][k] != v
    }
    out["changed_keys"] = {k: {"A": va, "B": vb} for k, (va, vb) in changed.items()}
    return out


def comparison_json(c: dict[str, Any]) -> str:
    return json.dumps(c, indent=2) + "\n"


def comparison_csv(c: dict[str, Any]) -> str:
    """One row per compared number: section, quantity, joint, A, B, B - A, |B| - |A| and
    whether the sign flipped (1: reversed)."""
    rows = [["section", "quantity", "joint", "A", "B", "B_minus_A", "absB_minus_absA", "reversed"]]

    def cells(a: float, b: float) -> list[str]:
        return [
            f"{a:.6f}",
            f"{b:.6f}",
            f"{b - a:.6f}",
            f"{abs(b) - abs(a):.6f}",
            str(int(a * b < 0)),
        ]

    def walk(section: str, a: dict, b: dict) -> None:
        for q, va in a.items():
            if isinstance(va, dict):
                for j, x in va.items():
                    rows.append([section, q, j, *cells(x, b[q][j])])
            else:
                rows.append([section, q, "", *cells(va, b[q])])

    p = c["at_pose"]
    walk("pose " + " ".join(f"{v:g}" for v in c["pose_deg"]) + " deg", p["A"], p["B"])
    if "movement_max_balanced_nmm" in c:
        m = c["movement_max_balanced_nmm"]
        for name in m["A"]:
            walk(f"{name} max", {"balanced_nmm": m["A"][name]}, {"balanced_nmm": m["B"][name]})
    for k, v in c["changed_keys"].items():
        rows.append(["design", k, "", str(v["A"]), str(v["B"]), "", "", ""])
    out = io.StringIO()  # csv quotes a cell with a comma (a list of angles in changed_keys)
    csv.writer(out, lineterminator="\n").writerows(rows)
    return out.getvalue()
