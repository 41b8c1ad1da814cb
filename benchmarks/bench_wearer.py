"""Benchmark of the wearer layer where users wait (issue 21). A script, not a timed test.

Prints, in one run, with the machine (CPU, cores, load) first:
1. poses/s of ``app.wearer.anatomy`` at 1,000,000 rows: ``within_rom_blocks`` (what
   ``torques --trajectory`` runs for its range-of-motion note), ``within_rom`` on the whole batch
   and ``angles`` with all seven fields read, beside the previous implementation (a copy of its
   functions kept below as the "before" route: three (N, 3, 3) stacks, two batched matmuls,
   seven outputs for every check), fresh random poses within Table 2 each repetition, the two
   routes taking turns; and how many poses the two routes flag differently;
2. the Wearer tab's worker: the wall time per pose of the function it calls
   (``WearerPanel._compute``: the wearer's report, the scene's places), before and after, each in
   a child process (the before route is the package as it was at commit ``BEFORE_COMMIT``,
   taken from git into a temporary folder; skipped without git), on the same poses;
3. with ``--command``: ``python -m app torques --trajectory F --out G`` on a 1,000,000-row
   trajectory (with time) before and after, the same way (children, the old package from git);
4. with ``--events N`` (N > 0): the browser app's slider events (``PrototypeApp.apply`` of a
   joint change, one every 10 ms, no browser connected), median and p95, with the Wearer
   tab's worker at its ``MIN_INTERVAL_S`` and with the worker held back (the interval set to
   hours for that round), rounds taking turns: what the throttle costs the events.

The machine is shared: the best of ``--repeats`` rounds is reported (the routes taking turns).

Run: .venv/bin/python benchmarks/bench_wearer.py [--rows 1000000] [--repeats 5] [--command]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from app import Design  # noqa: E402
from app.design.kinematics import as_batch, theta_rad  # noqa: E402
from app.wearer import anatomy  # noqa: E402
from benchmarks.bench_model import machine  # noqa: E402

BEFORE_COMMIT = "9c6451d"  # main before issue 21's wearer work (the closed form and Poses)


# ---- the before route: app.wearer.anatomy as it was (a copy, for the ratio) -------------------
@dataclass(frozen=True)
class OldAngles:
    elbow_flexion_deg: np.ndarray
    humeral_elevation_deg: np.ndarray
    plane_of_elevation_deg: np.ndarray
    isb_axial_rotation_deg: np.ndarray
    humeral_rotation_deg: np.ndarray
    forearm_elevation_deg: np.ndarray
    forearm_plane_deg: np.ndarray


def _old_wrap_deg(a: np.ndarray) -> np.ndarray:
    return (a + 180.0) % 360.0 - 180.0


def old_humerus_in_thorax(theta: np.ndarray) -> np.ndarray:
    s, c = np.sin(theta), np.cos(theta)
    s0, s2, s3, s4 = s[:, 0], s[:, 2], s[:, 3], s[:, 4]
    c0, c2, c3, c4 = c[:, 0], c[:, 2], c[:, 3], c[:, 4]
    n = theta.shape[0]
    z, o = np.zeros(n), np.ones(n)
    rz0 = np.stack([c0, -s0, z, s0, c0, z, z, z, o], -1).reshape(n, 3, 3)
    rx2 = np.stack([o, z, z, z, c2, -s2, z, s2, c2], -1).reshape(n, 3, 3)
    rz3 = np.stack([c3, -s3, z, s3, c3, z, z, z, o], -1).reshape(n, 3, 3)
    r3 = rz0 @ rx2 @ rz3
    h = np.stack([-c4, -s4, z, z, z, -o, s4, -c4, z], -1).reshape(n, 3, 3)
    thorax = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    return thorax.T @ r3 @ h


def old_angles(design: Design, dtheta_rad) -> OldAngles:
    th = theta_rad(design, as_batch(dtheta_rad))
    s, c = np.sin(th), np.cos(th)
    r = old_humerus_in_thorax(th)
    cos_el = np.clip(r[:, 1, 1], -1.0, 1.0)
    elevation = np.degrees(np.arccos(cos_el))
    sin_el = np.sqrt(np.maximum(1.0 - cos_el * cos_el, 0.0))
    lifted = sin_el > 1e-9
    plane = np.where(lifted, np.degrees(np.arctan2(-r[:, 0, 1], -r[:, 2, 1])), 0.0)
    axial = np.degrees(np.arctan2(-r[:, 1, 0], r[:, 1, 2]))
    hanging_twist = np.degrees(np.arctan2(r[:, 0, 2], r[:, 0, 0]))
    axial = np.where(lifted, axial, hanging_twist)
    s5, c5 = s[:, 5], c[:, 5]
    u5_z = s[:, 2] * s[:, 3] * s5 + c[:, 2] * c5
    rz3_x = c[:, 3] * s5
    rz3_y = s[:, 3] * s5
    rx_y = c[:, 2] * rz3_y - s[:, 2] * c5
    u5_x = c[:, 0] * rz3_x - s[:, 0] * rx_y
    u5_y = s[:, 0] * rz3_x + c[:, 0] * rx_y
    return OldAngles(
        elbow_flexion_deg=np.degrees(th[:, 4] - th[:, 5]),
        humeral_elevation_deg=elevation,
        plane_of_elevation_deg=plane,
        isb_axial_rotation_deg=np.where(lifted, axial, 0.0),
        humeral_rotation_deg=_old_wrap_deg(np.where(lifted, plane + axial, axial)),
        forearm_elevation_deg=np.degrees(np.arccos(np.clip(-u5_z, -1.0, 1.0))),
        forearm_plane_deg=np.degrees(np.arctan2(u5_x, -u5_y)),
    )


def old_rom_violations(design: Design, dtheta_rad, rom=None) -> dict[str, np.ndarray]:
    table = anatomy.rom_table(rom)
    a = old_angles(design, dtheta_rad)
    lo, hi = table.elbow_flexion_deg
    elbow = (a.elbow_flexion_deg < lo) | (a.elbow_flexion_deg > hi)
    elevation = a.humeral_elevation_deg > table.elevation_limit_deg(a.plane_of_elevation_deg)
    rot = a.humeral_rotation_deg
    rotation = (rot > table.medial_rotation_deg) | (rot < -table.lateral_rotation_deg)
    return {"elbow_flexion": elbow, "humeral_elevation": elevation, "humeral_rotation": rotation}


def old_within_rom(design: Design, dtheta_rad, rom=None) -> np.ndarray:
    v = old_rom_violations(design, dtheta_rad, rom)
    return ~(v["elbow_flexion"] | v["humeral_elevation"])


def old_within_rom_blocks(design: Design, dtheta_rad, rom=None, block: int = 65_536):
    dtheta = as_batch(dtheta_rad)
    table = anatomy.rom_table(rom)
    out = np.empty(len(dtheta), dtype=bool)
    for i in range(0, len(dtheta), block):
        out[i : i + block] = old_within_rom(design, dtheta[i : i + block], table)
    return out


# ---- 1. angles and the range of motion at 1M rows -----------------------------------------------
def random_poses(design: Design, rows: int, seed: int) -> np.ndarray:
    lo, hi = np.radians(design.dtheta_min_deg), np.radians(design.dtheta_max_deg)
    return lo + np.random.default_rng(seed).random((rows, 6)) * (hi - lo)


def read_all(a) -> float:
    """Every field of the wearer's angles read (the sum only keeps the reads from being idle)."""
    return float(sum(getattr(a, f)[0] for f in anatomy.Angles.FIELDS))


