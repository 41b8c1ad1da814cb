#!/usr/bin/env bash
# Set up everything the tests need, then run the whole suite: lint, the type check (mypy), unit
# tests, the install check (tests/test_install.py: the wheel in a clean venv, ~1.5 min) and the
# browser tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
echo "[test] ruff"
.venv/bin/ruff check .
.venv/bin/ruff format --check .
echo "[test] mypy"
.venv/bin/python -m mypy  # the files and settings: [tool.mypy] in pyproject.toml
echo "[test] pytest"
exec .venv/bin/python -m pytest "$@"
