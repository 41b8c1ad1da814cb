"""Benchmark: a 1,000,000-row trajectory through ``torques --trajectory F --out G`` (issue 14,
item 4). A script, not a timed test.

Writes a trajectory CSV of N rows (t and dtheta0..dtheta5 in degrees, uniform within Table 2),
then runs the command line on it in a child process and prints its wall time and peak memory
(the child's maximum resident set, from getrusage), and the same for reading the written
torque table back (the round trip); once static (no time column) and once with time, which adds
the inverse dynamics (app.model.rnea). Beside it, in the same run, the plain script a user
would write without ExoProto (issue 21): polars read, ``numpy.gradient``, a per-pose
``pin.rnea`` loop on the exported URDF, polars write of the six torques, also in a child.
Targets: < 10 s and < 1 GB for 1,000,000 rows, and with time at least 2x faster than the
plain script (the two take turns over ``--repeats`` rounds; best of each).

Run: .venv/bin/python benchmarks/bench_trajectory.py [--rows 1000000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def write_trajectory(path: Path, rows: int, timed: bool = True) -> None:
    import polars as pl

    sys.path.insert(0, str(ROOT))
    from app import Design

    d = Design.paper()
    lo, hi = np.array(d.dtheta_min_deg), np.array(d.dtheta_max_deg)
    x = lo + np.random.default_rng(0).random((rows, 6)) * (hi - lo)
    columns = {"t": np.arange(rows) * 0.01} if timed else {}
    columns |= {f"dtheta{i}": np.round(x[:, i], 4) for i in range(6)}
    pl.DataFrame(columns).write_csv(path)


def run_child(args: list[str]) -> tuple[float, float]:
    """Wall time (s) and peak resident memory (MB) of ``python -m app ARGS`` in a child."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "app", *args], cwd=ROOT, capture_output=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(proc.stderr.decode())
    # ru_maxrss of the children is the largest of all children so far: run one child per call
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return wall, peak_kb / 1024.0


PLAIN_SCRIPT = """
import sys, numpy as np, polars as pl, pinocchio as pin
traj, urdf, out = sys.argv[1:4]
df = pl.read_csv(traj)
t = df["t"].to_numpy()
q = np.radians(df.select([f"dtheta{i}" for i in range(6)]).to_numpy())
v = np.gradient(q, t, axis=0)
a = np.gradient(v, t, axis=0)
model = pin.buildModelFromUrdf(urdf, mimic=True)
data = model.createData()
iq = [model.idx_qs[model.getJointId(f"R{i}")] for i in range(6)]
iv = [model.idx_vs[model.getJointId(f"R{i}")] for i in range(6)]
tau = np.empty_like(q)
qq, vv, aa = np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv)
for k in range(len(q)):
    qq[iq], vv[iv], aa[iv] = q[k], v[k], a[k]
    tau[k] = pin.rnea(model, data, qq, vv, aa)[iv]
pl.DataFrame({"t": t} | {f"tau_R{i}_nmm": tau[:, i] * 1e3 for i in range(6)}).write_csv(out)
"""


def run_plain_script(traj: Path, out_dir: Path) -> tuple[float, float]:
    """Wall time and peak memory of PLAIN_SCRIPT in a child (the URDF written beforehand)."""
    sys.path.insert(0, str(ROOT))
    from app import Design
    from app.export.urdf import write_urdf_folder

    urdf = write_urdf_folder(Design.paper(), out_dir / "urdf")
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", PLAIN_SCRIPT, str(traj), str(urdf), str(out_dir / "plain.csv")],
        capture_output=True,
    )
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(proc.stderr.decode())
    return wall, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3, help="rounds of ExoProto vs the script")
    a = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; "
          f"rows: {a.rows:,}")  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        for timed, what in ((False, "static (no t column)"), (True, "with t: + inverse dynamics")):
            traj, out = Path(tmp) / "traj.csv", Path(tmp) / "torques.csv"
            write_trajectory(traj, a.rows, timed)
            wall, peak = run_child(["torques", "--trajectory", str(traj), "--out", str(out)])
            size_in, size = traj.stat().st_size / 2**20, out.stat().st_size / 2**20
            print(f"{what}: {size_in:.1f} MiB in, {wall:.2f} s, peak memory so far "
                  f"{peak:.0f} MB (targets < 10 s, < 1000 MB); wrote {size:.1f} MiB")  # fmt: skip
            back = Path(tmp) / "again.csv"
            wall, peak = run_child(["torques", "--trajectory", str(out), "--out", str(back)])
            a_ = np.loadtxt(out, delimiter=",", skiprows=1, max_rows=100_000)
            b_ = np.loadtxt(back, delimiter=",", skiprows=1, max_rows=100_000)
            print(f"  read back: {wall:.2f} s; largest change of a cell in the first 100,000 "
                  f"rows {np.abs(a_ - b_).max():.3g}")  # fmt: skip
            if timed:
                # the two take turns, --repeats rounds, best of each: a shared machine's load
                # then hits both alike
                ours_all, plain_all = [], []
                for _ in range(a.repeats):
                    args = ["torques", "--trajectory", str(traj), "--out", str(out)]
                    ours_all.append(run_child(args)[0])
                    plain, peak = run_plain_script(traj, Path(tmp))
                    plain_all.append(plain)
                ours, plain = min(ours_all), min(plain_all)
                pairs = zip(ours_all, plain_all, strict=True)
                runs = ", ".join(f"{o:.2f}/{p:.2f}" for o, p in pairs)
                print(f"  plain script (polars, numpy.gradient, per-pose pin.rnea, polars): best "
                      f"{plain:.2f} s, peak memory so far {peak:.0f} MB; ExoProto best "
                      f"{ours:.2f} s: {plain / ours:.2f}x faster (target >= 2x); rounds, "
                      f"ExoProto/plain s: {runs}; load {os.getloadavg()[0]:.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
