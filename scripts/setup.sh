#!/usr/bin/env bash
# Set up ExoProto on a fresh machine: a virtual environment with the app (and, with --test,
# what the tests need: pytest, Pinocchio, playwright, ruff, MuJoCo, OpenSim, matplotlib, MyoArm
# (myo-sim, the muscles extra), plus
# Debian's Chromium and urdfdom's check_urdf). No browser is downloaded: the browser tests drive
# Debian's /usr/bin/chromium.
set -euo pipefail
cd "$(dirname "$0")/.."

want_test=0
[ "${1:-}" = "--test" ] && want_test=1

PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "[setup] creating .venv with $($PY --version)"
  "$PY" -m venv .venv
fi
PIP=(.venv/bin/python -m pip install --quiet --disable-pip-version-check)
if [ "$want_test" = 1 ]; then
  # the tests cover MuJoCo/OpenSim, the compiled kernel (numba) and the Dask runs: all required
  echo "[setup] installing the app with the test, engines, fast, cluster and muscles extras into .venv"
  "${PIP[@]}" -e ".[test,engines,fast,cluster,muscles]"
else
  echo "[setup] installing the app (with the compiled kernel, numba, where it installs) into .venv"
  "${PIP[@]}" -e ".[fast]" || {
    echo "[setup] numba did not install here: the app runs on its numpy path (slower)"
    "${PIP[@]}" -e "."
  }
fi

if [ "$want_test" = 1 ]; then
  missing=()
  [ -x /usr/bin/chromium ] || missing+=(chromium)
  command -v check_urdf >/dev/null 2>&1 || missing+=(liburdfdom-tools)
  fc-list 2>/dev/null | grep -qi dejavu || missing+=(fonts-dejavu-core)
  if [ "${#missing[@]}" -gt 0 ]; then
    echo "[setup] installing Debian packages: ${missing[*]}"
    SUDO=""
    [ "$(id -u)" = 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
fi
# Compile the fast kernels (numba) now, into numba's on-disk cache beside the sources, so that
# no user's first study or first large evaluate waits 15-25 s for a compiler (both modes).
echo "[setup] compiling the fast kernels into numba's cache (python -m app warm-up)"
.venv/bin/python -m app warm-up || echo "[setup] warm-up failed: the first study compiles instead"
echo "[setup] ready"
