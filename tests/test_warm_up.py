"""The set-up's warm-up (issue 19): `python -m app warm-up` compiles every kernel a first study
and a first large evaluate use, so that afterwards neither compiles anything (numba's on-disk
cache then serves every later process); scripts/setup.sh runs it in both modes."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from app.model import kernel

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PROBE = """
from numba.core.registry import CPUDispatcher
from app.cli.main import main
from app.model import _kernel_jit, _rnea_jit

assert main(["warm-up"]) == 0

def signatures():
    return {f"{m.__name__}.{n}": len(f.signatures) for m in (_kernel_jit, _rnea_jit)
            for n, f in vars(m).items() if isinstance(f, CPUDispatcher)}

before = signatures()
# a first study (compiled: over 2 M candidate-poses) and first large evaluates
assert main(["study", "--vary", "b4=60:240:25", "--vary", "c4=10:70:40", "--out", "/dev/null"]) == 0
import numpy as np
from app import Design, evaluate
from app.core.paths import example
rng = np.random.default_rng(0)
d = Design.load(example("realistic.json")).replace(payload_kg=1.5)
n = 120_000  # past every compiled route's threshold (torques, RNEA, their parallel paths)
dth = rng.uniform(-0.15, 0.0, (n, 6))  # within every joint's range (R5: -140..0 deg)
ev = evaluate(d, dth, dth * 2.0, dth * 3.0)
assert np.isfinite(ev.required).all()
after = signatures()
print("BEFORE", before)
print("NEW", {k: after[k] - before[k] for k in after if after[k] != before[k]})
"""


@pytest.mark.skipif(not kernel.fast_available(), reason=f"no compiled kernel: {kernel.backend()}")
def test_after_warm_up_a_first_study_and_evaluate_compile_nothing(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "EXOPROTO_KERNEL"} | {"PYTHONPATH": ROOT}
    out = subprocess.run(
        [sys.executable, "-c", PROBE], cwd=tmp_path, env=env, capture_output=True, text=True,
        timeout=600, check=True,
    )  # fmt: skip
    assert "warm-up: kernels ready in" in out.stdout
    assert "NEW {}" in out.stdout, out.stdout  # nothing compiled after the warm-up
    before = eval(re.search(r"BEFORE (\{.*\})", out.stdout).group(1))  # noqa: S307 (our own dict)
    # every kernel but the tests' sine helper and the inlined pieces has been compiled (or loaded)
    inlined = {"_sincos", "_rows", "_candidate", "_block"}
    missing = [k for k, n in before.items() if n == 0 and k.split(".")[-1] not in inlined]
    assert missing == ["app.model._kernel_jit.sincos_array"], missing


def test_setup_warms_the_cache_in_both_modes():
    with open(os.path.join(ROOT, "scripts", "setup.sh"), encoding="utf-8") as f:
        text = f.read()
    # one unindented line, after the install branches: run in both modes
    assert len(re.findall(r"^\.venv/bin/python -m app warm-up", text, re.M)) == 1
    assert text.index("-m app warm-up") > text.index('-e ".[fast]"')
    subprocess.run(["bash", "-n", os.path.join(ROOT, "scripts", "setup.sh")], check=True)


@pytest.mark.skipif(not kernel.fast_available(), reason=f"no compiled kernel: {kernel.backend()}")
def test_a_second_process_loads_the_kernels_from_the_cache(tmp_path):
    """numba keys its cache on a function's closure too: the kernels close over a number only,
    so a new process finds them (a closure over a compiled function missed in every process)."""
    code = (
        "from app.model import kernel, _kernel_jit as k\n"
        "kernel.warm_up()\n"
        "fs = (k.torques_serial, k.pose_table, k.peaks_serial, k.peaks_parallel)\n"
        "print(sum(sum(f.stats.cache_hits.values()) for f in fs),"
        " sum(sum(f.stats.cache_misses.values()) for f in fs))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "EXOPROTO_KERNEL"} | {"PYTHONPATH": ROOT}
    run = [sys.executable, "-c", code]
    subprocess.run(run, cwd=tmp_path, env=env, check=True, capture_output=True, timeout=600)
    out = subprocess.run(run, cwd=tmp_path, env=env, check=True, capture_output=True, text=True,
                         timeout=600).stdout.split()  # fmt: skip
    hits, misses = int(out[0]), int(out[1])
    assert misses == 0 and hits >= 4, out