def bench_angles(design: Design, rows: int, repeats: int) -> None:
    routes = {
        "within_rom_blocks": (
            lambda x: old_within_rom_blocks(design, x),
            lambda x: anatomy.within_rom_blocks(design, x),
        ),
        "within_rom (one batch)": (
            lambda x: old_within_rom(design, x),
            lambda x: anatomy.within_rom(design, x),
        ),
        "angles, all seven fields read": (
            lambda x: read_all(old_angles(design, x)),
            lambda x: read_all(anatomy.angles(design, x)),
        ),
    }
    x = random_poses(design, rows, seed=1000)
    differ = int((old_within_rom_blocks(design, x) != anatomy.within_rom_blocks(design, x)).sum())
    print(f"  within_rom: the routes differ at {differ} of {rows:,} poses")
    for name, (before, after) in routes.items():
        best = {"before": np.inf, "after": np.inf}
        for rep in range(repeats):
            order = (("before", before), ("after", after))
            for label, fn in order if rep % 2 == 0 else order[::-1]:
                x = random_poses(design, rows, seed=rep * 2 + (label == "after"))  # fresh
                t0 = time.perf_counter()
                fn(x)
                best[label] = min(best[label], time.perf_counter() - t0)
        b, a = rows / best["before"], rows / best["after"]
        print(
            f"  {name:<32} before {b / 1e6:6.2f} M poses/s ({best['before'] * 1e3:7.1f} ms)"
            f"   after {a / 1e6:6.2f} M poses/s ({best['after'] * 1e3:7.1f} ms)   {a / b:5.1f}x"
        )


