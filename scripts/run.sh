#!/usr/bin/env bash
# Set up and start the browser app on the paper's design (pass --design F, --port P, ...).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/python -m app "$@"
