"""Issue 25's targets (item 4): the wearer-optimised design from the shipped catalogue beside
the paper's design, both from one run. A script, not a timed test.

Prints, with the machine first:
1. per library task (app.io.tasks): the bound (app.studies.wearer_bound, the rigid reading on
   well-conditioned poses: any torque at the sprung joints; and with a spring added at R2 or
   R3), and each design's springs-only relief in that reading, as a share of the bound
   (target >= 80%), beside its relief at the worn device's equilibrium. Designs: the paper's;
   the one wearer design optimised over the whole library (each task 1/9 of the time); and
   each task's own (``optimize-springs --for wearer --task NAME``);
2. over the wearable workspace sample (``--poses``, seed 0) at equilibrium, springs only: the
   mean relief (target >= 20%), the share of poses worse than with no device (target <= 15%),
   the share with both cuffs below 13.7 kPa (target >= 95%), for the paper's design, the
   library design and a design optimised over the workspace sample itself; and the bound there;
3. the paper's figures with the paper's design (max |M1b|, |M2|, |M3|, |M4b|, |M5b| over
   Mov 1-3, N*mm, to 0.1).
Each target line says met or not; a target not met says what bounds it.

Run: .venv/bin/python benchmarks/bench_wearer_targets.py [--poses 300] [--json F]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from app.design.design import Design
from app.io.report import PAPER_MAXIMA_NMM, evaluate_movements, paper_figures
from app.io.tasks import library
from app.model.evaluate import evaluate
from app.studies import wearer_bound
from app.studies.wearer_design import optimise_for_wearer
from app.studies.wearer_objectives import wearer_objectives
from app.studies.workspace import sample_wearable_increments
from app.wearer.cuffs import Cuffs
from app.wearer.tasks import posture_increments

PAPER_RTOL = 0.01  # the paper rounds its figures; agreement within 1% of each (tests/test_model)
SHARE_OF_BOUND = 0.80
MEAN_RELIEF = 20.0
MAX_WORSE = 0.15
MIN_BELOW = 0.95


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if "model name" in line)
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f} (shared machine)"


def _cuffs(c: Cuffs) -> str:
    if c.upper_arm_mm is None and c.forearm_mm is None:
        return "at their default places (0.5 l4, 0.6 l5)"
    return f"upper arm {c.upper_arm_mm} mm from S, forearm {c.forearm_mm} mm from the elbow"


def _row(design: Design, cuffs: Cuffs, dth, shares) -> dict:
    b = wearer_bound.shoulder_bound(design, dth, "R4")
    rows = b.trusted if b.trusted.any() else np.ones(len(dth), bool)
    bound = b.relief_pct(shares, rows)
    rigid = b.design_relief_pct(shares, rows)
    eq = wearer_objectives(design, dth, shares, cuffs)
    return {"bound": bound, "rigid": rigid, "share": rigid / bound, "eq": eq.mean_relief_pct}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=300, help="workspace sample size (300)")
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args()
    t_start = time.perf_counter()
    print(f"machine: {machine()}")
    paper = Design()
    tasks = {}
    for name, t in library(paper).items():
        dth = posture_increments(paper, t.postures)
        tasks[name] = (dth, np.array([q.share for q in t.postures]))
    mix = np.concatenate([d for d, _ in tasks.values()])
    mix_w = np.concatenate([w / len(tasks) for _, w in tasks.values()])
    lib = optimise_for_wearer(paper, mix, mix_w)
    print(
        f"library design (every task 1/9 of the time): {lib.chosen.label}, cuffs "
        f"{_cuffs(lib.chosen.cuffs)}"
    )
    out: dict = {"machine": machine(), "tasks": {}, "workspace": {}}

    print(
        "\n1. Per task, springs only: bound (%) and relief in its reading (% of the bound), "
        "relief at equilibrium (%)"
    )
    print("(bound, +R2, +R3: the task design's; each design's share is of its own bound, which")
    print(" moves with the device's masses: the parts' own weight is in the torques)")
    print(
        f"{'task':<14}{'bound':>7}{'+R2':>7}{'+R3':>7} | {'paper':>16} | {'library design':>16}"
        f" | {'task design':>16} | target >= 80% of the bound"
    )
    for name, (dth, w) in tasks.items():
        own = optimise_for_wearer(paper, dth, w)
        cells = {
            "paper": _row(paper, Cuffs(), dth, w),
            "library": _row(lib.design, lib.chosen.cuffs, dth, w),
            "task": _row(own.design, own.chosen.cuffs, dth, w),
        }
        added = {k: wearer_bound.shoulder_bound(own.design, dth, k) for k in ("R4+R2", "R4+R3")}
        trusted = added["R4+R2"].trusted
        rows = trusted if trusted.any() else np.ones(len(dth), bool)
        plus = {k: b.relief_pct(w, rows) for k, b in added.items()}

        def cell(c: dict) -> str:
            return f"{c['share']:5.0%} eq {c['eq']:6.1f}"

        met = "met" if cells["task"]["share"] >= SHARE_OF_BOUND else "NOT met"
        print(
            f"{name:<14}{cells['task']['bound']:7.1f}{plus['R4+R2']:7.1f}{plus['R4+R3']:7.1f}"
            f" | {cell(cells['paper']):>16} | {cell(cells['library']):>16} | "
            f"{cell(cells['task']):>16} | task design {met}"
        )
        out["tasks"][name] = {**cells, "bound_added_pct": plus}

    print(
        f"\n2. Wearable workspace sample ({args.poses} poses, seed 0), at equilibrium, springs only"
    )
    ws = sample_wearable_increments(paper, args.poses, seed=0)
    ws_w = np.full(len(ws), 1.0 / len(ws))
    t0 = time.perf_counter()
    wsd = optimise_for_wearer(paper, ws, ws_w)
    t_ws = time.perf_counter() - t0
    b = wearer_bound.shoulder_bound(wsd.design, ws, "R4")
    good = b.trusted
    print(
        f"  bound on the {good.mean():.0%} well-conditioned poses (rigid reading): "
        f"{b.relief_pct(rows=good):.1f}% (R2 added "
        f"{wearer_bound.shoulder_bound(wsd.design, ws, 'R4+R2').relief_pct(rows=good):.1f}%, "
        f"R3 added "
        f"{wearer_bound.shoulder_bound(wsd.design, ws, 'R4+R3').relief_pct(rows=good):.1f}%)"
    )
    print(
        f"  {'design':<22}{'mean relief':>12}{'worse':>8}{'cuffs<13.7':>12}{'motor peak':>12}"
        f"{'rigid, good':>13}"
    )
    for label, d, c in (
        ("paper", paper, Cuffs()),
        ("library design", lib.design, lib.chosen.cuffs),
        ("workspace design", wsd.design, wsd.chosen.cuffs),
    ):
        o = wearer_objectives(d, ws, ws_w, c)
        rigid = wearer_bound.shoulder_bound(d, ws, "R4").design_relief_pct(rows=good)
        print(
            f"  {label:<22}{o.mean_relief_pct:11.1f}%{o.share_worse:8.0%}"
            f"{o.share_below_discomfort:12.0%}{o.motor_peak_nmm:9.1f} N*mm{rigid:11.1f}%"
        )
        out["workspace"][label] = {**o.to_dict(), "rigid_relief_good_pct": rigid}
    o = wsd.chosen.objectives
    print(
        f"  (workspace design: {wsd.chosen.label}, cuffs {_cuffs(wsd.chosen.cuffs)}; "
        f"optimised in {t_ws:.0f} s)"
    )
    for what, ok, target in (
        ("mean relief", o.mean_relief_pct >= MEAN_RELIEF, ">= 20%"),
        ("worse than no device", o.share_worse <= MAX_WORSE, "<= 15% of poses"),
        ("cuffs below 13.7 kPa", o.share_below_discomfort >= MIN_BELOW, ">= 95% of poses"),
    ):
        print(f"  target {what} {target}: {'met' if ok else 'NOT met'}")
    law = wearer_bound.law_bound(wsd.design, ws, good)
    print(f"  the best torque law in th4 alone (rigid reading, well-conditioned poses): {law:.1f}%")
    out["workspace"]["bounds_good_pct"] = {"per_pose": b.relief_pct(rows=good), "law_th4": law}
    rates = evaluate(paper, np.zeros((1, 6))).stiffness / 1e3  # N/mm
    weak = paper.replace(k1=rates[0] * 0.01, k4=rates[1] * 0.01, k5=rates[2] * 0.01)
    ow = wearer_objectives(weak, ws, ws_w)
    print(
        f"  the paper's device with its springs at 1% of their rates: mean relief "
        f"{ow.mean_relief_pct:.1f}%, worse in {ow.share_worse:.0%} of poses (the passive "
        "device's own weight)"
    )
    out["workspace"]["springs_at_1pct"] = ow.to_dict()
    if o.mean_relief_pct < MEAN_RELIEF or o.share_worse > MAX_WORSE:
        print(
            "  why not: the bound does not forbid it (the rigid reading's per-pose ideal "
            f"{b.relief_pct(rows=good):.1f}% and the best law in th4 {law:.1f}% are above "
            "20%, on the well-conditioned poses only). The gap is the equilibrium's: with "
            "the motors off every joint is passive, the device's own weight at R2, R3 (no "
            "spring) and at R0, R1 reaches the wearer through the cuffs, and joints rest on "
            "their Table 2 stops (the springs-only table of app.wearer.coupled.stops); "
            "this optimiser varies the springs and the cuffs' places, not those"
        )

    print("\n3. The paper's figures, the paper's design, max over Mov 1-3 (N*mm)")
    got = paper_figures(evaluate_movements(paper))  # the report's route (Sect. 4.3's five)
    for k, v in PAPER_MAXIMA_NMM.items():
        ok = abs(got[k] - v) <= PAPER_RTOL * v
        print(
            f"  {k}: {got[k]:.1f} (the paper prints {v:g}; within {PAPER_RTOL:.0%}) "
            f"{'reproduced' if ok else 'NOT reproduced'}"
        )
    out["paper_figures_nmm"] = {k: round(float(v), 2) for k, v in got.items()}
    print(f"\ntotal {time.perf_counter() - t_start:.0f} s")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2, default=float)


if __name__ == "__main__":
    main()
