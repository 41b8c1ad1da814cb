"""Benchmark of the short commands as a user runs them (issue 21, item 3). A script, not a test.

Each command runs as its own process on the paper's design, as typed in a terminal (numba's
cache warm, as ``scripts/setup.sh`` leaves it), and its wall time is compared with Python's own
start in the same run (``python -c pass`` and ``python -m app --help``, which imports the CLI):
the difference is the work the command adds. The commands take turns in each round; the best of
``--repeats`` rounds is printed, with the machine and its load.

Target (issue 21): ``report``, ``torques`` and ``optimize-springs`` well under a second of work
beyond Python's start.

Run: .venv/bin/python benchmarks/bench_commands.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.bench_model import machine  # noqa: E402

POSE = ["0", "0", "30", "0", "20", "-40"]  # deg, R0..R5: an arm raised, the elbow bent


def commands(out: Path) -> dict[str, list[str]]:
    py = [sys.executable]
    app = [*py, "-m", "app"]
    return {
        "python -c pass": [*py, "-c", "pass"],
        "python -m app --help": [*app, "--help"],
        "report": [*app, "report"],
        "report --json": [*app, "report", "--json"],
        "torques --dtheta 0 0 30 0 20 -40": [*app, "torques", "--dtheta", *POSE],
        "optimize-springs (tuned, the default)": [*app, "optimize-springs", "--out", str(out)],
        "optimize-springs --robust": [*app, "optimize-springs", "--robust", "--out", str(out)],
        "optimize-springs --nominal": [*app, "optimize-springs", "--nominal", "--out", str(out)],
        "optimize-springs --ideal": [*app, "optimize-springs", "--ideal", "--out", str(out)],
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"machine: {machine()}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        cmds = commands(Path(tmp) / "optimised.json")
        best = dict.fromkeys(cmds, float("inf"))
        for _ in range(args.repeats):
            for label, cmd in cmds.items():
                t = time.perf_counter()
                subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
                best[label] = min(best[label], time.perf_counter() - t)
    start = best["python -m app --help"]
    print(f"best of {args.repeats} rounds, wall time of the process:")
    for label, t in best.items():
        extra = "" if label.startswith("python") else f"  ({t - start:+.2f} s beyond app --help)"
        print(f"  {label:40s} {t:6.2f} s{extra}")
    print(f"load average now: {machine().rsplit('load average ', 1)[1]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