# ---- 2. the Wearer tab's worker, one pose -------------------------------------------------------
WORKER_CHILD = """
import json, statistics, sys, time
from types import SimpleNamespace
import numpy as np
from app import Design
import app.ui.panels.wearer as panel
from app.ui.panels.wearer import WearerPanel
from app.wearer import Cuffs
poses, rounds = int(sys.argv[1]), int(sys.argv[2])
d = Design.paper()
me = SimpleNamespace(cuff_set=Cuffs())
lo, hi = np.array(d.dtheta_min_deg), np.array(d.dtheta_max_deg)
rng = np.random.default_rng(7)
states = [SimpleNamespace(design=d, dtheta_deg=tuple(lo + rng.random(6) * (hi - lo)))
          for _ in range(poses)]
for s in states[:20]:
    WearerPanel._compute(me, s)  # warm: imports, lazy loads, first calls
out = []
for _ in range(rounds):
    times = []
    for s in states:
        t0 = time.perf_counter()
        WearerPanel._compute(me, s)
        times.append(time.perf_counter() - t0)
    out.append(statistics.median(times))
print(json.dumps({"median_s": min(out), "file": panel.__file__}))
"""


def before_tree(tmp: Path) -> Path | None:
    """The package at BEFORE_COMMIT in ``tmp`` (app, assets, examples, pyproject.toml), or None
    without git or the commit."""
    dest = tmp / "before"
    dest.mkdir()
    try:
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", BEFORE_COMMIT, "app", "assets", "examples",
             "pyproject.toml"],
            capture_output=True, check=True,
        )  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return None
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive.stdout, check=True)
    return dest


