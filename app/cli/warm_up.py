"""``python -m app warm-up``: compile the fast kernels into numba's on-disk cache now, so that no
first study or first large evaluate waits for a compiler (scripts/setup.sh runs it).

What it compiles: every function of app.model._kernel_jit a study or an evaluate calls (serial
and parallel torques and peaks, the pose table: app.model.kernel.warm_up) and the compiled
recursive Newton-Euler of app.model._rnea_jit (its self-check, app.model.rnea.backend).

Where numba keeps the cache: NUMBA_CACHE_DIR when set (``--cache-dir`` sets it for this run);
else the ``__pycache__`` folder beside the source when that folder is writable (a checkout, a
virtual environment); else, for a read-only install (a system site-packages), the user's own
cache folder (~/.cache/numba; numba falls back to it by itself): then each user runs
``python -m app warm-up`` once (without it a read-only install's first study waits some 25 s
for the compiler, with it about 3 s). A shared folder (``--cache-dir DIR``, users'
NUMBA_CACHE_DIR=DIR) works only where the users can write to it: numba skips a cache folder it
cannot write.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from app.core.errors import InputError

NAME = "warm-up"
HELP = "compile the fast kernels into numba's on-disk cache (set-up runs it)"


def register(sub) -> argparse.ArgumentParser:
    sp = sub.add_parser(NAME, help=HELP)
    sp.add_argument(
        "--cache-dir",
        metavar="DIR",
        help="numba's cache folder for this run (sets NUMBA_CACHE_DIR; default: numba's own "
        "choice, the source's __pycache__ where writable, else ~/.cache/numba)",
    )
    return sp


def _writable_folder(text: str) -> Path:
    path = Path(text).expanduser().resolve()
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        raise InputError("--cache-dir", text, "a folder this user can create and write") from None
    return path


def cache_folder(dispatcher) -> str:
    """Where numba keeps (or would keep) a compiled function's cache."""
    cache = getattr(dispatcher, "_cache", None)
    path = getattr(cache, "_cache_path", None)
    return str(path) if path else "nowhere (numba caching is off)"


def run(args: argparse.Namespace) -> None:
    if args.cache_dir is not None:
        os.environ["NUMBA_CACHE_DIR"] = str(_writable_folder(args.cache_dir))
    from app.model import kernel, rnea  # numba loads here, never when the parser is built

    t0 = time.perf_counter()
    kernel.warm_up()
    if not kernel.fast_available():
        print(f"warm-up: nothing to compile: {kernel.backend()}")
        return
    t_kernel = time.perf_counter() - t0
    rnea_route = rnea.backend()  # compiles (or loads) the RNEA through its self-check
    t_all = time.perf_counter() - t0
    from app.model import _kernel_jit

    print(
        f"warm-up: kernels ready in {t_all:.1f} s (study kernel {t_kernel:.1f} s, "
        f"{kernel.backend()}; RNEA: {rnea_route}); numba cache: "
        f"{cache_folder(_kernel_jit.peaks_parallel)}"
    )