def run_child(tree: Path, args: list[str], code: str | None = None) -> tuple[float, str]:
    """(wall s, stdout) of ``python -c code ARGS`` (else ``-m app ARGS``) with ``tree``'s app."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    cmd = [sys.executable, "-c", code, *args] if code else [sys.executable, "-m", "app", *args]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(proc.stderr)
    return wall, proc.stdout


def bench_worker(trees: dict[str, Path], poses: int, repeats: int) -> None:
    best = dict.fromkeys(trees, np.inf)
    for rep in range(repeats):
        labels = list(trees) if rep % 2 == 0 else list(trees)[::-1]
        for label in labels:
            _, out = run_child(trees[label], [str(poses), "3"], WORKER_CHILD)
            doc = json.loads(out.strip().splitlines()[-1])
            assert Path(doc["file"]).resolve().is_relative_to(trees[label].resolve()), doc
            best[label] = min(best[label], doc["median_s"])
    line = "   ".join(f"{k} {v * 1e3:6.2f} ms" for k, v in best.items())
    ratio = f"   {best['before'] / best['after']:4.1f}x" if len(best) == 2 else ""
    print(f"  WearerPanel._compute, median per pose over {poses} poses: {line}{ratio}")


def bench_command(trees: dict[str, Path], rows: int, repeats: int) -> None:
    from benchmarks.bench_trajectory import write_trajectory

    with tempfile.TemporaryDirectory() as tmp:
        traj, out = Path(tmp) / "traj.csv", Path(tmp) / "torques.csv"
        write_trajectory(traj, rows, timed=True)
        best = dict.fromkeys(trees, np.inf)
        for rep in range(repeats):
            labels = list(trees) if rep % 2 == 0 else list(trees)[::-1]
            for label in labels:
                args = ["torques", "--trajectory", str(traj), "--out", str(out)]
                best[label] = min(best[label], run_child(trees[label], args)[0])
    line = "   ".join(f"{k} {v:6.2f} s" for k, v in best.items())
    ratio = f"   {best['before'] / best['after']:4.2f}x" if len(best) == 2 else ""
    print(f"  torques --trajectory ({rows:,} rows, with t) --out: {line}{ratio}")


# ---- 4. slider events beside the worker ------------------------------------------------------
def bench_events(design: Design, events: int, rounds: int) -> None:
    import contextlib
    import io
    import statistics

    import app.ui.panels.wearer as panel
    from app.ui.server import serve

    interval = panel.MIN_INTERVAL_S
    with contextlib.redirect_stdout(io.StringIO()):
        _server, proto = serve(design, host="127.0.0.1", port=0, block=False)
    rng = np.random.default_rng(0)
    lo, hi = design.dtheta_min_deg, design.dtheta_max_deg

    def run(n: int) -> list[float]:
        times = []
        for _ in range(n):
            i = int(rng.integers(0, 6))
            v = float(np.round(rng.uniform(lo[i], hi[i]), 1))
            t0 = time.perf_counter()
            proto.apply(lambda s, i=i, v=v: s.with_joint(i, v))
            times.append((time.perf_counter() - t0) * 1e3)
            time.sleep(0.01)
        return times

    try:
        run(50)  # warm
        got: dict[str, list[float]] = {"worker": [], "worker held back": []}
        for rep in range(rounds):
            labels = list(got) if rep % 2 == 0 else list(got)[::-1]
            for label in labels:
                panel.MIN_INTERVAL_S = interval if label == "worker" else 3600.0
                with proto.wearer._cond:
                    proto.wearer._cond.notify_all()
                if label == "worker":
                    proto.wearer.wait()
                time.sleep(0.2)
                got[label].append(statistics.median(run(events)))
    finally:
        panel.MIN_INTERVAL_S = interval
        proto.close()
    line = "   ".join(f"{k}: {min(v):5.2f} ms (rounds {', '.join(f'{x:.2f}' for x in v)})"
                       for k, v in got.items())  # fmt: skip
    print(f"  apply per joint event, median of {events}, MIN_INTERVAL_S = {interval:g} s: {line}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000, help="poses for the angles")
    parser.add_argument("--repeats", type=int, default=5, help="rounds (best reported)")
    parser.add_argument("--poses", type=int, default=300, help="poses for the worker's call")
    parser.add_argument("--command", action="store_true", help="also the torques command")
    parser.add_argument("--events", type=int, default=0, help="slider events per round (4.)")
    args = parser.parse_args(argv)
    print(f"machine: {machine()}", flush=True)
    design = Design.paper()
    print(f"1. the wearer's angles and range of motion at {args.rows:,} poses (best of "
          f"{args.repeats}, fresh poses each repetition)", flush=True)  # fmt: skip
    bench_angles(design, args.rows, args.repeats)
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"after": ROOT}
        old = before_tree(Path(tmp))
        if old is None:
            print(f"  (no git or no commit {BEFORE_COMMIT}: the before routes of 2 and 3 skipped)")
        else:
            trees = {"before": old, "after": ROOT}
        print(f"2. the Wearer tab's worker, one pose (children; before = {BEFORE_COMMIT})",
              flush=True)  # fmt: skip
        bench_worker(trees, args.poses, max(args.repeats // 2, 1))
        if args.command:
            print("3. the command line", flush=True)
            bench_command(trees, args.rows, 2)
    if args.events > 0:
        print("4. slider events beside the Wearer tab's worker (in this process)", flush=True)
        bench_events(design, args.events, max(args.repeats // 2, 1) * 2)
    print(f"load average now: {machine().rsplit('load average ', 1)[1]}")


if __name__ == "__main__":
    main()
